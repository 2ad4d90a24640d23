#!/usr/bin/env bash
# The thesis experiment (docs/spec.md §7) on this machine: the three robots one after the other, DE
# rand/1/bin (F = 1, CR = 0.9), population 40, 16 generations, 30 s evaluations, seed 1, 2 worker
# threads, no video; wall and CPU time and the evolved speeds per robot.
# With --install the results become gaits/evolved/: genotypes, logs and summaries copied, the gait
# tables keyed again by `genotype-to-table`, speeds.json measured by `simulate` (30 s, open loop
# and hormone controller). That is how the shipped gaits are made.
# Usage: bench/thesis-evolution.sh [--physics NAME] [--install] [--out DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${HORMODULAR_BINARY:-build/hormodular}  # the binary to measure
PHYSICS=default
INSTALL=0
OUT=""
while [ $# -gt 0 ]; do
  case "$1" in
    --physics) PHYSICS=$2; shift 2 ;;
    --install) INSTALL=1; shift ;;
    --out) OUT=$2; shift 2 ;;
    *) echo "usage: $0 [--physics NAME] [--install] [--out DIR]" >&2; exit 2 ;;
  esac
done
if [ -z "$OUT" ]; then
  OUT=$(mktemp -d)
  trap 'rm -rf "$OUT"' EXIT
fi
ROBOTS=(multidof-7-tripod multidof-9-quad multidof-11-2)
declare -A BOUNDS=([multidof-7-tripod]="A=0:80,O=-45:45" [multidof-9-quad]="A=0:60,O=-15:15" [multidof-11-2]="A=0:60,O=-15:15")

echo "thesis experiment, --physics $PHYSICS: NP 40, 16 generations, 30 s evaluations, seed 1, 2 workers ($(nproc) cores here)"
printf '%-20s %-18s %8s %8s %10s %14s\n' robot bounds wall_s cpu_s best_cm_s gen0_best_cm_s
total_start=$(date +%s.%N)
TIMEFORMAT='%U %S'
for robot in "${ROBOTS[@]}"; do
  start=$(date +%s.%N)
  cpu=$( { time $BIN evolve robots/$robot.xml --out "$OUT/$robot" --force --seed 1 --workers 2 --population 40 \
             --generations 16 --eval-time 30 --bounds "${BOUNDS[$robot]}" --physics "$PHYSICS" --no-video >/dev/null 2>&1; } 2>&1 )
  end=$(date +%s.%N)
  python3 - "$robot" "${BOUNDS[$robot]}" "$start" "$end" "$cpu" "$OUT/$robot/summary.json" <<'PY'
import json, sys
robot, bounds, start, end, cpu, summary = sys.argv[1:]
u, s = map(float, cpu.split())
j = json.load(open(summary))
print(f"{robot:<20} {bounds:<18} {float(end) - float(start):8.1f} {u + s:8.1f} {j['best_speed_cm_s']:10.2f} {j['generation0_best_cm_s']:14.2f}")
PY
done
total_end=$(date +%s.%N)
python3 -c "print(f'total wall time {float($total_end) - float($total_start):.1f} s')"

if [ "$INSTALL" = 1 ]; then
  DEST=gaits/evolved
  rm -f "$DEST"/T*.txt "$DEST"/frequencies.txt
  for robot in "${ROBOTS[@]}"; do
    cp "$OUT/$robot/best.genotype" "$DEST/$robot.genotype"
    cp "$OUT/$robot/log.csv" "$DEST/$robot-log.csv"
    cp "$OUT/$robot/summary.json" "$DEST/$robot-summary.json"
    $BIN genotype-to-table "$DEST/$robot.genotype" robots/$robot.xml -o "$DEST" >/dev/null
  done
  bench/evolved-speeds.sh "$DEST"
  [ "$DEST" = gaits/evolved ] && tools/pin-evolved-speeds.sh
fi
