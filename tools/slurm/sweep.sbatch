#!/bin/bash
# A cagewear sweep on Slurm: a job array whose tasks each run one shard of the sweep (one CPU
# a task), then a collect job that builds the tables and plots once every task has ended.
# Shards write only their own case folders, so a file system every node shares is all they
# need. Submit both with tools/slurm/submit.sh, or by hand:
#
#   jid=$(sbatch --parsable --array=0-15 --export=ALL,SWEEP=$PWD/s.toml,OUT=$PWD/out tools/slurm/sweep.sbatch)
#   sbatch --dependency=afterok:$jid --export=ALL,SWEEP=$PWD/s.toml,OUT=$PWD/out tools/slurm/sweep.sbatch
#
# In an array task the script runs the shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT;
# outside one (the dependent job) it collects. A task killed (time limit, preemption) and
# resubmitted redoes only the runs it had not finished. Environment:
#   SWEEP     the sweep file (absolute path, or relative to the submission folder)
#   OUT       the sweep's output folder (likewise)
#   CAGEWEAR  the cagewear binary (default: cagewear on PATH)
#
# Edit the #SBATCH lines for your cluster (partition, account, time limit).
#SBATCH --job-name=cagewear-sweep
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --output=cagewear-sweep-%A_%a.out
set -euo pipefail
: "${SWEEP:?set SWEEP to the sweep file}"
: "${OUT:?set OUT to the output folder}"
cagewear=${CAGEWEAR:-cagewear}
if [ -n "${SLURM_ARRAY_TASK_ID:-}" ]; then
    # One case at a time: the task has one CPU.
    exec "$cagewear" sweep "$SWEEP" --out "$OUT" --jobs 1 --quiet \
        --shard "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT"
else
    exec "$cagewear" sweep "$SWEEP" --out "$OUT" --quiet --collect
fi
