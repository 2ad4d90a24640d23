#!/usr/bin/env bash
# Every C and C++ source of the project is formatted as .clang-format says.
# Usage: tools/check-format.sh [CLANG_FORMAT]   (fix: the same files with clang-format -i)
set -euo pipefail
cd "$(dirname "$0")/.."
FORMAT=${1:-clang-format}
mapfile -t files < <(find bench firmware include src tests tools -type f \( -name '*.cpp' -o -name '*.hpp' -o -name '*.h' -o -name '*.c' \) | sort)
[ "${#files[@]}" -gt 0 ] || { echo "no sources found" >&2; exit 1; }
bad=0
for f in "${files[@]}"; do
  if ! "$FORMAT" --dry-run --Werror "$f" >/dev/null 2>&1; then
    echo "not formatted: $f (clang-format -i $f)"
    bad=$((bad + 1))
  fi
done
echo "checked ${#files[@]} files, $bad not formatted"
[ "$bad" -eq 0 ]
