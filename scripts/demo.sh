#!/usr/bin/env bash
# The main job on sample_images/: set up, build, then for every sample session
# check it and `lidcal run` it: calibrate the board, measure the lids in the
# gaze photos, fit the sample rig it names, validate it on the +-7.5 deg photos,
# and write report.html (out/<session>/); then fit, validate and drive the
# sample rig on the thesis's Table 4.2 displacements (out/rig/).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
# Only what the demo runs: the lidcal executable (not the tests and benches).
BUILD_TARGETS=lidcal bash scripts/build.sh
lidcal=./build/cli/lidcal
for session in sample_images/*/session.json; do
  name=$(basename "$(dirname "$session")")
  mkdir -p "out/$name"
  echo "== $session"
  "$lidcal" check "$session"
  "$lidcal" run "$(dirname "$session")" -o "out/$name"
done
echo "== sample rig, Table 4.2 displacements (MODEL.md section 6)"
mkdir -p out/rig
cat > out/rig/table42_measurements.json <<'JSON'
{"format": "lidcal.measurements/1",
 "images": [{"file": "up15", "gaze_deg": 15}, {"file": "dn15", "gaze_deg": -15},
            {"file": "up07", "gaze_deg": 7.5, "role": "validation"}],
 "displacements": [
  {"gaze_deg": 15, "left_upper_mm": [null, 1.8], "right_upper_mm": [null, 2.1], "left_lower_mm": [null, 1.2], "right_lower_mm": [null, 0.8]},
  {"gaze_deg": -15, "left_upper_mm": [null, -2.9], "right_upper_mm": [null, -3.0], "left_lower_mm": [null, -1.5], "right_lower_mm": [null, -1.4]},
  {"gaze_deg": 7.5, "left_upper_mm": [null, 0.9], "right_upper_mm": [null, 1.05], "left_lower_mm": [null, 0.6], "right_lower_mm": [null, 0.4]}]}
JSON
"$lidcal" fit out/rig/table42_measurements.json --rig-def sample_images/rig/rig_def.json -o out/rig/rig.json
"$lidcal" validate out/rig/rig.json out/rig/table42_measurements.json -o out/rig/validation.json
"$lidcal" deform out/rig/rig.json sample_images/rig/face.obj --gaze-deg 7.5 -o out/rig/face_up07.obj
echo "done: outputs in out/. The reports:"
for report in out/*/report.html; do echo "  $(pwd)/$report"; done
