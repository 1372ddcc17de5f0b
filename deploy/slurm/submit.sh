#!/usr/bin/env bash
# Submits a followbot sweep to Slurm: an array job of TASKS shards (default 4), then a merge
# job that starts when every shard has succeeded. Prints the merge job's id.
#   deploy/slurm/submit.sh SWEEP.ron OUT_DIR [TASKS] [extra sbatch options...]
# Extra options go to both jobs (e.g. --partition=cpu).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
sweep="$1"
out="$2"
tasks="${3:-4}"
shift $(( $# < 3 ? $# : 3 ))
mkdir -p "$out/logs"
jid=$(sbatch --parsable --array="0-$((tasks - 1))" --output="$out/logs/sweep-%A_%a.out" \
    "$@" "$here/sweep.sbatch" "$sweep" "$out")
jid="${jid%%;*}"
sbatch --parsable --dependency="afterok:$jid" --output="$out/logs/merge-%j.out" \
    --cpus-per-task=1 "$@" "$here/sweep.sbatch" --merge "$out"
