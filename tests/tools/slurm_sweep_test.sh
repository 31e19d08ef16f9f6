#!/usr/bin/env bash
# A real one-node SLURM cluster (Debian's slurm-wlm and munge) in a temporary directory: a sweep
# of 6 jobs through `avsa sweep run --executor slurm` must give, job for job, the same
# events.jsonl as the local executor. Stops exactly the daemons it started (by their pid files).
#
#   slurm_sweep_test.sh AVSA SWEEP_FILE
# Exit 0: passed; 77: skipped (no root, or SLURM not installed: says why); else failed.
set -euo pipefail
avsa="$1"
sweep_file="$2"

skip() { echo "SKIPPED: $*"; exit 77; }
[[ $(id -u) -eq 0 ]] || skip "starting munged and slurmd needs root"
for b in munged slurmctld slurmd sbatch sinfo squeue; do
  command -v "$b" >/dev/null || skip "$b is not installed (tools/setup.sh installs slurm-wlm and munge)"
done

t="$(mktemp -d /tmp/avsa-slurm.XXXXXX)"
chmod 755 "$t"
started=()  # pid files of the daemons this test started
cleanup() {
  local rc=$?
  for pf in "${started[@]}"; do
    [[ -s "$pf" ]] || continue
    pid="$(cat "$pf")"
    kill "$pid" 2>/dev/null || true
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  done
  if [[ $rc -ne 0 && $rc -ne 77 ]]; then
    for f in "$t"/*.log "$t"/munge/*.log; do [[ -f "$f" ]] && { echo "== $f"; tail -20 "$f"; }; done
  fi
  rm -rf "$t"
  exit $rc
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

# munge: its own key, socket and pid file.
mkdir -m 700 "$t/munge"
dd if=/dev/urandom of="$t/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$t/munge/munge.key"
munged --force --key-file="$t/munge/munge.key" --socket="$t/munge/munge.socket" \
  --pid-file="$t/munge/munged.pid" --log-file="$t/munge/munged.log" \
  --seed-file="$t/munge/munged.seed"
started+=("$t/munge/munged.pid")

host="$(hostname -s)"
port=$((20000 + RANDOM % 20000))
mkdir -p "$t/state" "$t/spool"
cat >"$t/slurm.conf" <<EOF
ClusterName=avsatest
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$t/munge/munge.socket
CredType=cred/munge
SlurmctldPort=$port
SlurmdPort=$((port + 1))
StateSaveLocation=$t/state
SlurmdSpoolDir=$t/spool
SlurmctldPidFile=$t/slurmctld.pid
SlurmdPidFile=$t/slurmd.pid
SlurmctldLogFile=$t/slurmctld.log
SlurmdLogFile=$t/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=avsatest Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$t/slurm.conf"
slurmctld -f "$SLURM_CONF"
started+=("$t/slurmctld.pid")
slurmd -f "$SLURM_CONF"
started+=("$t/slurmd.pid")

state=""
for _ in $(seq 120); do
  state="$(sinfo -h -n "$host" -o %t 2>/dev/null || true)"
  [[ "$state" == "idle" ]] && break
  sleep 0.5
done
[[ "$state" == "idle" ]] || { echo "FAILED: the node did not become idle (sinfo: '$state')"; exit 1; }
echo "SLURM node $host idle"

# Submitted without waiting: status counts from the directory and squeue until all are done.
"$avsa" sweep run "$sweep_file" --out "$t/slurm-sweep" --executor slurm --max-parallel 2
seen_held=0
status=""
for _ in $(seq 480); do
  status="$("$avsa" sweep status "$t/slurm-sweep" --json)"
  [[ "$status" == *'"failed":0'* && "$status" == *'"total":6'* ]] ||
    { echo "FAILED: status $status"; exit 1; }
  [[ "$status" == *'"pending":0'* && "$status" == *'"running":0'* ]] || seen_held=1
  [[ "$status" == *'"done":6'* ]] && break
  sleep 0.5
done
echo "$status"
[[ "$status" == *'"done":6'* ]] || { echo "FAILED: the SLURM sweep did not complete: $status"; exit 1; }
echo "status saw queued or running tasks: $seen_held"
# Again, with sbatch --wait: everything is done, nothing is submitted, exit 0.
again="$("$avsa" sweep run "$sweep_file" --out "$t/slurm-sweep" --executor slurm --wait 2>&1)"
echo "$again"
[[ "$again" == *"6 done (6 passed"* ]] || { echo "FAILED: the resubmission ran again"; exit 1; }
[[ $(wc -l <"$t/slurm-sweep/slurm/submissions.jsonl") -eq 1 ]] ||
  { echo "FAILED: a second array was submitted"; exit 1; }
# A job removed from the results is resubmitted, as one task, and waited for.
rm -rf "$t/slurm-sweep/jobs/0003" "$t/slurm-sweep/jobs/0003.status.json"
"$avsa" sweep run "$sweep_file" --out "$t/slurm-sweep" --executor slurm --wait
[[ $(wc -l <"$t/slurm-sweep/slurm/submissions.jsonl") -eq 2 ]] ||
  { echo "FAILED: the missing job was not resubmitted"; exit 1; }
[[ "$(cat "$t/slurm-sweep/slurm/submit-1.ids")" == "0003" ]] ||
  { echo "FAILED: the resubmission holds other jobs"; exit 1; }

"$avsa" sweep run "$sweep_file" --out "$t/local-sweep" --executor local --jobs 2

n=0
for ev in "$t"/local-sweep/jobs/*/events.jsonl; do
  id="$(basename "$(dirname "$ev")")"
  other="$t/slurm-sweep/jobs/$id/events.jsonl"
  [[ -f "$other" ]] || { echo "FAILED: job $id has no events.jsonl from SLURM"; exit 1; }
  cmp "$ev" "$other" || { echo "FAILED: job $id: events.jsonl differs between executors"; exit 1; }
  n=$((n + 1))
done
[[ $n -eq 6 ]] || { echo "FAILED: $n jobs compared, expected 6"; exit 1; }
grep -q '"array_job"' "$t/slurm-sweep/slurm/submissions.jsonl" ||
  { echo "FAILED: no SLURM submission recorded"; exit 1; }
ls "$t"/slurm-sweep/slurm/*_*.out >/dev/null || { echo "FAILED: no array task output"; exit 1; }
status="$("$avsa" sweep status "$t/slurm-sweep" --json)"
[[ "$status" == *'"done":6'* ]] || { echo "FAILED: SLURM sweep not complete: $status"; exit 1; }
echo "PASSED: $n jobs, events.jsonl byte-identical between the SLURM and local executors"
