#!/usr/bin/env bash
# usage: check_sdk.sh BUILD_DIR SOURCE_DIR CMAKE CTEST [CPACK]
# Installs BUILD_DIR into a temporary prefix, builds the out-of-tree example
# against it and runs its tests; with CPACK, does the same from the .deb.
set -euo pipefail
build=$1 source=$2 cmake=$3 ctest=$4 cpack=${5:-}
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
unset SKINNING_PLUGIN_PATH
example=$source/docs/examples/out_of_tree_plugin
generator=()
command -v ninja > /dev/null && generator=(-G Ninja)

build_example() {  # PREFIX NAME
  local prefix=$1 dir=$scratch/$2
  "$cmake" -S "$example" -B "$dir" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix" > "$dir.log" 2>&1 \
    || { cat "$dir.log"; echo "configuring the example against $prefix failed"; exit 1; }
  "$cmake" --build "$dir" -j 2 >> "$dir.log" 2>&1 || { cat "$dir.log"; echo "building the example failed"; exit 1; }
  "$ctest" --test-dir "$dir" --output-on-failure
  # The installed tools see the example's module next to their own plugins.
  local listed
  listed=$(SKINNING_PLUGIN_PATH=$dir/plugins "$prefix/bin/skinning" plugins)
  grep -q "smoothed_lbs" <<< "$listed" || { echo "$listed"; echo "the installed skinning does not list the example plugin"; exit 1; }
  grep -q "harmonic" <<< "$listed" || { echo "$listed"; echo "the installed skinning does not find its own plugins"; exit 1; }
  SKINNING_PLUGIN_PATH=$dir/plugins "$prefix/bin/skinning" deform "$prefix/share/skinning/data/default" \
    --deformer smoothed_lbs --param iterations=3 --time 0.5 --out "$dir/f.obj" > /dev/null
}

echo "== cmake --install into $scratch/prefix"
"$cmake" --install "$build" --prefix "$scratch/prefix" > "$scratch/install.log"
for f in bin/skinning bin/skinning-conformance lib/cmake/skinning/skinningConfig.cmake include/skinning/session.h \
         include/skinning/testing/test_data.h include/skinning/testing/scratch_folder.h \
         share/skinning/data/default/rest.obj; do
  [ -e "$scratch/prefix/$f" ] || { echo "not installed: $f"; exit 1; }
done
ls "$scratch"/prefix/lib*/skinning/plugins/skinning_plugin_lbs.so > /dev/null 2>&1 \
  || ls "$scratch"/prefix/lib/*/skinning/plugins/skinning_plugin_lbs.so > /dev/null
"$scratch/prefix/bin/skinning" demo --frames 2 --out-dir "$scratch/demo" > /dev/null  # finds its default character
build_example "$scratch/prefix" example-prefix

if [ -n "$cpack" ] && command -v dpkg-deb > /dev/null; then
  echo "== cpack -G DEB, unpacked into $scratch/root"
  (cd "$build" && "$cpack" -G DEB -B "$scratch/deb" > "$scratch/cpack.log" 2>&1) \
    || { cat "$scratch/cpack.log"; echo "cpack failed"; exit 1; }
  deb=$(ls "$scratch"/deb/*.deb)
  info=$(dpkg-deb --info "$deb")
  grep -q "Package: skinning" <<< "$info" || { echo "$info"; exit 1; }
  dpkg-deb -x "$deb" "$scratch/root"
  build_example "$scratch/root/usr" example-deb
fi
echo "== the framework as a subproject (add_subdirectory), configured"
mkdir -p "$scratch/outer"
cat > "$scratch/outer/CMakeLists.txt" <<OUTER
cmake_minimum_required(VERSION 3.20)
project(outer LANGUAGES CXX)
set(SKINNING_BUILD_TESTS OFF CACHE BOOL "" FORCE)
set(SKINNING_BUILD_BENCHMARKS OFF CACHE BOOL "" FORCE)
set(SKINNING_BUILD_GUI OFF CACHE BOOL "" FORCE)
add_subdirectory($source skinning)
add_executable(outer main.cpp)
target_link_libraries(outer PRIVATE skinning::core)
OUTER
echo 'int main() {}' > "$scratch/outer/main.cpp"
"$cmake" -S "$scratch/outer" -B "$scratch/outer/build" "${generator[@]}" > "$scratch/outer.log" 2>&1 \
  || { cat "$scratch/outer.log"; echo "the framework does not configure as a subproject"; exit 1; }
echo "SDK checks passed"
