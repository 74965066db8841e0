#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (build-fuzz/: ASan + UBSan) and runs
# each for FUZZ_SECONDS (default 60) from its committed seed corpus in
# fuzz/corpus/<target>/ (new inputs go to a scratch copy, not the repo). A crash
# fails the script and leaves its input in build-fuzz/artifacts/: add that
# input to the tests and the corpus when fixing it.
# With --build-dir DIR it runs the targets already built there (scripts/
# sanitize.sh builds them in build-asan/) instead of building its own.
set -euo pipefail
cd "$(dirname "$0")/.."
build=build-fuzz
targets="manifest rig_definition measurements image obj rig calibration"
if [ "${1:-}" = "--build-dir" ]; then
  build=${2:?fuzz: --build-dir needs a folder}
  for target in $targets; do
    [ -x "$build/fuzz/fuzz_$target" ] || { echo "fuzz: $build/fuzz/fuzz_$target not built (scripts/sanitize.sh builds it)" >&2; exit 1; }
  done
fi
command -v clang++ >/dev/null 2>&1 || { echo "fuzz: clang++ not installed (apt-get install clang)" >&2; exit 1; }
seconds=${FUZZ_SECONDS:-60}
if [ "$build" = build-fuzz ]; then
  flags="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g -O1"
  cmake -S . -B build-fuzz -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
    -DCMAKE_BUILD_TYPE=Debug -DLIDCAL_BUILD_FUZZERS=ON -DLIDCAL_BUILD_TESTS=OFF \
    -DLIDCAL_BUILD_BENCH=OFF -DLIDCAL_WITH_DLIB=OFF \
    -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_C_FLAGS="$flags" \
    -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" >/dev/null
  cmake --build build-fuzz -j"${JOBS:-2}" --target fuzzers
fi
mkdir -p "$build/artifacts"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
status=0
for target in $targets; do
  work="$build/corpus_$target"
  mkdir -p "$work"
  echo "fuzz: $target for ${seconds}s"
  if ! "$build/fuzz/fuzz_$target" "$work" "fuzz/corpus/$target" -max_total_time="$seconds" \
      -timeout=10 -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
      -artifact_prefix="$build/artifacts/${target}_" 2>"$build/fuzz_$target.log"; then
    echo "fuzz: $target FAILED; see $build/fuzz_$target.log and $build/artifacts/" >&2
    tail -40 "$build/fuzz_$target.log" >&2
    status=1
  else
    grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$build/fuzz_$target.log" | tr '\n' ' '
    echo
  fi
done
exit $status
