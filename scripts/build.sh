#!/usr/bin/env bash
# Configures and builds lidcal into build/ (Release, 2 parallel jobs by default).
# BUILD_TARGETS="lidcal ..." builds only those targets (and what they need).
set -euo pipefail
cd "$(dirname "$0")/.."
JOBS=${JOBS:-2}
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "$@"
if [ -n "${BUILD_TARGETS:-}" ]; then
  # shellcheck disable=SC2086 # a list of target names
  cmake --build build -j"$JOBS" --target ${BUILD_TARGETS}
else
  cmake --build build -j"$JOBS"
fi
