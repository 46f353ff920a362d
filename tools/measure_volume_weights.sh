#!/usr/bin/env bash
# The numbers of docs/weights.md's "Solving in the volume" table: for each
# dataset and solver, `skinning weights` three times; prints the median wall
# time and peak memory (GNU time), and the tetrahedral mesh's size and meshing
# time from the solver's statistics (median of the three).
#
# usage: tools/measure_volume_weights.sh [BUILD_DIR] [DATASET ...]   (default: build; hand context-aware doozy)
# SOLVERS (default "harmonic biharmonic bbw") and RUNS (default 3) may be set.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
shift || true
data=${SKINNING_SHARED_DATA:-$root/../shared/data}
datasets=("$@")
[ ${#datasets[@]} -eq 0 ] && datasets=(hand context-aware doozy)
runs=${RUNS:-3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
median() { sort -g | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }
printf "%-14s %-10s %-8s %10s %8s %10s %10s %10s %9s\n" dataset solver domain tetrahedra vertices "mesh ms" "total ms" "wall s" "peak MB"
for dataset in "${datasets[@]}"; do
  for solver in ${SOLVERS:-harmonic biharmonic bbw}; do
    for domain in surface volume; do
      : > "$work/runs"
      for ((i = 0; i < runs; ++i)); do
        /usr/bin/time -f "%e %M" -o "$work/time" "$build/bin/skinning" weights "$data/$dataset" --solver "$solver" \
          --param "domain=$domain" --out "$work/W.dmat" > "$work/out" 2> "$work/err"
        awk -v t="$(cat "$work/time")" '
          /^  tetrahedra:/ { tets = $2 } /^  domain vertices:/ { verts = $3 } /^  meshing ms:/ { mesh = $3 }
          /^  total ms:/ { total = $3 }
          END { split(t, a, " "); printf "%s %s %s %s %s %s\n", tets + 0, verts + 0, mesh + 0, total, a[1], a[2] / 1024 }' \
          "$work/out" >> "$work/runs"
      done
      col() { awk -v c="$1" '{ print $c }' "$work/runs" | median; }
      printf "%-14s %-10s %-8s %10s %8s %10.0f %10.0f %10.2f %9.0f\n" "$dataset" "$solver" "$domain" "$(col 1)" "$(col 2)" \
        "$(col 3)" "$(col 4)" "$(col 5)" "$(col 6)"
    done
  done
done
