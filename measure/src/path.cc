#include "path.h"

#include <algorithm>

namespace lidcal::measure::detail {

std::vector<int> BestPath(const cv::Mat& score, const std::vector<int>& cols,
                          const std::vector<int>& lo, const std::vector<int>& hi, int max_jump,
                          double penalty) {
  const size_t n = cols.size();
  const size_t rows = static_cast<size_t>(score.rows);
  // One flat table per quantity (column-major by sampled column): this runs
  // for every hypothesis of every lid.
  std::vector<double> value(n * rows, -1e30);
  std::vector<int> from(n * rows, -1);
  for (size_t j = 0; j < n; ++j) {
    if (lo[j] > hi[j]) return {};
    double* here = &value[j * rows];
    const double* before = j > 0 ? &value[(j - 1) * rows] : nullptr;
    int* link = &from[j * rows];
    for (int r = lo[j]; r <= hi[j]; ++r) {
      const double s = score.at<float>(r, static_cast<int>(j));
      if (j == 0) {
        here[r] = s;
        continue;
      }
      double best = -1e30;
      int best_r = -1;
      for (int q = std::max(lo[j - 1], r - max_jump); q <= std::min(hi[j - 1], r + max_jump); ++q) {
        const double v = before[q] - penalty * std::abs(r - q);
        if (v > best) {
          best = v;
          best_r = q;
        }
      }
      if (best_r < 0) continue;
      here[r] = best + s;
      link[r] = best_r;
    }
  }
  std::vector<int> path(n, -1);
  const auto last = value.begin() + static_cast<long>((n - 1) * rows);
  path[n - 1] = static_cast<int>(std::max_element(last, value.end()) - last);
  if (last[path[n - 1]] <= -1e29) return {};
  for (size_t j = n - 1; j > 0; --j) {
    path[j - 1] = from[j * rows + static_cast<size_t>(path[j])];
    if (path[j - 1] < 0) return {};
  }
  return path;
}

void LetAPathThrough(int max_jump, std::vector<int>* lo, std::vector<int>* hi) {
  int a = 0, b = 0;  // the rows a path can have reached in the previous column
  for (size_t j = 0; j < lo->size() && j < hi->size(); ++j) {
    int& l = (*lo)[j];
    int& h = (*hi)[j];
    if (l > h) return;
    if (j == 0) {
      a = l;
      b = h;
      continue;
    }
    const int reach_lo = a - max_jump, reach_hi = b + max_jump;
    l = std::min(l, reach_hi);
    h = std::max(h, reach_lo);
    a = std::max(l, reach_lo);
    b = std::min(h, reach_hi);
  }
}

}  // namespace lidcal::measure::detail
