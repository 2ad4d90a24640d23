#!/usr/bin/env bash
# Gaits evolved for the clocks they will run on: the thesis' budget (DE, population 40, 16
# generations, 30 s evaluations) with every candidate run by the hormone controller on clocks off
# by up to 5000 ppm from random phases (--drift-ppm 5000 --random-phase), once as the sinusoid and
# once as the cpg, on the three thesis robots (tree protocol, seed 1); then each best gait run for
# 300 s on the same kind of clocks (another seed: other clocks). Usage: bench/cpg-evolution.sh
# [generations, default 16] [population, default 40]
set -euo pipefail
cd "$(dirname "$0")/.."
G=${1:-16}
NP=${2:-40}
BIN=${HORMODULAR_BINARY:-build/hormodular}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
printf '%-18s %-9s %12s %14s %14s\n' robot model evolved_cm_s "300s_5000ppm" "300s_lockstep"
for r in multidof-7-tripod multidof-9-quad multidof-11-2; do
  for m in sinusoid cpg; do
    $BIN evolve robots/$r.xml --out "$work/$r-$m" --gait-model $m --drift-ppm 5000 --random-phase --seed 1 \
      --population "$NP" --generations "$G" --eval-time 30 --no-video --workers 2 > /dev/null 2>&1
    best=$(python3 -c "import json; print('%.2f' % json.load(open('$work/$r-$m/summary.json'))['best_speed_cm_s'])")
    long=$($BIN simulate robots/$r.xml --gaits "$work/$r-$m" --drift-ppm 5000 --random-phase --seed 7 --time 300 \
      --json | python3 -c "import json,sys; print('%.2f' % json.load(sys.stdin)['speed_cm_s'])")
    ideal=$($BIN simulate robots/$r.xml --gaits "$work/$r-$m" --time 300 --json |
      python3 -c "import json,sys; print('%.2f' % json.load(sys.stdin)['speed_cm_s'])")
    printf '%-18s %-9s %12s %14s %14s\n' "$r" "$m" "$best" "$long" "$ideal"
  done
done
