#!/usr/bin/env bash
# Every C and C++ source of the project is formatted as .clang-format says.
# Usage: tools/check-format.sh [CLANG_FORMAT]   (fix: the same files with clang-format -i)
set -euo pipefail
cd "$(dirname "$0")/.."
FORMAT=${1:-clang-format}
mapfile -t files < <(find bench firmware include src tests tools -type f \( -name '*.cpp' -o -name '*.hpp' -o -name '*.h' -o -name '*.c' \) | sort)
[ "${#files[@]}" -gt 0 ] || { echo "no sources found" >&2; exit 1; }
# One clang-format for all files (one per file took a minute on a loaded machine); it names each
# file that differs in its warnings.
report=$("$FORMAT" --dry-run --Werror "${files[@]}" 2>&1 || true)
mapfile -t differing < <(printf '%s\n' "$report" | sed -n 's/^\([^:]*\):[0-9]*:[0-9]*: error: code should be clang-formatted.*/\1/p' | sort -u)
for f in "${differing[@]}"; do echo "not formatted: $f (clang-format -i $f)"; done
if [ "${#differing[@]}" -eq 0 ] && printf '%s\n' "$report" | grep -q .; then
  printf '%s\n' "$report" >&2  # clang-format failed for another reason
  exit 1
fi
echo "checked ${#files[@]} files, ${#differing[@]} not formatted"
[ "${#differing[@]}" -eq 0 ]
