#!/usr/bin/env bash
# Configures and builds skullcut into build/ (Release). Extra arguments name the targets to build.
set -euo pipefail
cd "$(dirname "$0")/.."
# ccache, where a developer has it, makes rebuilds in other clones cheap; CI has none and needs none.
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" >/dev/null
cmake --build build --parallel "$(nproc)" ${1:+--target "$@"}
