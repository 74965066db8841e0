#!/usr/bin/env bash
# The main job on sample_images/: set up, build, then run lidcal on every sample
# session. (Until the calib/measure/fit stages land this validates each session
# and prints what it holds; see README.md.)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
for session in sample_images/*/session.json; do
  echo "== $session"
  ./build/cli/lidcal check "$session"
done
