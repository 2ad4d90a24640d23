#!/usr/bin/env bash
# The tripod's Pareto front of speed against cost of transport (evolve --objectives, NSGA-II) against
# a single-objective run for speed (DE) at the same budget, the thesis' (population 40, 16
# generations, 30 s evaluations), per seed: the front's fastest member as a share of the speed run's
# best, and the cheapest member walking at 5 cm/s or more as a share of that best's cost of transport.
# Usage: bench/pareto-front.sh [WORK]   (env SEEDS="1 2 3", MODEL=sinusoid, POPULATION=40,
# GENERATIONS=16, EVAL=30, ROBOT=robots/multidof-7-tripod.xml, JOBS=2 workers)
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${HORMODULAR_BINARY:-build/hormodular}
SEEDS=${SEEDS:-1 2 3}
MODEL=${MODEL:-sinusoid}
POPULATION=${POPULATION:-40}
GENERATIONS=${GENERATIONS:-16}
EVAL=${EVAL:-30}
ROBOT=${ROBOT:-robots/multidof-7-tripod.xml}
JOBS=${JOBS:-2}
WORK=${1:-$(mktemp -d)}
mkdir -p "$WORK"
budget="--population $POPULATION --generations $GENERATIONS --eval-time $EVAL --gait-model $MODEL --workers $JOBS --no-video"
echo "robot $ROBOT, gait model $MODEL, population $POPULATION, $GENERATIONS generations, ${EVAL} s evaluations"
printf '%-5s %12s %10s %14s %10s %9s %13s %11s %9s\n' seed speed_best speed_cot front_fastest share \
  members cheap_5cm_s cheap_cot cot_share
for seed in $SEEDS; do
  front="$WORK/front-$seed" speed="$WORK/speed-$seed"
  [ -f "$front/summary.json" ] || $BIN evolve "$ROBOT" --out "$front" --objectives speed,cost-of-transport \
    --seed "$seed" $budget > "$WORK/front-$seed.log" 2>&1
  [ -f "$speed/summary.json" ] || $BIN evolve "$ROBOT" --out "$speed" --seed "$seed" $budget \
    > "$WORK/speed-$seed.log" 2>&1
  # The speed run's best walked as it was evaluated (open loop for the sinusoid, the hormone
  # controller for cpg), for its cost of transport.
  if [ "$MODEL" = sinusoid ]; then
    walk=(--open-loop --params "$speed/best.genotype")
  else
    walk=(--gaits "$speed" --gait-model "$MODEL")
  fi
  $BIN simulate "$ROBOT" "${walk[@]}" --time "$EVAL" --json > "$WORK/speed-$seed.json"
  python3 - "$front/front.csv" "$WORK/speed-$seed.json" "$seed" <<'EOF'
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1])))
best = json.load(open(sys.argv[2]))
speed, cot = best["speed_cm_s"], best["cost_of_transport"]
fastest = max(float(r["speed"]) for r in rows)
walking = [r for r in rows if float(r["speed"]) >= 5]
cheap = min(walking, key=lambda r: float(r["cost-of-transport"])) if walking else None
print("%-5s %12.2f %10.2f %14.2f %10.2f %9d %13s %11s %9s" % (
    sys.argv[3], speed, cot, fastest, fastest / speed, len(rows),
    "%.2f" % float(cheap["speed"]) if cheap else "-",
    "%.2f" % float(cheap["cost-of-transport"]) if cheap else "-",
    "%.2f" % (float(cheap["cost-of-transport"]) / cot) if cheap else "-"))
EOF
done
echo "goals: share >= 0.90 (the front's fastest against the speed run's best); cot_share <= 0.50 at >= 5 cm/s"
echo "runs in $WORK (front-SEED/front.csv, front.png; speed-SEED)"
