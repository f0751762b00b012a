#!/usr/bin/env bash
# The table of docs/results.md, "Payload sweeps under the 16 N m limit": one row per committed
# payload sweep (results/sweeps/*/, written by `sweep`, commands in docs/sweeps.md), read from its
# sweep.csv and spec.json: the payloads at which the PSM's fit held its torque limit, those where
# it was solved only with the torque limits relaxed, the first infeasible one, and in MuJoCo the
# payloads at which the PSM went over the limit it was fitted with and the DMP over the same limit.
#
#   bash scripts/sweep-summary.sh [--write-docs]
#
# writes the table to results/sweeps/blocks/payload-sweeps.md; with --write-docs also into
# docs/results.md's block of that name.
set -euo pipefail
cd "$(dirname "$0")/.."
write_docs=${1:-}
if [ -n "$write_docs" ] && [ "$write_docs" != "--write-docs" ]; then
    echo "$0: the argument is --write-docs or nothing, not '$write_docs'" >&2
    exit 2
fi
python3 - "$write_docs" "$0 $*" <<'PY'
import csv, glob, json, os, sys

write_docs, command = sys.argv[1], sys.argv[2].strip()


def kg(v):
    return f"{float(v):g} kg"


def span(values):
    """Payloads [kg] as ranges of consecutive grid values: '0-0.65 kg', or 'none'."""
    if not values:
        return "none"
    return ", ".join(f"{a:g}" if a == b else f"{a:g}-{b:g}" for a, b in values) + " kg"


def runs(payloads, grid):
    """Consecutive runs of `payloads` along the sorted `grid`."""
    out, idx = [], {p: i for i, p in enumerate(grid)}
    for p in sorted(payloads):
        if out and idx[p] == idx[out[-1][1]] + 1:
            out[-1] = (out[-1][0], p)
        else:
            out.append((p, p))
    return out


rows = []
for d in sorted(p for p in glob.glob("results/sweeps/*/") if os.path.isfile(p + "spec.json")):
    spec = json.load(open(d + "spec.json"))["spec"]
    cases = list(csv.DictReader(open(d + "sweep.csv")))
    limit = {float(c["constraints.torque_limit"]) for c in cases}
    if len(limit) != 1 or {a["key"] for a in spec["axes"]} != {"payload_kg", "constraints.torque_limit"}:
        sys.exit(f"{d}: not a payload sweep under one torque limit")
    limit = limit.pop()
    grid = sorted({float(c["payload_kg"]) for c in cases})
    psm = {float(c["payload_kg"]): c for c in cases if c["controller"] == "psm"}
    dmp = {float(c["payload_kg"]): c for c in cases if c["controller"] == "dmp"}
    held = [p for p, c in psm.items() if c["fit_status"] == "Solved"]
    relaxed = [p for p, c in psm.items() if c["fit_status"].startswith("Solved (")]
    infeasible = sorted(p for p in grid if p not in held and p not in relaxed)
    over = [p for p in held + relaxed if int(psm[p]["limit_violations"] or 0) > 0]
    worst = max(over, key=lambda p: float(psm[p]["worst_violation_nm"]), default=None)
    over_text = span(runs(over, grid))
    if worst is not None:
        w = psm[worst]
        over_text += f" (worst {float(w['worst_violation_nm']):.2f} N m over at {kg(worst)}, {w['limit_violations']} steps)"
    dmp_over = [p for p, c in dmp.items() if int(c["limit_violations"] or 0) > 0]
    source = spec["demo_name"] or "synthetic"
    rows.append(
        f"| {spec['motion']} ({source}) | {kg(grid[0])} to {kg(grid[-1])}, {len(grid)} payloads | {limit:g} N m | "
        f"{span(runs(held, grid))} | {span(runs(relaxed, grid))} | "
        f"{kg(infeasible[0]) if infeasible else 'none'} | {over_text} | {span(runs(dmp_over, grid))} |"
    )
table = "\n".join(
    [
        "| motion (demonstration) | payloads | torque limit | PSM fit within the limit | PSM fit solved with the torque limits relaxed | PSM fit first infeasible | PSM over its fitted limit in MuJoCo | DMP over the limit in MuJoCo |",
        "|---|---|---|---|---|---|---|---|",
    ]
    + rows
)
os.makedirs("results/sweeps/blocks", exist_ok=True)
open("results/sweeps/blocks/payload-sweeps.md", "w").write(table + "\n")
print("results/sweeps/blocks/payload-sweeps.md")
if write_docs:
    path, block = "docs/results.md", "payload-sweeps"
    text = open(path).read()
    begin, end = f"<!-- {block}:begin", f"<!-- {block}:end -->"
    a, b = text.find(begin), text.find(end)
    if a < 0 or b < a:
        sys.exit(f"{path}: no block {block} (`{begin} ... -->` to `{end}`)")
    text = text[:a] + f"{begin} (written by `bash {command}`) -->\n" + table + "\n" + text[b:]
    open(path, "w").write(text)
    print(f"{path}: block {block}")
PY
