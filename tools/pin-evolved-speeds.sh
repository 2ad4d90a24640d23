#!/usr/bin/env bash
# Pins the speeds of the shipped evolved gaits as this build simulates them: writes
# gaits/evolved/speeds.json, which tests/hormones/evolved_gaits_test.cpp compares bit for bit.
# The simulation is deterministic, so the numbers only change when the physics, the controller or
# the gait tables do; then rerun this (after ./run build) and commit the new file:
#   tools/pin-evolved-speeds.sh [path/to/hormodular]
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${1:-build/hormodular}
TIME=30
OUT=gaits/evolved/speeds.json

# speed_cm_s of one `simulate --json` run, exactly as the program printed it.
speed() {
  local value
  value=$("$BIN" simulate "$@" --time "$TIME" --json | sed -n 's/^  "speed_cm_s": \(.*\),$/\1/p')
  if [ -z "$value" ]; then
    echo "error: $BIN simulate $* printed no speed_cm_s" >&2
    exit 1
  fi
  printf '%s' "$value"
}

tmp=$(mktemp "$OUT.XXXXXX")
trap 'rm -f "$tmp"' EXIT
robots=(multidof-7-tripod multidof-9-quad multidof-11-2)
{
  echo "{"
  for i in "${!robots[@]}"; do
    robot=${robots[$i]}
    hormones=$(speed "robots/$robot.xml" --gaits gaits/evolved)
    open_loop=$(speed "robots/$robot.xml" --open-loop --params "gaits/evolved/$robot.genotype")
    comma=$([ "$i" -lt $((${#robots[@]} - 1)) ] && echo "," || true)
    printf '  "%s": {\n    "hormones_cm_s": %s,\n    "open_loop_cm_s": %s,\n    "time_s": %s\n  }%s\n' \
      "$robot" "$hormones" "$open_loop" "$TIME" "$comma"
    printf '%-18s hormones %s cm/s, open-loop %s cm/s\n' "$robot" "$hormones" "$open_loop" >&2
  done
  echo "}"
} > "$tmp"
mv "$tmp" "$OUT"
trap - EXIT
echo "wrote $OUT" >&2
