#!/usr/bin/env bash
# Studies (docs/studies.md): what the study runner adds to the CPU time of the runs it holds, and
# how long `study report` takes on a study of 100 runs.
#  1. A small study (the tripod, 4 seeds, population 10, 8 generations of 5 s, one worker) against
#     the same four `evolve` runs by hand (--no-video, and no gnuplot on their PATH, so that neither
#     side draws a picture); REPEAT times each, interleaved, medians of the CPU seconds.
#  2. A study of 100 real runs (the tripod, 100 seeds, population 5, 16 generations of 0.2 s), then
#     `study report` as text, as JSON, and with its plots (wall time of each).
# usage: bench/study.sh [OUT_DIR]   (REPEAT from the environment, default 3)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-build/bench-study}
repeat=${REPEAT:-3}
bin=$PWD/build/hormodular
rm -rf "$out"
mkdir -p "$out"
robot=$PWD/robots/multidof-7-tripod.xml
cat > "$out/small.json" <<JSON
{"name": "overhead", "robots": ["$robot"], "seeds": [1, 2, 3, 4],
 "evolve": {"population": 10, "generations": 8, "eval_time": 5}}
JSON
TIMEFORMAT='%U %S'
cpu() { { time "$@" > /dev/null 2>&1; } 2>&1 | /usr/bin/python3 -c 'import sys; u, s = map(float, sys.stdin.read().split()); print(u + s)'; }
byhand() {
  for s in 1 2 3 4; do
    env PATH=/nonexistent "$bin" evolve "$robot" --out "$out/byhand/$s" --seed "$s" --population 10 --generations 8 \
      --eval-time 5 --workers 1 --no-video
  done
}
study_cpu=() byhand_cpu=()
for r in $(seq "$repeat"); do
  rm -rf "$out/study" "$out/byhand"
  study_cpu+=("$(cpu "$bin" study "$out/small.json" -o "$out/study" --workers 1)")
  mkdir -p "$out/byhand"
  byhand_cpu+=("$(cpu byhand)")
done
/usr/bin/python3 - "${study_cpu[*]}" "${byhand_cpu[*]}" <<'PY'
import statistics, sys
study = [float(x) for x in sys.argv[1].split()]
byhand = [float(x) for x in sys.argv[2].split()]
s, b = statistics.median(study), statistics.median(byhand)
print("## The study runner's overhead: tripod, 4 seeds, population 10, 8 generations of 5 s, 1 worker")
print(f"  study           CPU s: {' '.join(f'{x:.2f}' for x in study)}  median {s:.2f}")
print(f"  evolve by hand  CPU s: {' '.join(f'{x:.2f}' for x in byhand)}  median {b:.2f}")
print(f"  overhead {100 * (s / b - 1):+.1f} %")
PY
cmp <(sed 's/,[^,]*$//' "$out/study/runs/multidof-7-tripod/sinusoid/flat/3/log.csv") \
    <(sed 's/,[^,]*$//' "$out/byhand/3/log.csv") && echo "  (seed 3: the same log.csv but for its times)"

seeds=$(/usr/bin/python3 -c 'print(", ".join(str(s) for s in range(1, 101)))')
cat > "$out/hundred.json" <<JSON
{"name": "hundred", "robots": ["$robot"], "seeds": [$seeds],
 "evolve": {"population": 5, "generations": 16, "eval_time": 0.2}}
JSON
"$bin" study "$out/hundred.json" -o "$out/hundred" > /dev/null 2>&1
echo "## study report of 100 runs (17 generations each), wall time"
TIMEFORMAT='%R'
for mode in text json plots; do
  case $mode in
    text) t=$( { time "$bin" study report "$out/hundred" > /dev/null; } 2>&1 ) ;;
    json) t=$( { time "$bin" study report "$out/hundred" --json > /dev/null; } 2>&1 ) ;;
    plots) t=$( { time "$bin" study report "$out/hundred" -o "$out/hundred-report" > /dev/null 2>&1; } 2>&1 ) ;;
  esac
  printf '  %-6s %6.3f s\n' "$mode" "$t"
done
