// LidOptions::IsValid, the lid finder's one validation (lids.h), and the
// search window's reach the options give (lid_search.h).
#include <algorithm>
#include <cmath>
#include <string>

#include "lid_search.h"
#include "lidcal/measure/lids.h"

namespace lidcal::measure {

bool LidOptions::IsValid(std::string* why) const {
  const auto fail = [why](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(half_width_r > 1 && half_width_r < 6)) return fail("half_width_r must be in (1, 6)");
  if (!(upper_from_r < upper_to_r) || !(lower_from_r < lower_to_r))
    return fail("each search range needs from_r < to_r");
  if (!(smooth_sigma_r >= 0 && smooth_sigma_r < 0.2))
    return fail("smooth_sigma_r must be in [0, 0.2)");
  if (!(max_slope > 0.2 && max_slope <= 10)) return fail("max_slope must be in (0.2, 10]");
  if (!(slope_penalty >= 0 && slope_penalty < 10)) return fail("slope_penalty must be in [0, 10)");
  if (!(lower_bending >= 0 && lower_bending < 100))
    return fail("lower_bending must be in [0, 100)");
  if (!(min_edge_share > 0 && min_edge_share < 1)) return fail("min_edge_share must be in (0, 1)");
  if (!(tip_window_r > 0.1 && tip_window_r < 2)) return fail("tip_window_r must be in (0.1, 2)");
  if (!(tip_reach_r >= 0.5 && tip_reach_r <= 6)) return fail("tip_reach_r must be in [0.5, 6]");
  if (!(min_fissure_r >= 0 && min_fissure_r < 2)) return fail("min_fissure_r must be in [0, 2)");
  if (!(max_fissure_r > min_fissure_r && max_fissure_r <= 4))
    return fail("max_fissure_r must be in (min_fissure_r, 4]");
  if (hypotheses < 1 || hypotheses > 8) return fail("hypotheses must be in [1, 8]");
  if (!(upper_typical_r > -2 && upper_typical_r < 1))
    return fail("upper_typical_r must be in (-2, 1)");
  if (!(upper_spread_r > 0.05 && upper_spread_r < 5))
    return fail("upper_spread_r must be in (0.05, 5)");
  if (!(upper_ptotic_r >= upper_typical_r && upper_ptotic_r < 1))
    return fail("upper_ptotic_r must be in [upper_typical_r, 1)");
  if (!(lower_typical_r > -1 && lower_typical_r < 2))
    return fail("lower_typical_r must be in (-1, 2)");
  if (!(lower_spread_r > 0.05 && lower_spread_r < 5))
    return fail("lower_spread_r must be in (0.05, 5)");
  if (!(upper_smooth_r >= 0 && upper_smooth_r < 2) || !(lower_smooth_r >= 0 && lower_smooth_r < 2))
    return fail("upper_smooth_r and lower_smooth_r must be in [0, 2)");
  if (!(inner_support_share > 0 && inner_support_share <= 1))
    return fail("inner_support_share must be in (0, 1]");
  if (!(max_upper_above_r >= 0.5 && max_upper_above_r <= 4))
    return fail("max_upper_above_r must be in [0.5, 4]");
  if (!(retracted_upper_above_r >= max_upper_above_r && retracted_upper_above_r <= 4))
    return fail("retracted_upper_above_r must be in [max_upper_above_r, 4]");
  if (!(retracted_fissure_r >= max_fissure_r && retracted_fissure_r <= 5))
    return fail("retracted_fissure_r must be in [max_fissure_r, 5]");
  if (!(template_band_r > 0.01 && template_band_r < 1))
    return fail("template_band_r must be in (0.01, 1)");
  if (!(hold_pins_min_iris_confidence >= 0 && hold_pins_min_iris_confidence <= 1))
    return fail("hold_pins_min_iris_confidence must be in [0, 1]");
  if (!(fissure_edge_cost >= 0 && fissure_edge_cost < 5))
    return fail("fissure_edge_cost must be in [0, 5)");
  if (!(lower_band_px < 1e4)) return fail("lower_band_px must be a number under 10000");
  if (!(upper_band_px < 1e4)) return fail("upper_band_px must be a number under 10000");
  if (!(std::abs(head_roll_deg) <= 45)) return fail("head_roll_deg must be in [-45, 45]");
  if (margin != "globe" && margin != "lash") return fail("margin must be \"globe\" or \"lash\"");
  return true;
}

namespace detail {

SearchReachR LidSearchReachR(const LidOptions& options) {
  const double from = std::min(options.upper_from_r, options.lower_from_r);
  const double to = std::max(options.upper_to_r, options.lower_to_r);
  if (options.head_roll_deg == 0) return {options.half_width_r, -from, to};
  const double tall = std::max({std::abs(options.upper_from_r), std::abs(options.upper_to_r),
                                std::abs(options.lower_from_r), std::abs(options.lower_to_r)});
  const double d = std::hypot(options.half_width_r, tall);
  return {d, d, d};
}

}  // namespace detail

}  // namespace lidcal::measure
