#!/usr/bin/env bash
# Installs what glovebake needs on Debian 12, skipping what is already there.
#   scripts/install-deps.sh          build dependencies (and three.js for glovebake view: npm ci
#                                    in viewer/)
#   scripts/install-deps.sh --test   build + test dependencies (validator, Blender, assimp,
#                                    chromium and puppeteer-core for the viewer's page)
#   scripts/install-deps.sh --bench  build + bench dependencies (GNU time, gltfpack, gltf-transform)
#   scripts/install-deps.sh --fuzz   build + fuzz dependencies (clang-14 and libFuzzer: make fuzz)
set -euo pipefail
cd "$(dirname "$0")/.."

build_packages=(
  cmake g++ make pkg-config
  libeigen3-dev libopenmesh-dev libcgal-dev libtinygltf-dev libdraco-dev libhidapi-dev
  libopenimageio-dev openimageio-tools nlohmann-json3-dev libstb-dev
  libembree-dev  # render/: the ray tracer of glovebake render
  libcpp-httplib-dev  # viewer/live_server.cpp: capture --preview's web server
  fonts-dejavu-core  # plot/write_plot.cpp: DejaVuSans.ttf for plot text
  libgtest-dev libbenchmark-dev
)
# viewer: node + npm build glovebake view's page (three.js from viewer/package-lock.json, put
# into the page by viewer/page/assemble.mjs); the tests' and benches' npm tools use them too.
# Debian's unless a node with npm is already there (a NodeSource nodejs conflicts with
# Debian's npm package).
if ! command -v npm >/dev/null 2>&1; then build_packages+=(nodejs npm); fi
test_packages=(
  # exporter: Blender's glTF importer (needs numpy), assimp's `assimp info`
  blender python3-numpy assimp-utils
  clang-format-14  # ctest Repository.Formatted: the tree stays formatted (make format)
  slurm-wlm munge  # tests/cli/farm_test.cpp: batch --farm slurm on a single-node Slurm
  # viewer: the page in a real browser, headless over the DevTools protocol (puppeteer-core
  # from tests/external/package-lock.json; WebGL on SwiftShader, no GPU needed)
  chromium
)
# bench/bake_bench.sh: GNU time for wall time and peak RSS, node for the tools it compares with.
bench_packages=(time)
# make fuzz: clang-14 with libFuzzer and the sanitizer runtimes; llvm-14 for llvm-symbolizer
# (ASan's stack traces with file and line).
fuzz_packages=(clang-14 libclang-rt-14-dev llvm-14)

want=("${build_packages[@]}")
if [[ "${1:-}" == "--test" ]]; then want+=("${test_packages[@]}"); fi
if [[ "${1:-}" == "--bench" ]]; then want+=("${bench_packages[@]}"); fi
if [[ "${1:-}" == "--fuzz" ]]; then want+=("${fuzz_packages[@]}"); fi

missing=()
for p in "${want[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "install-deps: installing ${missing[*]}"
  if [[ $(id -u) -ne 0 ]]; then echo "install-deps: run as root (apt-get)" >&2; exit 1; fi
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}"
fi

# viewer: three.js from viewer/package-lock.json (npm registry), needed to build glovebake.
# Skipped when node_modules is newer than the lock file (already installed from it).
lock=viewer/package-lock.json installed=viewer/node_modules/.package-lock.json
if command -v npm >/dev/null 2>&1 && ! [[ "$installed" -nt "$lock" ]]; then
  echo "install-deps: npm ci in viewer"
  (cd viewer && npm ci --no-audit --no-fund --loglevel=error)
fi

# exporter, viewer: the glTF-Validator and puppeteer-core from tests/external/package-lock.json.
# Skipped when node_modules is newer than the lock file (already installed from it).
lock=tests/external/package-lock.json installed=tests/external/node_modules/.package-lock.json
if [[ "${1:-}" == "--test" ]] && command -v npm >/dev/null 2>&1 && ! [[ "$installed" -nt "$lock" ]]; then
  echo "install-deps: npm ci in tests/external"
  (cd tests/external && npm ci --no-audit --no-fund --loglevel=error)
fi

# bench: gltfpack and @gltf-transform/cli from bench/package-lock.json.
lock=bench/package-lock.json installed=bench/node_modules/.package-lock.json
if [[ "${1:-}" == "--bench" ]] && command -v npm >/dev/null 2>&1 && ! [[ "$installed" -nt "$lock" ]]; then
  echo "install-deps: npm ci in bench"
  (cd bench && npm ci --no-audit --no-fund --loglevel=error)
fi
