#!/usr/bin/env bash
# Body evolution (docs/bodies.md), the issue's benchmark:
#  1. Evolved against drawn: SEEDS runs of `evolve-body --modules 4:11 --bodies BODIES` (the first
#     seed's run goes on to FIRST_BODIES; the default inner search: cpg, DE, 60 evaluations of
#     10 s) against every shipped robot of at most 11 modules given the same inner search with the
#     same seeds (`evolve-body --from ROBOT --bodies 1`). A run's first BODIES bodies do not depend
#     on how many follow, so every seed is compared at BODIES, and the first also at FIRST_BODIES.
#     Prints each run's best, the medians and quartiles, the ratio of the evolved median to the best
#     drawn robot's median, and a Mann-Whitney U test (scipy) of the evolved runs against that robot.
#  2. The body overhead (model build and dry-run discovery over each body's evaluation CPU), bodies
#     per CPU-hour, and the resident memory of the first run sampled as its bodies accumulate.
#  3. MAP-Elites with and without Lamarckian inheritance (QD_SEEDS runs of QD_BODIES bodies): the
#     coverage (cells at 2 cm/s or more) and QD score, and the best.
# usage: bench/body-evolution.sh [OUT_DIR]   (BODIES=600 FIRST_BODIES=BODIES SEEDS="1 2 3 4 5"
#        QD_BODIES=200 QD_SEEDS="1 2 3" WORKERS=2 from the environment; an interrupted benchmark
#        continues where it stopped, each run resumed)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-build/bench-bodies}
bodies=${BODIES:-600}
first_bodies=${FIRST_BODIES:-$bodies}
seeds=${SEEDS:-1 2 3 4 5}
qd_bodies=${QD_BODIES:-200}
qd_seeds=${QD_SEEDS:-1 2 3}
workers=${WORKERS:-2}
bin=$PWD/build/hormodular
mkdir -p "$out"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); workers $workers"

run() {  # run DIR ARGS…: a run, resumed when a killed one is there, its wall time into DIR.wall
  local dir=$1
  shift
  if [ -f "$dir/log.csv" ] && [ -f "$dir.wall" ]; then return; fi
  local start=$SECONDS
  if [ -f "$dir/run.json" ]; then
    "$bin" evolve-body --resume "$dir" --workers "$workers" --no-plot > /dev/null 2>&1
  else
    "$bin" evolve-body --out "$dir" "$@" --workers "$workers" --no-plot > /dev/null 2>&1
  fi
  echo $((SECONDS - start)) > "$dir.wall"
}

# The first run, its memory sampled every 5 s.
first=$(echo $seeds | cut -d' ' -f1)
if [ ! -f "$out/evolved-s$first.wall" ]; then
  ( while sleep 5; do
      pid=$(pgrep -f "evolve-body --(out|resume) $out/evolved-s$first " | head -1 || true)
      [ -n "$pid" ] || continue
      n=$(ls "$out/evolved-s$first/bodies" 2>/dev/null | grep -c '\.xml$' || true)
      echo "$n $(awk '/VmRSS/ {print $2}' /proc/$pid/status 2>/dev/null)"
    done ) > "$out/memory.txt" &
  sampler=$!
  run "$out/evolved-s$first" --modules 4:11 --bodies "$first_bodies" --seed "$first"
  kill $sampler 2>/dev/null || true
fi
for s in $seeds; do run "$out/evolved-s$s" --modules 4:11 --bodies "$bodies" --seed "$s"; done
drawn=()
for robot in robots/*.xml; do
  n=$(grep -c '<Module>' "$robot")
  [ "$n" -le 11 ] || continue
  drawn+=("$robot")
  name=$(basename "$robot" .xml)
  for s in $seeds; do run "$out/drawn-$name-s$s" --from "$robot" --bodies 1 --population 1 --modules 2:11 --seed "$s"; done
done
for algorithm in map-elites; do
  for inheritance in none lamarckian; do
    for s in $qd_seeds; do
      run "$out/qd-$inheritance-s$s" --algorithm "$algorithm" --inheritance "$inheritance" --modules 4:11 \
        --bodies "$qd_bodies" --seed "$s"
    done
  done
done
for dir in "$out"/evolved-s* "$out"/qd-*-s*; do
  [ -d "$dir" ] && "$bin" evolve-body report "$dir" --json > "$dir.report.json"
done
for dir in "$out"/drawn-*; do
  [ -d "$dir" ] && "$bin" evolve-body report "$dir" --json > "$dir.report.json"
done
/usr/bin/python3 - "$out" "$bodies" "$qd_bodies" "$first_bodies" "${drawn[@]}" <<'PY'
import glob, json, os, sqlite3, statistics, sys
out, bodies, qd_bodies, first_bodies, drawn = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4], sys.argv[5:]
def best(report):
    r = json.load(open(report))
    return r["best"][0]["score"] if r["best"] else 0.0, r
def quartiles(values):
    q = statistics.quantiles(values, n=4, method="inclusive") if len(values) > 1 else [values[0]] * 3
    return q[0], statistics.median(values), q[2]
def seed_of(path):
    return int(path.rsplit("-s", 1)[1].split(".")[0])
evolved = sorted(glob.glob(f"{out}/evolved-s*.report.json"), key=seed_of)
rows = {}
print(f"\n1. Evolved bodies (4-11 modules, {bodies} bodies a run) against the drawn robots, the same inner search")
print(f"   (cpg, DE, 60 evaluations of 10 s); best speed of each run, cm/s")
def best_within(report, n):  # the best of a run's first n bodies
    folder = json.load(open(report))["folder"]
    db = sqlite3.connect(f"file:{folder}/bodies.sqlite?mode=ro", uri=True)
    return db.execute("SELECT max(score) FROM bodies WHERE id <= ? AND ok = 1", (n,)).fetchone()[0]
e = [best_within(f, bodies) for f in evolved]
print(f"   {'evolved':28s} " + " ".join(f"{v:6.2f}" for v in e) + "   median %.2f  quartiles %.2f %.2f" %
      (quartiles(e)[1], quartiles(e)[0], quartiles(e)[2]))
for robot in drawn:
    name = os.path.basename(robot)[:-4]
    v = [best(f)[0] for f in sorted(glob.glob(f"{out}/drawn-{name}-s*.report.json"), key=seed_of)]
    rows[name] = v
    print(f"   {name:28s} " + " ".join(f"{x:6.2f}" for x in v) + "   median %.2f  quartiles %.2f %.2f" %
          (quartiles(v)[1], quartiles(v)[0], quartiles(v)[2]))
if first_bodies != str(bodies):
    print(f"   the first seed's run at {first_bodies} bodies: best {best(evolved[0])[0]:.2f} cm/s")
top = max(rows, key=lambda n: statistics.median(rows[n]))
ratio = statistics.median(e) / statistics.median(rows[top])
print(f"   evolved median / best drawn median ({top}): {ratio:.2f} (goal: at least 1.2)")
try:
    from scipy.stats import mannwhitneyu
    u = mannwhitneyu(e, rows[top], alternative="two-sided", method="exact")
    print(f"   Mann-Whitney U, evolved against {top}: U = {u.statistic:.1f}, p = {u.pvalue:.4f} (two-sided, exact)")
except ImportError:
    print("   (scipy not installed: no U test)")
print("\n2. Cost")
cpu = build = count = 0
for f in evolved:
    r = json.load(open(f))
    cpu += r["cpu_seconds"]; build += r["build_seconds"]; count += r["bodies"]
walls = [json.load(open(f))["elapsed_seconds"] for f in evolved]
print(f"   body overhead (model build and dry-run discovery): {100 * build / cpu:.2f} % of the bodies' CPU time (goal: at most 10 %)")
print(f"   {count / (cpu / 3600):.0f} bodies per CPU-hour; the first run ({first_bodies} bodies) took {walls[0] / 60:.1f} "
      f"min of wall time (goal: 600 within 45 min), the others {min(walls[1:] or [0]) / 60:.1f} to "
      f"{max(walls[1:] or [0]) / 60:.1f} min ({bodies} bodies)")
memory = [l.split() for l in open(f"{out}/memory.txt") if len(l.split()) == 2]
if memory:
    picks = [memory[int(i * (len(memory) - 1) / 4)] for i in range(5)]
    print("   resident memory of the first run as bodies accumulate: " +
          ", ".join(f"{n} bodies {int(kb) / 1024:.0f} MiB" for n, kb in picks))
print("\n3. The first run's map: every elite checked, and the five best on emulated MCUs")
import subprocess
binary = os.path.join(os.getcwd(), "build", "hormodular")
first = json.load(open(evolved[0]))
ok = settled = 0
for cell in first["archive"]["cells"]:
    robot = os.path.join(first["folder"], "bodies", f"B{cell['body']}.xml")
    ok += subprocess.run([binary, "inspect", robot], capture_output=True).returncode == 0
    found = json.loads(subprocess.run([binary, "discover", robot, "--json"], capture_output=True, text=True).stdout)
    settled += bool(found.get("settled", True))
print(f"   {len(first['archive']['cells'])} elites: {ok} pass inspect (which includes the overlap check), {settled} settle "
      "with the tree protocol")
def speed(args):
    text = subprocess.run([binary, "simulate", *args, "--json"], capture_output=True, text=True).stdout
    return json.loads(text)
print(f"   {'body':6s} {'score':>7s} {'C++ 10 s':>9s} {'MCUs 10 s':>10s} {'keys':>6s} {'C++ 30 s':>9s}")
for b in first["best"][:5]:
    cpp = speed([b["robot"], "--time", "10"])["speed_cm_s"]
    emulated = speed([b["robot"], "--time", "10", "--emulate-modules"])
    longer = speed([b["robot"], "--time", "30"])["speed_cm_s"]
    same = emulated.get("emulated", {}).get("keys_as_cpp")
    print(f"   {b['name']:6s} {b['score']:7.2f} {cpp:9.2f} {emulated['speed_cm_s']:10.2f} {str(same):>6s} {longer:9.2f}")
print(f"\n4. MAP-Elites (modules x limbs), {qd_bodies} bodies a run")
for inheritance in ("none", "lamarckian"):
    reports = sorted(glob.glob(f"{out}/qd-{inheritance}-s*.report.json"), key=seed_of)
    if not reports:
        continue
    cov = [json.load(open(f))["archive"]["cells_at_least_2_cm_s"] for f in reports]
    qd = [json.load(open(f))["archive"]["qd_score"] for f in reports]
    b = [best(f)[0] for f in reports]
    print(f"   inheritance {inheritance:10s}: cells at 2 cm/s or more " + " ".join(map(str, cov)) +
          f"; QD score median {statistics.median(qd):.1f}; best median {statistics.median(b):.2f} cm/s")
PY
