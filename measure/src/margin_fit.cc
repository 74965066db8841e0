#include "margin_fit.h"

#include <algorithm>
#include <cmath>

#include "median.h"
#include "path.h"

namespace lidcal::measure::detail {

Quadratic FitQuadratic(const std::vector<Sample>& s, double x0, double half_width) {
  Quadratic q;
  q.x0 = x0;
  std::vector<const Sample*> pts;
  for (const Sample& p : s) {
    if (p.kept && std::abs(p.x - x0) <= half_width) pts.push_back(&p);
  }
  double limit = 1e30;
  for (int round = 0; round < 3; ++round) {
    cv::Matx33d ata = cv::Matx33d::zeros();
    cv::Vec3d aty(0, 0, 0);
    int n = 0;
    for (const Sample* p : pts) {
      const double u = p->x - x0;
      if (round > 0 && std::abs(p->y - (q.a * u * u + q.b * u + q.c)) > limit) continue;
      const cv::Vec3d row(u * u, u, 1);
      ata += row * row.t();
      aty += row * p->y;
      ++n;
    }
    if (n < 5) return Quadratic{};
    cv::Vec3d abc;
    if (!cv::solve(ata, aty, abc, cv::DECOMP_CHOLESKY)) return Quadratic{};
    q.a = abc[0];
    q.b = abc[1];
    q.c = abc[2];
    double ss = 0;
    for (const Sample* p : pts) {
      const double u = p->x - x0;
      const double r = p->y - (q.a * u * u + q.b * u + q.c);
      if (round > 0 && std::abs(r) > limit) continue;
      ss += r * r;
    }
    q.rms = std::sqrt(ss / std::max(1, n - 3));
    q.used = n;
    q.cov = ata.inv(cv::DECOMP_CHOLESKY) * (q.rms * q.rms);
    limit = std::max(0.5, 3 * q.rms);
  }
  q.ok = true;
  return q;
}

bool KeptOnBothSides(const std::vector<Sample>& s, double x0, double reach) {
  bool left = false, right = false;
  for (const Sample& p : s) {
    if (!p.kept || std::abs(p.x - x0) > reach) continue;
    left = left || p.x <= x0;
    right = right || p.x >= x0;
  }
  return left && right;
}

double ScleraOffset(const std::vector<Sample>& lower, const std::vector<double>& top, double x0,
                    double r, int far_only) {
  double xl = 1e30, xr = -1e30;
  for (size_t j = 0; j < lower.size(); ++j) {
    if (std::isnan(top[j])) continue;
    xl = std::min(xl, lower[j].x);
    xr = std::max(xr, lower[j].x);
  }
  struct Row {
    double u, y, sclera;
  };
  std::vector<Row> rows;
  int n_iris = 0, n_sclera = 0;
  const bool left = far_only != 1, right = far_only != 0;
  const auto near_exit = [&](double x) {
    return far_only < 0 || (left && x < xl + 0.5 * r) || (right && x > xr - 0.5 * r);
  };
  for (size_t j = 0; j < lower.size(); ++j) {
    const Sample& q = lower[j];
    if (!q.kept) continue;
    if (!std::isnan(top[j])) {
      if (q.x >= xl + 0.05 * r && q.x <= xr - 0.05 * r && near_exit(q.x)) {
        rows.push_back({(q.x - x0) / r, top[j], 0});
        ++n_iris;
      }
    } else if ((left && q.x < xl - 0.15 * r && q.x > xl - 0.5 * r) ||
               (right && q.x > xr + 0.15 * r && q.x < xr + 0.5 * r)) {
      rows.push_back({(q.x - x0) / r, q.y, 1});
      ++n_sclera;
    }
  }
  if (n_iris < 5 || n_sclera < 5) return NAN;
  // Least squares, twice more without the points over max(0.3 px, 3 rms).
  std::vector<bool> use(rows.size(), true);
  double offset = NAN;
  for (int round = 0; round < 3; ++round) {
    cv::Matx44d ata = cv::Matx44d::zeros();
    cv::Vec4d atb(0, 0, 0, 0);
    int n = 0, on_sclera = 0;
    for (size_t i = 0; i < rows.size(); ++i) {
      if (!use[i]) continue;
      const cv::Vec4d a(1, rows[i].u, rows[i].u * rows[i].u, rows[i].sclera);
      ata += a * a.t();
      atb += a * rows[i].y;
      ++n;
      on_sclera += rows[i].sclera > 0 ? 1 : 0;
    }
    if (on_sclera < 5 || n - on_sclera < 5) return NAN;
    cv::Vec4d x;
    if (!cv::solve(ata, atb, x, cv::DECOMP_SVD)) return NAN;
    offset = x[3];
    std::vector<double> res(rows.size());
    double ss = 0;
    for (size_t i = 0; i < rows.size(); ++i) {
      const Row& q = rows[i];
      res[i] = q.y - (x[0] + x[1] * q.u + x[2] * q.u * q.u + x[3] * q.sclera);
      if (use[i]) ss += res[i] * res[i];
    }
    const double tol = std::max(0.3, 3 * std::sqrt(ss / n));
    for (size_t i = 0; i < rows.size(); ++i) use[i] = std::abs(res[i]) < tol;
  }
  return offset;
}

void DropOutliers(std::vector<Sample>* samples, size_t from, size_t to, int reach, double tol) {
  const std::vector<Sample> raw = *samples;
  std::vector<double> near;
  for (size_t j = from; j <= to && j < raw.size(); ++j) {
    if (!raw[j].kept) continue;
    near.clear();
    for (long i = static_cast<long>(j) - reach; i <= static_cast<long>(j) + reach; ++i) {
      if (i >= 0 && i < static_cast<long>(raw.size()) && raw[static_cast<size_t>(i)].kept)
        near.push_back(raw[static_cast<size_t>(i)].y);
    }
    if (std::abs(raw[j].y - Median(near)) > tol) (*samples)[j].kept = false;
  }
}

namespace {

// The strongest local maximum of sign·m in column jc over the rows from `from`
// to `to` (walked in that order, either way, and kept within 1..rows − 2; the
// first of equal ones), at a sub-pixel row by a parabola through the three
// samples around it; false when none is above 0.
bool StrongestPeak(const cv::Mat& m, int jc, int from, int to, float sign, double* y,
                   float* value) {
  const int dir = to >= from ? 1 : -1;
  int best = -1;
  float best_v = 0;
  for (int q = from; dir * (to - q) >= 0; q += dir) {
    if (q < 1 || q > m.rows - 2) continue;
    const float v = sign * m.at<float>(q, jc);
    if (v > best_v && v >= sign * m.at<float>(q - 1, jc) && v >= sign * m.at<float>(q + 1, jc)) {
      best_v = v;
      best = q;
    }
  }
  if (best < 0) return false;
  const double gm = sign * m.at<float>(best - 1, jc), gp = sign * m.at<float>(best + 1, jc);
  const double den = gm - 2 * best_v + gp;
  *y = best + (den < 0 ? std::clamp(0.5 * (gm - gp) / den, -0.5, 0.5) : 0.0);
  *value = best_v;
  return true;
}

}  // namespace

bool PeakNear(const cv::Mat& unit, int jc, int row, double* y, float* value) {
  return StrongestPeak(unit, jc, row - 2, row + 2, 1.0f, y, value);
}

// How far RetraceOverIris's prediction holds a path of bright-above edges (a
// band's top) and one of dark-above edges (the margin's polarity), iris radii.
constexpr double kBandTopHoldR = 0.15, kMarginHoldR = 0.25;
// The columns RetraceOverIris replaces and compares its paths over: within
// this many iris radii of the iris centre (about the pupil and a ring round it).
constexpr double kOverIrisR = 0.6;

void RetraceOverIris(const cv::Mat& unit, const cv::Mat& gy, const std::vector<int>& cols,
                     const cv::Point2d& origin, const cv::Point2d& c, double r, double pupil_r,
                     int max_jump, double penalty, int suppress, int hypotheses,
                     double min_edge_share, const std::array<cv::Point2d, 2>& crossings_px,
                     Trace* trace) {
  std::vector<Sample>& up = trace->samples;
  size_t ja = cols.size(), jb = 0;
  const cv::Point2d &xa = crossings_px[0], &xb = crossings_px[1];
  const bool spans = std::isfinite(xa.x) && std::isfinite(xb.x) && xb.x > xa.x;
  const double from_x =
      spans ? std::min(xa.x + 0.05 * r, c.x - kOverIrisR * r) : c.x - kOverIrisR * r;
  const double to_x =
      spans ? std::max(xb.x - 0.05 * r, c.x + kOverIrisR * r) : c.x + kOverIrisR * r;
  for (size_t j = trace->first; j <= trace->last; ++j) {
    if (up[j].x > from_x && up[j].x < to_x) {
      ja = std::min(ja, j);
      jb = std::max(jb, j);
    }
  }
  if (ja == cols.size() || ja + 5 >= jb) return;
  std::vector<Sample> beside = up;
  for (Sample& q : beside) {
    const double d = std::abs(q.x - c.x);
    if (d < 0.85 * r || d > 2.0 * r) q.kept = false;
  }
  const Quadratic lid = FitQuadratic(beside, c.x, 2.0 * r);
  if (!lid.ok) return;
  const std::vector<int> sc(cols.begin() + static_cast<long>(ja),
                            cols.begin() + static_cast<long>(jb) + 1);
  std::vector<int> lo(sc.size()), hi(sc.size());
  for (size_t i = 0; i < sc.size(); ++i) {
    const double dx = sc[i] + origin.x - c.x;
    const double top = c.y - std::sqrt(std::max(0.0, r * r - dx * dx));
    lo[i] = std::clamp(static_cast<int>(std::lround(top - 0.1 * r - origin.y)), 1, unit.rows - 2);
    hi[i] =
        std::clamp(static_cast<int>(std::lround(c.y - pupil_r - origin.y)), lo[i], unit.rows - 2);
  }
  const int hold = std::max(2, static_cast<int>(std::lround(0.04 * r)));
  // Between its two ends the lid arches up from the chord joining them: a low
  // lid's ends may lie below the pupil mask's row, and the rows reach down to
  // that chord.
  const double ya = up[ja].y - origin.y, yb = up[jb].y - origin.y;
  for (size_t i = 0; i < sc.size(); ++i) {
    const double t = static_cast<double>(i) / static_cast<double>(sc.size() - 1);
    const int chord = static_cast<int>(std::lround(ya + t * (yb - ya)));
    hi[i] = std::clamp(std::max(hi[i], chord + hold), lo[i], unit.rows - 2);
  }
  for (size_t e : {size_t{0}, sc.size() - 1}) {
    const int y = static_cast<int>(std::lround(up[ja + e].y - origin.y));
    lo[e] = std::max(lo[e], y - hold);
    hi[e] = std::min(hi[e], y + hold);
    if (lo[e] > hi[e]) lo[e] = hi[e] = std::clamp(y, 1, unit.rows - 2);
  }
  cv::Mat masked = unit.colRange(static_cast<int>(ja), static_cast<int>(jb) + 1).clone();
  std::vector<int> pick;
  double pick_score = -1;
  bool pick_sags = true;
  const double sag_tol = std::max(2.0, 0.16 * r);
  for (int h = 0; h < hypotheses; ++h) {
    std::vector<int> p = detail::BestPath(masked, sc, lo, hi, max_jump, penalty);
    if (p.empty()) break;
    // Paths are compared over the columns they would replace (within kOverIrisR);
    // a span beyond only leads to their ends.
    double along = 0;
    std::vector<double> dev;
    int dark_above = 0;  // columns where the path's edge is the margin's polarity
    int below_chord = 0;
    for (size_t i = 0; i < p.size(); ++i) {
      const double x = sc[i] + origin.x;
      if (std::abs(x - c.x) >= kOverIrisR * r) continue;
      if (spans)
        below_chord +=
            p[i] + origin.y > xa.y + (x - xa.x) / (xb.x - xa.x) * (xb.y - xa.y) + sag_tol;
      const int jc = static_cast<int>(ja + i);
      dark_above += gy.at<float>(p[i], sc[i]) > 0;
      float v = 0;
      for (int y = std::max(0, p[i] - 1); y <= std::min(unit.rows - 1, p[i] + 1); ++y)
        v = std::max(v, unit.at<float>(y, jc));
      along += v;
      const double u = sc[i] + origin.x - lid.x0;
      dev.push_back(std::abs(p[i] + origin.y - (lid.a * u * u + lid.b * u + lid.c)));
      // The next path shares the end points but nothing between them.
      if (i == 0 || i + 1 == p.size()) continue;
      for (int y = std::max(0, p[i] - suppress); y <= std::min(masked.rows - 1, p[i] + suppress);
           ++y)
        masked.at<float>(y, static_cast<int>(i)) = 0;
    }
    if (dev.empty()) break;
    const double n = static_cast<double>(dev.size());
    const double dark_share = static_cast<double>(dark_above) / n;
    const double hold_r = kBandTopHoldR + (kMarginHoldR - kBandTopHoldR) * dark_share;
    const double z = Median(dev) / (hold_r * r);
    const double score = along / n * std::exp(-0.5 * z * z);
    const bool sags = 2 * below_chord > static_cast<int>(dev.size());
    if ((pick_sags && !sags) || (sags == pick_sags && score > pick_score)) {
      pick_score = score;
      pick_sags = sags;
      pick = std::move(p);
    }
  }
  // A winner with an edge of its own in at least half of the columns it
  // replaces is the lid there: in its columns without one, the first trace's
  // edge is another edge (mostly the band's top), and the column is left
  // empty rather than keep it.
  struct Peak {
    bool found = false;
    double y = 0;
    float v = 0;
  };
  std::vector<Peak> peaks(pick.size());
  int over = 0, with_edge = 0;
  for (size_t i = 0; i < pick.size(); ++i) {
    if (std::abs(up[ja + i].x - c.x) >= kOverIrisR * r) continue;
    Peak& q = peaks[i];
    q.found = PeakNear(unit, static_cast<int>(ja + i), pick[i], &q.y, &q.v);
    ++over;
    with_edge += q.found && q.v >= min_edge_share;
  }
  const bool seen = 2 * with_edge >= over;
  for (size_t i = 0; i < pick.size(); ++i) {
    Sample& s = up[ja + i];
    if (std::abs(s.x - c.x) >= kOverIrisR * r) continue;  // the span's ends keep the trace
    const Peak& q = peaks[i];
    // No edge of its own here, nor in most columns: nothing to overrule the
    // trace's edge with.
    if (s.kept && !(q.found && q.v >= min_edge_share) && !seen) continue;
    if (!q.found) {
      s.y = pick[i] + origin.y;
      s.kept = false;
      continue;
    }
    s.y = q.y + origin.y;
    s.strength = q.v;
    s.kept = q.v >= min_edge_share;
  }
}

double LashBandThickness(const cv::Mat& gy, const std::vector<int>& cols, const cv::Point2d& origin,
                         const cv::Point2d& c, double r, int reach, const Trace& trace) {
  const std::vector<Sample>& up = trace.samples;
  std::vector<double> thickness;
  for (size_t j = trace.first; j <= trace.last && j < up.size() && j < cols.size(); ++j) {
    const Sample& s = up[j];
    const double d = std::abs(s.x - c.x);
    if (!s.kept || d < 0.9 * r || d > 1.8 * r) continue;
    const int y = std::clamp(static_cast<int>(std::lround(s.y - origin.y)), 1, gy.rows - 2);
    const float margin = gy.at<float>(y, cols[j]);
    if (!(margin > 0)) continue;
    // The strongest bright-above edge (a local minimum of gy) within `reach`
    // above: the band's top.
    double top;
    float strength;
    if (StrongestPeak(gy, cols[j], y - 1, std::max(1, y - reach), -1.0f, &top, &strength))
      thickness.push_back(s.y - origin.y - top);
  }
  if (thickness.size() < 6) return NAN;
  const double m = Median(thickness);
  const double tolerance = std::max(1.5, 0.15 * m);
  const auto near = std::count_if(thickness.begin(), thickness.end(),
                                  [&](double v) { return std::abs(v - m) <= tolerance; });
  return static_cast<double>(near) >= 0.6 * static_cast<double>(thickness.size()) ? m : NAN;
}

double BandTopOverSclera(const cv::Mat& gy, const std::vector<int>& cols, const cv::Point2d& origin,
                         const cv::Point2d& c, double r, int gap, int reach, const Trace& trace) {
  const std::vector<Sample>& lo = trace.samples;
  std::vector<double> width;
  int seen = 0;
  for (size_t j = trace.first; j <= trace.last && j < lo.size() && j < cols.size(); ++j) {
    const Sample& s = lo[j];
    const double d = std::abs(s.x - c.x);
    if (!s.kept || d < 0.9 * r || d > 1.8 * r) continue;
    const int y = std::clamp(static_cast<int>(std::lround(s.y - origin.y)), 1, gy.rows - 2);
    const float side = -gy.at<float>(y, cols[j]);  // bright above: gy < 0
    if (!(side > 0)) continue;
    ++seen;
    double top;
    float strength;
    if (StrongestPeak(gy, cols[j], y - gap, std::max(1, y - reach), -1.0f, &top, &strength) &&
        strength >= 0.25f * side)
      width.push_back(s.y - origin.y - top);
  }
  if (width.size() < 6 || static_cast<double>(width.size()) < 0.6 * seen) return NAN;
  const double m = Median(width);
  const double tolerance = std::max(1.0, 0.15 * m);
  const auto near = std::count_if(width.begin(), width.end(),
                                  [&](double v) { return std::abs(v - m) <= tolerance; });
  return static_cast<double>(near) >= 0.6 * static_cast<double>(width.size()) ? m : NAN;
}

double LowerOverDarkIris(const cv::Mat& gy, const std::vector<int>& cols, const cv::Point2d& origin,
                         const cv::Point2d& c, double r, int reach, double known_t, Trace* trace) {
  std::vector<Sample>& up = trace->samples;
  const auto row = [&](const Sample& s) {
    return std::clamp(static_cast<int>(std::lround(s.y - origin.y)), 1, gy.rows - 2);
  };
  const double t = LashBandThickness(gy, cols, origin, c, r, reach, *trace);
  const double shift = std::isnan(t) ? known_t : t;
  if (!(shift > 0)) return t;
  for (size_t j = trace->first; j <= trace->last && j < up.size(); ++j) {
    Sample& s = up[j];
    if (!s.kept || std::abs(s.x - c.x) >= 0.85 * r || s.y >= c.y + 0.2 * r) continue;
    if (gy.at<float>(row(s), cols[j]) < 0) s.y += shift;
  }
  return t;
}

bool BridgePupil(const cv::Point2d& a, const cv::Point2d& b, double pupil_x, double half_width,
                 Trace* trace) {
  std::vector<Sample>& s = trace->samples;
  if (s.empty() || trace->last >= s.size() || trace->first > trace->last) return false;
  const auto nearest = [&](double x) {
    size_t best = trace->first;
    for (size_t j = trace->first; j <= trace->last; ++j)
      if (std::abs(s[j].x - x) < std::abs(s[best].x - x)) best = j;
    return best;
  };
  const size_t ja = nearest(std::min(a.x, b.x)), jb = nearest(std::max(a.x, b.x));
  if (ja + 1 >= jb) return false;
  std::vector<Sample> bridged = s;
  for (size_t j = ja + 1; j < jb; ++j) bridged[j].kept = false;
  bridged[ja].y = a.x < b.x ? a.y : b.y;
  bridged[jb].y = a.x < b.x ? b.y : a.y;
  bridged[ja].kept = bridged[jb].kept = true;
  const Quadratic q = FitQuadratic(bridged, pupil_x, half_width);
  if (!q.ok) return false;
  for (size_t j = ja + 1; j < jb; ++j) {
    const double u = bridged[j].x - q.x0;
    bridged[j].y = (q.a * u + q.b) * u + q.c;
    bridged[j].kept = true;
  }
  s.swap(bridged);
  return true;
}

}  // namespace lidcal::measure::detail
