#!/usr/bin/env bash
# Speed with the hormone controller vs the same parameters applied open-loop by module index.
# Usage: bench/hormones-vs-open-loop.sh [GAIT_DIR] [seconds]
#   GAIT_DIR is a gait folder (either protocol's) with <robot>.genotype files for robots/<robot>.xml
#   (default gaits/thesis); the hormone controller runs the protocol the folder was made for.
set -euo pipefail
cd "$(dirname "$0")/.."
DIR=${1:-gaits/thesis}
T=${2:-30}
BIN=${HORMODULAR_BINARY:-build/hormodular}  # the binary to measure
field() { python3 -c "import json,sys; print(json.load(sys.stdin)['$1'])"; }
printf '%-20s %14s %14s %8s %10s\n' robot hormones_cm_s open_loop_cm_s ratio discovery
for genotype in "$DIR"/*.genotype; do
  robot=$(basename "$genotype" .genotype)
  [ -f "robots/$robot.xml" ] || continue
  hj=$($BIN simulate robots/$robot.xml --gaits "$DIR" --time "$T" --json 2>/dev/null)
  h=$(field speed_cm_s <<<"$hj")
  d=$(field discovery_steps <<<"$hj")
  o=$($BIN simulate robots/$robot.xml --open-loop --params "$DIR/$robot.genotype" --time "$T" --json 2>/dev/null | field speed_cm_s)
  python3 -c "print('%-20s %14.3f %14.3f %7.1f%% %7s steps' % ('$robot', $h, $o, 100*$h/$o if $o else 0, '$d'))"
done
