#!/usr/bin/env bash
# The main job: install, build, and run the demo planning session on the default skull (libcgal-demo's
# real CT), headless: out/scene.glb (the plan for review), out/*.png (before, cut, after), out/report.json.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh skullcut
build/bin/skullcut demo -o out
echo "demo: wrote out/scene.glb, out/before.png, out/cut.png, out/after.png, out/after-skull.png, out/after-vault.png, out/chin.stl, out/report.json"
