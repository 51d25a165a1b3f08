#!/usr/bin/env bash
# The main job: install, build, and run skullcut on the default skull (libcgal-demo's real CT).
# Until the `demo` verb lands (issue 5) this meshes the default skull and prints what it is.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh skullcut
mkdir -p out
build/bin/skullcut mesh skull-ct --iso 2.9 --upsample 2 -o out/skull.ply
build/bin/skullcut info out/skull.ply
