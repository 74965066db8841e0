#!/usr/bin/env bash
# The test suite again, built with clang, AddressSanitizer and
# UndefinedBehaviorSanitizer (build-asan/, Debug, -O1): any report fails it.
# The same build holds the libFuzzer targets (the code carries libFuzzer's
# coverage instrumentation, which the tests do not use), so that
# `scripts/fuzz.sh --build-dir build-asan` runs them without a second build
# of the libraries. The session renderer that draws the tests' photos (test
# tooling) is built without the sanitizers (render/CMakeLists.txt). CI runs it after scripts/test.sh (which also did the
# setup, clang included).
set -euo pipefail
cd "$(dirname "$0")/.."
command -v clang++ >/dev/null 2>&1 || { echo "sanitize: clang++ not installed (apt-get install clang)" >&2; exit 1; }
flags="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -O1"
cmake -S . -B build-asan -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_BUILD_TYPE=Debug -DLIDCAL_BUILD_BENCH=OFF -DLIDCAL_WITH_DLIB=OFF -DLIDCAL_BUILD_FUZZERS=ON \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_C_FLAGS="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DLIDCAL_RENDERER_FLAGS="-fno-sanitize=all;-fno-sanitize-coverage=inline-8bit-counters,indirect-calls,trace-cmp,pc-table;-O2" >/dev/null
cmake --build build-asan -j"${JOBS:-2}"
cmake --build build-asan -j"${JOBS:-2}" --target fuzzers
# The export test's glTF validator, as test.sh installs it.
if [ -d build/npm/node_modules ] && [ ! -e build-asan/npm ]; then ln -s ../build/npm build-asan/npm; fi
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# render/ground_truth checks the test renderer itself (not product code) and is
# by far the slowest under ASan (3.6 min of 6); blender/addon checks the
# Python add-on in Blender, where the sanitizers see only the test's own
# harness. Both run in test.sh only.
# LeakSanitizer's stop-the-world tracer itself sometimes segfaults at a
# test's exit, after every test in it passed ("Tracer caught signal 11";
# google/sanitizers#1353, intermittent). Only then, and only when no
# sanitizer reported anything, the failed tests run once more and must pass.
log=build-asan/ctest.log
if ! ctest --test-dir build-asan --output-on-failure -j"${JOBS:-2}" \
  -E '^(render/ground_truth|blender/addon)$' 2>&1 | tee "$log"; then
  if grep -q 'Tracer caught signal' "$log" &&
    ! grep -qE 'ERROR: (AddressSanitizer|LeakSanitizer: detected)|runtime error:' "$log"; then
    echo "sanitize: LeakSanitizer's tracer crashed at exit (not a report); the failed tests once more" >&2
    ctest --test-dir build-asan --output-on-failure --rerun-failed
  else
    exit 1
  fi
fi
