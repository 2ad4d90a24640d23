#!/usr/bin/env bash
# Evaluations per second and simulated seconds per CPU second of `hormodular evolve`, for 1 and 2
# worker threads and 1 and 2 MPI worker ranks (plus rank 0), wall and CPU time side by side.
# Usage: bench/evolution-bench.sh [robot] [population] [generations] [eval-seconds]
set -euo pipefail
cd "$(dirname "$0")/.."
ROBOT=${1:-multidof-11-2}
NP=${2:-20}
GEN=${3:-2}
EVAL=${4:-10}
BIN=${HORMODULAR_BINARY:-build/hormodular}  # the binary to measure
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
EVALS=$((NP * (GEN + 1)))
echo "evolve $ROBOT: population $NP, $GEN generations (+ the initial one) = $EVALS evaluations of $EVAL s, seed 1"
printf '%-16s %8s %8s %12s %14s %s\n' mode wall_s cpu_s evals_per_s sim_s_per_cpu best
measure() {
  local mode=$1; shift
  local start end cpu
  TIMEFORMAT='%U %S'
  start=$(date +%s.%N)
  cpu=$( { time "$@" >/dev/null 2>&1; } 2>&1 )
  end=$(date +%s.%N)
  python3 - "$mode" "$start" "$end" "$cpu" "$EVALS" "$EVAL" "$OUT/$mode/summary.json" <<'PY'
import json, sys
mode, start, end, cpu, evals, ev, summary = sys.argv[1:]
wall = float(end) - float(start)
u, s = map(float, cpu.split())
c = u + s
best = json.load(open(summary))["best_speed_cm_s"]
print(f"{mode:<16} {wall:8.2f} {c:8.2f} {int(evals)/wall:12.2f} {int(evals)*float(ev)/c:14.1f} {best:.6f}")
PY
}
common=(evolve robots/$ROBOT.xml --population "$NP" --generations "$GEN" --eval-time "$EVAL" --seed 1 --no-video)
measure threads-1 $BIN "${common[@]}" --out "$OUT/threads-1" --workers 1
measure threads-2 $BIN "${common[@]}" --out "$OUT/threads-2" --workers 2
if command -v mpirun >/dev/null; then
  MPI=(mpirun --allow-run-as-root --oversubscribe --bind-to none)
  measure mpi-1-worker "${MPI[@]}" -n 2 $BIN "${common[@]}" --out "$OUT/mpi-1-worker" --mpi
  measure mpi-2-workers "${MPI[@]}" -n 3 $BIN "${common[@]}" --out "$OUT/mpi-2-workers" --mpi
fi
echo "(the same best speed in every row: the result does not depend on workers or ranks)"
