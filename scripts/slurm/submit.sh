#!/usr/bin/env bash
# Submit a flexascent campaign to Slurm as a job array of N shards and a dependent merge.
#   scripts/slurm/submit.sh CAMPAIGN.json N OUTDIR [extra sbatch options...]
# Prints "ARRAY_JOB_ID MERGE_JOB_ID".  OUTDIR must be visible to every node (shared file
# system), or set STAGE for node-local scratch plus a copy back (docs/campaign.md).
# FLEXASCENT (default: the flexascent on PATH, else build/flexascent of this checkout) is the
# binary every task runs; the tasks' logs go to OUTDIR/slurm-ARRAY_TASK.out.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
[ $# -ge 3 ] || { echo "usage: $0 CAMPAIGN.json N OUTDIR [sbatch options...]" >&2; exit 2; }
campaign=$(realpath "$1"); n=$2; outdir=$3; shift 3
case "$n" in ''|*[!0-9]*|0) echo "$0: N must be a positive integer" >&2; exit 2 ;; esac
mkdir -p "$outdir"; outdir=$(realpath "$outdir")
fa=${FLEXASCENT:-$(command -v flexascent || echo "$here/../../build/flexascent")}
fa=$(realpath "$fa")
"$fa" campaign validate "$campaign" >/dev/null || { "$fa" campaign validate "$campaign" >&2; exit 2; }
export CAMPAIGN=$campaign OUTDIR=$outdir FLEXASCENT=$fa
array=$(sbatch --parsable --array=0-$((n - 1)) --export=ALL --output="$outdir/slurm-%A_%a.out" \
        "$@" "$here/campaign.sbatch")
array=${array%%;*}
merge=$(sbatch --parsable --dependency=afterok:"$array" --kill-on-invalid-dep=yes --export=ALL \
        --output="$outdir/slurm-%j-merge.out" "$@" "$here/merge.sbatch")
merge=${merge%%;*}
echo "$array $merge"
