#!/usr/bin/env bash
# Installs the build into a fresh prefix, builds a user's project against it with
# find_package(hormodular) and runs it; then imports the Python module from the same prefix.
# usage: package_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 source=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
test -x "$work/prefix/bin/hormodular"
test -f "$work/prefix/share/hormodular/robots/multidof-7-tripod.xml"
test -f "$work/prefix/share/man/man1/hormodular.1"
test -f "$work/prefix/include/hormodular/hormodular.hpp"
cmake -S "$source/tests/package/consumer" -B "$work/consumer" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_BUILD_TYPE=Release > "$work/configure.log" || { cat "$work/configure.log"; exit 1; }
cmake --build "$work/consumer" > "$work/build.log" || { cat "$work/build.log"; exit 1; }
out=$("$work/consumer/walk")
echo "$out"
grep -Eq '^MultiDof-7-tripod walked 0\.[0-9]+ m in 3 s; discovery 4 steps$' <<< "$out"
if [ -n "${PYTHON:-}" ]; then
  site=$(find "$work/prefix" -type d -name dist-packages -o -type d -name site-packages | head -1)
  test -n "$site"
  (cd "$work" && PYTHONPATH="$site" "$PYTHON" -c '
import hormodular, os, sys
assert hormodular.__file__.startswith(sys.argv[1]), hormodular.__file__
robot = hormodular.load_robot(os.path.join(sys.argv[2], "robots/multidof-7-tripod.xml"))
print("python:", robot.name, len(robot.modules), "modules from", hormodular.__file__)
' "$work/prefix" "$source")
fi
