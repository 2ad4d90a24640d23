#!/usr/bin/env bash
# Measures the shipped evolved gaits: 30 s with the hormone controller (the tables in gaits/evolved)
# and open loop (the genotypes), default physics, rounded as the README's table shows them. The
# exact figures the tests pin are written by tools/pin-evolved-speeds.sh.
# Usage: bench/evolved-speeds.sh [gait folder]   (default gaits/evolved)
set -euo pipefail
cd "$(dirname "$0")/.."
DEST=${1:-gaits/evolved}
python3 - "${HORMODULAR_BINARY:-build/hormodular}" "$DEST" <<'PY'
import json, subprocess, sys
binary, dest = sys.argv[1:]
def speed(*args):
    out = subprocess.run([binary, "simulate", *args, "--time", "30", "--json"], check=True, capture_output=True, text=True).stdout
    return round(json.loads(out[out.index("{"):])["speed_cm_s"], 3)
speeds = {}
for robot in ["multidof-7-tripod", "multidof-9-quad", "multidof-11-2"]:
    xml = f"robots/{robot}.xml"
    speeds[robot] = {"hormones_cm_s": speed(xml, "--gaits", dest),
                     "open_loop_cm_s": speed(xml, "--open-loop", "--params", f"{dest}/{robot}.genotype"),
                     "time_s": 30}
    s = speeds[robot]
    print(f"{robot:<20} hormones {s['hormones_cm_s']:7.3f} cm/s  open loop {s['open_loop_cm_s']:7.3f} cm/s  "
          f"({100 * s['hormones_cm_s'] / s['open_loop_cm_s']:.1f} %)")
PY
