#!/bin/bash
# The merge step of a sharded flexascent campaign: runs after every array task succeeded
# (submit.sh gives it --dependency=afterok:ARRAY_JOB) and writes $OUTDIR/result.json.
# Environment: OUTDIR, FLEXASCENT (as campaign.sbatch); RESULT (default $OUTDIR/result.json).
#SBATCH --job-name=fa-campaign-merge
#SBATCH --cpus-per-task=1
set -eu
: "${OUTDIR:?set OUTDIR to the shard directory}"
FA=${FLEXASCENT:-flexascent}
out=${RESULT:-$OUTDIR/result.json}
"$FA" campaign merge "$OUTDIR"/shard-*.json -o "$out.part"
mv "$out.part" "$out"
