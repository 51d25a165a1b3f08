#!/usr/bin/env bash
# Installs everything skullcut needs on Debian 12 (as root, or through sudo). Idempotent: when every
# package is already there it changes nothing and touches no network.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config clang libclang-rt-14-dev
  zlib1g-dev libglm-dev libglfw3-dev libimgui-dev libstb-dev nlohmann-json3-dev libtinygltf-dev
  libcgal-dev libgmp-dev libmpfr-dev libgdcm-dev libhidapi-dev libosmesa6-dev libmeshoptimizer-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcgal-demo
  python3-pydicom python3-numpy  # real DICOM files from other programs, and pydicom as the second reader
  xvfb xauth xdotool
  chromium
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# Node.js runs the Khronos glTF-Validator in the tests; any node with npm will do (Debian's if none).
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  missing+=(nodejs npm)
fi

# npm packages kept in build/tools: the glTF-Validator for the tests, and three.js, which skullcut report
# copies beside the review page it writes (the page then opens offline, nothing fetched). three is ES
# modules only, which browsers refuse to load from file://, so esbuild bundles it once into one classic
# script that sets window.THREE (build/tools/three.iife.min.js).
install_npm_tool() {
  local package="$1" why="$2"
  local tools="$(cd "$(dirname "$0")/.." && pwd)/build/tools"
  [ -f "$tools/node_modules/$package/package.json" ] && return 0
  mkdir -p "$tools"
  echo "setup: npm install $package into $tools"
  npm install --prefix "$tools" --no-audit --no-fund --silent "$package" >/dev/null ||
    echo "setup: warning: could not install $package ($why)" >&2
}
install_npm_tools() {
  install_npm_tool gltf-validator "the glTF validation test will fail"
  install_npm_tool three "skullcut report cannot write its 3D view"
  install_npm_tool esbuild "three.js cannot be bundled for the review page"
  local tools="$(cd "$(dirname "$0")/.." && pwd)/build/tools"
  [ -f "$tools/three.iife.min.js" ] && return 0
  [ -x "$tools/node_modules/.bin/esbuild" ] && [ -f "$tools/node_modules/three/build/three.module.js" ] || return 0
  echo "setup: bundling three.js into $tools/three.iife.min.js"
  "$tools/node_modules/.bin/esbuild" "$tools/node_modules/three/build/three.module.js" --bundle --format=iife \
    --global-name=THREE --minify --log-level=warning --outfile="$tools/three.iife.min.js.partial" &&
    mv "$tools/three.iife.min.js.partial" "$tools/three.iife.min.js" ||
    echo "setup: warning: could not bundle three.js (skullcut report cannot write its 3D view)" >&2
}

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
  install_npm_tools
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "setup: run as root (apt-get install ${missing[*]})" >&2; exit 1; }
  SUDO=sudo
fi
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
install_npm_tools
