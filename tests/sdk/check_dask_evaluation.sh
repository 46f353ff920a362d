#!/usr/bin/env bash
# usage: check_dask_evaluation.sh PYTHON SKINNING_CLI SOURCE_DIR
# The evaluation grid on a Dask LocalCluster (2 worker processes, one task per
# cell) gives the same results.csv as `skinning evaluate --workers 1`, byte for byte.
set -euo pipefail
python=$1 cli=$2 source=$3
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
character=$source/data/default
grid=(--deformer lbs,dqs,context --poses stress,examples,loo --stress-bones 1,2 --stress-steps 4)
"$cli" evaluate "$character" "${grid[@]}" --workers 1 --out-dir "$scratch/single" > /dev/null
"$python" "$source/docs/examples/python/evaluate_on_dask.py" "$character" "${grid[@]}" --workers 2 \
  --out "$scratch/dask.csv"
cmp "$scratch/single/results.csv" "$scratch/dask.csv" \
  || { diff "$scratch/single/results.csv" "$scratch/dask.csv" | head -20; echo "the Dask run differs"; exit 1; }
echo "Dask LocalCluster results.csv equals the single-process one ($(wc -l < "$scratch/dask.csv") lines)"
