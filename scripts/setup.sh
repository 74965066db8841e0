#!/usr/bin/env bash
# Installs every Debian 12 package lidcal needs to build, test and benchmark.
# Idempotent: packages already installed are left alone. Installing needs root:
# as another user it uses sudo when there is one, and otherwise prints the
# apt-get line to run and exits non-zero.
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config
  libopencv-dev opencv-data          # image I/O, calib3d, cascades
  libjpeg-dev                        # strict JPEG decoding (truncation is an error)
  libapriltag-dev                    # AprilTag 3 (library + image utils)
  libceres-dev libeigen3-dev         # least-squares fit
  nlohmann-json3-dev libcli11-dev    # JSON, command line
  libgtest-dev libgmock-dev libbenchmark-dev
  libdlib-dev libdlib-data           # optional eye locator (LIDCAL_WITH_DLIB); model: non-commercial
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages are installed"
  exit 0
fi

line="apt-get install -y --no-install-recommends ${missing[*]}"
as_root=()
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then
    as_root=(sudo)
  else
    echo "setup: these packages are missing; as root, run:" >&2
    echo "  apt-get update && $line" >&2
    exit 1
  fi
fi
echo "setup: installing ${missing[*]}"
"${as_root[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -qq
# shellcheck disable=SC2086
"${as_root[@]}" env DEBIAN_FRONTEND=noninteractive $line
