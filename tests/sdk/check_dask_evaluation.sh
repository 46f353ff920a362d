#!/usr/bin/env bash
# usage: check_dask_evaluation.sh PYTHON SKINNING_CLI SOURCE_DIR
# The evaluation grid on a Dask LocalCluster (2 worker processes, one task per
# cell) gives the same results.csv as `skinning evaluate --workers 1`, byte for byte.
set -euo pipefail
python=$1 cli=$2 source=$3
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
character=$source/data/default
grid=(--deformer "lbs,dqs,context,lbs(max-influences=2)" --poses stress,examples,loo --stress-bones 1,2 --stress-steps 4)
"$cli" evaluate "$character" "${grid[@]}" --workers 1 --out-dir "$scratch/single" > /dev/null
"$python" "$source/docs/examples/python/evaluate_on_dask.py" "$character" "${grid[@]}" --workers 2 \
  --out "$scratch/dask.csv"
cmp "$scratch/single/results.csv" "$scratch/dask.csv" \
  || { diff "$scratch/single/results.csv" "$scratch/dask.csv" | head -20; echo "the Dask run differs"; exit 1; }
# The experiment file the single run saved gives the same grid on the cluster.
"$python" "$source/docs/examples/python/evaluate_on_dask.py" --config "$scratch/single/experiment.json" --workers 2 \
  --out "$scratch/dask_config.csv"
cmp "$scratch/single/results.csv" "$scratch/dask_config.csv" || { echo "the Dask run from experiment.json differs"; exit 1; }
echo "Dask LocalCluster results.csv equals the single-process one ($(wc -l < "$scratch/dask.csv") lines)"
