#!/bin/bash
# Merges the shards of an eom dispersion campaign: CAMPAIGN/shard-* into
# CAMPAIGN/merged (table, statistics.json, figures). Submitted by submit.sh
# with --dependency=afterok on the array: it runs only if every shard
# succeeded. eom merge refuses shards of another campaign and names any run
# missing or repeated.
#SBATCH --job-name=eom-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=%x-%j.out
set -euo pipefail
: "${CAMPAIGN:?set CAMPAIGN, the campaign folder}"
exec "${EOM:-eom}" merge "$CAMPAIGN"/shard-* --out "$CAMPAIGN/merged"
