#!/usr/bin/env bash
# The tables behind a default of the method (docs/psm.md): validate's corpus run over every
# recording in data/ as recorded, at 0 and 1 kg, once per value of one configuration key, and the
# "By group" rows of its corpus.md (written by validate: runs outside a bound, clamps, goals missed,
# the ratios to the DMP, timing, tracking, path error) for the tuning part and, apart, for the
# evaluation part. The default is chosen on the tuning table alone.
#
#   bash scripts/choose-default.sh NAME KEY V1,V2,... [--write-docs]
#
# writes results/choices/blocks/NAME-tuning.md and NAME-evaluation.md; with --write-docs also the
# blocks of the same names in docs/psm.md. Example (the cut points, docs/psm.md section 2):
#   bash scripts/choose-default.sh cut-points cut_points 6,7,8,9,10,12,16 --write-docs
set -euo pipefail
cd "$(dirname "$0")/.."
if [ $# -lt 3 ]; then
    echo "usage: $0 NAME KEY V1,V2,... [--write-docs]" >&2
    exit 2
fi
name=$1 key=$2 values=$3 write_docs=${4:-}
if [ -n "$write_docs" ] && [ "$write_docs" != "--write-docs" ]; then
    echo "$0: the fourth argument is --write-docs or nothing, not '$write_docs'" >&2
    exit 2
fi
bash scripts/setup-mujoco.sh > /dev/null
cargo build --release --bin validate
work=target/choose/$name
mkdir -p "$work" results/choices/blocks
IFS=, read -r -a list <<< "$values"
for part in tuning evaluation; do
    : > "$work/$part.md"
done
header=""
for v in "${list[@]}"; do
    out="$work/$v"
    rm -rf "$out"
    # validate exits non-zero when a gate fails: that is a row of the table, not an error; no
    # corpus.md is one (a bad key or value: see the log).
    ./target/release/validate --corpus data/ui-prmd/vicon --set "$key=$v" --out "$out" > "$out.log" 2>&1 || true
    if [ ! -f "$out/corpus.md" ]; then
        echo "$0: validate with $key=$v wrote no corpus.md; see $out.log" >&2
        tail -3 "$out.log" >&2
        exit 1
    fi
    table=$(awk '/^## By group/ { on = 1; next } on && /^\|/ { print; seen = 1; next } seen { exit }' "$out/corpus.md")
    header=$(echo "$table" | head -1 | sed "s/^| group |/| $key |/")
    sep=$(echo "$table" | sed -n 2p)
    for part in tuning evaluation; do
        echo "$table" | grep "^| $part |" | sed "s/^| $part |/| $v |/" >> "$work/$part.md"
    done
done
for part in tuning evaluation; do
    { echo "$header"; echo "$sep"; cat "$work/$part.md"; } > "results/choices/blocks/$name-$part.md"
    echo "results/choices/blocks/$name-$part.md"
done
if [ -n "$write_docs" ]; then
    python3 - "$name" "$0 $*" <<'PY'
import sys
name, command = sys.argv[1], sys.argv[2]
path = "docs/psm.md"
text = open(path).read()
for part in ("tuning", "evaluation"):
    block = f"{name}-{part}"
    body = open(f"results/choices/blocks/{block}.md").read()
    begin, end = f"<!-- {block}:begin", f"<!-- {block}:end -->"
    a = text.find(begin)
    b = text.find(end, a)
    if a < 0 or b < 0:
        sys.exit(f"{path}: no block {block} (`{begin} ... -->` to `{end}`)")
    text = text[:a] + f"{begin} (written by `bash {command}`) -->\n" + body + text[b:]
open(path, "w").write(text)
print(f"{path}: blocks {name}-tuning, {name}-evaluation")
PY
fi
