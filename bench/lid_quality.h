// Shared by the measure benches: one lid's quality figures (LidQuality) as a
// line of text, for LIDCAL_BENCH_QUALITY dumps that calibrate LidConfidence.
#pragma once

#include <cstdio>
#include <string>

#include "lidcal/measure/lids.h"

namespace lidcal::bench {

inline std::string QualityLine(const measure::LidMargin& m, double iris_radius_px) {
  const measure::LidQuality& q = m.quality;
  char b[400];
  std::snprintf(b, sizeof b,
                "support %.4f strength %.4f fit_rms_r %.5f roughness_r %.5f kept_share %.4f "
                "span_r %.3f height_z %.3f choice_ratio %.4f iris_confidence %.4f radius_px %.2f "
                "fissure_r %.3f tip_dx_r %.3f crossings %d pupil_found %d rescale_shift_r %.4f "
                "readings_spread_r %.4f confidence %.4f",
                q.support, q.strength, q.fit_rms_r, q.roughness_r, q.kept_share, q.span_r,
                q.height_z, q.choice_ratio, q.iris_confidence, iris_radius_px, q.fissure_r,
                q.tip_dx_r, q.crossings, q.pupil_found ? 1 : 0, q.rescale_shift_r,
                q.readings_spread_r, m.confidence);
  return b;
}

}  // namespace lidcal::bench
