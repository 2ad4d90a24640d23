#!/usr/bin/env bash
# One emulated MCU per module (docs/hardware.md "A module of its own"):
#  1. the module firmware's flash and RAM with the shipped tree gaits (module-firmware);
#  2. keys: discover --emulate-modules on the shipped robots and random trees of 12 and 30 modules;
#  3. speed: the tripod's shipped gait, C++ module program against --emulate-modules (30 s), and
#     cpg with --drift-ppm 5000 against the lock-step cpg run (120 s);
#  4. cost: the busiest control and communication step in MCU cycles, and the real-time factor of
#     simulate --emulate-modules (physics and every MCU, wall clock) for 7, 11 and 30 modules.
# usage: bench/module-emulation.sh [SECONDS]   (the real-time runs' simulated time, default 20)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-20}
bin=${HORMODULAR_BINARY:-$PWD/build/hormodular}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
py=/usr/bin/python3
field() { $py -c "import json,sys; d=json.load(sys.stdin); print(eval(sys.argv[1]))" "$1"; }

echo "== module firmware for the ATmega2560 with gaits/tree"
"$bin" module-firmware --gaits gaits/tree -o "$work/module.hex" | sed -n 2,3p

echo "== keys: discover --emulate-modules (the module firmware on simavr) against the C++ tree protocol"
"$bin" generate-robot --tree 12 --seed 5 -o "$work/tree-12.xml" > /dev/null
"$bin" generate-robot --tree 30 --seed 5 -o "$work/tree-30.xml" > /dev/null
for robot in robots/*.xml "$work/tree-12.xml" "$work/tree-30.xml"; do
  json=$("$bin" discover "$robot" --emulate-modules --json 2>/dev/null)
  printf '  %-34s %2s modules  keys as C++: %s\n' "$(basename "$robot")" \
    "$(echo "$json" | field 'len(d["modules"])')" "$(echo "$json" | field 'd["emulated"]["keys_as_cpp"]')"
done

echo "== speed: the tripod's shipped gait"
tripod="robots/multidof-7-tripod.xml --gaits gaits/tree"
cpp=$("$bin" simulate $tripod --time 30 --json | field 'd["speed_cm_s"]')
emu=$("$bin" simulate $tripod --time 30 --json --emulate-modules | field 'd["speed_cm_s"]')
$py -c "import sys; c, e = map(float, sys.argv[1:]); print(f'  sinusoid, 30 s:  C++ program {c:.3f} cm/s, emulated MCUs {e:.3f} cm/s ({100 * (e - c) / c:+.1f} %)')" "$cpp" "$emu"
cpp=$("$bin" simulate $tripod --time 120 --json --gait-model cpg | field 'd["speed_cm_s"]')
emu=$("$bin" simulate $tripod --time 120 --json --gait-model cpg --drift-ppm 5000 --emulate-modules | field 'd["speed_cm_s"]')
$py -c "import sys; c, e = map(float, sys.argv[1:]); print(f'  cpg, 120 s:      lock-step C++ {c:.3f} cm/s, emulated MCUs with --drift-ppm 5000 {e:.3f} cm/s ({100 * (e - c) / c:+.1f} %)')" "$cpp" "$emu"

echo "== cost: simulate --emulate-modules for $seconds s (wall clock, physics and MCUs, one thread)"
for robot in robots/multidof-7-tripod.xml robots/multidof-11-2.xml "$work/tree-30.xml"; do
  json=$("$bin" simulate "$robot" --gaits gaits/tree --time "$seconds" --json --emulate-modules)
  echo "$json" | $py -c "
import json, sys
d = json.load(sys.stdin); e = d['emulated']
print(f\"  {len(e['modules']):2d} modules  real-time factor {e['realtime_factor']:.2f}  busiest control step {e['cycles_per_control_step']} cycles (of 320000)  communication step {e['cycles_per_communication_step']} (of 1600000)\")"
done
