#!/usr/bin/env bash
# Labelling at cluster scale: one `clamber data` shard per task of a Slurm job array.
#
#   sbatch --array=0-63 deploy/slurm/label.sbatch          # 64 shards
#   COUNT=600000 SEED=3 OUT_DIR=/scratch/labels sbatch --array=0-63 --export=ALL deploy/slurm/label.sbatch
#   clamber merge "$OUT_DIR"/shard-*.jsonl --out labels.jsonl   # after the array: checks and merges
#
# Each task labels its contiguous range of blocks (`--shard K/N`, N = the array's size); shards are
# deterministic, so a failed task can simply be rerun. A task that was preempted or timed out leaves
# `shard-K.jsonl.partial` with its finished blocks; requeued or rerun, the task resumes from it.
#SBATCH --job-name=clamber-label
#SBATCH --cpus-per-task=2
#SBATCH --mem=2G
#SBATCH --time=04:00:00
#SBATCH --requeue
#SBATCH --output=clamber-label-%A_%a.log
set -euo pipefail
: "${SLURM_ARRAY_TASK_ID:?submit as a job array: sbatch --array=0-N deploy/slurm/label.sbatch}"
COUNT=${COUNT:-100000}
SEED=${SEED:-1}
BUDGET=${BUDGET:-50000}
OUT_DIR=${OUT_DIR:-labels}
CLAMBER=${CLAMBER:-clamber}
EXTRA=${EXTRA:-}            # further `clamber data` flags, e.g. "--robot robot.ron --incline 75 --friction 0.6"
# The number of shards is the array's size (the `--array=0-N` range must start at 0 and have no gaps).
N=${SLURM_ARRAY_TASK_COUNT:?}
K=$SLURM_ARRAY_TASK_ID
mkdir -p "$OUT_DIR"
out="$OUT_DIR/shard-$K.jsonl"
if [ -f "$out" ]; then
  echo "shard $K/$N: $out exists, nothing to do"
  exit 0
fi
resume=()
[ -f "$out.partial" ] && resume=(--resume)
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
# shellcheck disable=SC2086
exec "$CLAMBER" data --count "$COUNT" --seed "$SEED" --budget "$BUDGET" --shard "$K/$N" --out "$out" \
  "${resume[@]}" $EXTRA
