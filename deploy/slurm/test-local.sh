#!/usr/bin/env bash
# End-to-end test of the Slurm path on one machine: installs Debian's slurm-wlm and munge if needed,
# starts a single-node cluster (munged, slurmctld, slurmd) with a throwaway configuration, submits
# deploy/slurm/label.sbatch as a 4-task job array, waits for it, merges the shards with `clamber merge`,
# and checks that the result is byte-identical to the same run made without Slurm; then a preempted and
# resubmitted array, and deploy/slurm/sweep.sbatch for a wall and a robot sweep. Run as root:
#
#   deploy/slurm/test-local.sh [path/to/clamber]
#
# It stops the daemons it started when it ends. docs/scale-out.md records what it printed.
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=$(realpath "${1:-target/release/clamber}")
[ -x "$bin" ] || { cargo build --release --quiet; bin=$(realpath target/release/clamber); }
if ! command -v slurmctld > /dev/null || ! command -v munged > /dev/null; then
  DEBIAN_FRONTEND=noninteractive apt-get install -y slurm-wlm munge > /dev/null
fi
work=$(mktemp -d /tmp/clamber-slurm.XXXXXX)
chmod 755 "$work"
host=$(hostname -s)
cpus=$(nproc)
mem=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 512 ))
mkdir -p "$work"/{state,spool,log,run} /etc/munge /var/run/munge /var/log/munge /var/lib/munge
# munge: a fresh key unless the machine has one.
[ -s /etc/munge/munge.key ] || dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key 2> /dev/null
chown -R munge:munge /etc/munge /var/run/munge /var/log/munge /var/lib/munge 2> /dev/null || true
chmod 400 /etc/munge/munge.key
pkill -x munged 2> /dev/null || true
sudo_munge() { if id munge > /dev/null 2>&1; then su -s /bin/sh munge -c "$1"; else sh -c "$1"; fi; }
sudo_munge "/usr/sbin/munged --force"
cat > "$work/slurm.conf" <<CONF
ClusterName=clamber-test
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/run/slurmctld.pid
SlurmdPidFile=$work/run/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=main Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$work/slurm.conf"
cleanup() {
  scancel --user=root > /dev/null 2>&1 || true
  [ -f "$work/run/slurmd.pid" ] && kill "$(cat "$work/run/slurmd.pid")" 2> /dev/null || true
  [ -f "$work/run/slurmctld.pid" ] && kill "$(cat "$work/run/slurmctld.pid")" 2> /dev/null || true
  pkill -x munged 2> /dev/null || true
}
trap cleanup EXIT
slurmctld -c -f "$SLURM_CONF"
slurmd -c -f "$SLURM_CONF"
for _ in $(seq 60); do sinfo -h -o %T 2> /dev/null | grep -qE '^idle' && break; sleep 1; done
echo "== the cluster"
sinfo
echo "== submitting 4 shards of a 2,000-label run"
mkdir -p "$work/labels"
job=$(COUNT=2000 SEED=7 BUDGET=5000 OUT_DIR="$work/labels" CLAMBER="$bin" \
  sbatch --parsable --array=0-3 --cpus-per-task=1 --mem=500M --chdir="$work" --export=ALL deploy/slurm/label.sbatch)
echo "job array $job"
for _ in $(seq 600); do
  [ -z "$(squeue -h -j "$job" 2> /dev/null)" ] && break
  sleep 1
done
echo "== the tasks' logs"
for f in "$work"/clamber-label-"${job}"_*.log; do echo "-- $(basename "$f")"; cat "$f"; done
echo "== sacct-free check: every shard file present"
ls -l "$work/labels"
"$bin" merge "$work"/labels/shard-*.jsonl --out "$work/merged.jsonl"
echo "== the same run without Slurm"
"$bin" data --count 2000 --seed 7 --budget 5000 --out "$work/single.jsonl"
if cmp -s "$work/merged.jsonl" "$work/single.jsonl"; then
  echo "OK: the merged Slurm shards are byte-identical to the single-machine run ($(wc -l < "$work/merged.jsonl") lines)"
else
  echo "FAIL: the merged shards differ from the single-machine run"
  exit 1
fi
echo "== preemption: cancel a 2-task array of a 6,000-label run once it has finished blocks, then resubmit it"
mkdir -p "$work/pre"
submit() {
  COUNT=6000 SEED=8 BUDGET=5000 OUT_DIR="$work/pre" CLAMBER="$bin" \
    sbatch --parsable --array=0-1 --cpus-per-task=1 --mem=500M --chdir="$work" --export=ALL deploy/slurm/label.sbatch
}
wait_job() { for _ in $(seq 900); do [ -z "$(squeue -h -j "$1" 2> /dev/null)" ] && return; sleep 1; done; }
job=$(submit)
for _ in $(seq 300); do
  [ "$(cat "$work"/pre/*.partial 2> /dev/null | wc -l)" -gt 300 ] && break
  sleep 0.2
done
scancel "$job"
wait_job "$job"
echo "after scancel (SIGTERM): $(ls "$work/pre")"
for f in "$work"/pre/*.partial; do echo "  $(basename "$f"): $(($(wc -l < "$f") - 1)) records kept"; done
grep -h "records" "$work"/clamber-label-"${job}"_*.log || true
job=$(submit)
wait_job "$job"
grep -h "resuming" "$work"/clamber-label-"${job}"_*.log || true
"$bin" merge "$work"/pre/shard-*.jsonl --out "$work/pre-merged.jsonl"
"$bin" data --count 6000 --seed 8 --budget 5000 --out "$work/pre-single.jsonl" > /dev/null
if cmp -s "$work/pre-merged.jsonl" "$work/pre-single.jsonl"; then
  echo "OK: cancelled and resubmitted, the merged shards are byte-identical to the single-machine run"
else
  echo "FAIL: after preemption the merged shards differ from the single-machine run"
  exit 1
fi
echo "== a wall sweep and a robot sweep (deploy/slurm/sweep.sbatch), one item per task, 3 tasks each"
for kind in walls robots; do
  job=$(KIND=$kind N=3 COUNT=300 SEED=9 BUDGET=5000 OUT_DIR="$work/$kind" CLAMBER="$bin" \
    sbatch --parsable --array=0-2 --cpus-per-task=1 --mem=500M --chdir="$work" --export=ALL deploy/slurm/sweep.sbatch)
  wait_job "$job"
  ls "$work/$kind"
  "$bin" data --"$kind" 3 --count 300 --seed 9 --budget 5000 --block-size 1000 --out "$work/$kind-single" > /dev/null
  for f in "$work/$kind"/*.jsonl; do
    if ! cmp -s "$f" "$work/$kind-single/$(basename "$f")"; then
      echo "FAIL: $kind: $(basename "$f") from Slurm differs from the single-machine sweep"
      exit 1
    fi
  done
  echo "OK: $kind: the 3 Slurm tasks' files are byte-identical to the single-machine sweep's"
done
