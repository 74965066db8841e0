// A lid's confidence from its quality figures, and the words that say why
// it is low (lids.h).
#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <string>
#include <vector>

#include "lidcal/measure/lids.h"

namespace lidcal::measure {

namespace {

// LidConfidence's factors (see lids.h); ConfidenceWhy names the weak ones.
struct ConfidenceFactors {
  double support, edge, fit, plausibility, stability, agreement;
};
// The scatter that counts fully against a lid: 3 px on an iris up to
// kScatterIrisPx in radius (the samples' 14 px/mm), the same share of the
// radius on a larger one.
constexpr double kScatterPx = 3, kScatterIrisPx = 82;

ConfidenceFactors FactorsOf(const LidQuality& f, double iris_radius_px) {
  const double rms_px = f.fit_rms_r * iris_radius_px;
  const double scale_px = kScatterPx * std::max(1.0, iris_radius_px / kScatterIrisPx);
  const double strength = std::max(1e-6, f.strength);
  const double shift_px = std::max(0.0, f.rescale_shift_r) * iris_radius_px;
  const double spread_px = std::max(0.0, f.readings_spread_r) * iris_radius_px;
  return {f.support,
          std::min(strength, 1 / strength),
          std::exp(-(rms_px / scale_px) * (rms_px / scale_px)),
          f.plausibility,
          std::exp(-(shift_px / scale_px) * (shift_px / scale_px)),
          std::exp(-(spread_px / scale_px) * (spread_px / scale_px))};
}

// printf into a string: one factor's words, short.
[[gnu::format(printf, 1, 2)]] std::string Printed(const char* format, ...) {
  char buf[200];
  std::va_list args;
  va_start(args, format);
  std::vsnprintf(buf, sizeof buf, format, args);
  va_end(args);
  return buf;
}

}  // namespace

double LidConfidence(const LidQuality& f, double iris_radius_px) {
  const ConfidenceFactors k = FactorsOf(f, iris_radius_px);
  return k.support * k.edge * k.fit * k.plausibility * k.stability * k.agreement;
}

std::string ConfidenceWhy(const LidQuality& f, double iris_radius_px) {
  const ConfidenceFactors k = FactorsOf(f, iris_radius_px);
  struct Factor {
    double value;
    std::string words;
  };
  std::vector<Factor> factors{
      {k.support, Printed("%.0f %% of the columns near the tip carry a margin point (support %.2f)",
                          100 * f.support, f.support)},
      {k.edge, Printed("the edge there is %.2f of a typical margin edge, %s (%.2f)", f.strength,
                       f.strength < 1 ? "weak" : "strong as a glare's or a frame's", k.edge)},
      {k.fit, Printed("the margin scatters %.1f px rms about the tip's curve (fit %.2f)",
                      f.fit_rms_r * iris_radius_px, k.fit)},
      {k.plausibility,
       Printed("it lies beyond an open eye's limits (plausibility %.2f)", k.plausibility)}};
  if (f.rescale_shift_r >= 0)
    factors.push_back(
        {k.stability, Printed("found again on a reduced copy of the eye, the margin moves %.1f px "
                              "(stability %.2f)",
                              f.rescale_shift_r * iris_radius_px, k.stability)});
  if (f.readings_spread_r >= 0)
    factors.push_back(
        {k.agreement, Printed("read again mirrored and reduced, the margin's readings lie up to "
                              "%.1f px from their median (agreement %.2f)",
                              f.readings_spread_r * iris_radius_px, k.agreement)});
  std::stable_sort(factors.begin(), factors.end(),
                   [](const Factor& a, const Factor& b) { return a.value < b.value; });
  constexpr double kWeak = 0.75;
  std::string out;
  for (size_t i = 0; i < factors.size(); ++i) {
    const bool weak = factors[i].value < kWeak;
    if (!weak && (i >= 2 || factors[0].value < kWeak)) break;
    out += (out.empty() ? "" : "; ") + factors[i].words;
  }
  return out;
}

}  // namespace lidcal::measure
