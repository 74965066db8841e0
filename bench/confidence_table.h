// Shared by the measure benches: the measure issue's confidence bar. The
// low-confidence warning (LidMargin::confidence < kLowConfidence) must fire on
// at most 10 % of the lids within 3 px of the truth and on at least 80 % of
// those off by more than 6 px.
#pragma once

#include <algorithm>
#include <cstdio>

#include "lidcal/measure/measure.h"

namespace lidcal::bench {

struct ConfidenceTally {
  int good = 0, good_flagged = 0, bad = 0, bad_flagged = 0;

  // One measured lid: its confidence and its error (px, by the bench's own
  // definition of a lid's error).
  void Add(double confidence, double error_px) {
    const bool flagged = confidence < measure::kLowConfidence;
    if (error_px <= 3) {
      ++good;
      good_flagged += flagged;
    } else if (error_px > 6) {
      ++bad;
      bad_flagged += flagged;
    }
  }

  // The table and the bar's verdict; `what` says which lids and which error
  // (empty: nothing added to the table's heading). With no lid off by more than
  // 6 px, only the first half can be judged.
  void Print(const char* what) const {
    std::printf(
        "\n| confidence < %.2f fires on%s | lids |\n|---|---|\n| within 3 px | %d of %d (%.1f %%) "
        "|\n| off by more than 6 px | %d of %d (%.0f %%) |\n",
        measure::kLowConfidence, what, good_flagged, good, 100.0 * good_flagged / std::max(1, good),
        bad_flagged, bad, 100.0 * bad_flagged / std::max(1, bad));
    std::printf(
        "\nconfidence bar (fires on at most 10 %% of the lids within 3 px and at least 80 %% of "
        "those off by more than 6 px): %s\n",
        good_flagged > 0.1 * good || bad_flagged < 0.8 * bad ? "misses"
        : bad == 0 ? "meets on the good lids (none off by 6 px)"
                   : "meets");
  }
};

}  // namespace lidcal::bench
