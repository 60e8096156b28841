#!/usr/bin/env bash
# Installs the Debian 12 packages the build, the tests and the demo need, and nothing when
# they are all present (no apt-get call at all then). Run as root or with sudo available.
#   tools/setup.sh            build + test + demo dependencies (ffmpeg and a font for the video
#                             tests, python3-jsonschema for the dataset index test, pybind11,
#                             the Python headers and pytest for the Python module)
#   tools/setup.sh --plot     also the charting tools (matplotlib)
set -euo pipefail

packages=(
  cmake g++ ninja-build pkg-config git
  libgtest-dev libembree-dev libtinygltf-dev libopenimageio-dev
  libeigen3-dev libtbb-dev libglm-dev libcli11-dev nlohmann-json3-dev libfmt-dev
  python3-numpy python3-jsonschema ffmpeg fonts-dejavu-core
  pybind11-dev python3-dev python3-pytest
)
if [[ "${1:-}" == "--plot" ]]; then
  packages+=(python3-matplotlib)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "setup: all ${#packages[@]} Debian packages present"
  exit 0
fi

echo "setup: installing ${missing[*]}"
sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "setup: not root and no sudo; install: ${missing[*]}" >&2; exit 1; }
  sudo_cmd=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -q
"${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
