#!/bin/bash
# A wxplan sweep as a Slurm job array: one array task plans one slice.
#
#   jid=$(sbatch --parsable --array=1-8 --cpus-per-task=4 \
#         contrib/slurm/sweep.sbatch MISSION [SWEEP OPTIONS...])
#   sbatch --dependency=afterok:$jid contrib/slurm/merge.sbatch
#
# The array's size is the number of slices (--array=1-N: task K plans
# slice K of N); each task's plans run on --cpus-per-task threads. Size it
# so that N x cpus-per-task is about the cores you may use, and N at most
# the sweep's plans (altitudes x days). Every task passes the same SWEEP
# OPTIONS (--altitudes, --days, --algo, --seed, --exempt-endpoints): the
# merge refuses slices that differ. A requeued or preempted task continues
# from its slice's journal (--resume).
#
# Environment: WXPLAN (the binary, default `wxplan` on PATH), SHARDS (the
# slices' parent folder, default `shards`, relative to the job's folder).
#SBATCH --job-name=wxplan-sweep
#SBATCH --array=1-8
#SBATCH --cpus-per-task=4
#SBATCH --time=02:00:00
set -euo pipefail
mission=${1:?usage: sbatch --array=1-N contrib/slurm/sweep.sbatch MISSION [SWEEP OPTIONS...]}
shift
k=$((SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN + 1))
n=${SLURM_ARRAY_TASK_COUNT}
exec "${WXPLAN:-wxplan}" sweep "$mission" "$@" \
  --threads "${SLURM_CPUS_PER_TASK:-1}" \
  --shard "$k/$n" --out "${SHARDS:-shards}/$k" --resume
