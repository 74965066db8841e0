#!/usr/bin/env bash
# The test suite again, built with AddressSanitizer and
# UndefinedBehaviorSanitizer (build-asan/, Debug, -O1): any report fails it.
# CI runs it after scripts/test.sh (which also did the setup).
set -euo pipefail
cd "$(dirname "$0")/.."
flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -O1"
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug -DLIDCAL_BUILD_BENCH=OFF -DLIDCAL_WITH_DLIB=OFF \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_C_FLAGS="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined"
cmake --build build-asan -j"${JOBS:-2}"
# The export test's glTF validator, as test.sh installs it.
if [ -d build/npm/node_modules ] && [ ! -e build-asan/npm ]; then ln -s ../build/npm build-asan/npm; fi
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# render/ground_truth checks the test renderer itself (not product code) and is
# by far the slowest under ASan (3.6 min of 6); blender/addon checks the
# Python add-on in Blender, where the sanitizers see only the test's own
# harness. Both run in test.sh only.
ctest --test-dir build-asan --output-on-failure -j"${JOBS:-2}" -E '^(render/ground_truth|blender/addon)$'

