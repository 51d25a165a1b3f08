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
  xvfb xauth xdotool
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# Node.js runs the Khronos glTF-Validator in the tests; any node with npm will do (Debian's if none).
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  missing+=(nodejs npm)
fi

# The glTF-Validator (npm package gltf-validator), kept in build/tools for the tests.
install_validator() {
  local tools="$(cd "$(dirname "$0")/.." && pwd)/build/tools"
  [ -f "$tools/node_modules/gltf-validator/package.json" ] && return 0
  mkdir -p "$tools"
  echo "setup: npm install gltf-validator into $tools"
  npm install --prefix "$tools" --no-audit --no-fund --silent gltf-validator >/dev/null ||
    echo "setup: warning: could not install gltf-validator (the glTF validation test will fail)" >&2
}

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
  install_validator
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
install_validator
