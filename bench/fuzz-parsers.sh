#!/usr/bin/env bash
# Fuzzes every file parser with libFuzzer (clang, AddressSanitizer + UndefinedBehaviorSanitizer):
# robot XML, gait and frequency tables, genotypes, settings JSON, tree gait folders' index.txt,
# normalised gene vectors, scenario files, terrain heightmaps (CSV or PNG), module rule files. 10^6 inputs per target by
# default.
# Usage: bench/fuzz-parsers.sh [runs-per-target] [target...]
# Targets live in tests/fuzz/ (the firmware's parser has its own: bench/fuzz-firmware.sh). The
# parser sources are compiled once into build/fuzz/ (again only when a source changed).
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS=${1:-1000000}
shift || true
TARGETS=("$@")
[ ${#TARGETS[@]} -gt 0 ] || TARGETS=(robot_xml gait_table genotype settings_json tree_index gene_vector scenario heightmap rule_file)
CXX=$(command -v clang++-14 || command -v clang++ || true)
[ -n "$CXX" ] || { echo "error: clang++ is not installed (./run deps installs clang-14 and libclang-rt-14-dev)" >&2; exit 1; }
OUT=${HORMODULAR_FUZZ_DIR:-build/fuzz}
mkdir -p "$OUT/obj"
FLAGS=(-std=c++20 -O1 -g -fno-sanitize-recover=all -Iinclude -Isrc -Ifirmware/module)
SOURCES=(src/error.cpp src/util/files.cpp src/util/numbers.cpp src/util/json_input.cpp src/gait/text_matrix.cpp src/gait/tables.cpp src/gait/genotype.cpp
         src/gait/oscillator.cpp src/gait/gait_model.cpp src/gait/cpg.cpp src/gait/module_rule.cpp src/topology/connector.cpp src/topology/local_id.cpp src/topology/orientation.cpp
         src/topology/robot_description.cpp src/topology/robot_file.cpp src/topology/wiring.cpp src/topology/placement.cpp
         src/topology/module_overlap.cpp src/topology/body_variation.cpp src/sim/settings.cpp
         src/sim/terrain.cpp src/sim/terrain_kinds.cpp src/sim/heightmap_file.cpp src/util/registry.cpp
         src/util/portable_random.cpp src/hormones/protocol.cpp src/hormones/protocols.cpp src/hormones/gait_library.cpp src/hormones/hormone.cpp
         src/hormones/module_program.cpp src/hormones/thesis_program.cpp src/hormones/tree_program.cpp src/robot/scenario.cpp
         src/cad/module_catalogue.cpp src/cad/module_cad.cpp src/cad/hardware.cpp
         "${HORMODULAR_GENERATED_DIR:-build/generated}/builtin_hardware.cpp"  # settings name a module
         "${HORMODULAR_GENERATED_DIR:-build/generated}/shipped_rule.cpp")     # the default gait's rule
[ -f "${SOURCES[-1]}" ] || { echo "error: ${SOURCES[-1]} is missing: build first (./run build), or set HORMODULAR_GENERATED_DIR" >&2; exit 1; }
newer() {  # newer TARGET FILE...: TARGET is missing or older than a FILE or a header
  local target=$1; shift
  [ -f "$target" ] || return 0
  for f in "$@" include/hormodular/*.hpp include/hormodular/*/*.hpp src/gait/text_matrix.hpp; do
    [ "$f" -nt "$target" ] && return 0
  done
  return 1
}
for s in "${SOURCES[@]}"; do
  o="$OUT/obj/$(echo "$s" | tr / _).o"
  if newer "$o" "$s"; then echo "$CXX ${FLAGS[*]} -fsanitize=fuzzer-no-link,address,undefined -c $s -o $o"; fi
done | xargs -P 2 -I{} sh -c '{}'
OBJECTS=()
for s in "${SOURCES[@]}"; do OBJECTS+=("$OUT/obj/$(echo "$s" | tr / _).o"); done

# Seeds: the shipped files (the first byte of a table or genotype input picks the variant).
seed() {  # seed TARGET NAME PREFIX FILE
  mkdir -p "$CORPUS/$1"
  { printf "$3"; cat "$4"; } > "$CORPUS/$1/$2"
}
CORPUS=$(mktemp -d)
trap 'rm -rf "$CORPUS"' EXIT
for f in robots/*.xml tests/data/*.xml; do seed robot_xml "$(basename "$f")" "" "$f"; done
for f in gaits/*/T*.txt; do seed gait_table "$(echo "$f" | tr / _)" '\000' "$f"; done
for f in gaits/*/frequencies.txt; do seed gait_table "$(echo "$f" | tr / _)" '\001' "$f"; done
for f in gaits/*.genotype gaits/*/*.genotype; do [ -f "$f" ] && seed genotype "$(echo "$f" | tr / _)" '\001' "$f"; done
mkdir -p "$CORPUS/settings_json"
echo '{"timestep_s": 0.001, "friction": 0.8, "solver_iterations": 60}' > "$CORPUS/settings_json/some"
echo '{}' > "$CORPUS/settings_json/empty"
for f in gaits/*/index.txt; do seed tree_index "$(echo "$f" | tr / _)" "" "$f"; done
mkdir -p "$CORPUS/gene_vector"  # the first byte: modules - 1
printf '\006v = [ 0.434181, 0.845216, -0.5, 0.25, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, -0.7, 0.9, 1, -1, 0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6 ];\n' \
  > "$CORPUS/gene_vector/tripod"
printf '\0010.1 0.2 0.3\n0.4\n' > "$CORPUS/gene_vector/one"
printf '\0010.1; 0.2, 0.3\n# f\n0.4\n' > "$CORPUS/gene_vector/separators"
for f in scenarios/*.txt; do seed scenario "$(basename "$f")" "" "$f"; done
for f in gaits/*rule*.txt; do seed rule_file "$(basename "$f")" "" "$f"; done
printf '1 fail 2 limp\n2 loss 0 back 0.5\n3 clock 1 -200\n0.5 detach 0 back\n' > "$CORPUS/scenario/events"
mkdir -p "$CORPUS/heightmap"  # the first byte: even a CSV, odd a PNG
printf '\0000,0.5,1\n0.25, 0.75 ,0\n' > "$CORPUS/heightmap/csv"
printf '\0001,1\r\n1,1\r\n' > "$CORPUS/heightmap/plateau"
for f in docs/img/*.png; do seed heightmap "png-$(basename "$f")" '\001' "$f"; done  # colour: refused
if command -v ffmpeg >/dev/null; then  # a grey one
  ffmpeg -loglevel error -f lavfi -i color=gray:s=5x4 -frames:v 1 -pix_fmt gray "$CORPUS/grey.png" &&
    seed heightmap png-grey '\001' "$CORPUS/grey.png" && rm "$CORPUS/grey.png"
fi

status=0
for t in "${TARGETS[@]}"; do
  binary="$OUT/${t}_fuzzer"
  if newer "$binary" "tests/fuzz/${t}_fuzzer.cpp" "${OBJECTS[@]}"; then
    "$CXX" "${FLAGS[@]}" -fsanitize=fuzzer,address,undefined "tests/fuzz/${t}_fuzzer.cpp" "${OBJECTS[@]}" -ltinyxml2 -lpng -o "$binary"
  fi
  mkdir -p "$CORPUS/$t"
  start=$(date +%s.%N)
  code=0
  "$binary" -runs="$RUNS" -max_len=4096 -timeout=10 -rss_limit_mb=2048 -seed=1 -print_final_stats=1 \
    -artifact_prefix="$OUT/${t}-" "$CORPUS/$t" > "$CORPUS/${t}.log" 2>&1 || code=$?
  end=$(date +%s.%N)
  if [ "$code" -ne 0 ]; then
    tail -40 "$CORPUS/${t}.log" >&2
    echo "error: $t: the fuzzer found a problem (exit $code); the input is in $OUT/${t}-*" >&2
    status=1
    continue
  fi
  executed=$(grep -oE "stat::number_of_executed_units: [0-9]+" "$CORPUS/${t}.log" | grep -oE "[0-9]+$" || echo "?")
  python3 -c "print(f'$t: fuzzed $executed inputs in {$end - $start:.1f} s: no crash, no hang, no sanitizer report')"
done
exit $status
