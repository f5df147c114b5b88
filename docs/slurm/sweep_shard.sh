#!/usr/bin/env bash
# One shard of a umv robustness sweep, as a task of a Slurm job array.
#
# Submit the whole sweep (the array, then the merge once every task succeeded) with
# docs/slurm/submit.sh. Run of a sweep i draws its parameters and fault from (seed, i) only,
# so shard I of M computes the runs i ≡ I (mod M) anywhere, in any order, and the merged
# runs.csv is byte for byte that of the unsharded sweep.
#
# Settings (environment, with defaults): SCENARIO, RUNS, SEED, OUT, CONTROLLERS (comma-
# separated, empty: the scenario's list) and UMV (the umv binary).
#
#SBATCH --job-name=umv-sweep
#SBATCH --cpus-per-task=2
#SBATCH --time=01:00:00
#SBATCH --output=%x-%A_%a.out
set -euo pipefail

: "${SCENARIO:=scenarios/rov_sweep.toml}" "${RUNS:=1000}" "${SEED:=1}" "${OUT:=sweeps/rov}"
: "${CONTROLLERS:=}" "${UMV:=umv}"
shard="${SLURM_ARRAY_TASK_ID:?run as a task of a job array}"
shards="${SLURM_ARRAY_TASK_COUNT:?run as a task of a job array}"

args=(sweep "$SCENARIO" --runs "$RUNS" --seed "$SEED" --shard "$shard/$shards" --out "$OUT")
if [[ -n "$CONTROLLERS" ]]; then
    args+=(--controllers "$CONTROLLERS")
fi
# Each shard uses the cores Slurm gave it (rayon reads RAYON_NUM_THREADS).
export RAYON_NUM_THREADS="${SLURM_CPUS_PER_TASK:-${RAYON_NUM_THREADS:-2}}"
exec "$UMV" "${args[@]}"
