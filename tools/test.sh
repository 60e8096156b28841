#!/usr/bin/env bash
# The test command (README, .ci/run): set-up, Release build, the whole GoogleTest suite.
#   tools/test.sh              Release build in build/, all tests
#   tools/test.sh --sanitize   ASan/UBSan build in build-asan/, all tests
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/tools/setup.sh"
if [[ "${1:-}" == "--sanitize" ]]; then
  export TOF_BUILD_DIR="${TOF_BUILD_DIR:-$root/build-asan}"
  "$root/tools/build.sh" -DTOF_SANITIZE=ON
else
  export TOF_BUILD_DIR="${TOF_BUILD_DIR:-$root/build}"
  "$root/tools/build.sh"
fi
ctest --test-dir "$TOF_BUILD_DIR" --output-on-failure -j"${TOF_JOBS:-$(nproc)}"
