// Private to lidcal::measure: the best path of a lid's edge across the
// sampled columns of its evidence (Viterbi).
#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace lidcal::measure::detail {

// The row path maximising Σ score − penalty·|Δrow| with |Δrow| ≤ max_jump
// between neighbouring columns; column j of `score` is sampled column j of
// `cols`, and its rows are limited to [lo[j], hi[j]]. Returns one row per
// column, or an empty vector when a column has no rows or no path meets the
// limits.
std::vector<int> BestPath(const cv::Mat& score, const std::vector<int>& cols,
                          const std::vector<int>& lo, const std::vector<int>& hi, int max_jump,
                          double penalty);

// BestPath with a bending penalty as well: a second-order path whose state
// is a column's row and the step that reached it. Between neighbouring
// columns the step may change by one row for free (rows are integers, so a
// sloped straight margin changes its step now and then); each row of change
// beyond that costs `bending`. Maximises Σ score − penalty·|Δrow| −
// bending·max(0, |Δ²row| − 1). The first column's step is free.
std::vector<int> BestSmoothPath(const cv::Mat& score, const std::vector<int>& cols,
                                const std::vector<int>& lo, const std::vector<int>& hi,
                                int max_jump, double penalty, double bending);

// Widens the row limits [lo[j], hi[j]] by the fewest rows that let a path
// with |Δrow| ≤ max_jump through (each column keeps a row within reach of the
// rows the path can have reached in the one before). Limits a path can meet
// are left as they are; so is everything from a column with lo > hi on.
void LetAPathThrough(int max_jump, std::vector<int>* lo, std::vector<int>* hi);

// Holds column `at` to the rows [pin_lo, pin_hi] and opens a corridor to it:
// walking away from it on both sides, each column's limits are widened to the
// nearest row a path with |Δrow| ≤ max_jump from the pin can have, until they
// meet the rows it can have. A pin outside a template's band then still holds.
void HoldThrough(int max_jump, size_t at, int pin_lo, int pin_hi, std::vector<int>* lo,
                 std::vector<int>* hi);

}  // namespace lidcal::measure::detail
