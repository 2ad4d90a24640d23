#!/usr/bin/env bash
# A module rule on bodies it never saw (docs/gaits.md "A learned rule"): 20 random trees of 5 to 20
# modules (generate-robot --tree N --seed S, seeds 1-20; the shipped rule trained on seeds 1000-1015)
# and the shipped robots, each walking 30 s from rest with
#   rule   the rule (default gaits/default-rule.txt, the shipped default gait),
#   wave   the rule it started from (gaits/travelling-wave-rule.txt, round 3's default gait),
#   cpg    a cpg table evolved for that body alone (evolve --gait-model cpg, DE, CPG_POPULATION x
#          CPG_GENERATIONS evaluations of CPG_EVAL s; the thesis' budget is 40 x 16 of 30 s),
# then the rule for DRIFT_TIME s in lock step and with --drift-ppm 10000 --random-phase --loss 0.1.
# Resumable: results go to WORK/results.jsonl one body at a time; run it again to go on.
# Usage: bench/rule-generalisation.sh [WORK_DIR]   (env RULE, START, JOBS, CPG_*, DRIFT_TIME, ONLY=GLOB)
set -euo pipefail
cd "$(dirname "$0")/.."
export BIN=${HORMODULAR_BINARY:-build/hormodular}
export RULE=${RULE:-gaits/default-rule.txt} START=${START:-gaits/travelling-wave-rule.txt}
export CPG_POPULATION=${CPG_POPULATION:-20} CPG_GENERATIONS=${CPG_GENERATIONS:-8} CPG_EVAL=${CPG_EVAL:-10}
export DRIFT_TIME=${DRIFT_TIME:-300}
WORK=${1:-runs/bench-rule}
JOBS=${JOBS:-2}
mkdir -p "$WORK/bodies"
export WORK
for s in $(seq 1 20); do
  n=$((5 + (s - 1) * 15 / 19))
  [[ -f "$WORK/bodies/tree-$s-${n}m.xml" ]] || $BIN generate-robot --tree "$n" --seed "$s" -o "$WORK/bodies/tree-$s-${n}m.xml" > /dev/null 2>&1
done
for r in robots/*.xml; do cp -n "$r" "$WORK/bodies/"; done
touch "$WORK/results.jsonl"
one_body() {
  python3 - "$1" <<'PY'
import json, os, subprocess, sys, time
robot = sys.argv[1]
name = os.path.basename(robot)[:-4]
work, binary = os.environ["WORK"], os.environ["BIN"]
def speed(*args):
    out = subprocess.run([binary, "simulate", robot, "--json", *args], check=True, capture_output=True, text=True).stdout
    return json.loads(out)["speed_cm_s"]
started = time.time()
row = {"body": name, "modules": json.loads(subprocess.run([binary, "inspect", robot, "--json"], check=True,
                                                          capture_output=True, text=True).stdout)["modules"].__len__()}
row["rule"] = speed("--gait-model", "rule:" + os.environ["RULE"], "--time", "30")
row["wave"] = speed("--gait-model", "rule:" + os.environ["START"], "--time", "30")
cpg = os.path.join(work, "cpg", name)
if not os.path.exists(os.path.join(cpg, "run.json")):
    subprocess.run([binary, "evolve", robot, "--protocol", "tree", "--gait-model", "cpg", "--out", cpg, "--force",
                    "--population", os.environ["CPG_POPULATION"], "--generations", os.environ["CPG_GENERATIONS"],
                    "--eval-time", os.environ["CPG_EVAL"], "--no-video", "--workers", "1"],
                   check=True, capture_output=True)
row["cpg"] = speed("--gaits", cpg, "--gait-model", "cpg", "--time", "30")
t = os.environ["DRIFT_TIME"]
row["lock"] = speed("--gait-model", "rule:" + os.environ["RULE"], "--time", t)
row["drift"] = speed("--gait-model", "rule:" + os.environ["RULE"], "--time", t, "--drift-ppm", "10000",
                     "--random-phase", "--loss", "0.1", "--seed", "1")
row["seconds"] = round(time.time() - started, 1)
with open(os.path.join(work, "results.jsonl"), "a") as f:
    f.write(json.dumps(row) + "\n")
PY
}
export -f one_body
todo=()
for f in "$WORK"/bodies/${ONLY:-*}.xml; do
  name=$(basename "$f" .xml)
  grep -q "\"body\": \"$name\"" "$WORK/results.jsonl" || todo+=("$f")
done
printf '%s\n' "${todo[@]}" | xargs -r -P "$JOBS" -I{} bash -c 'one_body "$@"' _ {}
python3 - "$WORK/results.jsonl" <<'PY'
import json, statistics, sys
rows = {}
for line in open(sys.argv[1]):
    r = json.loads(line)
    rows[r["body"]] = r
def key(name):
    return (0, int(name.split("-")[1])) if name.startswith("tree-") else (1, name)
print("%-26s %7s %8s %8s %8s %9s %8s %8s %9s" % ("body", "modules", "rule", "wave", "cpg", "rule/cpg", "lock", "drift",
                                                "drift/lock"))
for name in sorted(rows, key=key):
    r = rows[name]
    ratio = r["rule"] / r["cpg"] if r["cpg"] > 0 else float("nan")
    kept = r["drift"] / r["lock"] if r["lock"] > 0 else float("nan")
    print("%-26s %7d %8.2f %8.2f %8.2f %9.2f %8.2f %8.2f %9.2f" % (name, r["modules"], r["rule"], r["wave"], r["cpg"],
                                                                    ratio, r["lock"], r["drift"], kept))
def summary(title, names):
    if not names:
        return
    get = lambda k: [rows[n][k] for n in names]
    med = statistics.median
    print("%s (%d bodies): median rule %.2f cm/s, wave %.2f, cpg %.2f; rule/cpg of medians %.2f; drift/lock of medians %.2f"
          % (title, len(names), med(get("rule")), med(get("wave")), med(get("cpg")),
             med(get("rule")) / med(get("cpg")), med(get("drift")) / med(get("lock"))))
trees = [n for n in rows if n.startswith("tree-")]
summary("unseen random trees", trees)
summary("shipped robots", [n for n in rows if not n.startswith("tree-")])
summary("all", list(rows))
PY
