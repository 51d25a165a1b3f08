#!/usr/bin/env bash
# Configures and builds skullcut into build/ (Release). Extra arguments name the targets to build.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build --parallel "$(nproc)" ${1:+--target "$@"}
