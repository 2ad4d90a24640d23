#!/usr/bin/env bash
# Time to generate every part of both REPY-2.1 modules (OpenSCAD sources + STL): lower, upper and
# assembly of the standard (S3003 + SkyMega) and the small (SG90 + small board) module.
# Target: under a minute in all. Usage: bench/module-cad-bench.sh [BINARY]
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${1:-build/hormodular}
command -v openscad >/dev/null || { echo "error: openscad is not installed (./run deps)" >&2; exit 1; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
printf '%-16s %-8s %-9s %9s %11s\n' servo board part seconds triangles
total_start=$(date +%s.%N)
for module in "futaba-s3003 skymega" "towerpro-sg90 small"; do
  read -r servo board <<<"$module"
  for part in lower upper assembly; do
    start=$(date +%s.%N)
    json=$($BIN module-cad --servo "$servo" --board "$board" --part "$part" --json -o "$out/$servo")
    end=$(date +%s.%N)
    triangles=$(python3 -c 'import json,sys; j=json.load(sys.stdin); print(sum(p["triangles"] for p in j["parts"].values()))' <<<"$json")
    printf '%-16s %-8s %-9s %9.2f %11s\n' "$servo" "$board" "$part" "$(echo "$end - $start" | bc)" "$triangles"
  done
done
total_end=$(date +%s.%N)
printf 'all parts of both modules: %.1f s (target < 60 s)\n' "$(echo "$total_end - $total_start" | bc)"
