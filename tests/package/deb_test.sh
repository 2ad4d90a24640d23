#!/usr/bin/env bash
# Builds the Debian package from the build tree (cpack), checks its control fields, unpacks it
# into a temporary root (dpkg-deb -x) and runs what it holds from there: `hormodular --version`,
# an `inspect`, `evolve --help` (hormodular-evolve in libexec), and the Python module.
# usage: deb_test.sh BUILD_DIR
set -euo pipefail
build=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
(cd "$work" && cpack --config "$build/CPackConfig.cmake" -B "$work/out" > "$work/cpack.log") ||
  { cat "$work/cpack.log"; exit 1; }
deb=$(ls "$work"/out/hormodular_*.deb)
echo "built $(basename "$deb") ($(du -h "$deb" | cut -f1))"
fields=$(dpkg-deb -f "$deb" Package Version Architecture Depends)
echo "$fields"
grep -q '^Package: hormodular$' <<< "$fields"
for library in libmujoco libpagmo libtinyxml2 libglfw3 libsqlite3 python3-numpy ffmpeg; do
  grep -q "^Depends:.*$library" <<< "$fields" || { echo "Depends lacks $library" >&2; exit 1; }
done
dpkg-deb -x "$deb" "$work/root"
usr=$work/root/usr
"$usr/bin/hormodular" --version
"$usr/bin/hormodular" inspect "$usr/share/hormodular/robots/multidof-7-tripod.xml" | head -3
"$usr/bin/hormodular" evolve --help | grep -q -- '--resume'
# The shipped study's report, read from the installed (read-only) database.
"$usr/bin/hormodular" study report "$usr/share/hormodular/studies/thesis-results" | grep -q "30 of 30 runs done"
test -f "$usr/share/man/man1/hormodular.1"
test -f "$usr/share/hormodular/gaits/thesis/T1.txt"
if [ -d "$build/firmware" ]; then test -f "$usr/share/hormodular/firmware/hormodular-master.hex"; fi
site=$(find "$usr/lib" -type d -name dist-packages | head -1)
if [ -n "$site" ]; then
  PYTHONPATH="$site" /usr/bin/python3 -c 'import hormodular, sys; assert hormodular.__file__.startswith(sys.argv[1]); print("python:", hormodular.snake(3))' "$site"
fi
echo "the package unpacks and runs"
