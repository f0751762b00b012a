#!/usr/bin/env bash
# The Slurm job arrays of docs/sweeps.md, run for real: installs Debian's
# slurm-wlm and munge (as root, from Debian's packages) where they are missing, starts munged, a
# controller and a node on this machine, submits a sweep split into shards as a job array (the
# job script of docs/sweeps.md on a small grid), joins the shards with `sweep merge`, runs the
# same sweep in one process, and fails unless sweep.csv and every case file are byte-identical;
# then the same for a corpus run with derived recordings and a Monte Carlo on plant draws
# (`validate --corpus ... --shard i/n`, joined with `validate ... --merge`): every file of the
# merged run byte-identical to the run in one process; then `claims`' per-recording studies (the
# lowest-limits bisection, the ablation, the corpus under the plant: `claims --shard i/n`, joined
# with `claims --recording-studies --merge`) against the same studies in one process.
# Everything it writes is under target/slurm-test/; the daemons are stopped at the end.
#
#   bash scripts/slurm-array-test.sh        (about a minute once built; needs root)
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
work="$root/target/slurm-test"
shards=4
# The grid: the bench's 4-case payload sweep of the real scaption repetition.
grid=(--motion scaption --demo data/ui-prmd/vicon/m10_s01_e01_positions.txt.gz --payload 0:1.5:0.5)

if [ "$(id -u)" != 0 ]; then
    echo "slurm-array-test: needs root (it installs and starts munged, slurmctld and slurmd)" >&2
    exit 2
fi
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
    echo "slurm-array-test: installing slurm-wlm and munge (Debian)"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq slurm-wlm munge >/dev/null
fi

bash scripts/setup-mujoco.sh
# With --tests: the features the test build unified (dev-dependencies included), so that after
# `cargo test --release` (as in .ci/run) the binaries are already built; the two binaries alone
# would build every dependency whose features differ again.
cargo build --release -q --bin sweep --bin validate --bin claims --tests
sweep="$root/target/release/sweep"
validate="$root/target/release/validate"
claims="$root/target/release/claims"

stop() {
    for pidfile in "$work/slurmctld.pid" "$work/slurmd.pid"; do
        [ -f "$pidfile" ] && kill "$(cat "$pidfile")" 2>/dev/null || true
    done
    [ -n "${munge_pid:-}" ] && kill "$munge_pid" 2>/dev/null || true
}
trap stop EXIT

rm -rf "$work"
mkdir -p "$work/state" "$work/spool" "$work/munge"

# munge: a fresh key and socket of our own, so that nothing of the machine's is touched.
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$work/munge/munge.key"
munged --force --key-file="$work/munge/munge.key" --socket="$work/munge/socket" --pid-file="$work/munge/munged.pid" --log-file="$work/munge/munged.log" --seed-file="$work/munge/seed"
munge_pid=$(cat "$work/munge/munged.pid")

host=$(hostname -s)
cpus=$(nproc)
mem=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 / 2 ))
conf="$work/slurm.conf"
cat > "$conf" <<EOF
ClusterName=psmtest
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$work/munge/socket
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
SlurmctldPort=16817
SlurmdPort=16818
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
ReturnToService=2
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$conf"
slurmctld
slurmd
for _ in $(seq 60); do
    if sinfo -h -N -o '%t' 2>/dev/null | grep -q idle; then break; fi
    sleep 1
done
sinfo -h -N -o '%N %t %c' | grep -q idle || { echo "slurm-array-test: the node did not come up" >&2; cat "$work"/slurm*.log >&2; exit 1; }

# The job script of docs/sweeps.md, on the small grid.
cat > "$work/array.sh" <<EOF
#!/bin/bash
#SBATCH --array=0-$((shards - 1))
#SBATCH --cpus-per-task=1
#SBATCH --output=$work/shard-%a.log
cd "$root"
"$sweep" ${grid[*]} --shard \$SLURM_ARRAY_TASK_ID/$shards --threads \$SLURM_CPUS_PER_TASK --out "$work/shards/\$SLURM_ARRAY_TASK_ID"
EOF
start=$(date +%s)
job=$(sbatch --parsable --wait "$work/array.sh")
echo "slurm-array-test: array job $job ($shards shards) done in $(( $(date +%s) - start )) s"
states=$(sacct -n -j "$job" -o State 2>/dev/null || true)
for i in $(seq 0 $((shards - 1))); do
    [ -f "$work/shards/$i/sweep.csv" ] || { echo "slurm-array-test: shard $i wrote no sweep.csv (its log: $work/shard-$i.log)" >&2; cat "$work/shard-$i.log" >&2; exit 1; }
    grep -q "in shard $i/$shards" "$work/shard-$i.log" || { echo "slurm-array-test: shard $i's log does not name its shard" >&2; exit 1; }
done
: "$states"

"$sweep" merge "$work"/shards/* --out "$work/merged" > /dev/null
"$sweep" "${grid[@]}" --out "$work/single" > /dev/null
cmp "$work/merged/sweep.csv" "$work/single/sweep.csv"
diff -r "$work/merged/cases" "$work/single/cases"
cases=$(ls "$work/single/cases" | wc -l)
[ "$cases" -gt 0 ] || { echo "slurm-array-test: no case files" >&2; exit 1; }
echo "slurm-array-test: passed: $shards Slurm array tasks, merged, byte-identical to one process ($cases case files, sweep.csv)"

# array NAME FILE BINARY ARGS...: BINARY ARGS --shard i/n as a job array of $shards tasks, each
# writing its shard's FILE under $work/NAME-shards/i; fails unless every task wrote it and its
# log names its shard.
array() {
    local name=$1 file=$2 binary=$3
    shift 3
    cat > "$work/$name-array.sh" <<EOF
#!/bin/bash
#SBATCH --array=0-$((shards - 1))
#SBATCH --cpus-per-task=1
#SBATCH --output=$work/$name-shard-%a.log
cd "$root"
"$binary" $* --shard \$SLURM_ARRAY_TASK_ID/$shards --out "$work/$name-shards/\$SLURM_ARRAY_TASK_ID"
EOF
    local start job
    start=$(date +%s)
    job=$(sbatch --parsable --wait "$work/$name-array.sh")
    echo "slurm-array-test: $name array job $job ($shards shards) done in $(( $(date +%s) - start )) s"
    for i in $(seq 0 $((shards - 1))); do
        [ -f "$work/$name-shards/$i/$file" ] || { echo "slurm-array-test: $name shard $i wrote no $file (its log: $work/$name-shard-$i.log)" >&2; cat "$work/$name-shard-$i.log" >&2; exit 1; }
        grep -q "in shard $i/$shards" "$work/$name-shard-$i.log" || { echo "slurm-array-test: $name shard $i's log does not name its shard" >&2; exit 1; }
    done
}

# A corpus run and its Monte Carlo as a job array: two recordings (one of each part of the
# split), as recorded and cut, at 0 and 1 kg (8 cases), each on 2 draws of the `yumi` plant.
corpus=(--corpus data/ui-prmd/vicon/m10_s01_e01_positions.txt.gz data/ui-prmd/vicon/m07_s02_e03_positions.txt.gz --derive cut10 --payload 0,1 --plant yumi --trials 2)
array corpus shard.cbor "$validate" "${corpus[@]}"
"$validate" "${corpus[@]}" --merge "$work"/corpus-shards/* --out "$work/corpus-merged" > /dev/null
"$validate" "${corpus[@]}" --out "$work/corpus-single" > /dev/null
diff -r "$work/corpus-merged" "$work/corpus-single"
[ -f "$work/corpus-single/plant.csv" ] && [ -f "$work/corpus-single/corpus.csv" ] || { echo "slurm-array-test: the corpus run wrote no corpus.csv or plant.csv" >&2; exit 1; }
echo "slurm-array-test: passed: the corpus and its Monte Carlo in $shards Slurm array tasks, merged, byte-identical to one process ($(ls "$work/corpus-single" | wc -l) files)"

# claims' per-recording studies as a job array: two recordings at 1 kg (about 5 s each), in as
# many shards as above (so some hold none).
limits=(--corpus data/ui-prmd/vicon/m10_s01_e01_positions.txt.gz data/ui-prmd/vicon/m10_s01_e01_positions_inc.txt.gz)
array recordings recording-shard.cbor "$claims" "${limits[@]}"
"$claims" "${limits[@]}" --recording-studies --merge "$work"/recordings-shards/* --out "$work/recordings-merged" > /dev/null
"$claims" "${limits[@]}" --recording-studies --out "$work/recordings-single" > /dev/null
diff -r "$work/recordings-merged" "$work/recordings-single"
[ "$(wc -l < "$work/recordings-single/limits/lowest_limits.csv")" -eq 3 ] || { echo "slurm-array-test: the lowest-limits study wrote no row per recording" >&2; exit 1; }
# Two recordings x 2 payloads x 4 draws x PSM and DMP, and the header.
[ "$(wc -l < "$work/recordings-single/plant/claims.csv")" -eq 33 ] || { echo "slurm-array-test: the corpus under the plant wrote no row per recording, payload, draw and controller" >&2; exit 1; }
[ -f "$work/recordings-single/ablation.csv" ] || { echo "slurm-array-test: the ablation wrote no ablation.csv" >&2; exit 1; }
echo "slurm-array-test: passed: claims' per-recording studies in $shards Slurm array tasks, merged, byte-identical to one process"
