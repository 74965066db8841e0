#include "fissure.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "median.h"

namespace lidcal::measure::detail {
namespace {

// How far each canthus lies at least beside the iris centre's column, in iris
// radii: beyond the limbus by 0.1 R (about 0.6 mm of sclera or caruncle; the
// clinical graders' fissure ends lie at least 1.2 R out).
constexpr double kCanthusFromR = 1.1;
// How far a canthus may lie beyond the sampled columns (FissureEvidence::
// past_left, past_right), in iris radii: at side gaze the iris moves toward
// one canthus and the other can lie past the search's reach, with the lids
// still apart at its edge; held inside it, the template closed them on the
// sclera instead (a rendered eye at 20° side gaze, 7.5° up).
constexpr double kCanthusPastR = 1.0;

double Bump(double t, double skew, double full) {
  const double b = 4 * t * (1 - t);
  return (1 + skew * (2 * t - 1)) * (b + full * b * (1 - b));
}

constexpr int kParams = 10;
using Params = std::array<double, kParams>;

// The search's parameters: the canthi, each arc's row at the iris centre's
// column `xc` (so that moving a canthus leaves the arc's middle where it is),
// and each arc's skew and fullness.
double Rise(const FissureShape& s, double xc, bool upper) {
  const double t = std::clamp((xc - s.x_left) / (s.x_right - s.x_left), 0.0, 1.0);
  return upper ? Bump(t, s.upper_skew, s.upper_full) : Bump(t, s.lower_skew, s.lower_full);
}

Params ToParams(const FissureShape& s, double xc) {
  return {s.x_left,     s.y_left,     s.x_right,     s.y_right,    s.UpperAt(xc),
          s.upper_skew, s.upper_full, s.LowerAt(xc), s.lower_skew, s.lower_full};
}

FissureShape FromParams(const Params& p, double xc) {
  FissureShape s;
  s.x_left = p[0];
  s.y_left = p[1];
  s.x_right = p[2];
  s.y_right = p[3];
  s.upper_skew = p[5];
  s.upper_full = p[6];
  s.lower_skew = p[8];
  s.lower_full = p[9];
  const double t = std::clamp((xc - s.x_left) / (s.x_right - s.x_left), 0.0, 1.0);
  const double base = s.y_left + t * (s.y_right - s.y_left);
  const double ru = Rise(s, xc, true), rl = Rise(s, xc, false);
  s.upper_h = ru > 1e-6 ? (base - p[4]) / ru : -1;
  s.lower_h = rl > 1e-6 ? (p[7] - base) / rl : -1;
  return s;
}

// The objective, with the evidence already widened by a few rows (so that a
// template within them of an edge scores it) and the columns it samples.
class Objective {
 public:
  Objective(const FissureEvidence& e, const cv::Mat& upper, const cv::Mat& lower,
            std::vector<int> cols)
      : e_(e), upper_(upper), lower_(lower), cols_(std::move(cols)) {
    for (int j : cols_)
      if (std::abs(e_.x[static_cast<size_t>(j)] - e_.center.x) <= e_.radius) ++iris_cols_;
    if (cols_.size() > 1)
      col_spacing_ =
          (e_.x[static_cast<size_t>(cols_.back())] - e_.x[static_cast<size_t>(cols_.front())]) /
          static_cast<double>(cols_.size() - 1);
  }

  double operator()(const FissureShape& s) const {
    const double r = e_.radius;
    const double x_lo = e_.x.front(), x_hi = e_.x.back();
    // The iris lies inside the fissure, with sclera (or the caruncle) beside it:
    // each canthus at least kCanthusFromR iris radii beside the iris centre.
    if (!(s.x_left >= x_lo - (e_.past_left ? kCanthusPastR * r : 0) &&
          s.x_right <= x_hi + (e_.past_right ? kCanthusPastR * r : 0) &&
          s.x_left <= e_.center.x - kCanthusFromR * r &&
          s.x_right >= e_.center.x + kCanthusFromR * r))
      return -1e30;
    if (!(s.upper_h >= 0.05 * r && s.lower_h >= 0.05 * r)) return -1e30;
    if (std::abs(s.upper_skew) > 0.8 || std::abs(s.lower_skew) > 0.8) return -1e30;
    if (s.upper_full < -0.8 || s.upper_full > 1 || s.lower_full < -0.8 || s.lower_full > 1)
      return -1e30;
    if (s.y_left < e_.upper_row_min || s.y_left > e_.lower_row_max ||
        s.y_right < e_.upper_row_min || s.y_right > e_.lower_row_max)
      return -1e30;
    double sum = 0;
    for (int j : cols_) {
      const double x = e_.x[static_cast<size_t>(j)];
      if (!s.Covers(x)) continue;
      const int yu = static_cast<int>(std::lround(s.UpperAt(x)));
      const int yl = static_cast<int>(std::lround(s.LowerAt(x)));
      const double eu = yu >= e_.upper_row_min && yu <= e_.upper_row_max
                            ? static_cast<double>(upper_.at<float>(yu, j))
                            : 0.0;
      const double el = yl >= e_.lower_row_min && yl <= e_.lower_row_max
                            ? static_cast<double>(lower_.at<float>(yl, j))
                            : 0.0;
      sum += eu + el - 2 * e_.edge_cost;
    }
    // Past the window the arcs cost as columns with no edge would.
    const double past = std::max(0.0, x_lo - s.x_left) + std::max(0.0, s.x_right - x_hi);
    sum -= 2 * e_.edge_cost * past / col_spacing_;
    const double zu = UpperHeightZ((s.UpperAt(e_.center.x) - e_.center.y) / r, e_.upper_typical_r,
                                   e_.upper_ptotic_r, e_.upper_spread_r);
    const double zl =
        ((s.LowerAt(e_.center.x) - e_.center.y) / r - e_.lower_typical_r) / e_.lower_spread_r;
    // A 1σ deviation of one margin costs as much as an eighth of the iris's
    // columns of full-strength edge: the prior breaks near ties only.
    double z2 = zu * zu + zl * zl;
    for (const FissureEvidence::Pin& p : e_.upper_pins) {
      const double y = s.UpperAt(p.x);
      const double miss = std::max({0.0, p.lo - y, y - p.hi}) / e_.pin_px;
      z2 += std::min(miss * miss, 25.0);
    }
    return sum - 0.25 * iris_cols_ * 0.5 * z2;
  }

 private:
  const FissureEvidence& e_;
  const cv::Mat& upper_;
  const cv::Mat& lower_;
  std::vector<int> cols_;
  int iris_cols_ = 0;
  double col_spacing_ = 1;  // px between the sampled columns
};

// Compass search: try ± each parameter's step, move to the best improvement,
// halve every step when none improves, stop when the steps are 1/32 of their
// starting size (or after max_moves moves).
FissureShape Refine(const Objective& f, FissureShape start, double r, double xc) {
  Params p = ToParams(start, xc);
  double best = f(start);
  Params step = {0.25 * r, 0.15 * r, 0.25 * r, 0.15 * r, 0.15 * r, 0.3, 0.4, 0.15 * r, 0.3, 0.4};
  constexpr int kHalvings = 5, kMaxMoves = 300;
  for (int halvings = 0, moves = 0; halvings <= kHalvings && moves < kMaxMoves;) {
    Params move = p;
    double move_score = best;
    for (int i = 0; i < kParams; ++i) {
      for (double sign : {-1.0, 1.0}) {
        Params q = p;
        q[static_cast<size_t>(i)] += sign * step[static_cast<size_t>(i)];
        const double v = f(FromParams(q, xc));
        if (v > move_score + 1e-9) {
          move_score = v;
          move = q;
        }
      }
    }
    if (move_score > best) {
      // Hooke-Jeeves: keep going the way the move went while that pays.
      Params d;
      for (int i = 0; i < kParams; ++i)
        d[static_cast<size_t>(i)] = move[static_cast<size_t>(i)] - p[static_cast<size_t>(i)];
      p = move;
      best = move_score;
      ++moves;
      for (int k = 0; k < 8; ++k) {
        Params q = p;
        for (int i = 0; i < kParams; ++i) q[static_cast<size_t>(i)] += d[static_cast<size_t>(i)];
        const double v = f(FromParams(q, xc));
        if (!(v > best + 1e-9)) break;
        p = q;
        best = v;
      }
    } else {
      for (double& s : step) s *= 0.5;
      ++halvings;
    }
  }
  FissureShape out = FromParams(p, xc);
  out.score = best;
  return out;
}

}  // namespace

double FissureShape::UpperAt(double x) const {
  const double t = std::clamp((x - x_left) / (x_right - x_left), 0.0, 1.0);
  return y_left + t * (y_right - y_left) - upper_h * Bump(t, upper_skew, upper_full);
}

double FissureShape::LowerAt(double x) const {
  const double t = std::clamp((x - x_left) / (x_right - x_left), 0.0, 1.0);
  return y_left + t * (y_right - y_left) + lower_h * Bump(t, lower_skew, lower_full);
}

FissureShape FitFissure(const FissureEvidence& evidence, const std::vector<FissureShape>& starts) {
  FissureShape best;
  if (starts.empty() || evidence.x.size() < 2) return best;
  // Widen each edge by 2% of the iris radius (at least a row) up and down.
  const int k = std::max(1, static_cast<int>(std::lround(0.02 * evidence.radius)));
  const cv::Mat kernel = cv::Mat::ones(2 * k + 1, 1, CV_8U);
  cv::Mat upper, lower;
  cv::dilate(evidence.upper, upper, kernel);
  cv::dilate(evidence.lower, lower, kernel);
  // and add a wider, weaker halo (a vertical Gaussian of 0.05 R) so that a
  // template a few rows off an edge still feels it and is drawn to it.
  const double halo = std::max(1.0, 0.05 * evidence.radius);
  for (cv::Mat* m : {&upper, &lower}) {
    cv::Mat wide;
    cv::GaussianBlur(*m, wide, cv::Size(1, 2 * static_cast<int>(std::ceil(3 * halo)) + 1), 1e-3,
                     halo);
    *m = cv::max(*m, 0.5 * wide);
  }
  // About ten sampled columns per iris radius.
  const double spacing = (evidence.x.back() - evidence.x.front()) /
                         std::max<double>(1, static_cast<double>(evidence.x.size() - 1));
  const int stride = std::max(1, static_cast<int>(std::lround(0.1 * evidence.radius / spacing)));
  std::vector<int> cols;
  for (size_t j = 0; j < evidence.x.size(); j += static_cast<size_t>(stride))
    cols.push_back(static_cast<int>(j));
  const Objective f(evidence, upper, lower, std::move(cols));
  // From each start, the best canthi on a grid first (each canthus 1.2-3.2 R
  // beside the iris centre, every 0.2 R from the first such step at least
  // kCanthusFromR out, and up to 0.4 R above or below the
  // start's, every 0.2 R; the arcs keep their rows at the iris centre's
  // column), then the pattern search from there: a compass search alone stalls
  // when the canthi start far from where the margins meet.
  const double r = evidence.radius, xc = evidence.center.x;
  for (const FissureShape& s : starts) {
    const Params p0 = ToParams(s, xc);
    Params grid_best = p0;
    double grid_score = f(FromParams(p0, xc));
    for (double dl = 1.2; dl <= 3.2 + 1e-9; dl += 0.2) {
      for (double dr = 1.2; dr <= 3.2 + 1e-9; dr += 0.2) {
        for (int yl = -2; yl <= 2; ++yl) {
          for (int yr = -2; yr <= 2; ++yr) {
            Params q = p0;
            q[0] = xc - dl * r;
            q[2] = xc + dr * r;
            q[1] = p0[1] + 0.2 * r * yl;
            q[3] = p0[3] + 0.2 * r * yr;
            const double v = f(FromParams(q, xc));
            if (v > grid_score) {
              grid_score = v;
              grid_best = q;
            }
          }
        }
      }
    }
    const FissureShape refined = Refine(f, FromParams(grid_best, xc), r, xc);
    if (refined.score > best.score) best = refined;
  }
  return best;
}

std::array<long, 2> FissureRunsOn(const cv::Mat& smoothed, const std::vector<int>& cols,
                                  const std::vector<int>& upper_rows,
                                  const std::vector<int>& lower_rows, const FissureShape& shape,
                                  cv::Point2d center, double radius) {
  std::array<long, 2> end{-1, -1};
  const size_t n = cols.size();
  if (smoothed.type() != CV_32F || upper_rows.size() != n || lower_rows.size() != n) return end;
  const int inset = std::max(1, static_cast<int>(std::lround(0.03 * radius)));
  const int band = std::max(2, static_cast<int>(std::lround(0.05 * radius)));
  const double close_px = std::max(2.0, 0.05 * radius);
  // The fissure's inside against the lids either side at column j; NAN where
  // the paths leave no inside or the bands leave the patch.
  const auto contrast = [&](size_t j) {
    const int yu = upper_rows[j], yl = lower_rows[j], x = cols[j];
    if (x < 0 || x >= smoothed.cols || yl - inset < yu + inset || yu - inset - band < 0 ||
        yl + inset + band >= smoothed.rows)
      return double{NAN};
    std::vector<double> inside, above, below;
    for (int y = yu + inset; y <= yl - inset; ++y) inside.push_back(smoothed.at<float>(y, x));
    for (int y = yu - inset - band; y <= yu - inset; ++y) above.push_back(smoothed.at<float>(y, x));
    for (int y = yl + inset; y <= yl + inset + band; ++y) below.push_back(smoothed.at<float>(y, x));
    return Median(inside) - std::max(Median(above), Median(below));
  };
  for (size_t side = 0; side < 2; ++side) {
    const long dir = side == 0 ? -1 : 1;
    long start = -1;  // the first column past this side's canthus
    for (size_t k = 0; k < n; ++k) {
      const size_t j = side == 0 ? n - 1 - k : k;
      if (side == 0 ? cols[j] < shape.x_left : cols[j] > shape.x_right) {
        start = static_cast<long>(j);
        break;
      }
    }
    if (start < 0) continue;
    std::vector<double> sclera;
    for (size_t j = 0; j < n; ++j) {
      const double out = static_cast<double>(dir) * (cols[j] - center.x) / radius;
      if (out < 1.05 || out > 1.5 || !shape.Covers(cols[j])) continue;
      const double v = contrast(j);
      if (!std::isnan(v)) sclera.push_back(v);
    }
    const double reference = sclera.size() >= 3 ? Median(sclera) : NAN;
    if (!(reference > 0)) continue;
    double narrowest = 1e30;
    for (long j = start; j >= 0 && j < static_cast<long>(n); j += dir) {
      const size_t u = static_cast<size_t>(j);
      const double gap = lower_rows[u] - upper_rows[u];
      if (gap > narrowest + close_px || !(contrast(u) >= 0.25 * reference)) break;
      if (gap < narrowest) {
        narrowest = gap;
        end[side] = j;
      }
    }
  }
  return end;
}

}  // namespace lidcal::measure::detail
