#!/usr/bin/env bash
# usage: tools/check_format.sh [SOURCE_DIR]
# Exit status 1, listing them, if any tracked .cpp/.h file is not formatted as
# .clang-format says (clang-format --dry-run --Werror). See tools/format.sh.
exec bash "$(dirname "$0")/format.sh" --check "$@"
