#!/usr/bin/env bash
# Installs what glovebake needs on Debian 12, skipping what is already there.
#   scripts/install-deps.sh          build dependencies
#   scripts/install-deps.sh --test   build + test dependencies (validator, Blender, assimp)
set -euo pipefail
cd "$(dirname "$0")/.."

build_packages=(
  cmake g++ make pkg-config
  libeigen3-dev libopenmesh-dev libcgal-dev libtinygltf-dev libdraco-dev libhidapi-dev
  libopenimageio-dev openimageio-tools nlohmann-json3-dev libstb-dev
  libgtest-dev libbenchmark-dev
)
test_packages=(
  # (test-only packages are added here)
)

want=("${build_packages[@]}")
if [[ "${1:-}" == "--test" ]]; then want+=("${test_packages[@]}"); fi

missing=()
for p in "${want[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "install-deps: installing ${missing[*]}"
  if [[ $(id -u) -ne 0 ]]; then echo "install-deps: run as root (apt-get)" >&2; exit 1; fi
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
