#!/bin/bash
# test_slurm.sh: suspflow-campaign on a real single-node Slurm cluster on localhost.
# Installs slurm-wlm and munge (apt-get; needs root), starts munged, slurmctld and slurmd with
# their own key, socket, ports and state under a temporary folder, then:
#   1. submits campaigns/smoke.toml (8 runs, N = 50, strain 0.1) as a job array of 2 runs per
#      task, waits, checks every run finished and that aggregate writes the table and figures;
#   2. submits 2 longer runs (strain 3), and while they run sends one task the time-limit
#      warning (scancel --batch --signal=USR1, the path of --signal=B:USR1@WARN) and cancels the
#      other (scancel); checks both stopped incomplete with a checkpoint, that a resubmission
#      is refused while jobs are queued, then resubmits and checks both resume and finish with
#      outputs bitwise equal to the same runs never interrupted;
#   3. submits a run longer than its 1-minute limit and checks that the warning of
#      --signal=B:USR1@45 stops it with a checkpoint (exit 75) before the limit.
# Stops the daemons it started on exit. About a minute on 2 cores. ctest -L slurm, or run it directly;
# KEEP=1 keeps the temporary folder. SUSPFLOW_BIN: the apps' folder (default build/apps).
set -euo pipefail
REPO=$(cd "$(dirname "$0")/../.." && pwd)
CAMPAIGN="$REPO/scripts/suspflow-campaign"
export SUSPFLOW_BIN="${SUSPFLOW_BIN:-$REPO/build/apps}"
[ "$(id -u)" -eq 0 ] || { echo "test_slurm: needs root (apt-get and the Slurm daemons)"; exit 1; }

missing=""
for p in slurm-wlm munge; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
    echo "test_slurm: installing$missing"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq && apt-get install -y -qq --no-install-recommends $missing > /dev/null
fi

WORK=$(mktemp -d /tmp/suspflow-slurm-test.XXXXXX)
chmod 755 "$WORK"
PIDS=()
cleanup() {
    set +e
    [ -n "${SLURM_CONF:-}" ] && scancel --quiet -u root 2>/dev/null
    sleep 1
    for ((k = ${#PIDS[@]} - 1; k >= 0; k--)); do kill "${PIDS[k]}" 2>/dev/null; done
    for pid in "${PIDS[@]}"; do wait "$pid" 2>/dev/null; done
    [ "${KEEP:-0}" = 1 ] && echo "test_slurm: kept $WORK" || rm -rf "$WORK"
}
trap cleanup EXIT
fail() { echo "test_slurm: FAIL: $*"; exit 1; }
ok() { echo "test_slurm: ok: $*"; }

# munge with its own key and socket, so a munged of the machine is left alone.
mkdir -p "$WORK/munge" "$WORK/state" "$WORK/spool"
chmod 711 "$WORK/munge"
dd if=/dev/urandom of="$WORK/munge/munge.key" bs=1024 count=1 2> /dev/null
chmod 400 "$WORK/munge/munge.key"
SOCKET="$WORK/munge/munge.socket"
munged --force --foreground --socket="$SOCKET" --key-file="$WORK/munge/munge.key" \
    --log-file="$WORK/munge/munged.log" --pid-file="$WORK/munge/munged.pid" \
    --seed-file="$WORK/munge/munged.seed" > "$WORK/munge/out" 2>&1 &
PIDS+=($!)
for _ in $(seq 50); do munge -S "$SOCKET" -n > /dev/null 2>&1 && break; sleep 0.2; done
munge -S "$SOCKET" -n | unmunge -S "$SOCKET" > /dev/null || fail "munged did not start: $(cat "$WORK/munge/out")"

# One node, this machine, with its real CPU count; ports away from the defaults.
HOST=$(hostname -s)
CPUS=$(env -u OMP_NUM_THREADS -u OMP_THREAD_LIMIT nproc)   # nproc alone obeys the OpenMP limits a test run sets
PORT=$((20000 + ($$ % 5000) * 2))
cat > "$WORK/slurm.conf" <<EOF
ClusterName=suspflowtest
SlurmctldHost=$HOST(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$SOCKET
CredType=cred/munge
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
StateSaveLocation=$WORK/state
SlurmdSpoolDir=$WORK/spool
SlurmctldPidFile=$WORK/slurmctld.pid
SlurmdPidFile=$WORK/slurmd.pid
SlurmctldLogFile=$WORK/slurmctld.log
SlurmdLogFile=$WORK/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
KillWait=20
MinJobAge=600
NodeName=$HOST NodeAddr=127.0.0.1 CPUs=$CPUS State=UNKNOWN
PartitionName=test Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$WORK/slurm.conf"
slurmctld -D -i -f "$SLURM_CONF" > "$WORK/slurmctld.out" 2>&1 &
PIDS+=($!)
sleep 1
slurmd -D -f "$SLURM_CONF" > "$WORK/slurmd.out" 2>&1 &
PIDS+=($!)
for _ in $(seq 60); do sinfo -h -o %t 2> /dev/null | grep -q idle && break; sleep 0.5; done
sinfo -h -o %t | grep -q idle || fail "no idle node: $(tail -n 3 "$WORK/slurmctld.log" "$WORK/slurmd.log")"
ok "single-node cluster up ($HOST, $CPUS CPUs, ports $PORT-$((PORT + 1)))"

wait_jobs() {  # wait until the campaign's array jobs have left the queue
    local jobs deadline=$((SECONDS + $2))
    jobs=$(cut -d' ' -f1 "$1/slurm/jobs.txt" | paste -sd,)
    while [ -n "$(squeue -h -j "$jobs" 2> /dev/null)" ]; do
        [ $SECONDS -lt $deadline ] || fail "jobs $jobs still queued after $2 s: $(squeue)"
        sleep 1
    done
}
complete_runs() { find "$1/runs" -name summary.json | wc -l; }

# ---------------------------------------------------------------- 1. a campaign as an array
ROOT1="$WORK/smoke"
"$CAMPAIGN" expand "$REPO/campaigns/smoke.toml" --root "$ROOT1"
"$CAMPAIGN" slurm "$ROOT1" --runs-per-task 2 --time 5 --warn 60 --partition test --submit
grep -q -- "--array=0-3" "$ROOT1/slurm/array.sh" || fail "expected 4 array tasks of 2 runs"
wait_jobs "$ROOT1" 300
[ "$(complete_runs "$ROOT1")" -eq 8 ] || fail "$(complete_runs "$ROOT1") of 8 runs complete; $("$CAMPAIGN" status "$ROOT1")"
"$CAMPAIGN" status "$ROOT1" || fail "status: not every run complete"
[ "$(ls "$ROOT1"/slurm/logs/*.out | wc -l)" -eq 4 ] || fail "expected 4 array task logs"
grep -l "1 threads" "$ROOT1"/logs/*.log | wc -l | grep -qx 8 || fail "runs did not use one thread each"
ok "8 runs finished as 4 array tasks"
"$CAMPAIGN" aggregate "$ROOT1" > "$WORK/aggregate1.out"
[ "$(tail -n +2 "$ROOT1/aggregate/table.tsv" | wc -l)" -eq 4 ] || fail "expected 4 points in the table"
[ -s "$ROOT1/aggregate/figures/kappa_vs_rate.png" ] || fail "no kappa_vs_rate.png"
ok "aggregate: $ROOT1/aggregate/table.tsv (4 points) and figures"

# ---------------------------------------------------------------- 2. stop tasks mid-run, resubmit
ROOT2="$WORK/long"
cat > "$WORK/long.toml" <<EOF
[campaign]
root = "$ROOT2"
base = "$REPO/scenes/default.toml"
[scene]
run.strain = 3.0
particles.generator.n = 50
particles.generator.aspect = [1, 1, 1]
output.transient = 1.0
output.snapshot_interval = 0
output.checkpoint_interval = 0.1
[axes]
flow = ["shear"]
rate = [0.02]
seed = [1, 2]
EOF
"$CAMPAIGN" expand "$WORK/long.toml"
"$CAMPAIGN" slurm "$ROOT2" --runs-per-task 1 --time 5 --warn 60 --submit
JOB=$(tail -n 1 "$ROOT2/slurm/jobs.txt" | cut -d' ' -f1)
LIST=$(sed -n 's/^list=//p' "$ROOT2/slurm/array.sh")
WARNED=$(sed -n 1p "$LIST")
CANCELLED=$(sed -n 2p "$LIST")
deadline=$((SECONDS + 120))
until [ -f "$ROOT2/runs/$WARNED/checkpoint.bin" ] && [ -f "$ROOT2/runs/$CANCELLED/checkpoint.bin" ]; do
    [ $SECONDS -lt $deadline ] || fail "the runs did not start: $(squeue)"
    sleep 0.5
done
if "$CAMPAIGN" slurm "$ROOT2" > "$WORK/refused.out" 2>&1; then fail "resubmission while running was not refused"; fi
grep -q "still queued or running" "$WORK/refused.out" || fail "unexpected refusal: $(cat "$WORK/refused.out")"
scancel --batch --signal=USR1 "${JOB}_0"
scancel "${JOB}_1"
wait_jobs "$ROOT2" 120
[ "$(complete_runs "$ROOT2")" -eq 0 ] || fail "a stopped run completed (the runs were too short to stop)"
grep -q '"exit": 75' "$ROOT2/logs/$WARNED.status" || fail "warned run: $(cat "$ROOT2/logs/$WARNED.status")"
grep -q SIGUSR1 "$ROOT2/logs/$WARNED.status" || fail "the warning did not reach the run"
grep -q '"exit": 75' "$ROOT2/logs/$CANCELLED.status" || fail "cancelled run did not checkpoint: $(cat "$ROOT2/logs/$CANCELLED.status")"
"$CAMPAIGN" status "$ROOT2" > "$WORK/status2.out" || true
[ "$(grep -c "interrupted: " "$WORK/status2.out")" -eq 2 ] || fail "expected 2 interrupted runs: $(cat "$WORK/status2.out")"
ok "warned task: $(cat "$ROOT2/logs/$WARNED.status")"
ok "cancelled task: $(cat "$ROOT2/logs/$CANCELLED.status")"
"$CAMPAIGN" slurm "$ROOT2" --runs-per-task 1 --time 5 --warn 60 --submit
wait_jobs "$ROOT2" 300
[ "$(complete_runs "$ROOT2")" -eq 2 ] || fail "after resubmission: $("$CAMPAIGN" status "$ROOT2")"
for id in "$WARNED" "$CANCELLED"; do
    grep -q "resuming from .*checkpoint.bin at strain" "$ROOT2/logs/$id.log" || fail "$id did not resume from its checkpoint"
    ok "$id: $(grep -o "resuming from .*" "$ROOT2/logs/$id.log" | tail -n 1)"
done
# A resumed run is the run never interrupted: the same scene run whole here gives bitwise the
# same time series and microstructure.
for id in "$WARNED" "$CANCELLED"; do
    OMP_THREAD_LIMIT=1 OPENBLAS_NUM_THREADS=1 "$SUSPFLOW_BIN/suspflow-shear" "$ROOT2/scenes/$id.toml" --threads 1 \
        --out "$WORK/whole/$id" > "$WORK/whole_$id.out" 2>&1 || fail "uninterrupted $id: $(tail -n 2 "$WORK/whole_$id.out")"
    for f in timeseries.tsv pair_distribution_lab.tsv pair_distribution_principal.tsv contact_angles.tsv; do
        cmp -s "$ROOT2/runs/$id/$f" "$WORK/whole/$id/$f" || fail "$id: the resumed $f differs from the uninterrupted run's"
    done
    ok "$id: resumed outputs bitwise equal to the uninterrupted run's"
done
"$CAMPAIGN" aggregate "$ROOT2" > /dev/null
[ -s "$ROOT2/aggregate/table.tsv" ] || fail "no aggregate for the resubmitted campaign"
ok "resubmission finished both runs from their checkpoints"

# ---------------------------------------------------------------- 3. the time-limit warning itself
# A run far longer than a 1-minute limit; --signal=B:USR1@45 must stop it (exit 75) before the
# limit does (Slurm checks the warning times about every 30 s, so it comes 15-45 s in).
ROOT3="$WORK/limit"
sed -e "s|^root = .*|root = \"$ROOT3\"|" -e 's|^run.strain = .*|run.strain = 100.0|' -e 's|^seed = .*|seed = [3]|' \
    "$WORK/long.toml" > "$WORK/limit.toml"
"$CAMPAIGN" expand "$WORK/limit.toml"
"$CAMPAIGN" slurm "$ROOT3" --runs-per-task 1 --time 1 --warn 45 --submit
wait_jobs "$ROOT3" 150
STATUS3=$(cat "$ROOT3"/logs/*.status)
echo "$STATUS3" | grep -q '"exit": 75' || fail "time-limit run: $STATUS3"
echo "$STATUS3" | grep -q '"signals": \["SIGUSR1"\]' || fail "the run was not stopped by the warning: $STATUS3"
ok "time-limit warning: $STATUS3"
echo "test_slurm: PASS"
