#!/usr/bin/env bash
# Terrains (docs/terrain.md): what a simulated second costs on each ground, and the table of the
# three thesis robots × {flat, slope 5° and 10° up, rough 1 cm, rough 2 cm, steps 1.5 cm} ×
# {shipped sinusoid, cpg, cpg-feedback}, each evolved on flat ground and on a terrain set (flat,
# slope 5° rising along +x and along −x — so that walking downhill pays no more than uphill — two
# rough 2 cm grounds of seeds 1 and 2, steps 1.5 cm). The table's rough grounds use seed 7, which
# no run saw; its slopes rise along the direction each gait walks on the flat (up, whichever way
# the gait goes). Speeds in cm/s over 30 s (climb in m on slopes and steps). One seed per run: a
# sample, not a study.
# usage: bench/terrain.sh [OUT_DIR] (POP, GENS, EVAL, SEED, WORKERS from the environment)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-build/bench-terrain}
pop=${POP:-16} gens=${GENS:-8} eval_time=${EVAL:-20} seed=${SEED:-1} workers=${WORKERS:-2}
bin=build/hormodular
mkdir -p "$out"

cpu_of() { "$bin" simulate "$@" --json | /usr/bin/python3 -c 'import json,sys; print(json.load(sys.stdin)["cpu_time_s"])'; }
echo "## What a simulated second costs (tripod, its shipped gait, 120 s, CPU time of the run)"
flat=$(cpu_of robots/multidof-7-tripod.xml --time 120)
for t in flat rough:0.01:0.25:7 rough:0.02:0.25:7 slope:10 steps:0.015:0.1; do
  cpu=$(cpu_of robots/multidof-7-tripod.xml --time 120 --terrain "$t")
  /usr/bin/python3 -c "import sys; c=float(sys.argv[2]); f=float(sys.argv[3]); print(f'  {sys.argv[1]:22s} {c/120*1000:6.2f} ms per simulated s  ({c/f:4.2f} x flat)')" "$t" "$cpu" "$flat"
done

set_flags=(--terrain flat --terrain slope:5 --terrain slope:5:180 --terrain rough:0.02:0.25:1
  --terrain steps:0.015:0.1 --terrain-seeds 2)
tests=(flat slope:5 slope:10 rough:0.01:0.25:7 rough:0.02:0.25:7 steps:0.015:0.1)
# The azimuth (degrees) a gait walks towards on the flat, from its trajectory.
heading() {
  "$bin" simulate "$@" --time 30 --trajectory "$out/heading.csv" >/dev/null
  /usr/bin/python3 -c 'import csv,math,sys
rows = list(csv.reader(open(sys.argv[1])))
x0, y0, x1, y1 = float(rows[1][1]), float(rows[1][2]), float(rows[-1][1]), float(rows[-1][2])
print(f"{math.degrees(math.atan2(y1 - y0, x1 - x0)):.1f}")' "$out/heading.csv"
}
start=$(date +%s)
for robot in multidof-7-tripod multidof-9-quad multidof-11-2; do
  for model in sinusoid cpg cpg-feedback; do
    for trained in flat set; do
      [ "$model" = sinusoid ] && [ "$trained" = flat ] && continue  # the shipped gait
      dir="$out/$robot-$model-$trained"
      [ -f "$dir/summary.json" ] && continue
      extra=()
      [ "$trained" = set ] && extra=("${set_flags[@]}")
      "$bin" evolve "robots/$robot.xml" --out "$dir" --force --population "$pop" --generations "$gens" \
        --eval-time "$eval_time" --seed "$seed" --workers "$workers" --gait-model "$model" --no-video \
        "${extra[@]}" >/dev/null 2>"$dir.log" || { cat "$dir.log" >&2; exit 1; }
    done
  done
done
wall=$(($(date +%s) - start))

echo
echo "## Speeds, cm/s over 30 s (climb, m); $pop × $gens generations of $eval_time s evaluations, seed $seed, evolved in ${wall} s"
printf '| robot | gait | evolved on |'
for t in "${tests[@]}"; do if [[ $t == slope:* ]]; then printf ' %s up |' "$t"; else printf ' %s |' "$t"; fi; done
printf ' kept on rough 2 cm |\n|---|---|---|'
for t in "${tests[@]}"; do printf -- '---|'; done
printf -- '---|\n'
for robot in multidof-7-tripod multidof-9-quad multidof-11-2; do
  for model in sinusoid cpg cpg-feedback; do
    for trained in flat set; do
      if [ "$model" = sinusoid ] && [ "$trained" = flat ]; then
        gaits=() label="shipped sinusoid" where="flat (gaits/)"
      else
        gaits=(--gaits "$out/$robot-$model-$trained") label=$model where=$trained
      fi
      printf '| %s | %s | %s |' "$robot" "$label" "$where"
      azimuth=$(heading "robots/$robot.xml" "${gaits[@]}")
      row=()
      for t in "${tests[@]}"; do
        ground=$t
        [[ $t == slope:* ]] && ground="$t:$azimuth"
        row+=("$("$bin" simulate "robots/$robot.xml" "${gaits[@]}" --time 30 --terrain "$ground" --json |
          /usr/bin/python3 -c 'import json,sys; j=json.load(sys.stdin); print(j["speed_cm_s"], j["climb_m"])')")
      done
      /usr/bin/python3 - "${tests[@]}" -- "${row[@]}" <<'PY'
import sys
args = sys.argv[1:]
split = args.index("--")
tests, cells = args[:split], args[split + 1:]
speeds = []
for t, cell in zip(tests, cells):
    speed, climb = (float(v) for v in cell.split())
    speeds.append(speed)
    shown = f"{speed:.2f}"
    if t.startswith(("slope", "steps")):
        shown += f" ({climb:+.2f})"
    print(f" {shown} |", end="")
flat, rough2 = speeds[0], speeds[4]
print(f" {100 * rough2 / flat:.0f} % |" if flat > 0 else " – |")
PY
    done
  done
done
