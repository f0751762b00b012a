#!/usr/bin/env bash
# Our DMP against movement_primitives 0.9.1's in the same MuJoCo loop: m10 s01 e01 mapped by
# `correspond`, movement_primitives' rollout written as a CSV (scripts/mp_dmp_rollout.py), and
# `validate --reference` runs it beside our PSM and DMP under the same law, plant and metrics
# (results/reference/: summary.json, reference.md; with --write-docs the block in docs/results.md).
# Installs the Python package into a scratch virtual environment under target/ (PyPI).
set -euo pipefail
cd "$(dirname "$0")/.."
out=target/dmp-compare
demo=data/ui-prmd/vicon/m10_s01_e01_positions.txt.gz
mkdir -p "$out"
if [ ! -x "$out/venv/bin/python" ]; then
    python3 -m venv "$out/venv"
fi
"$out/venv/bin/pip" install -q movement_primitives==0.9.1 numpy==2.4.6 scipy==1.17.1 pytransform3d==3.18.0
cargo run --release -q --bin correspond -- --demo "$demo" --out "$out/q" > /dev/null
"$out/venv/bin/python" scripts/mp_dmp_rollout.py "$out/q/q.csv" "$out/mp-rollout.csv"
cargo run --release -q --bin validate -- --demo "$demo" --reference "$out/mp-rollout.csv" --out results/reference "$@"
