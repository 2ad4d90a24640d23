#!/usr/bin/env bash
# Regenerates gaits/tree/ (the tree protocol's gait folder) from what made it:
#  - the thesis robots: their evolved genotypes in gaits/evolved/, keyed for the tree protocol (the
#    tree protocol gives every module its own key, so evolving per key is evolving per module: the
#    same run as gaits/evolved's, keyed differently);
#  - Walker-6 (robots/walker-6.xml, none of the thesis robots): evolved here with a fixed seed.
# Run it whenever the physics or the keys change. Usage: tools/regenerate-tree-gaits.sh
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=build/hormodular
OUT=gaits/tree
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for robot in multidof-7-tripod multidof-9-quad multidof-11-2; do
  $BIN genotype-to-table gaits/evolved/$robot.genotype robots/$robot.xml -o "$work/tree" --protocol tree
  cp gaits/evolved/$robot.genotype "$work/tree/"
done
$BIN evolve robots/walker-6.xml --out "$work/walker-run" --protocol tree --population 24 --generations 12 \
  --eval-time 20 --seed 3 --workers 2 --no-video
$BIN genotype-to-table "$work/walker-run/best.genotype" robots/walker-6.xml -o "$work/tree" --protocol tree
cp "$work/walker-run/best.genotype" "$work/tree/walker-6.genotype"
cp "$work/walker-run/log.csv" "$work/tree/walker-6-log.csv"
cp "$work/walker-run/summary.json" "$work/tree/walker-6-summary.json"
mkdir -p "$OUT"
cp "$work/tree/"* "$OUT/"
echo "regenerated $OUT"
