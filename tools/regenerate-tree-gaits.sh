#!/usr/bin/env bash
# Regenerates gaits/tree/ (the tree protocol's gait folder) from what made it:
#  - the thesis robots: their evolved genotypes in gaits/evolved/, keyed for the tree protocol (the
#    tree protocol gives every module its own key, so evolving per key is evolving per module: the
#    same run as gaits/evolved's, keyed differently);
#  - Walker-6 (robots/walker-6.xml, none of the thesis robots) and Kusanagi-2 (the seed's two-module
#    snake, which the thesis protocol does not recognise): evolved here with fixed seeds.
# Run it whenever the physics or the keys change. Usage: tools/regenerate-tree-gaits.sh
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${HORMODULAR_BINARY:-build/hormodular}
OUT=gaits/tree
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for robot in multidof-7-tripod multidof-9-quad multidof-11-2; do
  $BIN genotype-to-table gaits/evolved/$robot.genotype robots/$robot.xml -o "$work/tree" --protocol tree
  cp gaits/evolved/$robot.genotype "$work/tree/"
done
for robot in walker-6 kusanagi-2; do
  $BIN evolve robots/$robot.xml --out "$work/$robot-run" --protocol tree --population 24 --generations 12 \
    --eval-time 20 --seed 3 --workers 2 --no-video
  $BIN genotype-to-table "$work/$robot-run/best.genotype" robots/$robot.xml -o "$work/tree" --protocol tree
  cp "$work/$robot-run/best.genotype" "$work/tree/$robot.genotype"
  cp "$work/$robot-run/log.csv" "$work/tree/$robot-log.csv"
  cp "$work/$robot-run/summary.json" "$work/tree/$robot-summary.json"
done
mkdir -p "$OUT"
cp "$work/tree/"* "$OUT/"
echo "regenerated $OUT"
