#!/usr/bin/env bash
# The labels of a wall- or robot-conditioned classifier at cluster scale: one wall (or robot) of a
# `clamber data --walls N` (or `--robots N`) sweep per task of a Slurm job array.
#
#   KIND=walls  N=64 COUNT=8000 SEED=100 OUT_DIR=/scratch/walls  sbatch --array=0-63 --export=ALL deploy/slurm/sweep.sbatch
#   KIND=robots N=64 COUNT=8000 SEED=300 OUT_DIR=/scratch/robots sbatch --array=0-63 --export=ALL deploy/slurm/sweep.sbatch
#   clamber train --labels /scratch/walls --model nn-wall --incline-range 30,90 --friction-range 0.3,1.0 ...
#
# Task K labels item K of the sweep (`--index K`) into OUT_DIR/wall-KK.jsonl (or robot-KK.ron and
# robot-KK.jsonl). Every item is deterministic, so a failed task can simply be rerun; one that was preempted
# or timed out resumes from its partial file, and one whose file is complete does nothing.
#SBATCH --job-name=clamber-sweep
#SBATCH --cpus-per-task=2
#SBATCH --mem=2G
#SBATCH --time=02:00:00
#SBATCH --requeue
#SBATCH --output=clamber-sweep-%A_%a.log
set -euo pipefail
: "${SLURM_ARRAY_TASK_ID:?submit as a job array: sbatch --array=0-N deploy/slurm/sweep.sbatch}"
KIND=${KIND:-walls}         # walls or robots
N=${N:?the sweep size: N walls or robots (the array is 0-(N-1), or any part of it)}
COUNT=${COUNT:-8000}
SEED=${SEED:-100}
BUDGET=${BUDGET:-50000}
OUT_DIR=${OUT_DIR:-sweep}
CLAMBER=${CLAMBER:-clamber}
EXTRA=${EXTRA:-}            # further `clamber data` flags, e.g. "--robot robot.ron" for a wall sweep of another robot
case "$KIND" in walls|robots) ;; *) echo "KIND must be walls or robots, got $KIND" >&2; exit 2 ;; esac
mkdir -p "$OUT_DIR"
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
# shellcheck disable=SC2086
exec "$CLAMBER" data --"$KIND" "$N" --index "$SLURM_ARRAY_TASK_ID" --count "$COUNT" --seed "$SEED" \
  --budget "$BUDGET" --block-size 1000 --out "$OUT_DIR" --resume $EXTRA
