#!/bin/bash
# Run a dfacs campaign as a Slurm job array: task K of N runs shard K/N.
#
#   sbatch docs/slurm-campaign.sbatch            # submits 16 shards
#
# Each array task writes its own folder shards/<K>; the shards are disjoint,
# so tasks never touch each other's files. When all of them have finished,
# merge them (on a login node, or as a dependent job, see the end):
#
#   dfacs campaign merge shards/* -o merged
#
# The number of shards is the size of the array: SLURM_ARRAY_TASK_COUNT is set
# by Slurm (checked on Slurm 22.05: it is the number of tasks in the array,
# 16 for --array=0-15). Keep the array 0-based and contiguous (0-N-1), since
# --shard K/N needs K in 0..N-1: with --array=1-16 or a step (0-30:2),
# SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT no longer form a valid K/N.
# A "%" throttle (--array=0-15%4: at most 4 at once) is fine.
#
#SBATCH --job-name=dfacs-campaign
#SBATCH --array=0-15
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --mem-per-cpu=2G
#SBATCH --time=01:00:00
#SBATCH --output=logs/%x-%A_%a.out
# The folder for --output (logs/) must exist before you submit: Slurm does not
# create it: a task whose output file cannot be opened fails (exit 1) without
# running the script and without any log.
# Slurm runs the script in the folder you submitted from (or --chdir=DIR).

set -euo pipefail

K=$SLURM_ARRAY_TASK_ID
# DFACS_SHARDS overrides N when re-running single shards (see the end).
N=${DFACS_SHARDS:-$SLURM_ARRAY_TASK_COUNT}

mkdir -p shards
# --resume: a task that is requeued or run again keeps the runs it wrote
# and flies the rest (a new folder is simply started).
dfacs campaign run campaign.toml -o "shards/$K" --shard "$K/$N" --resume --quiet

# ---------------------------------------------------------------------------
# Merge automatically once every shard succeeded, with a dependent job:
#
#   mkdir -p logs
#   jid=$(sbatch --parsable docs/slurm-campaign.sbatch)
#   sbatch --dependency=afterok:$jid --job-name=dfacs-merge \
#          --output=logs/%x-%j.out --wrap 'dfacs campaign merge shards/* -o merged'
#
# afterok on an array job waits for ALL its tasks and needs all of them to
# exit 0; if one fails, the merge job stays pending with reason
# DependencyNeverSatisfied; cancel it with scancel. To re-run only the failed
# shards, keep N fixed (a 2-task array has SLURM_ARRAY_TASK_COUNT=2):
#
#   sbatch --array=3,7 --export=ALL,DFACS_SHARDS=16 docs/slurm-campaign.sbatch
#
# Or wait in the foreground: `sbatch --wait` returns when all tasks are done,
# with the highest exit status of any task (0 if all succeeded):
#
#   sbatch --wait docs/slurm-campaign.sbatch && dfacs campaign merge shards/* -o merged
