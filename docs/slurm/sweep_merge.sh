#!/usr/bin/env bash
# Joins the shards of a sweep (docs/slurm/sweep_shard.sh) into OUT/runs.csv and recomputes
# the aggregate and the plots. Submitted by docs/slurm/submit.sh after the whole array.
#
# Settings (environment, with defaults): OUT, SHARDS and UMV, as for the shards.
#
#SBATCH --job-name=umv-sweep-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:10:00
#SBATCH --output=%x-%j.out
set -euo pipefail

: "${OUT:=sweeps/rov}" "${SHARDS:=10}" "${UMV:=umv}"
shopt -s nullglob
shard_files=("$OUT"/runs-shard-*-of-"$SHARDS".csv)
if (( ${#shard_files[@]} != SHARDS )); then
    echo "expected $SHARDS shard files in $OUT, found ${#shard_files[@]}" >&2
    exit 1
fi
exec "$UMV" sweep merge "$OUT" "${shard_files[@]}"
