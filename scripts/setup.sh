#!/usr/bin/env bash
# Installs everything skullcut needs on Debian 12 (as root, or through sudo). Idempotent: when every
# package is already there it changes nothing and touches no network.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config clang libclang-rt-14-dev
  zlib1g-dev libglm-dev libglfw3-dev libimgui-dev libstb-dev nlohmann-json3-dev libtinygltf-dev
  libcgal-dev libgmp-dev libmpfr-dev libgdcm-dev libhidapi-dev libosmesa6-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcgal-demo
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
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
