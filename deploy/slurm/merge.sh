#!/usr/bin/env bash
# Merges the parts written by render-array.sh into FINAL.exr and FINAL.png, bit-identical to a
# single-process render of the same scene. Submit after the array job:
#
#   sbatch --dependency=afterok:$jid deploy/slurm/merge.sh OUTDIR FINAL [--allow-partial]
#
# `dusk merge` refuses (exit 2, naming the file) parts of another scene, seed, size or dusk
# version, overlapping parts, and missing ones unless --allow-partial is given.
#SBATCH --job-name=dusk-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=dusk-merge-%j.out
set -euo pipefail

if [ $# -lt 2 ]; then
  echo "usage: sbatch --dependency=afterok:JOBID merge.sh OUTDIR FINAL [dusk merge flags...]" >&2
  exit 2
fi
outdir=$1
final=$2
shift 2
shopt -s nullglob
parts=("$outdir"/part-*-of-*.exr)
if [ ${#parts[@]} -eq 0 ]; then
  echo "merge.sh: no parts (part-I-of-N.exr) in $outdir" >&2
  exit 2
fi
exec "${DUSK:-dusk}" merge "${parts[@]}" --out "$final" "$@"
