#!/usr/bin/env bash
# Regenerates the README's pictures of the printed module with the tool itself:
#   docs/img/module-assembly.png     one module (the standard S3003 module), drawn from its STL parts
#   docs/img/module-assembly-sg90.png the small module, same camera
#   docs/img/tripod-meshes.png       the tripod walking, built of printed modules (--meshes)
# Needs openscad (the parts) and an offscreen OpenGL (EGL or OSMesa), as `render --meshes` does.
#   tools/module-images.sh [path/to/hormodular]
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${1:-build/hormodular}
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT

# A robot of one module, lying flat: the module alone, its body half dark, its head half orange.
cat > "$WORK/one-module.xml" <<'XML'
<ModularRobot name="one-module">
  <Module><Joint>0</Joint></Module>
</ModularRobot>
XML
printf '0 0 0\n1\n' > "$WORK/still.genotype"  # held straight: amplitude 0, 1 Hz

# The parts once per module, in a folder render reads (--mesh-folder).
"$BIN" module-cad --servo futaba-s3003 --board skymega -o "$WORK/s3003" > /dev/null
"$BIN" module-cad --servo towerpro-sg90 --board small -o "$WORK/sg90" > /dev/null

"$BIN" render "$WORK/one-module.xml" --open-loop --params "$WORK/still.genotype" --time 1 --strip 1 --size 640x480 \
  --camera-distance 0.25 --module futaba-s3003 --mesh-folder "$WORK/s3003" -o docs/img/module-assembly.png
"$BIN" render "$WORK/one-module.xml" --open-loop --params "$WORK/still.genotype" --time 1 --strip 1 --size 640x480 \
  --camera-distance 0.25 --module towerpro-sg90 --mesh-folder "$WORK/sg90" -o docs/img/module-assembly-sg90.png
"$BIN" render robots/multidof-7-tripod.xml --strip 4 --size 320x240 --module futaba-s3003 \
  --mesh-folder "$WORK/s3003" -o docs/img/tripod-meshes.png
