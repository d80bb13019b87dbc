#!/usr/bin/env bash
# Exits non-zero (listing the files) if a C++ file of src, tests, bench or python/src is not as
# clang-format-14 formats it with the repository's .clang-format. Run by ctest
# (Format.SourcesFollowClangFormat); fix with: clang-format-14 -i FILE.
set -euo pipefail
root="${1:-$(dirname "$0")/..}"
cd "$root"
tool=$(command -v clang-format-14 || command -v clang-format || true)
[[ -n $tool ]] || { echo "check_format: clang-format-14 not found (scripts/setup.sh installs it)"; exit 1; }
bad=()
while IFS= read -r -d '' f; do
  "$tool" --dry-run -Werror "$f" >/dev/null 2>&1 || bad+=("$f")
done < <(find src tests bench python/src \( -name '*.cpp' -o -name '*.h' \) -print0 | sort -z)
if ((${#bad[@]})); then
  printf 'not formatted (clang-format-14 -i FILE): %s\n' "${bad[@]}"
  exit 1
fi
echo "check_format: every C++ file of src, tests, bench and python/src follows .clang-format"
