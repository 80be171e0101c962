#!/bin/bash
# Joins the slices of contrib/slurm/sweep.sbatch once its array is done:
#
#   sbatch --dependency=afterok:$jid contrib/slurm/merge.sbatch
#
# Environment: WXPLAN (the binary, default `wxplan` on PATH), SHARDS (the
# slices' parent folder, default `shards`), OUT (the sweep's folder,
# default `sweep`).
#SBATCH --job-name=wxplan-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:30:00
set -euo pipefail
exec "${WXPLAN:-wxplan}" sweep merge "${SHARDS:-shards}"/* --out "${OUT:-sweep}"
