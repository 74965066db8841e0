// Shared by the measure benches: the measure issue's confidence bar. The
// low-confidence warning (LidMargin::confidence < kLowConfidence) must fire on
// at most 10 % of the lids within 3 px of the truth and on at least 80 % of
// those off by more than 6 px. Printed with it, free of the threshold: how
// well the confidence tells those two kinds of lid apart (the area under its
// ROC curve), and how many of the wrong lids a warning that fired on 10 % of
// the right ones would catch.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "lidcal/measure/measure.h"

namespace lidcal::bench {

struct ConfidenceTally {
  int good = 0, good_flagged = 0, bad = 0, bad_flagged = 0;
  std::vector<double> good_confidence, bad_confidence;

  // One measured lid: its confidence and its error (px, by the bench's own
  // definition of a lid's error).
  void Add(double confidence, double error_px) {
    const bool flagged = confidence < measure::kLowConfidence;
    if (error_px <= 3) {
      ++good;
      good_flagged += flagged;
      good_confidence.push_back(confidence);
    } else if (error_px > 6) {
      ++bad;
      bad_flagged += flagged;
      bad_confidence.push_back(confidence);
    }
  }

  // The chance that a lid off by more than 6 px has a lower confidence than
  // one within 3 px (ties count half): 0.5 tells nothing, 1 separates them.
  double RocArea() const {
    double wins = 0;
    for (double b : bad_confidence)
      for (double g : good_confidence) wins += b < g ? 1.0 : b == g ? 0.5 : 0.0;
    return wins /
           static_cast<double>(std::max<size_t>(1, good_confidence.size() * bad_confidence.size()));
  }

  // The share of the lids off by more than 6 px under the confidence that
  // the lowest `share` of the lids within 3 px lie under.
  double CaughtAt(double share) const {
    if (good_confidence.empty()) return NAN;
    std::vector<double> g = good_confidence;
    std::sort(g.begin(), g.end());
    const double at = g[static_cast<size_t>(share * static_cast<double>(g.size() - 1))];
    return static_cast<double>(std::count_if(bad_confidence.begin(), bad_confidence.end(),
                                             [&](double b) { return b < at; })) /
           static_cast<double>(std::max<size_t>(1, bad_confidence.size()));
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
    if (good > 0 && bad > 0)
      std::printf(
          "\nfree of the threshold: area under the confidence's ROC curve (lids off by more "
          "than 6 px against those within 3 px) %.3f; a warning that fired on 10 %% of the lids "
          "within 3 px would catch %.0f %% of those off by more than 6 px\n",
          RocArea(), 100 * CaughtAt(0.1));
  }
};

}  // namespace lidcal::bench
