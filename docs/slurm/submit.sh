#!/usr/bin/env bash
# Submits a sharded umv sweep to Slurm: SHARDS array tasks (docs/slurm/sweep_shard.sh), then
# the merge (docs/slurm/sweep_merge.sh), which starts only after every task succeeded.
#
#   SCENARIO=scenarios/rov_sweep.toml RUNS=1000 SHARDS=10 OUT=sweeps/rov docs/slurm/submit.sh
#
# Every setting is passed to both jobs through the environment (see the two scripts).
set -euo pipefail

: "${SHARDS:=10}"
export SHARDS
here="$(cd "$(dirname "$0")" && pwd)"
array="$(sbatch --parsable --export=ALL --array="0-$((SHARDS - 1))" "$here/sweep_shard.sh")"
sbatch --export=ALL --dependency="afterok:${array%%;*}" "$here/sweep_merge.sh"
