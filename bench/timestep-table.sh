#!/usr/bin/env bash
# Speed of one gait per configuration and simulated seconds per CPU second, for each timestep, with
# the default physics otherwise (docs/simulation.md "Physics presets"; bench_physics compares the presets).
# Usage: bench/timestep-table.sh [seconds]   (default 30 simulated seconds per run)
set -euo pipefail
cd "$(dirname "$0")/.."
T=${1:-30}
BIN=${HORMODULAR_BINARY:-build/hormodular}  # the binary to measure
printf '%-20s %-8s %12s %14s %16s\n' robot dt_ms speed_cm_s vs_0.25ms sim_s_per_cpu_s
for robot in kusanagi-2 multidof-7-tripod multidof-9-quad multidof-11-2; do
  gait=gaits/evolved/$robot.genotype
  [ -f "$gait" ] || gait=gaits/$robot.genotype
  ref=""
  for dt in 0.00025 0.001 0.0025 0.005 0.01; do
    json=$($BIN simulate robots/$robot.xml --open-loop --params "$gait" --time "$T" --dt $dt --json 2>/dev/null)
    read -r speed rate < <(python3 -c 'import json,sys; j=json.load(sys.stdin); print(j["speed_cm_s"], j["sim_seconds_per_cpu_second"])' <<<"$json")
    [ -n "$ref" ] || ref=$speed
    rel=$(python3 -c "print(f'{100*$speed/$ref:.0f}%' if $ref else '-')")
    printf '%-20s %-8s %12.3f %14s %16.0f\n' "$robot" "$(python3 -c "print($dt*1000)")" "$speed" "$rel" "$rate"
  done
done
