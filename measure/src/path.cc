#include "path.h"

#include <algorithm>
#include <cstdlib>

namespace lidcal::measure::detail {

std::vector<int> BestPath(const cv::Mat& score, const std::vector<int>& cols,
                          const std::vector<int>& lo, const std::vector<int>& hi, int max_jump,
                          double penalty) {
  const size_t n = cols.size();
  // One flat table per quantity, holding each sampled column's rows lo..hi
  // only (column j's row r at begin[j] + r - lo[j]): this runs for every
  // hypothesis of every lid, and a table of every row was mostly untouched
  // rows to allocate and fill (measure_speed).
  std::vector<size_t> begin(n + 1, 0);
  for (size_t j = 0; j < n; ++j) {
    if (lo[j] > hi[j]) return {};
    begin[j + 1] = begin[j] + static_cast<size_t>(hi[j] - lo[j] + 1);
  }
  std::vector<double> value(begin[n], -1e30);
  std::vector<int> from(begin[n], -1);
  // The best predecessor of each row r is the best of two sliding windows of
  // the previous column: rows q <= r, by before[q] + penalty·q, and rows
  // q >= r, by before[q] − penalty·q, each kept as a queue of its candidates
  // in falling order, so each row costs a constant, not one comparison per
  // allowed step. The winner's value is recomputed as before[q] −
  // penalty·|r − q|; of equal values the lower row wins.
  const int jump = std::max(0, max_jump);
  std::vector<int> queue(
      begin[n] > 0 ? static_cast<size_t>(*std::max_element(hi.begin(), hi.end()) + 2) : 0);
  std::vector<int> left_of(queue.size()), right_of(queue.size());
  for (size_t j = 0; j < n; ++j) {
    // Indexed by row: here[r] for lo[j] <= r <= hi[j], before[q] for
    // lo[j - 1] <= q <= hi[j - 1].
    double* here = value.data() + begin[j] - lo[j];
    int* link = from.data() + begin[j] - lo[j];
    if (j == 0) {
      for (int r = lo[j]; r <= hi[j]; ++r) here[r] = score.at<float>(r, 0);
      continue;
    }
    const double* before = value.data() + begin[j - 1] - lo[j - 1];
    const int plo = lo[j - 1], phi = hi[j - 1];
    const auto left_key = [&](int q) { return before[q] + penalty * q; };
    const auto right_key = [&](int q) { return before[q] - penalty * q; };
    // Rows q <= r (within jump), r rising: a new row drops the queue's
    // weaker tail; of equal keys the older, lower row stays ahead.
    size_t head = 0, tail = 0;
    int next = plo;
    for (int r = lo[j]; r <= hi[j]; ++r) {
      for (; next <= std::min(phi, r); ++next) {
        const double k = left_key(next);
        while (tail > head && left_key(queue[tail - 1]) < k) --tail;
        queue[tail++] = next;
      }
      while (tail > head && queue[head] < r - jump) ++head;
      left_of[static_cast<size_t>(r)] = tail > head ? queue[head] : -1;
    }
    // Rows q >= r (within jump), r falling: of equal keys the newer, lower
    // row replaces the older.
    head = tail = 0;
    next = phi;
    for (int r = hi[j]; r >= lo[j]; --r) {
      for (; next >= std::max(plo, r); --next) {
        const double k = right_key(next);
        while (tail > head && right_key(queue[tail - 1]) <= k) --tail;
        queue[tail++] = next;
      }
      while (tail > head && queue[head] > r + jump) ++head;
      right_of[static_cast<size_t>(r)] = tail > head ? queue[head] : -1;
    }
    for (int r = lo[j]; r <= hi[j]; ++r) {
      const int a = left_of[static_cast<size_t>(r)], b = right_of[static_cast<size_t>(r)];
      if (a < 0 && b < 0) continue;
      const double va = a < 0 ? -1e30 : before[a] - penalty * (r - a);
      const double vb = b < 0 ? -1e30 : before[b] - penalty * (b - r);
      const bool take_b = b >= 0 && (a < 0 || vb > va);
      // Only unreached rows in reach: this row is not reached either.
      if (!((take_b ? vb : va) > -1e30)) continue;
      here[r] = (take_b ? vb : va) + score.at<float>(r, static_cast<int>(j));
      link[r] = take_b ? b : a;
    }
  }
  std::vector<int> path(n, -1);
  const auto last = value.begin() + static_cast<long>(begin[n - 1]);
  const auto top = std::max_element(last, value.end());
  if (*top <= -1e29) return {};
  path[n - 1] = lo[n - 1] + static_cast<int>(top - last);
  for (size_t j = n - 1; j > 0; --j) {
    path[j - 1] = from[begin[j] + static_cast<size_t>(path[j] - lo[j])];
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
