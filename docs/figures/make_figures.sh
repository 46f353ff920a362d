#!/usr/bin/env bash
# Makes every figure, animation, table and quoted number of docs/: renders the
# "Required Output" figures and animations of the task and the other docs'
# pictures from the reference datasets in ../shared/data with the project's own
# viewer (headless under Xvfb) and CLI, then rewrites the numbers and tables the
# docs quote (docs/doc_numbers.py update). docs/results.md shows and discusses them.
#
# All or nothing: the pictures are rendered into a stage beside this folder and
# replace it only when every one was made; a failed or killed run leaves the
# committed figures as they were.
#
# usage: docs/figures/make_figures.sh [BUILD_DIR]      (default: build)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build}
data=${SKINNING_SHARED_DATA:-$root/../shared/data}
final=$root/docs/figures
viewer=$build/bin/skinning-viewer
cli=$build/bin/skinning
[ -x "$viewer" ] || { echo "build the viewer first (./run build)"; exit 1; }
[ -d "$data/hand" ] || { echo "no datasets in $data"; exit 1; }
# A Python 3 with numpy and matplotlib, for the plots and the numbers.
py=""
for candidate in ${PYTHON:-} python3 /usr/bin/python3; do
  if "$candidate" -c "import numpy, matplotlib" 2>/dev/null; then py=$candidate; break; fi
done
[ -n "$py" ] || { echo "no python3 with numpy and matplotlib (set PYTHON=...)"; exit 1; }
out=$root/docs/.figures.stage
rm -rf "$out"
mkdir -p "$out"
cp -r "$final/experiments" "$final/make_figures.sh" "$out/"
# Temporary inputs (handle files, weight maps) get names that say what they are:
# their names may appear in captions.
work=$(mktemp -d)
trap 'rm -rf "$work" "$out"' EXIT
export QT_QPA_PLATFORM=xcb
xrun() { xvfb-run -a -s "-screen 0 1600x1000x24" "$@" 2>&1 | grep -v XDG_RUNTIME_DIR; }
size=${SIZE:-760x520}
shot() { local name=$1; shift; xrun "$viewer" "$@" --size "$size" --screenshot "$out/$name.png"; }
# Every GIF's claimed duration goes into gif_durations.txt, which the test
# docs.gif_durations holds against the frame delays in the file.
durations=$out/gif_durations.txt
gif()  {
  local name=$1 d="" prev=""; shift
  for a in "$@"; do [ "$prev" = --duration ] && d=$a; prev=$a; done
  xrun "$viewer" "$@" --size "$size" --record "$out/$name.gif"
  { grep -v "^$name.gif " "$durations" 2>/dev/null || true; echo "$name.gif $d"; } | sort > "$durations.partial"
  mv "$durations.partial" "$durations"
}

# 3. Skeleton animation: the template's durations (hand 2 s, big_vegas 5 s) and
#    the same motion twice as slow; 20 frames per second in every GIF, and each
#    plays exactly its duration (the delays add up to it).
gif skeleton_hand_2s      "$data/hand" --no-mesh --duration 2 --frames 40 --pitch 0
gif skeleton_hand_4s      "$data/hand" --no-mesh --duration 4 --frames 80 --pitch 0
gif skeleton_vegas_5s     "$data/big_vegas" --no-mesh --duration 5 --frames 100 --pitch 0
gif skeleton_vegas_10s    "$data/big_vegas" --no-mesh --duration 10 --frames 200 --pitch 0

# 4.1 Handles: all bones by bone ID for each selector, and three single bones
#     (reference `file` beside `geometric`).
for h in file geometric cylinder; do
  shot handles_hand_$h "$data/hand" --handles $h --color handles --no-skeleton --pitch 0 --pose rest
done
for b in 2 7 13; do
  for h in file geometric cylinder; do
    shot handle_hand_bone${b}_$h "$data/hand" --handles $h --color handle --bone $b --pitch 0 --pose rest
  done
done
"$cli" handles "$data/hand" --handles geometric --compare-to file > "$out/handles_hand_geometric_vs_file.txt"
"$cli" handles "$data/hand" --handles cylinder --compare-to file > "$out/handles_hand_cylinder_vs_file.txt"

# The project's own handles: cylinder without and with the free band between
# bones (separation 0, 1, 2 rings), LBS at the closed fist, edge distortion.
xrun "$viewer" "$data/hand" --handles cylinder --handles-param separation=0 --deformer lbs \
  --view "handles=cylinder(separation=1)" --view "handles=cylinder(separation=2)" --duration 2 --time 1.0 \
  --pitch 0 --color edges --size 1500x560 --screenshot "$out/fist_cylinder_separation.png"

# 4.2 Harmonic weights of three bones.
for b in 2 7 13; do
  shot weights_hand_bone$b "$data/hand" --color weights --bone $b --pitch 0 --pose rest
done
shot weights_hand_blended "$data/hand" --color bones --no-skeleton --pitch 0 --pose rest

# 5-7. LBS, DQS (beside LBS), per-face (beside LBS).
# LBS with the reference handles beside the project's own (cylinder).
gif lbs_hand_file_vs_cylinder "$data/hand" --handles file --deformer lbs --view handles=cylinder --color difference \
  --duration 2 --frames 40 --pitch 0
# The template's row: LBS, DQS and per-face on the hand, one GIF each, 2 s.
gif lbs_hand            "$data/hand" --deformer lbs --duration 2 --frames 40 --pitch 0
gif dqs_hand            "$data/hand" --deformer dqs --duration 2 --frames 40 --pitch 0
gif perface_hand        "$data/hand" --deformer perface --duration 2 --frames 40 --pitch 0
# Party!: DQS on big_vegas (5 s), doozy (4 s) and mousey (7 s), 15 frames per
# second (6.67 cs a frame: the delays alternate 7 and 6 cs to add up exactly).
gif party_vegas_dqs_5s  "$data/big_vegas" --deformer dqs --duration 5 --frames 75 --pitch 0 --no-skeleton
gif party_doozy_dqs_4s  "$data/doozy" --deformer dqs --duration 4 --frames 60 --pitch 0 --no-skeleton --zoom 1.1
gif party_mousey_dqs_7s "$data/mousey" --deformer dqs --duration 7 --frames 105 --pitch 0 --no-skeleton --zoom 1.3
# The hand's three methods at the closed fist, as distances to LBS.
xrun "$viewer" "$data/hand" --deformer lbs --view deformer=dqs --view deformer=perface --color difference \
  --duration 2 --time 1.0 --pitch 0 --size 1500x520 --screenshot "$out/hand_lbs_dqs_perface_difference.png"
gif dqs_vs_lbs_cylinder "$data/cylinder" --deformer lbs --compare dqs --color difference --duration 2 --frames 31 --yaw 90
shot dqs_vs_lbs_cylinder "$data/cylinder" --deformer lbs --compare dqs --color difference --duration 1 --time 0.9 --yaw 90
gif dqs_vs_lbs_vegas    "$data/big_vegas" --deformer lbs --compare dqs --color difference --duration 6 --frames 61 --pitch 0
gif perface_vs_lbs_hand "$data/hand" --deformer lbs --compare perface --color difference --duration 2 --frames 31 --pitch 0
shot perface_vs_lbs_hand "$data/hand" --deformer lbs --compare perface --color difference --duration 1 --time 1 --pitch 0
gif perface_vs_dqs_doozy "$data/doozy" --deformer dqs --compare perface --color difference --duration 6 --frames 61 --pitch 0

# 8. Context-aware deformation: unposed examples (per-vertex and per-face), the
#    animation with context beside plain LBS, eq. 9 beside eq. 10.
ca="$data/context-aware"
# Run inside the work folder with relative output folders: the saved output names
# them as unposed/vertex/..., not as a path of this machine.
tmp=$work/unposed
(cd "$work" && "$cli" unpose "$ca" --deformer context --param mode=vertex --out-dir unposed/vertex) > "$out/unpose_vertex.txt"
(cd "$work" && "$cli" unpose "$ca" --deformer context --param mode=face-polar --out-dir unposed/face) > "$out/unpose_face.txt"
# Square pictures the figure fills (T-pose arms included).
portrait() { local name=$1; shift; xrun "$viewer" "$@" --size 640x680 --screenshot "$out/$name.png"; }
for j in 0 1 2 3; do
  portrait unposed_vertex_eg$j "$ca" --obj "$tmp/vertex/eg${j}_unposed.obj" --no-skeleton --pitch 0
  portrait unposed_face_eg$j   "$ca" --obj "$tmp/face/eg${j}_unposed.obj" --no-skeleton --pitch 0
  portrait example_eg$j        "$ca" --obj "$ca/eg$j.obj" --no-skeleton --pitch 0
done
gif context_vertex_vs_lbs "$ca" --deformer lbs --compare context --compare-param mode=vertex --color difference --duration 8 --frames 81 --pitch 0
gif context_eq9_vs_eq10   "$ca" --deformer context --param mode=face-linear --compare context --compare-param mode=face-polar --color difference --duration 8 --frames 81 --pitch 0
gif context_face_vs_vertex "$ca" --deformer context --param mode=vertex --compare context --compare-param mode=face-polar --color difference --duration 8 --frames 81 --pitch 0
# The project's own character (data/default): context from its generated examples.
gif context_vs_lbs_default "$root/data/default" --deformer lbs --compare context --color difference --duration 2 --frames 41

# The viewer as a comparison instrument (docs/viewer.md): each picture is an
# experiment file (docs/figures/experiments/), rendered headless at a fixed size;
# the character comes from $data so SKINNING_SHARED_DATA is honoured.
exp=$root/docs/figures/experiments
experiment() {  # NAME DATASET EXPERIMENT [more viewer flags]
  local name=$1 dataset=$2 file=$3; shift 3
  xrun "$viewer" "$data/$dataset" --experiment "$exp/$file.json" "$@" --screenshot "$out/$name.png"
}
experiment viewer_window        cylinder      twist_lbs_dqs_perface --window --size 1500x950
experiment viewer_twist_difference cylinder   twist_lbs_dqs_perface --size 1500x420
experiment viewer_twist_area    cylinder      twist_area_change --size 1500x420
# Signed deviation (docs/viewer.md "Signed deviation, references and weight differences"):
# LBS against DQS (the candy wrapper inward, blue) and DQS against LBS (outward, red).
experiment viewer_twist_signed  cylinder      twist_signed_lbs_dqs --size 1200x420
experiment viewer_handles       hand          hand_handles_three_selectors --size 1500x480
experiment viewer_weights       hand          hand_weights_harmonic_vs_cylinder --size 1200x480
experiment viewer_context_truth context-aware context_example_truth --size 1500x480
experiment viewer_overlay       hand          hand_overlay_lbs_dqs --size 700x480
# The slice plane (docs/viewer.md "Cross-sections"): LBS's pinched section vs DQS's round one at the joint.
xrun "$viewer" "$data/cylinder" --deformer lbs --compare dqs --pose rest --bone 1 --twist 150 --slice --yaw 40 \
  --size 1200x520 --screenshot "$out/viewer_cross_section.png"
# The metrics panel (docs/viewer.md, "Metrics over time"): LBS vs DQS under the
# stress test of bone 1, at t = 2 s of 4 s (the 180 degree twist).
xrun "$viewer" "$data/cylinder" --handles cylinder --deformer lbs --compare dqs --pose stress --bone 1 --duration 4 --time 2 --yaw 25 --pitch 15 \
  --metrics volume,twist,rms,self-intersections --window --size 1500x1100 --screenshot "$out/viewer_metrics.png"
# Comparisons as distance maps (docs/results.md): LBS vs DQS on big_vegas,
# LBS and context against the example shape eg1, eq. 9 vs eq. 10.
xrun "$viewer" "$data/doozy" --deformer dqs --compare perface --color difference --duration 6 --time 3 --pitch 0 \
  --size 1500x620 --screenshot "$out/perface_dqs_doozy_difference.png"
xrun "$viewer" "$data/big_vegas" --deformer lbs --compare dqs --color difference --duration 6 --time 3 --pitch 0 \
  --size 1500x620 --screenshot "$out/vegas_lbs_dqs_difference.png"
xrun "$viewer" "$ca" --deformer lbs --compare context --compare-param mode=vertex --color difference --reference truth \
  --pose example:1 --pitch 0 --size 1500x620 --screenshot "$out/context_vs_lbs_truth_eg1.png"
xrun "$viewer" "$ca" --deformer context --param mode=face-linear --compare context --compare-param mode=face-polar \
  --color difference --duration 8 --time 4 --pitch 0 --size 1500x620 --screenshot "$out/context_eq9_vs_eq10_difference.png"

xrun "$viewer" "$ca" --deformer lbs --view deformer=context --view "deformer=context(include-rest=false)" \
  --color difference --pose rest --pitch 0 --size 1500x560 --screenshot "$out/context_include_rest.png"

# The baselines (docs/deformers.md, docs/weights.md).
experiment bend_onehot_edges            cylinder bend_onehot_edges --size 1500x480
experiment bend_onehot_ddm_vs_deltamush cylinder bend_onehot_ddm_vs_deltamush --size 1500x480
experiment cor_twist_area               cylinder cor_twist_area --size 1500x420
experiment cor_bend_difference          cylinder cor_bend_difference --size 1500x420
experiment cor_bend_area                cylinder cor_bend_area --size 1500x420
experiment blend_twist_area             cylinder blend_twist_area --size 1500x420
# cor at the context-aware elbow; blend with a map that ramps across the joint.
xrun "$viewer" "$data/context-aware" --deformer dqs --view deformer=cor --view deformer=lbs --color difference \
  --reference view1 --pose rest --bone 19 --side 90 --target 0.45,0.12,-0.045 --zoom 3.5 --size 1500x480 --screenshot "$out/cor_elbow_difference.png"
map=$work/blend_ramp_across_the_joint.dmat
awk '/^v / { z = $4; b = (z + 0.2) / 0.4; if (b < 0) b = 0; if (b > 1) b = 1; v[n++] = b }
     END { print 1, n; for (i = 0; i < n; ++i) print v[i] }' "$data/cylinder/rest.obj" > "$map"
xrun "$viewer" "$data/cylinder" --handles cylinder --deformer dqs --view "deformer=blend(blend-map=$map)" --view deformer=lbs \
  --color difference --reference view1 --pose rest --bone 1 --twist 120 --bend 60 --yaw 90 --size 1500x420 \
  --screenshot "$out/blend_map_difference.png"
# Weights of one finger bone with small handles, where the solvers differ
# (bbw takes minutes here: 46k unknowns in its last active set system).
xrun "$viewer" "$data/hand" --handles cylinder --handles-param radius=1 --handles-param trim=0.45 \
  --solver harmonic --view solver=biharmonic --view solver=bbw --color weights --bone 7 --pose rest \
  --size 1500x560 --screenshot "$out/weights_hand_sparse_handles.png"
# Pure bone heat needs no handles: a handle file of -1 per vertex.
heat_figure() {  # NAME DATASET BONE [camera flags]
  local name=$1 dataset=$2 bone=$3 none; shift 3
  none=$work/no_handles_$dataset.dmat
  awk -v n="$(grep -c '^v ' "$data/$dataset/rest.obj")" 'BEGIN { print 1, n; for (i = 0; i < n; ++i) print -1 }' > "$none"
  xrun "$viewer" "$data/$dataset" --handles file --handles-param "path=$none" --solver heat \
    --view handles=file,solver=heat --view handles=file,solver=harmonic --color weights --bone "$bone" --pose rest \
    "$@" --size 1500x560 --screenshot "$out/$name.png"
  rm -f "$none"
}
heat_figure heat_vs_harmonic_hand  hand  7
heat_figure heat_vs_harmonic_doozy doozy 5 --target 0,1.15,0 --distance 2.3
# Weights solved in the volume (docs/weights.md): surface harmonic from the
# reference handles, then harmonic and biharmonic in the volume with the bones
# alone as constraints (a handle file of -1 per vertex).
volume_figure() {  # NAME DATASET BONE [camera flags]
  local name=$1 dataset=$2 bone=$3 none; shift 3
  none=$work/no_handles_$dataset.dmat
  awk -v n="$(grep -c '^v ' "$data/$dataset/rest.obj")" 'BEGIN { print 1, n; for (i = 0; i < n; ++i) print -1 }' > "$none"
  xrun "$viewer" "$data/$dataset" --solver harmonic \
    --view "handles=file(path=$none),solver=harmonic(domain=volume)" \
    --view "handles=file(path=$none),solver=biharmonic(domain=volume)" --color weights --bone "$bone" --pose rest \
    "$@" --size 1500x560 --screenshot "$out/$name.png"
  rm -f "$none"
}
volume_figure weights_volume_hand          hand          7
volume_figure weights_volume_context_aware context-aware 12

# Posing by hand (docs/viewer.md): three bones posed with --pose-bone, the rotation gizmo of bone 12 in the picture.
xrun "$viewer" "$data/hand" --deformer lbs --pose rest --pitch 0 --yaw 30 --pose-bone 12:0,50,0 --pose-bone 16:0,45,0 \
  --pose-bone 5:30,0,-25 --bone 12 --gizmo on --size 900x620 --screenshot "$out/posing_gizmo.png"

# The evaluation harness (docs/evaluation.md): its plots of the grid in
# docs/examples/evaluation/methods_grid.json, the characters taken from $data.
report=$work/evaluation
"$cli" evaluate --config "$root/docs/examples/evaluation/methods_grid.json" \
  "$data/cylinder" "$data/hand" "$data/context-aware" "$data/big_vegas" --out-dir "$report" > /dev/null
# The stress sweep's outlier (docs/evaluation.md): the hand's bone 1 bent by 150 degrees.
xrun "$viewer" "$data/hand" --deformer lbs --view deformer=dqs --color bones --bone-labels --pose rest --bone 1 \
  --bend 150 --size 1400x600 --screenshot "$out/hand_bend150_bones.png"
xrun "$viewer" "$data/hand" --deformer lbs --view deformer=dqs --color area --pose rest --bone 1 --bend 150 \
  --size 1400x600 --screenshot "$out/hand_bend150_area.png"
# Textures and the checkerboard (docs/viewer.md): CesiumMan (Cesium, Khronos glTF sample models, CC BY 4.0;
# the captions credit it) with its own texture, and the checkerboard with a twisted bone, LBS beside DQS.
cesium=$data/gltf/CesiumMan/CesiumMan.glb
xrun "$viewer" "$cesium" --solver file --deformer lbs --color texture --time 0.9 --skeleton none \
  --size 640x760 --screenshot "$out/viewer_cesium_texture.png"
xrun "$viewer" "$cesium" --solver file --deformer lbs --view deformer=dqs --color checker --checker-scale 24 \
  --time 0.9 --bone 1 --twist 100 --skeleton none --size 1200x760 --screenshot "$out/viewer_cesium_checker_lbs_dqs.png"
for plot in volume_vs_twist collapse_vs_twist error_per_example time_per_frame; do
  cp "$report/$plot.png" "$out/evaluation_$plot.png"
done
# The Python example's plot (docs/python.md).
PYTHONPATH=$build/python "$py" "$root/docs/examples/python/compare_lbs_dqs_volume.py" "$data/hand" \
  --out "$out/python_volume_hand.png" > /dev/null

# Every picture was made: the stage replaces the folder at once (the old one
# is kept until the new one is in place).
rm -rf "$final.old"
mv "$final" "$final.old"
mv "$out" "$final"
rm -rf "$final.old"
echo "figures written to $final"
# The numbers and tables the docs quote, from the same build.
PYTHONPATH=$build/python SKINNING_CLI=$cli SKINNING_SHARED_DATA=$data "$py" -W ignore "$root/docs/doc_numbers.py" update
