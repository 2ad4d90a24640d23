#!/usr/bin/env bash
# Fuzzes the firmware's command parser with libFuzzer (clang): 10^6 inputs by default.
# Usage: bench/fuzz-firmware.sh [runs]
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS=${1:-1000000}
CLANG=$(command -v clang-14 || command -v clang || true)
[ -n "$CLANG" ] || { echo "error: clang is not installed (./run deps installs clang-14 and libclang-rt-14-dev)" >&2; exit 1; }
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
"$CLANG" -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -Ifirmware/common \
  firmware/fuzz/parser_fuzzer.c firmware/common/parser.c -o "$OUT/parser_fuzzer"
mkdir -p "$OUT/corpus"
printf '\x00\x50\x00\x5a\x00\x5a\x00\x5a\x00\x5a\x00\x5a\x00\x5a\x00\x5a\x00\x5a' > "$OUT/corpus/set-all"
printf '\x00\x52\x00\x09\x00\x50' > "$OUT/corpus/relay"
start=$(date +%s.%N)
status=0
"$OUT/parser_fuzzer" -runs="$RUNS" -max_len=256 -timeout=1 -seed=1 -print_final_stats=1 "$OUT/corpus" > "$OUT/log" 2>&1 || status=$?
end=$(date +%s.%N)
grep -E "stat::number_of_executed_units|stat::peak_rss|^Done|ERROR|SUMMARY" "$OUT/log" || true
if [ "$status" -ne 0 ]; then
  tail -40 "$OUT/log" >&2
  echo "error: the fuzzer found a problem (exit $status)" >&2
  exit 1
fi
python3 -c "print(f'fuzzed $RUNS inputs in {$end - $start:.1f} s: no crash, no hang, no sanitizer report')"
