#!/usr/bin/env bash
# Install, build, and pass every test: the GoogleTest suites through CTest, then each libFuzzer
# target for a short bounded time under ASan and UBSan (FUZZ_SECONDS each, default 10).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
# A private cache, so the tests neither use nor disturb the user's cached default skull.
export XDG_CACHE_HOME="$PWD/build/test-cache"
(cd build && ctest --output-on-failure --parallel "$(nproc)" --timeout 1200)
FUZZ_SECONDS="${FUZZ_SECONDS:-10}" bash scripts/fuzz.sh
