#!/usr/bin/env bash
# Set up, build and run the whole test suite (ctest).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --test
bash scripts/build.sh
# Khronos' glTF validator for the export test (npm registry); optional: without
# it that check skips.
if command -v npm >/dev/null 2>&1; then
  npm install --silent --no-audit --no-fund --prefix build/npm gltf-validator@2.0.0-dev.3.10 ||
    echo "test: gltf-validator not installed; the glTF validation skips" >&2
fi
ctest --test-dir build --output-on-failure -j"${JOBS:-2}"
