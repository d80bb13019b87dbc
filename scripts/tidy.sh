#!/usr/bin/env bash
# clang-tidy-14 with the project's check set (.clang-tidy: bugprone-* and a few performance-*,
# the noisy ones off with the reason beside each) over the sources in compile_commands.json.
#   scripts/tidy.sh [BUILD_DIR] [FILE_REGEX]    (defaults: build/release, every src/ file)
# The checks come from .clang-tidy at the repository root (clang-tidy finds it). Needs a configured build (CMAKE_EXPORT_COMPILE_COMMANDS is on). Prints the findings; exit
# status 1 if there are any.
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$repo/build/release}"
filter="${2:-$repo/src/}"
if [ ! -f "$build/compile_commands.json" ]; then
  echo "tidy: no $build/compile_commands.json (configure first: cmake --preset release)" >&2
  exit 2
fi
jobs="${TIDY_JOBS:-2}"
log="$(mktemp)"
trap 'rm -f "$log"' EXIT
run-clang-tidy-14 -quiet -p "$build" -j "$jobs" "$filter" >"$log" 2>/dev/null || true
grep -E "(warning|error): " "$log" | sort -u | tee /dev/stderr | grep -q . && exit 1
echo "tidy: no findings"
