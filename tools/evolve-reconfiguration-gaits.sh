#!/usr/bin/env bash
# Regenerates gaits/reconfiguration/: the tree-protocol gait of the shape MultiDof-7-tripod takes
# when it loses its tail limb (robots/multidof-7-tripod-no-tail.xml; scenarios/tripod-loses-tail.txt
# detaches it at t = 10 s). Run with --gaits gaits/tree --gaits gaits/reconfiguration, the tripod
# walks on its own gait, re-discovers after the loss and walks on this one. Evolved here with a
# fixed seed at a small population. Run it whenever the physics or the keys change.
# Usage: tools/evolve-reconfiguration-gaits.sh
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${HORMODULAR_BINARY:-build/hormodular}
OUT=gaits/reconfiguration
ROBOT=multidof-7-tripod-no-tail
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
$BIN evolve robots/$ROBOT.xml --out "$work/run" --protocol tree --population 24 --generations 12 \
  --eval-time 20 --seed 3 --workers 2 --no-video
$BIN genotype-to-table "$work/run/best.genotype" robots/$ROBOT.xml -o "$work/gaits" --protocol tree
cp "$work/run/best.genotype" "$work/gaits/$ROBOT.genotype"
cp "$work/run/log.csv" "$work/gaits/$ROBOT-log.csv"
cp "$work/run/summary.json" "$work/gaits/$ROBOT-summary.json"
mkdir -p "$OUT"
cp "$work/gaits/"* "$OUT/"
echo "regenerated $OUT"
