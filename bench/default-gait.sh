#!/usr/bin/env bash
# The default gait (a configuration with no gait table): the speed of 20 random trees of 5 to 30
# modules (generate-robot --tree N --seed S) that no table was evolved for, 30 s from rest on flat
# ground, and their median. Usage: bench/default-gait.sh [seconds, default 30] [gait model, default sinusoid]
set -euo pipefail
cd "$(dirname "$0")/.."
T=${1:-30}
MODEL=${2:-sinusoid}
BIN=${HORMODULAR_BINARY:-build/hormodular}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
printf '%-6s %-8s %10s %8s\n' seed modules speed_cm_s gait
speeds=()
for s in $(seq 1 20); do
  n=$((5 + (s - 1) * 25 / 19))
  $BIN generate-robot --tree "$n" --seed "$s" -o "$work/tree.xml" > /dev/null 2>&1
  read -r speed gait < <($BIN simulate "$work/tree.xml" --gait-model "$MODEL" --time "$T" --json |
    python3 -c "import json,sys; j=json.load(sys.stdin); print('%.2f' % j['speed_cm_s'], ','.join(sorted({m['gait'] for m in j['modules']})))")
  printf '%-6s %-8s %10s %8s\n' "$s" "$n" "$speed" "$gait"
  speeds+=("$speed")
done
python3 -c "import statistics,sys; v=[float(x) for x in sys.argv[1:]]; print('median %.2f cm/s, min %.2f, max %.2f over %d trees' % (statistics.median(v), min(v), max(v), len(v)))" "${speeds[@]}"
