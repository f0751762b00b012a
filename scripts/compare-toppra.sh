#!/usr/bin/env bash
# The tool a user would pick for a torque limit, beside the PSM: the demonstrated path retimed by
# TOPP-RA (toppra 0.6.10, torques by Pinocchio 4.1.0's RNEA on models/yumi/yumi.urdf with the
# payload; scripts/toppra_retime.py), time-optimal and never faster than the demonstration, run
# in the same MuJoCo loop as PSM and DMP through `validate --reference` under the same limit and
# metrics. Two recordings at 1 kg (m10 s01 e01, the calibrated case; m10 s01 e02), each under the
# paper's ratio of its DMP's peak (16 / 19.5) and under the lowest limit the PSM holds, both read
# from results/limits/lowest_limits.csv (`claims`). Writes results/limits/toppra.csv and
# results/limits/blocks/toppra.md; with --write-docs the block in docs/results.md too.
# Installs the Python packages into a scratch virtual environment under target/ (PyPI).
set -euo pipefail
cd "$(dirname "$0")/.."
out=target/toppra-compare
mkdir -p "$out" results/limits/blocks
if [ ! -x "$out/venv/bin/python" ]; then
    python3 -m venv "$out/venv"
fi
"$out/venv/bin/pip" install -q toppra==0.6.10 pin==4.1.0 numpy==2.4.6 scipy==1.17.1
cargo build --release -q --bin correspond --bin validate
rows="$out/rows.jsonl"
: > "$rows"
for rec in m10_s01_e01 m10_s01_e02; do
    demo="data/ui-prmd/vicon/${rec}_positions.txt.gz"
    ./target/release/correspond --demo "$demo" --out "$out/q-$rec" > /dev/null
    limits=$(python3 - "$rec" <<'PY'
import csv, sys
row = next(r for r in csv.DictReader(open("results/limits/lowest_limits.csv")) if r["recording"] == f"{sys.argv[1]}_positions.txt.gz")
print(f"{round(16.0 / 19.5 * float(row['dmp_peak_nm']), 2)} {row['lowest_nm']}")
PY
)
    for limit in $limits; do
        run="$out/run-$rec-$limit"
        plan=$("$out/venv/bin/python" scripts/toppra_retime.py "$out/q-$rec/q.csv" models/yumi/yumi.urdf right 1.0 "$limit" 1000 "$out/toppra-$rec-$limit.csv")
        rm -rf "$run"
        # A limit the PSM cannot hold fails validate's checks; its runs are still written.
        ./target/release/validate --demo "$demo" --payload 1 --torque-limit "$limit" \
            --reference "$out/toppra-$rec-$limit.csv" --out "$run" > "$run.log" 2>&1 || true
        test -f "$run/summary.json" || { echo "validate wrote no summary for $rec at $limit N m: $run.log" >&2; exit 1; }
        python3 - "$rec" "$limit" "$plan" "$run/summary.json" >> "$rows" <<'PY'
import json, sys
rec, limit, plan, summary = sys.argv[1], float(sys.argv[2]), json.loads(sys.argv[3]), json.load(open(sys.argv[4]))
for r in summary["runs"]:
    ctl = "toppra" if r["controller"] == "reference" else r["controller"]
    print(json.dumps({"recording": rec, "limit_nm": limit, "controller": ctl, "fit": r.get("fit_status"),
                      "limit_violations": r.get("limit_violations"), "worst_violation": r.get("worst_violation"),
                      "peak_nm": max(r["peak_abs_torque"]) if r.get("peak_abs_torque") else None,
                      "time_to_goal_s": r.get("time_to_goal_s"), "path_error_mean_rad": r.get("path_error_mean_rad"),
                      "mean_sq_torque": r.get("mean_sq_torque_norm"), "saturations": r.get("saturations"),
                      "planned_duration_s": plan.get("duration_s") if ctl == "toppra" else None,
                      "planned_peak_nm": plan.get("planned_peak_1ms_nm") if ctl == "toppra" else None,
                      "demo_duration_s": plan.get("demo_duration_s")}))
PY
    done
done
python3 - "$rows" "${1:-}" <<'PY'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
num = lambda v, f: "" if v is None else (repr(v) if f == "r" else format(v, f))
with open("results/limits/toppra.csv", "w") as f:
    f.write("recording,payload_kg,limit_nm,controller,fit,limit_violations,peak_nm,time_to_goal_s,path_error_mean_rad,mean_sq_torque,saturations,planned_duration_s,planned_peak_nm,demo_duration_s\n")
    for r in rows:
        f.write(",".join([r["recording"], "1.0", repr(r["limit_nm"]), r["controller"], str(r["fit"] or ""), num(r["limit_violations"], "d"),
                          num(r["peak_nm"], "r"), num(r["time_to_goal_s"], "r"), num(r["path_error_mean_rad"], "r"), num(r["mean_sq_torque"], "r"),
                          num(r["saturations"], "d"), num(r["planned_duration_s"], "r"), num(r["planned_peak_nm"], "r"), num(r["demo_duration_s"], "r")]) + "\n")
label = {"psm": "PSM", "dmp": "DMP", "toppra": "TOPP-RA"}
cell = lambda v, f: "-" if v is None else format(v, f)
md = "| recording | limit [N m] | controller | MuJoCo steps over the limit | peak [N m] | time to goal [s] | path error [rad] | mean \\|\\|tau\\|\\|^2 [N^2 m^2] | motor clamps | TOPP-RA's plan: duration [s], peak at 1 ms [N m] |\n|---|---|---|---|---|---|---|---|---|---|\n"
for r in rows:
    plan = f"{r['planned_duration_s']:.3f}, {r['planned_peak_nm']:.2f}" if r["controller"] == "toppra" else "-"
    md += f"| {r['recording'].replace('_', ' ')} | {r['limit_nm']:.2f} | {label[r['controller']]} | {cell(r['limit_violations'], 'd')} | {cell(r['peak_nm'], '.2f')} | {cell(r['time_to_goal_s'], '.3f')} | {cell(r['path_error_mean_rad'], '.4f')} | {cell(r['mean_sq_torque'], '.1f')} | {cell(r['saturations'], 'd')} | {plan} |\n"
open("results/limits/blocks/toppra.md", "w").write(md)
if sys.argv[2] == "--write-docs":
    doc = open("docs/results.md").read()
    begin, end = "<!-- toppra:begin (written by `scripts/compare-toppra.sh --write-docs`) -->\n", "<!-- toppra:end -->"
    a, b = doc.index(begin) + len(begin), doc.index(end)
    open("docs/results.md", "w").write(doc[:a] + md + doc[b:])
print(md)
PY
