#!/usr/bin/env bash
# The seed's own gait folder (gaits/seed/, the seed's files unchanged) with the hormone controller,
# beside the speeds the thesis reported for its evolved gaits (its OpenRAVE simulation).
# Usage: bench/seed-gaits.sh [seconds]
set -euo pipefail
cd "$(dirname "$0")/.."
T=${1:-30}
BIN=${HORMODULAR_BINARY:-build/hormodular}  # the binary to measure
printf '%-20s %14s %14s %10s\n' robot hormones_cm_s thesis_cm_s discovery
for entry in multidof-7-tripod:9.06 multidof-9-quad:9.57 multidof-11-2:8.53; do
  robot=${entry%%:*}
  thesis=${entry##*:}
  $BIN simulate robots/$robot.xml --gaits gaits/seed --time "$T" --json 2>/dev/null |
    python3 -c "import json,sys; j=json.load(sys.stdin); print('%-20s %14.3f %14s %7s steps' % ('$robot', j['speed_cm_s'], '$thesis', j['discovery_steps']))"
done
