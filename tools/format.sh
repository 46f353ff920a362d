#!/usr/bin/env bash
# usage: tools/format.sh [--check] [SOURCE_DIR]
# Formats every tracked .cpp/.h file of the project in place with clang-format
# (.clang-format: Google style, 120 columns). With --check, changes nothing and
# lists the files clang-format would change (exit status 1 if any): the ctest
# style.clang_format, registered with -DSKINNING_CHECK_FORMAT=ON.
# The files are git's tracked ones (git ls-files), or every .cpp/.h under core,
# plugins, app, tests, data and docs when SOURCE_DIR is not a git checkout.
# CLANG_FORMAT names the program (default: clang-format; ./run installs Debian's, 14).
set -euo pipefail
check=0
if [ "${1:-}" = "--check" ]; then check=1; shift; fi
root=${1:-$(dirname "$0")/..}
cd "$root"
clang_format=${CLANG_FORMAT:-clang-format}
command -v "$clang_format" > /dev/null || { echo "format: $clang_format not found (apt-get install clang-format)" >&2; exit 2; }

files=()
if git rev-parse --is-inside-work-tree > /dev/null 2>&1; then
  while IFS= read -r -d '' f; do
    [ -f "$f" ] && files+=("$f")  # tracked but deleted in the work tree: nothing to format
  done < <(git ls-files -z -- '*.cpp' '*.h')
else
  while IFS= read -r -d '' f; do files+=("$f"); done \
    < <(find core plugins app tests data docs \( -name '*.cpp' -o -name '*.h' \) -type f -print0 2>/dev/null | sort -z)
fi
[ ${#files[@]} -gt 0 ] || { echo "format: no .cpp/.h files found under $(pwd)" >&2; exit 2; }

if [ $check -eq 0 ]; then
  "$clang_format" -i --style=file "${files[@]}"
  echo "formatted ${#files[@]} files with $("$clang_format" --version)"
  exit 0
fi

# One run over every file; each unformatted file is reported as FILE:LINE:COL: error: ...
unformatted=()
if ! report=$("$clang_format" --dry-run --Werror --style=file "${files[@]}" 2>&1); then
  mapfile -t unformatted < <(sed -n 's/^\(.*\):[0-9]*:[0-9]*: error: code should be clang-formatted.*/\1/p' <<< "$report" | sort -u)
  [ ${#unformatted[@]} -gt 0 ] || { echo "$report" >&2; echo "format: $clang_format failed" >&2; exit 2; }
fi
if [ ${#unformatted[@]} -gt 0 ]; then
  printf '%s\n' "${unformatted[@]}"
  echo "${#unformatted[@]} of ${#files[@]} files are not formatted as .clang-format says" \
       "($("$clang_format" --version)); run tools/format.sh to format them" >&2
  exit 1
fi
echo "all ${#files[@]} files formatted as .clang-format says"
