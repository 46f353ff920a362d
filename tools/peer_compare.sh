#!/usr/bin/env bash
# The per-face bind (and the LBS bind) against libigl's own code, side by side:
# the project's BM_Bind (tests/benchmarks/bench_deformers.cpp) and the peer
# benchmark of ../shared/peer (peer_bench.cpp, built against a libigl snapshot as
# its README says), one thread each (taskset -c 0), on the same characters with
# the same weights, interleaved over ROUNDS rounds whose order flips, under each
# glibc allocator setting of SETTINGS. Prints a Markdown table of medians
# (milliseconds per bind, wall clock) and the ratio project / libigl.
#
#   tools/peer_compare.sh PEER_BENCH [DATASET ...]
#
# DATASET: a folder name under the data folder (default: the seven course
# characters), or NAME@N for NAME subdivided N times by `skinning convert
# --subdivide N` (made in the work folder, never stored in the project).
# Environment (defaults in brackets):
#   BUILD     the project's build folder [build]
#   DATA      the course data [../shared/data]
#   WORK      scratch folder for weights and subdivided characters [/tmp/peer_compare]
#   ROUNDS    [2]    REPS  repetitions per run [5; 1 for characters over 200k vertices]
#   SETTINGS  "default notrim" [both]: glibc's defaults (dynamic mmap and trim
#             thresholds), and no trimming (mmap threshold 32 MiB, trim
#             threshold 4 GiB: freed memory stays with the process, so neither
#             side pays for faulting pages in again)
#   OPS       "perface lbs" [perface]
# The machine must be otherwise idle: the numbers are only comparable within one
# sitting.
set -euo pipefail

PEER=${1:?usage: tools/peer_compare.sh PEER_BENCH [DATASET ...]}
shift
PEER=$(realpath "$PEER")
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=$(realpath "${BUILD:-$ROOT/build}")
DATA=$(realpath "${DATA:-$ROOT/../shared/data}")
WORK=${WORK:-/tmp/peer_compare}
ROUNDS=${ROUNDS:-2}
SETTINGS=${SETTINGS:-default notrim}
OPS=${OPS:-perface}
DATASETS=("$@")
[ ${#DATASETS[@]} -gt 0 ] || DATASETS=(hand cylinder sphere context-aware big_vegas doozy mousey)
mkdir -p "$WORK/data"
LOG="$WORK/log.txt"
: >"$LOG"

# The character folder of a dataset (subdivided ones are made once).
folder() {
  local name=$1
  if [[ $name == *@* ]]; then
    local base=${name%@*} times=${name#*@}
    local out="$WORK/data/${base}_sub$times"
    if [ ! -f "$out/rest.obj" ]; then
      "$BUILD/bin/skinning" convert "$DATA/$base" --subdivide "$times" --out-dir "$out" >>"$LOG" 2>&1
    fi
    echo "$out"
  else
    echo "$DATA/$name"
  fi
}

allocator() {
  case $1 in
    default) echo "" ;;
    notrim) echo "glibc.malloc.trim_threshold=4294967296:glibc.malloc.mmap_threshold=33554432" ;;
    *) echo "unknown setting $1" >&2; exit 2 ;;
  esac
}

# ours NAME DIR OP SETTING REPS -> median ms of BM_Bind/NAME/OP
ours() {
  local name=$1 dir=$2 op=$3 tunables=$4 reps=$5
  GLIBC_TUNABLES=$tunables SKINNING_SHARED_DATA=$(dirname "$dir") SKINNING_BENCH_DATASETS=$(basename "$dir") \
    taskset -c 0 "$BUILD/bin/bench_deformers" --benchmark_filter="^BM_Bind/$(basename "$dir")/$op/" \
    --benchmark_repetitions="$reps" --benchmark_report_aggregates_only=true --benchmark_format=csv 2>>"$LOG" |
    tee -a "$LOG" | awk -F, '/_median"/ {t = $3; u = $5; gsub(/"/, "", u);
      if (u == "us") t /= 1e3; else if (u == "ns") t /= 1e6; else if (u == "s") t *= 1e3; print t}' | head -1
}

# peer DIR W OP SETTING REPS -> median wall ms of the peer's OP_bind
peer() {
  local dir=$1 weights=$2 op=$3 tunables=$4 reps=$5
  local label=perface_bind
  [ "$op" = lbs ] && label=igl_lbs_matrix_bind
  GLIBC_TUNABLES=$tunables taskset -c 0 "$PEER" "$dir" "$weights" --only "$op" --reps "$reps" 2>>"$LOG" |
    tee -a "$LOG" | awk -v l="$label" '$1 == l {for (i = 1; i <= NF; ++i) if ($i == "wall_ms") print $(i + 1)}'
}

echo "| dataset | vertices | bind | allocator | project (ms) | libigl (ms) | project / libigl |"
echo "|---|---|---|---|---|---|---|"
for name in "${DATASETS[@]}"; do
  dir=$(folder "$name")
  vertices=$(grep -c '^v ' "$dir/rest.obj")
  reps=${REPS:-$([ "$vertices" -gt 200000 ] && echo 1 || echo 5)}
  weights="$WORK/W_${name//@/_sub}.dmat"
  [ -f "$weights" ] || "$BUILD/bin/skinning" weights "$dir" --out "$weights" --binary >>"$LOG" 2>&1
  for op in $OPS; do
    for setting in $SETTINGS; do
      tunables=$(allocator "$setting")
      mine=() theirs=()
      for ((r = 0; r < ROUNDS; ++r)); do
        if ((r % 2 == 0)); then
          mine+=("$(ours "$name" "$dir" "$op" "$tunables" "$reps")")
          theirs+=("$(peer "$dir" "$weights" "$op" "$tunables" "$reps")")
        else
          theirs+=("$(peer "$dir" "$weights" "$op" "$tunables" "$reps")")
          mine+=("$(ours "$name" "$dir" "$op" "$tunables" "$reps")")
        fi
      done
      ratio=$(python3 -c "import sys; m=[float(x) for x in sys.argv[1].split()]; t=[float(x) for x in sys.argv[2].split()]; print(', '.join('%.2f' % (a / b) for a, b in zip(m, t)))" "${mine[*]}" "${theirs[*]}")
      printf '| %s | %s | %s | %s | %s | %s | %s |\n' "$name" "$vertices" "$op" "$setting" \
        "$(printf '%.3g, ' "${mine[@]}" | sed 's/, $//')" "$(printf '%.3g, ' "${theirs[@]}" | sed 's/, $//')" "$ratio"
    done
  done
done
