#!/usr/bin/env bash
# A tailless design study over a Slurm cluster, one shard per array task:
#
#   sbatch --array=1-16 examples/explore-slurm.sh STUDY.toml OUT [CACHE]
#   tailless explore merge OUT -o study.jsonl      # once every task has finished
#
# Each task runs `tailless explore --shard K/N` (K its array index, N the array's size)
# into OUT on a shared file system, with the Xfoil/AVL cache shared too (default
# OUT/cache), so polars computed by one task serve the others. A task that is killed
# (time limit, preemption) resumes its own shard when resubmitted with the same index:
#   sbatch --array=7 examples/explore-slurm.sh STUDY.toml OUT
# Give the tasks cores with --cpus-per-task: each runs that many cases at once, each with
# its own AVL process. TAILLESS names the binary (default: tailless on PATH).
#SBATCH --job-name=tailless-explore
#SBATCH --cpus-per-task=1
#SBATCH --output=tailless-explore-%A_%a.out
#SBATCH --error=tailless-explore-%A_%a.err
set -euo pipefail
study=${1:?usage: sbatch --array=1-N explore-slurm.sh STUDY OUT [CACHE]}
out=${2:?usage: sbatch --array=1-N explore-slurm.sh STUDY OUT [CACHE]}
cache=${3:-$out/cache}
exec "${TAILLESS:-tailless}" --json explore "$study" -o "$out" --cache "$cache" \
  --shard "${SLURM_ARRAY_TASK_ID:?not in a Slurm job array}/${SLURM_ARRAY_TASK_COUNT}" \
  --jobs "${SLURM_CPUS_PER_TASK:-1}"
