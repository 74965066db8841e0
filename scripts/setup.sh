#!/usr/bin/env bash
# Installs every Debian 12 package lidcal needs to build, test and benchmark.
# Idempotent: packages already installed are left alone. Installing needs root:
# as another user it uses sudo when there is one, and otherwise prints the
# apt-get line to run and exits non-zero.
# With --test it also installs clang and its runtimes (scripts/fuzz.sh) and tries
# Debian's chromium (the report's headless-browser test) and blender (the
# add-on's test in real Blender); those two are optional: one that cannot be
# installed makes its test skip.
set -euo pipefail
with_test_extras=0
[ "${1:-}" = "--test" ] && with_test_extras=1

PACKAGES=(
  build-essential cmake pkg-config
  libopencv-dev opencv-data          # image I/O, calib3d, cascades
  libjpeg-dev                        # strict JPEG decoding (truncation is an error)
  libapriltag-dev                    # AprilTag 3 (library + image utils)
  libceres-dev libeigen3-dev         # least-squares fit
  nlohmann-json3-dev libcli11-dev    # JSON, command line
  libgtest-dev libgmock-dev libbenchmark-dev
  libdlib-dev libdlib-data           # optional eye locator (LIDCAL_WITH_DLIB); model: non-commercial
  libtinygltf-dev                    # glTF 2.0 export of the morph targets
)

OPTIONAL=()
if [ "$with_test_extras" -eq 1 ]; then
  PACKAGES+=(clang libclang-rt-14-dev)  # the libFuzzer targets (scripts/fuzz.sh)
  OPTIONAL+=(chromium blender)
fi

installed() { dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"; }
missing=()
for p in "${PACKAGES[@]}"; do installed "$p" || missing+=("$p"); done
missing_optional=()
for p in "${OPTIONAL[@]}"; do installed "$p" || missing_optional+=("$p"); done

if [ ${#missing[@]} -eq 0 ] && [ ${#missing_optional[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages are installed"
  exit 0
fi

line="apt-get install -y --no-install-recommends ${missing[*]}"
as_root=()
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then
    as_root=(sudo)
  elif [ ${#missing[@]} -eq 0 ]; then
    echo "setup: optional ${missing_optional[*]} not installed (needs root); its tests will skip" >&2
    exit 0
  else
    echo "setup: these packages are missing; as root, run:" >&2
    echo "  apt-get update && $line" >&2
    exit 1
  fi
fi
"${as_root[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -qq
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  # shellcheck disable=SC2086
  "${as_root[@]}" env DEBIAN_FRONTEND=noninteractive $line
fi
for p in "${missing_optional[@]}"; do
  echo "setup: installing (optional) $p"
  "${as_root[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
    "$p" || echo "setup: could not install $p; the tests that need it will skip" >&2
done
