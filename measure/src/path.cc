#include "path.h"

#include <algorithm>
#include <cstdlib>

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
  // The penalty of a step of d rows, d = -max_jump..max_jump (the same
  // products as penalty * |d|, once).
  std::vector<double> step_cost(static_cast<size_t>(2 * std::max(0, max_jump) + 1));
  for (int d = -max_jump; d <= max_jump; ++d)
    step_cost[static_cast<size_t>(d + max_jump)] = penalty * std::abs(d);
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
      // Branch-free (the first best on a tie): which predecessor wins depends
      // on the evidence, and a mispredicted branch per candidate cost more
      // than the comparison (measure_speed).
      for (int q = std::max(lo[j - 1], r - max_jump); q <= std::min(hi[j - 1], r + max_jump); ++q) {
        const double v = before[q] - step_cost[static_cast<size_t>(r - q + max_jump)];
        const bool better = v > best;
        best = better ? v : best;
        best_r = better ? q : best_r;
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

namespace {

// For the steps' values w[0..m) (step d − max_jump at index d), the best
// w[d'] − bending·max(0, |d − d'| − 1) for every d, and the d' it came from:
// a dilation by one (the free change), then the L1 distance transform's two
// linear passes.
void BendSteps(const double* w, int m, double bending, double* out, int* arg) {
  for (int d = 0; d < m; ++d) {
    out[d] = w[d];
    arg[d] = d;
    if (d > 0 && w[d - 1] > out[d]) out[d] = w[d - 1], arg[d] = d - 1;
    if (d + 1 < m && w[d + 1] > out[d]) out[d] = w[d + 1], arg[d] = d + 1;
  }
  for (int d = 1; d < m; ++d)
    if (out[d - 1] - bending > out[d]) out[d] = out[d - 1] - bending, arg[d] = arg[d - 1];
  for (int d = m - 2; d >= 0; --d)
    if (out[d + 1] - bending > out[d]) out[d] = out[d + 1] - bending, arg[d] = arg[d + 1];
}

}  // namespace

std::vector<int> BestSmoothPath(const cv::Mat& score, const std::vector<int>& cols,
                                const std::vector<int>& lo, const std::vector<int>& hi,
                                int max_jump, double penalty, double bending) {
  constexpr double kNone = -1e30;
  const size_t n = cols.size();
  if (n == 0 || max_jump < 0 || lo.size() < n || hi.size() < n) return {};
  const int m = 2 * max_jump + 1;  // steps −max_jump..max_jump
  // Only the rows within each column's limits are kept: column j's cells
  // start at offset[j], row r's at offset[j] + (r − lo[j])·m, one per step.
  std::vector<size_t> offset(n + 1, 0);
  for (size_t j = 0; j < n; ++j) {
    if (lo[j] > hi[j] || lo[j] < 0 || hi[j] >= score.rows) return {};
    offset[j + 1] = offset[j] + static_cast<size_t>(hi[j] - lo[j] + 1) * static_cast<size_t>(m);
  }
  const auto cell = [&](size_t j, int r) {
    return offset[j] + static_cast<size_t>(r - lo[j]) * static_cast<size_t>(m);
  };
  // value[cell(j, r) + d]: the best path ending at row r of column j, reached
  // by step d − max_jump; from[…]: the step index it came by.
  std::vector<double> value(offset[n], kNone);
  std::vector<int> from(offset[n], -1);
  std::vector<double> bent;  // column j − 1's values, steps bent
  std::vector<int> bent_arg;
  for (size_t j = 0; j < n; ++j) {
    if (j > 0) {
      bent.assign(offset[j] - offset[j - 1], kNone);
      bent_arg.assign(offset[j] - offset[j - 1], -1);
      for (int q = lo[j - 1]; q <= hi[j - 1]; ++q) {
        const size_t at = cell(j - 1, q);
        BendSteps(&value[at], m, bending, &bent[at - offset[j - 1]], &bent_arg[at - offset[j - 1]]);
      }
    }
    for (int r = lo[j]; r <= hi[j]; ++r) {
      const double s = score.at<float>(r, static_cast<int>(j));
      const size_t here = cell(j, r);
      if (j == 0) {
        std::fill(value.begin() + static_cast<long>(here),
                  value.begin() + static_cast<long>(here) + m, s);
        continue;
      }
      for (int d = 0; d < m; ++d) {
        const int q = r - (d - max_jump);
        if (q < lo[j - 1] || q > hi[j - 1]) continue;
        const size_t at = cell(j - 1, q) - offset[j - 1] + static_cast<size_t>(d);
        if (bent[at] <= kNone / 2) continue;
        value[here + static_cast<size_t>(d)] = bent[at] + s - penalty * std::abs(d - max_jump);
        from[here + static_cast<size_t>(d)] = bent_arg[at];
      }
    }
  }
  const auto last = value.begin() + static_cast<long>(offset[n - 1]);
  const auto best = std::max_element(last, value.end());
  if (best == value.end() || *best <= kNone / 2) return {};
  const size_t k = static_cast<size_t>(best - last);
  std::vector<int> path(n, -1);
  int r = lo[n - 1] + static_cast<int>(k / static_cast<size_t>(m));
  int d = static_cast<int>(k % static_cast<size_t>(m));
  for (size_t j = n - 1;; --j) {
    path[j] = r;
    if (j == 0) break;
    const int d_before = from[cell(j, r) + static_cast<size_t>(d)];
    if (d_before < 0) return {};
    r -= d - max_jump;
    d = d_before;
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

void HoldThrough(int max_jump, size_t at, int pin_lo, int pin_hi, std::vector<int>* lo,
                 std::vector<int>* hi) {
  const size_t n = std::min(lo->size(), hi->size());
  if (at >= n || pin_lo > pin_hi) return;
  (*lo)[at] = pin_lo;
  (*hi)[at] = pin_hi;
  for (int dir : {-1, 1}) {
    long reach = 0;
    for (long j = static_cast<long>(at) + dir; j >= 0 && j < static_cast<long>(n); j += dir) {
      reach += max_jump;
      int& l = (*lo)[static_cast<size_t>(j)];
      int& h = (*hi)[static_cast<size_t>(j)];
      const long r_lo = pin_lo - reach, r_hi = pin_hi + reach;
      if (r_hi >= l && r_lo <= h) break;  // the pin is within reach of these rows
      if (r_hi < l)
        l = static_cast<int>(r_hi);
      else
        h = static_cast<int>(r_lo);
    }
  }
}

}  // namespace lidcal::measure::detail
