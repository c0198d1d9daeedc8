#!/bin/sh
# Example Slurm array job: each array task runs one shard of a protocol into the same results
# directory (on a shared file system). Merged shards equal a single-process sweep; resubmitting
# the same array resumes (finished episodes are skipped, interrupted ones redone).
#   sbatch --array=0-15 scripts/slurm_sweep.sbatch protocols/rooms.yaml results/rooms
# MPI instead of an array: srun/mpirun -np 16 build/apps/occamview/occamview sweep PROTOCOL -o OUT
#SBATCH --job-name=occamview-sweep
#SBATCH --cpus-per-task=2
#SBATCH --mem=8G
#SBATCH --time=12:00:00
set -eu
protocol=${1:?protocol file}
out=${2:?results directory}
n=${SLURM_ARRAY_TASK_COUNT:?submit with --array=0-(N-1)}
i=${SLURM_ARRAY_TASK_ID:?}
exec build/apps/occamview/occamview sweep "$protocol" -o "$out" --shard "$i/$n" --threads "${SLURM_CPUS_PER_TASK:-2}" -q
