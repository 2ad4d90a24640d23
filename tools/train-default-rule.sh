#!/usr/bin/env bash
# Trains the rule every module runs where no gait table matches (the default gait) and installs it
# as gaits/default-rule.txt, its run's run.json and log.csv beside it (gaits/default-rule/) so that the
# training set and budget are recorded with it. docs/gaits.md "A learned rule" shows the result.
# Usage: tools/train-default-rule.sh [RUN_DIR]   (resumable: run it again after an interruption)
# Then rebuild (the rule is compiled in) and regenerate what the default gait publishes:
# README's and docs' console examples (their tests say which) and bench/rule-generalisation.sh's table.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${HORMODULAR_BINARY:-build/hormodular}
RUN=${1:-runs/default-rule}
OPTIONS=(--random-bodies 20:5:20:1 --random-test-bodies 8:5:20:2 --hidden 0 --population 16 --generations "${GENERATIONS:-150}"
  --eval-time 20 --sigma 0.03 --aggregate median --seed 1)
GENERATIONS=${GENERATIONS:-150}  # the first K generations do not depend on how many follow
if [[ -f "$RUN/run.json" ]]; then
  "$BIN" evolve-rule --resume "$RUN" --generations "$GENERATIONS"
else
  "$BIN" evolve-rule --out "$RUN" "${OPTIONS[@]}"
fi
mkdir -p gaits/default-rule
cp "$RUN/run.json" "$RUN/log.csv" gaits/default-rule/
{
  echo "# The default gait: the rule every module runs where no gait table matches (docs/gaits.md)."
  echo "# Made by tools/train-default-rule.sh; its run's run.json and log.csv are in gaits/default-rule/."
  cat "$RUN/best.rule"
} > gaits/default-rule.txt
echo "installed gaits/default-rule.txt from $RUN/best.rule: rebuild, then regenerate the published examples"
