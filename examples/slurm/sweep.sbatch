#!/usr/bin/env bash
# A cohort sweep as a Slurm job array: each array task runs one shard (the array's first task
# is shard 1 of N, counted as `--shard 1/N` counts; it runs the runs whose index modulo N is
# 0), all writing into one sweep folder on a shared file system. Submit from the repository
# root (an array 1-4 works the same):
#
#   sbatch --array=0-3 examples/slurm/sweep.sbatch specs/sweeps/monte_carlo.ron runs/monte_carlo
#   # when every task is done (or submit with --wait):
#   cohort sweep merge runs/monte_carlo
#
# cohort reads SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT itself; each task uses the
# cores Slurm gives it (--cpus-per-task), one run per core.
#SBATCH --job-name=cohort-sweep
#SBATCH --cpus-per-task=1
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail
SWEEP=${1:?usage: sbatch --array=0-(N-1) sweep.sbatch SWEEP.ron OUT_DIR}
OUT=${2:?usage: sbatch --array=0-(N-1) sweep.sbatch SWEEP.ron OUT_DIR}
COHORT=${COHORT:-cohort}
exec "$COHORT" sweep "$SWEEP" --out "$OUT" --threads "${SLURM_CPUS_PER_TASK:-1}" --quiet
