#!/usr/bin/env bash
# Configures and builds the project (Release, Ninja) into build/ (or $TOF_BUILD_DIR).
# Extra arguments go to the CMake configure step, e.g. tools/build.sh -DTOF_SANITIZE=ON.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${TOF_BUILD_DIR:-$root/build}"
jobs="${TOF_JOBS:-$(nproc)}"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@"
cmake --build "$build" -j"$jobs"
