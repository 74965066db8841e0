#!/usr/bin/env bash
# Install and package checks (CI, after scripts/test.sh has built build/):
#  1. `cmake --install` into a scratch prefix, then a small consumer project
#     (tests/consumer) finds lidcal's CMake package, builds against the
#     installed libraries and headers, and runs;
#  2. `cpack -G DEB` makes the Debian package, `apt-get install ./lidcal_*.deb`
#     installs it with its dependencies, and `lidcal --help` works from PATH.
set -euo pipefail
cd "$(dirname "$0")/.."
prefix=$(mktemp -d)
trap 'rm -rf "$prefix" build-consumer' EXIT
cmake --install build --prefix "$prefix" >/dev/null
cmake -S tests/consumer -B build-consumer -DCMAKE_PREFIX_PATH="$prefix" >/dev/null
cmake --build build-consumer -j"${JOBS:-2}" >/dev/null
./build-consumer/lidcal_consumer
(cd build && rm -f lidcal_*.deb && cpack -G DEB >/dev/null)
deb=$(ls build/lidcal_*.deb)
sudo=""
[ "$(id -u)" -ne 0 ] && sudo="sudo"
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q "./$deb" >/dev/null
command -v lidcal
lidcal --help >/dev/null
lidcal --version
echo "package check: consumer built and ran; $(basename "$deb") installed; lidcal --help works from PATH"
