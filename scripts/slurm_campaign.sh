#!/usr/bin/env bash
# Runs a riskplan campaign on a Slurm cluster (docs/campaigns.md#on-a-cluster): an array job
# with one shard per task (`riskplan campaign FILE --shard K/SHARDS`, K = SLURM_ARRAY_TASK_ID,
# into OUTDIR/shard-K), and a merge job that starts when every task has succeeded
# (--dependency=afterok) and writes the whole campaign's results to OUTDIR/merged.
#
# Usage: scripts/slurm_campaign.sh CAMPAIGN.yaml OUTDIR SHARDS [sbatch options...]
#   sbatch options (e.g. --partition=long --time=04:00:00 --cpus-per-task=4) go to both jobs;
#   each shard runs with --threads SLURM_CPUS_PER_TASK (1 when not given).
# Environment:
#   RISKPLAN               the riskplan binary (default: riskplan on PATH, else build/apps/riskplan
#                          of this checkout); it must be reachable from the compute nodes
#   RISKPLAN_MERGE_OPTIONS words added to the merge command, e.g. --no-plots
# Prints the two job ids and where the results land. Submitting again after a failure
# resumes: every shard keeps its finished runs (OUTDIR/merged must not exist yet).
# Exit status: 0 submitted, 2 bad arguments, 1 sbatch failed.
set -euo pipefail

usage() {
  echo "usage: $0 CAMPAIGN.yaml OUTDIR SHARDS [sbatch options...]" >&2
  echo "  runs the campaign as SHARDS array tasks (riskplan campaign --shard K/SHARDS) and merges them" >&2
  exit 2
}
die() {
  echo "$(basename "$0"): $*" >&2
  exit 2
}

[ $# -ge 3 ] || usage
campaign=$1
outdir=$2
shards=$3
shift 3
[[ $shards =~ ^[1-9][0-9]{0,5}$ ]] || die "SHARDS must be an integer in [1, 999999], got '$shards'"
[ -f "$campaign" ] || die "no campaign file '$campaign'"
command -v sbatch >/dev/null || die "sbatch not found: run this where Slurm's commands are"

here=$(cd "$(dirname "$0")/.." && pwd)
if [ -n "${RISKPLAN:-}" ]; then
  riskplan=$RISKPLAN
elif command -v riskplan >/dev/null; then
  riskplan=$(command -v riskplan)
else
  riskplan=$here/build/apps/riskplan
fi
[ -x "$riskplan" ] || die "no riskplan binary at '$riskplan' (set RISKPLAN, put riskplan on PATH, or build build/apps/riskplan)"
riskplan=$(cd "$(dirname "$riskplan")" && pwd)/$(basename "$riskplan")

# Absolute paths: the jobs run wherever Slurm starts them, and the shards record the campaign
# file's path for the merge.
campaign=$(cd "$(dirname "$campaign")" && pwd)/$(basename "$campaign")
mkdir -p "$outdir"
outdir=$(cd "$outdir" && pwd)
if [ -e "$outdir/merged" ] && [ -n "$(ls -A "$outdir/merged")" ]; then
  die "$outdir/merged exists and is not empty; remove it (the shards are kept and resumed) or use another OUTDIR"
fi
mkdir -p "$outdir/logs"

shard_script=$outdir/logs/shard.sbatch
merge_script=$outdir/logs/merge.sbatch
{
  echo '#!/bin/bash'
  echo 'set -euo pipefail'
  printf 'k=${SLURM_ARRAY_TASK_ID:?not an array task}\n'
  printf 'exec %q campaign %q --out %q/shard-$k --shard $k/%d --threads ${SLURM_CPUS_PER_TASK:-1} --no-plots\n' \
    "$riskplan" "$campaign" "$outdir" "$shards"
} >"$shard_script"
{
  echo '#!/bin/bash'
  echo 'set -euo pipefail'
  printf 'exec %q campaign merge' "$riskplan"
  for ((k = 0; k < shards; ++k)); do printf ' %q' "$outdir/shard-$k"; done
  printf ' --out %q --config %q %s\n' "$outdir/merged" "$campaign" "${RISKPLAN_MERGE_OPTIONS:-}"
} >"$merge_script"

array_job=$(sbatch --parsable --job-name=riskplan-shards --array=0-$((shards - 1)) \
  --output="$outdir/logs/shard-%a.out" "$@" "$shard_script") || {
  echo "$(basename "$0"): sbatch of the shards failed" >&2
  exit 1
}
array_job=${array_job%%;*}
merge_job=$(sbatch --parsable --job-name=riskplan-merge --dependency=afterok:"$array_job" \
  --kill-on-invalid-dep=yes --output="$outdir/logs/merge.out" "$@" "$merge_script") || {
  echo "$(basename "$0"): sbatch of the merge failed; cancelling the shards (job $array_job)" >&2
  scancel "$array_job" || true
  exit 1
}
merge_job=${merge_job%%;*}

echo "array job $array_job: $shards shard(s) of $campaign into $outdir/shard-K (logs: $outdir/logs/shard-K.out)"
echo "merge job $merge_job: after job $array_job succeeds, into $outdir/merged (log: $outdir/logs/merge.out)"
echo "results: $outdir/merged/summary.md, episodes.csv, figures/; watch with: squeue -j $array_job,$merge_job"
