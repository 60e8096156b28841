#!/usr/bin/env bash
# The main job (README): set-up, Release build, render the default scene for the default rig,
# four-bucket range, and a table of range error against ground truth. Everything in out/demo/.
#   tools/demo.sh [extra `tof render` options, e.g. --spp 256 --transient]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/tools/setup.sh"
export TOF_BUILD_DIR="${TOF_BUILD_DIR:-$root/build}"
"$root/tools/build.sh" >/dev/null
out="$root/out/demo"
"$TOF_BUILD_DIR/bin/tof" render "$root/scenes/default.gltf" --rig "$root/scenes/rigs/default.json" \
  --transient --out "$out" "$@"
"$TOF_BUILD_DIR/bin/tof" eval "$out" | tee "$out/range_error.txt"
echo "demo: outputs in $out (docs/formats.md describes every file)"
