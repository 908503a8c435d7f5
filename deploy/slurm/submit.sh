#!/bin/bash
# Submits an eom dispersion campaign to Slurm: a job array of SHARDS shards
# and a merge job that starts when all of them have succeeded.
#
#   deploy/slurm/submit.sh CAMPAIGN_DIR RUNS SHARDS [SEED [SCENARIO]]
#
# Prints the two job ids (array, merge). EOM names the eom binary (default
# `eom` on PATH); the campaign folder must be on storage every node sees.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
if [ $# -lt 3 ]; then
    echo "usage: $0 CAMPAIGN_DIR RUNS SHARDS [SEED [SCENARIO]]" >&2
    exit 2
fi
campaign=$(realpath -m "$1") runs=$2 shards=$3 seed=${4:-1} scenario=${5:-}
mkdir -p "$campaign"
cd "$campaign"
vars="ALL,CAMPAIGN=$campaign,RUNS=$runs,SEED=$seed,SCENARIO=$scenario,EOM=${EOM:-eom}"
array=$(sbatch --parsable --array=0-$((shards - 1)) --export="$vars" "$here/disperse.sbatch")
array=${array%%;*}
merge=$(sbatch --parsable --dependency=afterok:"$array" --export="$vars" "$here/merge.sbatch")
merge=${merge%%;*}
echo "$array $merge"
