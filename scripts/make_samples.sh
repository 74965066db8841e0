#!/usr/bin/env bash
# Regenerates sample_images/ from fixed seeds (byte-identical on Debian 12).
set -euo pipefail
cd "$(dirname "$0")/.."
render=./build/render/lidcal-render
[ -x "$render" ] || bash scripts/build.sh
rm -rf sample_images/checkerboard_s1 sample_images/apriltag_s2
"$render" -o sample_images/checkerboard_s1 --seed 1 --board checkerboard \
  --rig-definition ../rig/rig_def.json
"$render" -o sample_images/apriltag_s2 --seed 2 --board apriltag --head-motion-mm 0.3 --no-rois \
  --rig-definition ../rig/rig_def.json
rm -rf sample_images/rig
"$render" --sample-rig -o sample_images/rig
