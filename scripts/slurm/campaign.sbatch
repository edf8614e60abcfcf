#!/bin/bash
# One shard of a flexascent campaign, as one task of a Slurm job array (docs/campaign.md).
# Task K of N flies the members m with m % N == K and writes $OUTDIR/shard-K.json.
# Submit through scripts/slurm/submit.sh (it sets the array 0..N-1 and the merge step), or:
#   sbatch --array=0-$((N-1)) --export=ALL,CAMPAIGN=c.json,OUTDIR=out campaign.sbatch
# Environment: CAMPAIGN (campaign file), OUTDIR (shard directory, on a file system the merge
# step can read), FLEXASCENT (the binary; default: flexascent on PATH), STAGE (optional local
# scratch directory: the shard is written there and copied to OUTDIR at the end).
#SBATCH --job-name=fa-campaign
#SBATCH --cpus-per-task=2
set -eu
: "${CAMPAIGN:?set CAMPAIGN to the campaign file}" "${OUTDIR:?set OUTDIR to the shard directory}"
FA=${FLEXASCENT:-flexascent}
K=${SLURM_ARRAY_TASK_ID:?not a job array task}
N=${SLURM_ARRAY_TASK_COUNT:?not a job array task}
J=${SLURM_CPUS_PER_TASK:-1}
dir=${STAGE:-$OUTDIR}
mkdir -p "$dir" "$OUTDIR"
# written under a temporary name and renamed: a shard file is complete or absent
"$FA" campaign "$CAMPAIGN" -j "$J" --shard "$K/$N" -o "$dir/shard-$K.json.part"
if [ "$dir" != "$OUTDIR" ]; then cp "$dir/shard-$K.json.part" "$OUTDIR/shard-$K.json.part"; rm -f "$dir/shard-$K.json.part"; fi
mv "$OUTDIR/shard-$K.json.part" "$OUTDIR/shard-$K.json"
