#!/usr/bin/env bash
# What export-mjcf writes loads and steps in the user's own MuJoCo: the shipped robots, a robot on a
# height field (with a ground friction of its own), one on steps, and a snake long enough to come
# in parts are exported, then stepped 100 times in MuJoCo 2.2.2 (contact_report, the simulator's
# MuJoCo) and, with `current`, in today's MuJoCo too (@mujoco/mujoco, MuJoCo's own WebAssembly
# build, under node). Either refuses a model, warns, gets a state that is not a number, or makes a
# contact that is not a listed pair: fail. With `current`, both must find the same contacts (the
# same pairs of geoms, as many contacts each) after step 50: later, the two MuJoCos' height field
# collisions part ways (the quad on rough ground, at step 100).
# usage: exported_models_test.sh 2.2.2|current HORMODULAR CONTACT_REPORT
# Without node or tests/node's package (./run deps installs both) `current` skips (exit 77), or
# fails when HORMODULAR_REQUIRE_ALL=1.
set -euo pipefail
mujoco=$1 hormodular=$2 contact_report=$3
source_dir=$(cd "$(dirname "$0")/../.." && pwd)
node_dir=$source_dir/tests/node
steps=100 report_at=50

if [ "$mujoco" = current ]; then
  missing=
  command -v node > /dev/null 2>&1 || missing="node (Debian's nodejs)"
  [ -n "$missing" ] || [ -f "$node_dir/node_modules/@mujoco/mujoco/package.json" ] ||
    missing="@mujoco/mujoco in tests/node/node_modules (npm ci in tests/node)"
  if [ -n "$missing" ]; then
    if [ "${HORMODULAR_REQUIRE_ALL:-}" = 1 ]; then
      echo "error: $missing is not installed (./run deps installs it), and HORMODULAR_REQUIRE_ALL=1" >&2
      exit 1
    fi
    echo "skipped: $missing is not installed (./run deps installs it): the exported models are not tried in today's MuJoCo"
    exit 77
  fi
elif [ "$mujoco" != 2.2.2 ]; then
  echo "usage: exported_models_test.sh 2.2.2|current HORMODULAR CONTACT_REPORT" >&2
  exit 2
fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
models=()
export_model() {  # NAME ROBOT [OPTIONS...]
  local name=$1 robot=$2
  shift 2
  mkdir "$work/$name"
  "$hormodular" export-mjcf "$robot" -o "$work/$name/$name.xml" "$@" 2> "$work/export.log" ||
    { cat "$work/export.log" >&2; exit 1; }
  models+=("$work/$name/$name.xml")
}
for robot in "$source_dir"/robots/*.xml; do export_model "$(basename "$robot" .xml)" "$robot"; done
export_model quad-rough "$source_dir/robots/multidof-9-quad.xml" --terrain rough:0.02:0.25:7,friction=0.6
export_model tripod-steps "$source_dir/robots/multidof-7-tripod.xml" --terrain steps:0.02:0.3
"$hormodular" generate-robot --snake 120 -o "$work/snake-120-modules.xml" > "$work/export.log" 2>&1 ||
  { cat "$work/export.log" >&2; exit 1; }
export_model snake "$work/snake-120-modules.xml"
[ -f "$work/quad-rough/quad-rough-terrain.hfield" ] || { echo "error: the rough ground's height field is not written" >&2; exit 1; }
[ -f "$work/snake/snake-part1.xml" ] || { echo "error: the 120-module snake is not written in parts" >&2; exit 1; }

if [ "$mujoco" = 2.2.2 ]; then
  "$contact_report" "$steps" "$report_at" "${models[@]}" > /dev/null
  echo "${#models[@]} exported models load and step $steps times in MuJoCo 2.2.2"
  exit 0
fi
node "$node_dir/contact_report.mjs" "$steps" "$report_at" "${models[@]}" > "$work/mujoco-current.txt"
"$contact_report" "$steps" "$report_at" "${models[@]}" > "$work/mujoco-2.2.2.txt"
if ! diff -u "$work/mujoco-2.2.2.txt" "$work/mujoco-current.txt" > "$work/diff.txt"; then
  echo "error: today's MuJoCo finds other contacts than MuJoCo 2.2.2 (- 2.2.2, + today's):" >&2
  cat "$work/diff.txt" >&2
  exit 1
fi
echo "${#models[@]} exported models load and step $steps times in today's MuJoCo, with the contacts of MuJoCo 2.2.2"
