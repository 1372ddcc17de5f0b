#!/usr/bin/env bash
# followbot sweep on Slurm: one array task per shard, then a merge job.
#
# Submit both with deploy/slurm/submit.sh SWEEP.ron OUT_DIR [TASKS], or by hand:
#
#   jid=$(sbatch --parsable --array=0-7 deploy/slurm/sweep.sbatch sweeps/lost_corner_speed.ron out/lcs)
#   sbatch --dependency=afterok:$jid deploy/slurm/sweep.sbatch --merge out/lcs
#
# Each array task runs the runs whose id falls in its shard: followbot reads the shard from
# SLURM_ARRAY_TASK_ID (less SLURM_ARRAY_TASK_MIN, so --array=1-8 works too) and
# SLURM_ARRAY_TASK_COUNT. OUT_DIR must be on a file system every node sees; the tasks write
# into it side by side (one folder per run, atomic files). A task that is killed or preempted
# leaves its finished runs complete: resubmit the same array and only the rest run. The
# merge job runs once every task has succeeded (afterok) and writes results.csv,
# summary.csv, summary.md and plots/ in OUT_DIR.
#
# FOLLOWBOT names the binary (default: followbot on PATH); sbatch passes the environment on.
#SBATCH --job-name=followbot-sweep
#SBATCH --cpus-per-task=2
#SBATCH --time=02:00:00
set -euo pipefail
bin="${FOLLOWBOT:-followbot}"
if [ "${1:-}" = "--merge" ]; then
    exec "$bin" sweep merge "$2" ${FOLLOWBOT_METRIC:+--metric "$FOLLOWBOT_METRIC"}
fi
sweep="$1"
out="$2"
# One worker per CPU Slurm gave the task; the camera's software rasteriser also uses them.
exec "$bin" sweep "$sweep" --out "$out" -j "${SLURM_CPUS_PER_TASK:-1}" --quiet
