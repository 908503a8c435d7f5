#!/bin/bash
# One shard of an eom dispersion campaign per array task.
#
# Submitted by submit.sh (which sets --array and the variables below), or by
# hand:
#   sbatch --array=0-99 --export=ALL,CAMPAIGN=/scratch/c1,RUNS=100000 disperse.sbatch
#
# Variables: CAMPAIGN (the campaign folder; shard K writes CAMPAIGN/shard-K),
# RUNS (runs in the whole campaign), SEED (default 1), SCENARIO (a scenario
# file; default the built-in launcher), EOM (the eom binary; default `eom`
# on PATH). eom reads SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT itself:
# the same command line flies every task's share. A task that is requeued or
# resubmitted resumes its shard (the runs on disk are skipped).
#SBATCH --job-name=eom-disperse
#SBATCH --cpus-per-task=2
#SBATCH --output=%x-%A_%a.out
set -euo pipefail
: "${CAMPAIGN:?set CAMPAIGN, the campaign folder}" "${RUNS:?set RUNS, the runs of the whole campaign}"
args=()
if [ -n "${SCENARIO:-}" ]; then args+=("$SCENARIO"); fi
exec "${EOM:-eom}" disperse "${args[@]}" --runs "$RUNS" --seed "${SEED:-1}" \
    --threads "${SLURM_CPUS_PER_TASK:-1}" --quiet --out "$CAMPAIGN/shard-$SLURM_ARRAY_TASK_ID"
