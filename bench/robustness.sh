#!/usr/bin/env bash
# Do the shipped evolved gaits survive small changes of the physics? Speed with the hormone
# controller (30 s, gaits/evolved) at the default settings, at half the timestep, with friction
# ±20 % and with a weaker servo (0.35 N·m); a variant passes when it keeps at least 85 % of the
# default speed. Exits non-zero when one fails.
# Usage: bench/robustness.sh [--physics NAME] [seconds]
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${HORMODULAR_BINARY:-build/hormodular}  # the binary to measure
PHYSICS=default
if [ "${1:-}" = --physics ]; then PHYSICS=$2; shift 2; fi
T=${1:-30}
python3 - "$BIN" "$PHYSICS" "$T" <<'PY'
import json, subprocess, sys
binary, physics, seconds = sys.argv[1:]
def speed(robot, *flags):
    out = subprocess.run([binary, "simulate", f"robots/{robot}.xml", "--gaits", "gaits/evolved", "--physics", physics,
                          "--time", seconds, "--json", *flags], check=True, capture_output=True, text=True).stdout
    return json.loads(out[out.index("{"):])
robots = ["multidof-7-tripod", "multidof-9-quad", "multidof-11-2"]
base = {r: speed(r) for r in robots}
dt = base[robots[0]]["dt_s"]
variants = [("default", []), (f"dt {dt / 2 * 1000:g} ms", ["--dt", str(dt / 2)]), ("friction 0.8", ["--friction", "0.8"]),
            ("friction 1.2", ["--friction", "1.2"]), ("torque 0.35 N·m", ["--torque-limit", "0.35"])]
print(f"robustness, --physics {physics}, hormone controller, {seconds} s, cm/s (share of the default speed)")
print(f"{'variant':<18}" + "".join(f"{r:>26}" for r in robots))
failed = False
for name, flags in variants:
    row = f"{name:<18}"
    for r in robots:
        v = base[r]["speed_cm_s"] if not flags else speed(r, *flags)["speed_cm_s"]
        share = v / base[r]["speed_cm_s"]
        ok = share >= 0.85
        failed |= not ok
        row += f"{v:>14.2f} ({100 * share:5.1f} %){'' if ok else ' FAIL'}"
    print(row)
print("FAIL" if failed else "PASS: every variant keeps at least 85 % of the default speed")
sys.exit(1 if failed else 0)
PY
