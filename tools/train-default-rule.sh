#!/usr/bin/env bash
# Trains a rule for the default gait (the rule every module runs where no gait table matches) and,
# with INSTALL=1, installs its best as gaits/default-rule.txt, the run's run.json and log.csv beside
# it (gaits/default-rule/) so that the training set and budget are recorded with it. docs/gaits.md
# "A learned rule" shows what the last training gave (it did not beat the travelling wave, so the
# default gait is still the wave).
# Usage: [GENERATIONS=K] [INSTALL=1] tools/train-default-rule.sh [RUN_DIR]   (resumable: run it again
#        after an interruption; INSTALL_ONLY=1 installs a run's best rule as it stands, e.g. one stopped early)
# Then rebuild (the rule is compiled in) and regenerate what the default gait publishes:
# README's and docs' console examples (their tests say which) and bench/rule-generalisation.sh's table.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${HORMODULAR_BINARY:-build/hormodular}
RUN=${1:-runs/default-rule}
OPTIONS=(--random-bodies 20:5:20:1 --random-test-bodies 8:5:20:2 --hidden 0 --population 16 --generations "${GENERATIONS:-150}"
  --eval-time 20 --sigma 0.03 --aggregate median --seed 1)
GENERATIONS=${GENERATIONS:-150}  # the first K generations do not depend on how many follow
if [[ -n "${INSTALL_ONLY:-}" ]]; then
  [[ -f "$RUN/best.rule" ]] || { echo "error: $RUN holds no best.rule" >&2; exit 1; }
elif [[ -f "$RUN/run.json" ]]; then
  "$BIN" evolve-rule --resume "$RUN" --generations "$GENERATIONS"
else
  "$BIN" evolve-rule --out "$RUN" "${OPTIONS[@]}"
fi
[[ -n "${INSTALL:-}${INSTALL_ONLY:-}" ]] || { echo "trained: $RUN/best.rule (INSTALL=1 installs it)"; exit 0; }
mkdir -p gaits/default-rule
cp "$RUN/run.json" "$RUN/log.csv" gaits/default-rule/
{
  echo "# The default gait: the rule every module runs where no gait table matches (docs/gaits.md)."
  echo "# Made by tools/train-default-rule.sh; its run's run.json and log.csv are in gaits/default-rule/."
  cat "$RUN/best.rule"
} > gaits/default-rule.txt
echo "installed gaits/default-rule.txt from $RUN/best.rule: rebuild, then regenerate the published examples"
