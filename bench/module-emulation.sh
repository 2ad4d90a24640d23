#!/usr/bin/env bash
# One emulated MCU per module (docs/hardware.md "A module of its own"):
#  1. the module firmware's flash and RAM with the shipped tree gaits (module-firmware);
#  2. keys: discover --emulate-modules on the shipped robots and random trees of 12 and 30 modules;
#  3. speed: the tripod's shipped gait, C++ module program against --emulate-modules (30 s), and
#     cpg with --drift-ppm 5000 against the lock-step cpg run (120 s);
#  4. cost: the busiest control and communication step in MCU cycles, and the real-time factor of
#     simulate --emulate-modules (physics and every MCU, wall clock) for 7, 11 and 30 modules;
#  5. the module rule: flash, RAM and one evaluation's cycles (the MCU's Timer1) with rules of 0, 4, 8
#     and 16 hidden units, as a share of a 20 ms servo frame (320 000 cycles at 16 MHz).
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

# A rule file of `hidden` hidden units, random weights (the firmware's cost, not a gait).
write_rule() {
  $py -c "
import random, sys
names = ('root leaf children subtree_height rest_height from_front from_right from_back from_left by_front '
         'by_right by_back by_left rotation_cos rotation_sin up_x up_y up_z').split()
hidden = int(sys.argv[2])
rng = random.Random(8)
w = lambda n: ' '.join(repr(rng.uniform(-1, 1)) for _ in range(n))
lines = ['hormodular-rule 1', 'inputs ' + ' '.join(names), f'hidden {hidden}', f'frequency {rng.uniform(-1, 1)!r}']
lines += [f'unit {u + 1} {w(len(names) + 1)}' for u in range(hidden)]
lines += [f'{o} {w(hidden + len(names) + 1)}' for o in ('amplitude', 'offset', 'lag', 'coupling')]
open(sys.argv[1], 'w').write('\n'.join(lines) + '\n')" "$1" "$2"
}

echo "== the module rule: --gait-model rule:FILE on the emulated MCUs of a 12-module tree (evaluated once per change of place)"
for hidden in 0 4 8 16; do
  write_rule "$work/rule-$hidden.txt" "$hidden"
  "$bin" simulate "$work/tree-12.xml" --gait-model "rule:$work/rule-$hidden.txt" --time 3 --json --emulate-modules | $py -c "
import json, sys
e = json.load(sys.stdin)['emulated']; rule = e['cycles_per_rule_evaluation']
print(f\"  {e['rule_hidden_units']:2d} hidden units  flash {e['flash_bytes']} bytes, RAM {e['ram_bytes']}  one evaluation {rule} cycles: {100 * rule / 320000:.1f} % of a 20 ms frame ({e['rule_evaluations']} evaluations in 3 s; busiest communication step {e['cycles_per_communication_step']})\")"
done
