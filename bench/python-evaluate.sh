#!/usr/bin/env bash
# Throughput of hormodular.evaluate() from Python against the evaluations of `hormodular evolve`
# (pagmo's batch evaluator over the gait problem, build/bench/bench_evaluate) on the very same
# random batch, robot, evaluation time and workers (target: within 5 %); also checks that both
# give the same speeds.
# usage: bench/python-evaluate.sh [ROBOT] [BATCH] [EVAL_TIME] [WORKERS]
set -euo pipefail
cd "$(dirname "$0")/.."
robot=${1:-robots/multidof-7-tripod.xml} batch=${2:-60} eval_time=${3:-5} workers=${4:-2}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
evolve_rate=$(build/bench/bench_evaluate "$robot" "$batch" "$eval_time" "$workers" "$work/batch.txt")
python_rate=$(PYTHONPATH=build/python /usr/bin/python3 - "$robot" "$work/batch.txt" "$eval_time" "$workers" <<'PY'
import sys, time
import numpy as np
import hormodular
robot, table, eval_time, workers = sys.argv[1], sys.argv[2], float(sys.argv[3]), int(sys.argv[4])
rows = np.loadtxt(table, ndmin=2)
genotypes, expected = rows[:, :-1], rows[:, -1]
start = time.perf_counter()
speeds = hormodular.evaluate(robot, genotypes, eval_time=eval_time, workers=workers)
rate = len(genotypes) / (time.perf_counter() - start)
if not np.array_equal(speeds, expected):
    sys.exit(f"hormodular.evaluate gave other speeds than evolve's evaluator: {speeds} vs {expected}")
print(f"{rate:.2f}")
PY
)
echo "robot $robot, $batch evaluations of $eval_time s, $workers workers (the same gaits, the same speeds)"
echo "  evolve's evaluator     $evolve_rate evaluations/s"
echo "  hormodular.evaluate    $python_rate evaluations/s"
awk -v e="$evolve_rate" -v p="$python_rate" 'BEGIN {printf "  Python / evolve        %.3f\n", p / e}'
