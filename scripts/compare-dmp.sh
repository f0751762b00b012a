#!/usr/bin/env bash
# Our DMP against movement_primitives 0.9.1 (the field's reference implementation) on the same Q and grid, both
# measured in this one run: m10 s01 e01 mapped by `correspond`, 50 basis functions per joint,
# rollout over tau + 3 s at 1 ms. Installs the Python package into a scratch virtual environment
# under target/ (PyPI), runs `cargo bench --bench dmp`, prints both and the ratio, and writes
# target/dmp-compare/comparison.json.
set -euo pipefail
cd "$(dirname "$0")/.."
out=target/dmp-compare
mkdir -p "$out"
if [ ! -x "$out/venv/bin/python" ]; then
    python3 -m venv "$out/venv"
fi
"$out/venv/bin/pip" install -q movement_primitives==0.9.1 numpy==2.4.6 scipy==1.17.1 pytransform3d==3.18.0
cargo run --release -q --bin correspond -- --demo data/ui-prmd/vicon/m10_s01_e01_positions.txt.gz --out "$out/q" > /dev/null
python_json=$("$out/venv/bin/python" scripts/compare_dmp.py "$out/q/q.csv" 20)
cargo bench -q --bench dmp > "$out/bench.log" 2>&1
median() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['median']['point_estimate'] * 1e-9)" "$1"; }
fit_s=$(median target/criterion/dmp/fit/new/estimates.json)
rollout_s=$(median target/criterion/dmp/rollout/new/estimates.json)
python3 - "$python_json" "$fit_s" "$rollout_s" "$out/comparison.json" <<'PY'
import json, sys
py = json.loads(sys.argv[1]); fit, roll = float(sys.argv[2]), float(sys.argv[3])
ours = fit + roll; theirs = py["imitate_s"] + py["open_loop_s"]
result = {"movement_primitives": py, "ours": {"fit_s": fit, "rollout_s": roll}, "ratio_total": theirs / ours, "ratio_fit": py["imitate_s"] / fit, "ratio_rollout": py["open_loop_s"] / roll}
json.dump(result, open(sys.argv[4], "w"), indent=2)
print(f"movement_primitives 0.9.1: imitate {py['imitate_s'] * 1e3:.2f} ms, open_loop {py['open_loop_s'] * 1e3:.1f} ms ({py['rollout_samples']} samples)")
print(f"ours (criterion dmp/): fit {fit * 1e3:.3f} ms, rollout {roll * 1e3:.2f} ms")
print(f"ratio: fit {result['ratio_fit']:.1f}x, rollout {result['ratio_rollout']:.1f}x, together {result['ratio_total']:.1f}x (goal: 50x)")
PY
