#!/usr/bin/env bash
# Gaits that stay in step: the sinusoid against the cpg gait model on clocks as real boards have
# them. Every run starts the modules at random phases (--random-phase) with 10 % of the hormones
# lost, each module's clock off by up to D ppm; seed 1. Prints, per robot and model:
#  1. the speed in each 30 s window of a 300 s run at D = 0, 1000, 5000, 10000 ppm;
#  2. the whole run's speed at D = 10000 with loss 0.1, loss 0.3 and latency 50 ms, against lock step,
#     and the cpg's phase locking (locked_at_s, max_error_deg);
# and writes the tripod's windows as docs/cpg-drift.png (gnuplot) when given --plot.
# Usage: bench/cpg-drift.sh [seconds, default 300] [--plot] [--part 1|2]
set -euo pipefail
cd "$(dirname "$0")/.."
T=${1:-300}
PLOT=${2:-}
PART=${4:-all}
BIN=${HORMODULAR_BINARY:-build/hormodular}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
robots="multidof-7-tripod multidof-9-quad multidof-11-2 walker-6"

windows() {  # trajectory.csv -> speeds (cm/s) of the 30 s windows
  python3 - "$1" <<'PY'
import csv, math, sys
rows = [(float(r['time_s']), float(r['x_m']), float(r['y_m'])) for r in csv.DictReader(open(sys.argv[1]))]
at = {round(t, 6): (x, y) for t, x, y in rows}
out, t = [], 0.0
while round(t + 30, 6) in at:
    (x0, y0), (x1, y1) = at[round(t, 6)], at[round(t + 30, 6)]
    out.append('%.2f' % (100 * math.hypot(x1 - x0, y1 - y0) / 30))
    t += 30
print(' '.join(out))
PY
}

if [ "$PART" != 2 ]; then
echo "1. speed (cm/s) in each 30 s window of a ${T} s run; --random-phase --loss 0.1 --drift-ppm D"
printf '%-18s %-9s %6s  %s\n' robot model ppm "windows 0-30, 30-60, ..."
for r in $robots; do
  for m in sinusoid cpg; do
    for d in 0 1000 5000 10000; do
      $BIN simulate robots/$r.xml --gaits gaits/tree --gait-model $m --random-phase --loss 0.1 --drift-ppm $d \
        --time "$T" --trajectory "$work/$r-$m-$d.csv" --sample-period 1 > /dev/null
      printf '%-18s %-9s %6s  %s\n' "$r" "$m" "$d" "$(windows "$work/$r-$m-$d.csv")"
    done
  done
done
fi

if [ "$PART" != 1 ]; then
echo
echo "2. whole-run speed (cm/s) at 10000 ppm, --random-phase, against lock step; cpg phase locking"
printf '%-18s %-9s %9s %9s %6s %9s %6s %9s %6s  %s\n' robot model lockstep loss0.1 kept loss0.3 kept lat50ms kept \
  "locked_at_s/max_error_deg (loss 0.1)"
for r in $robots; do
  for m in sinusoid cpg; do
    speed() { $BIN simulate robots/$r.xml --gaits gaits/tree --gait-model $m --time "$T" --json "$@" |
      python3 -c "import json,sys; j=json.load(sys.stdin); p=j.get('phase_locking'); print('%.2f' % j['speed_cm_s'], '-' if not p else '%s/%.1f' % ('-' if p['locked_at_s'] is None else '%.1f' % p['locked_at_s'], p['max_error_deg']))"; }
    read -r lock _ <<<"$(speed)"
    read -r l1 locking <<<"$(speed --random-phase --drift-ppm 10000 --loss 0.1)"
    read -r l3 _ <<<"$(speed --random-phase --drift-ppm 10000 --loss 0.3)"
    read -r lat _ <<<"$(speed --random-phase --drift-ppm 10000 --latency-ms 50)"
    kept() { python3 -c "print('%.0f%%' % (100 * $1 / $lock if $lock else 0))"; }
    printf '%-18s %-9s %9s %9s %6s %9s %6s %9s %6s  %s\n' "$r" "$m" "$lock" "$l1" "$(kept "$l1")" "$l3" "$(kept "$l3")" \
      "$lat" "$(kept "$lat")" "$locking"
  done
done
fi

if [ "$PLOT" = "--plot" ] && [ "$PART" != 2 ]; then
  for m in sinusoid cpg; do
    for d in 0 1000 5000 10000; do
      windows "$work/multidof-7-tripod-$m-$d.csv" | tr ' ' '\n' | awk -v m=$m -v d=$d '{print 30*NR-15, $1}' \
        > "$work/plot-$m-$d.dat"
    done
  done
  gnuplot <<GP
set terminal pngcairo size 900,500
set output 'docs/cpg-drift.png'
set title 'MultiDof-7-tripod, random phases, 10 % hormones lost: speed in 30 s windows'
set xlabel 'time (s)'
set ylabel 'speed (cm/s)'
set key outside right
set yrange [0:*]
plot for [d in "0 1000 5000 10000"] '$work/plot-sinusoid-'.d.'.dat' with linespoints dt 2 title 'sinusoid '.d.' ppm', \
     for [d in "0 1000 5000 10000"] '$work/plot-cpg-'.d.'.dat' with linespoints lw 2 title 'cpg '.d.' ppm'
GP
  echo "wrote docs/cpg-drift.png"
fi
