#!/usr/bin/env bash
# Submit a cagewear sweep to Slurm: an array of TASKS shards (one CPU each) and the collect job
# that depends on them (tools/slurm/sweep.sbatch). Prints the two job ids.
#
#   tools/slurm/submit.sh SWEEP.toml OUT TASKS [more sbatch options, e.g. --partition=short]
#
# The binary is $CAGEWEAR (default: cagewear on PATH); paths are made absolute here, so the
# jobs find them whatever folder they start in.
set -euo pipefail
if [ $# -lt 3 ]; then
    sed -n '2,8p' "$0" >&2
    exit 2
fi
here=$(cd "$(dirname "$0")" && pwd)
sweep=$(realpath "$1")
out=$(realpath -m "$2")
tasks=$3
shift 3
case "$tasks" in
    '' | *[!0-9]* | 0) echo "submit.sh: TASKS = '$tasks': a count of 1 or more" >&2; exit 2 ;;
esac
mkdir -p "$out"
export SWEEP="$sweep" OUT="$out" CAGEWEAR="${CAGEWEAR:-cagewear}"
array=$(sbatch --parsable --array=0-$((tasks - 1)) --chdir="$out" --export=ALL "$@" "$here/sweep.sbatch")
collect=$(sbatch --parsable --dependency=afterok:"$array" --chdir="$out" --export=ALL "$@" "$here/sweep.sbatch")
echo "array job $array ($tasks tasks), collect job $collect"
