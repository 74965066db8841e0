#!/usr/bin/env bash
# Regenerates sample_images/ from fixed seeds (byte-identical on Debian 12).
set -euo pipefail
cd "$(dirname "$0")/.."
render=./build/render/lidcal-render
[ -x "$render" ] || bash scripts/build.sh
rm -rf sample_images/checkerboard_s1 sample_images/apriltag_s2
# checkerboard_s1 names the sample rig (muscles placed by hand, as in the
# thesis); apriltag_s2 names a face mesh with open eyes, so that lidcal run
# places the muscles itself and the report's CG eye shows the fissure.
"$render" -o sample_images/checkerboard_s1 --seed 1 --board checkerboard \
  --rig-definition ../rig/rig_def.json
"$render" -o sample_images/apriltag_s2 --seed 2 --board apriltag --head-motion-mm 0.3 --no-rois \
  --mesh ../face_mesh/face.obj --eyeballs ../face_mesh/eyes.obj
rm -rf sample_images/face_mesh
"$render" --face-mesh -o sample_images/face_mesh
rm -rf sample_images/rig
"$render" --sample-rig -o sample_images/rig
