#!/usr/bin/env bash
# One part of a dusk render per Slurm array task: task I of N renders every pixel's sample
# indices of part I/N (`dusk render --part I/N`) into the partial EXR OUTDIR/part-I-of-N.exr.
# Merge the parts with merge.sh, submitted with --dependency=afterok:<this array job>:
#
#   jid=$(sbatch --parsable --array=0-15 deploy/slurm/render-array.sh scenes/deep-twilight.toml parts --spp 4096)
#   sbatch --dependency=afterok:$jid deploy/slurm/merge.sh parts final
#
# Arguments: SCENE OUTDIR [more `dusk render` flags]. The array must be 0-(N-1); N comes from
# $SLURM_ARRAY_TASK_COUNT. $DUSK names the binary (default: dusk on the PATH). OUTDIR must be
# on a file system every node sees. Threads follow --cpus-per-task (do not pass --threads).
#SBATCH --job-name=dusk-render
#SBATCH --array=0-3
#SBATCH --cpus-per-task=1
#SBATCH --output=dusk-render-%A_%a.out
set -euo pipefail

: "${SLURM_ARRAY_TASK_ID:?submit with sbatch --array=0-(N-1)}"
: "${SLURM_ARRAY_TASK_COUNT:?submit with sbatch --array=0-(N-1)}"
if [ $# -lt 2 ]; then
  echo "usage: sbatch --array=0-(N-1) render-array.sh SCENE OUTDIR [dusk render flags...]" >&2
  exit 2
fi
if [ "${SLURM_ARRAY_TASK_MIN:-0}" != 0 ] || [ "${SLURM_ARRAY_TASK_MAX:-}" != $((SLURM_ARRAY_TASK_COUNT - 1)) ]; then
  echo "render-array.sh: the array must be 0-$((SLURM_ARRAY_TASK_COUNT - 1)) (got ${SLURM_ARRAY_TASK_MIN:-?}-${SLURM_ARRAY_TASK_MAX:-?})" >&2
  exit 2
fi
scene=$1
outdir=$2
shift 2
i=$SLURM_ARRAY_TASK_ID
n=$SLURM_ARRAY_TASK_COUNT
mkdir -p "$outdir"
exec "${DUSK:-dusk}" render "$scene" --part "$i/$n" --threads "${SLURM_CPUS_PER_TASK:-1}" \
  --out "$outdir/part-$i-of-$n" "$@"
