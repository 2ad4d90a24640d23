#!/usr/bin/env bash
# The walking speed kept after each kind of scenario event: MultiDof-7-tripod on its tree gait
# (gaits/tree, plus gaits/reconfiguration for the shape without the tail limb), one event at 10 s,
# 30 s in all. Per event: steps to notice and to re-discover, the configuration the centre's part
# found (a part with no table runs the default gait), speed before and after. Usage: bench/scenario-speeds.sh [seconds, default 30]
set -euo pipefail
cd "$(dirname "$0")/.."
T=${1:-30}
BIN=${HORMODULAR_BINARY:-build/hormodular}  # the binary to measure
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
printf '%-28s %8s %13s %-28s %12s %12s\n' event noticed rediscovered configuration before_cm_s after_cm_s
while read -r line; do
  echo "$line" > "$work/s.txt"
  $BIN simulate robots/multidof-7-tripod.xml --gaits gaits/tree --gaits gaits/reconfiguration \
    --scenario "$work/s.txt" --time "$T" --json 2>/dev/null | python3 -c "
import json, sys
e = json.load(sys.stdin)['events'][0]
d = lambda s: '-' if s is None else '+%d' % (s - e['step'])
name = e['configuration_name'] or ('no table: default gait' if not e['configuration_has_gait'] else e['configuration'])
print('%-28s %8s %13s %-28s %12.2f %12.2f' % (e['event'], d(e['noticed_step']), d(e['rediscovered_step']), name,
                                             e['speed_before_cm_s'], e['speed_after_cm_s']))"
done <<'EVENTS'
10 detach 0 back
10 detach 0 right
10 fail 4 limp
10 fail 4 freeze
10 fail 0 limp
10 loss 0 right 0.5
10 loss 0 right 0.95
10 clock 2 10000
EVENTS
