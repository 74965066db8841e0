#include "lidcal/measure/iris.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

#include <opencv2/imgproc.hpp>

#include "bilinear.h"

namespace lidcal::measure {
using detail::Bilinear;

namespace {

constexpr double kPi = 3.14159265358979323846;

// A fixed-seed linear congruential generator: RANSAC's samples, and so its
// results, are the same on every run and machine.
struct Lcg {
  unsigned seed;
  explicit Lcg(unsigned s) : seed(s) {}
  unsigned operator()() {
    seed = seed * 1103515245u + 12345u;
    return (seed >> 8) & 0xffffffu;
  }
};

// Least-squares circle through points (algebraic fit, Kasa), then Gauss-Newton
// on the geometric distances. Returns false for fewer than 5 points.
bool FitCircle(const std::vector<cv::Point2d>& pts, cv::Point2d* c, double* r) {
  if (pts.size() < 5) return false;
  cv::Mat a(static_cast<int>(pts.size()), 3, CV_64F), b(static_cast<int>(pts.size()), 1, CV_64F);
  for (int i = 0; i < static_cast<int>(pts.size()); ++i) {
    const cv::Point2d& p = pts[static_cast<size_t>(i)];
    a.at<double>(i, 0) = p.x;
    a.at<double>(i, 1) = p.y;
    a.at<double>(i, 2) = 1;
    b.at<double>(i) = -(p.x * p.x + p.y * p.y);
  }
  cv::Mat x;
  if (!cv::solve(a, b, x, cv::DECOMP_SVD)) return false;
  *c = cv::Point2d(-x.at<double>(0) / 2, -x.at<double>(1) / 2);
  const double r2 = c->dot(*c) - x.at<double>(2);
  if (!(r2 > 0)) return false;
  *r = std::sqrt(r2);
  for (int it = 0; it < 10; ++it) {
    cv::Matx33d jtj = cv::Matx33d::zeros();
    cv::Vec3d jtr(0, 0, 0);
    for (const cv::Point2d& p : pts) {
      const cv::Point2d d = p - *c;
      const double dist = std::max(1e-9, cv::norm(d));
      const cv::Vec3d j(-d.x / dist, -d.y / dist, -1);
      const double res = dist - *r;
      jtj += j * j.t();
      jtr += j * res;
    }
    cv::Vec3d delta;
    if (!cv::solve(jtj, -jtr, delta, cv::DECOMP_CHOLESKY)) break;
    *c += cv::Point2d(delta[0], delta[1]);
    *r += delta[2];
    if (std::abs(delta[0]) + std::abs(delta[1]) + std::abs(delta[2]) < 1e-6) break;
  }
  return *r > 0;
}

// A robust circle: RANSAC over triples (the circle most points lie within
// `tolerance` of, radius in [r_lo, r_hi]), then least squares on its points.
bool RansacCircle(const std::vector<cv::Point2d>& pts, double tolerance, double r_lo, double r_hi,
                  std::vector<cv::Point2d>* kept, cv::Point2d* c, double* r) {
  kept->clear();
  if (pts.size() < 8) return false;
  Lcg next(12345);
  for (int trial = 0; trial < 300; ++trial) {
    const size_t i = next() % pts.size(), j = next() % pts.size(), k = next() % pts.size();
    if (i == j || j == k || i == k) continue;
    cv::Point2d c3;
    double r3;
    if (!FitCircle({pts[i], pts[j], pts[k], pts[i], pts[j]}, &c3, &r3)) continue;
    if (r3 < r_lo || r3 > r_hi) continue;
    std::vector<cv::Point2d> in;
    for (const cv::Point2d& p : pts) {
      if (std::abs(cv::norm(p - c3) - r3) < tolerance) in.push_back(p);
    }
    if (in.size() > kept->size()) *kept = in;
  }
  return FitCircle(*kept, c, r);
}

// How far the pupil's centre may lie from the iris circle's, in its radii; and
// when the circle stands on one side's limbus only (the side with fewer of
// its points has under kOneSidedShare of them).
constexpr double kPupilOffsetR = 0.2, kOneSidedPupilOffsetR = 0.5;
constexpr double kOneSidedShare = 0.15;

// The pupil: on rays all round the iris centre, the first clear dark-inside
// edge between min_pupil_r and max_pupil_r iris radii (sub-pixel by a parabola),
// then a RANSAC ellipse. The lids rarely cover the pupil, so its whole outline
// is seen and its centre does not shift with the iris's foreshortening in up
// or down gaze, or with how much of the limbus the lids hide. Kept when most
// rays agree on a clear edge (a share of the rays of at least `min_share`, its
// centre within `max_offset_r` iris radii of the rays' origin); otherwise the
// pupil stays concentric with the iris (a dark iris hides its pupil).
void FindPupil(const cv::Mat& patch, const cv::Point2d& origin, const IrisOptions& options,
               double max_offset_r, double min_share, IrisResult* result) {
  const double radius = result->radius_px;
  const cv::Point2d center = result->center_px;
  const double h = std::max(1.0, radius / 40);
  const double lo = options.min_pupil_r * radius, hi = options.max_pupil_r * radius;
  if (lo < 3) return;  // too few pixels for a pupil outline
  const int n_rays = 180;
  std::vector<cv::Point2d> pts;
  std::vector<double> strength;
  for (int k = 0; k < n_rays; ++k) {
    const double t = 2 * kPi * k / n_rays;
    const cv::Point2d u(std::cos(t), std::sin(t));
    const auto grad_at = [&](double s) {
      const cv::Point2d q = center - origin + s * u;
      return Bilinear(patch, q.x + h * u.x, q.y + h * u.y) -
             Bilinear(patch, q.x - h * u.x, q.y - h * u.y);
    };
    // The first clear dark-inside edge outward: the pupil's. Farther out,
    // the lids' edges over the iris (the lower lid's bright wet line) can be
    // stronger; a catchlight's inner side comes first and is an outlier.
    const double step = 0.25;
    std::vector<float> g;
    for (double s = lo - step; s <= hi + step; s += step) {
      const float v = grad_at(s);
      if (std::isnan(v)) break;
      g.push_back(v);
    }
    if (g.size() < 3) continue;
    const float clear = 8.0f;  // grey levels across ±h
    // The peak of the first run of samples over `clear` (not its first local
    // maximum: the smoothed edge's top is flat, and noise bumps it).
    size_t first = 1;
    while (first + 1 < g.size() && g[first] < clear) ++first;
    if (first + 1 >= g.size()) continue;
    size_t best = first;
    for (size_t i = first; i + 1 < g.size() && g[i] >= 0.5f * clear; ++i)
      if (g[i] > g[best]) best = i;
    const double den = g[best - 1] - 2 * g[best] + g[best + 1];
    const double s0 = lo - step + step * static_cast<double>(best) +
                      (den < 0 ? 0.5 * step * (g[best - 1] - g[best + 1]) / den : 0.0);
    pts.push_back(center + s0 * u);
    strength.push_back(g[best]);
  }
  // An ellipse, not a circle: in up or down gaze the pupil is foreshortened
  // (by cos 15 deg = 0.966 at 15 deg), and a circle through its sides and top
  // would put the centre off by a pixel or more on a big pupil.
  if (pts.size() < 12) return;
  const double tolerance = std::max(0.5, 0.005 * radius);
  const auto distance = [](const cv::RotatedRect& e, const cv::Point2d& p) {
    // Radial distance to the ellipse, scaled to its mean radius (close to
    // the geometric distance for the near-circles a pupil makes).
    const double t = e.angle * kPi / 180, ct = std::cos(t), st = std::sin(t);
    const double dx = p.x - e.center.x, dy = p.y - e.center.y;
    const double u = (dx * ct + dy * st) / (0.5 * e.size.width),
                 v = (-dx * st + dy * ct) / (0.5 * e.size.height);
    return (std::sqrt(u * u + v * v) - 1) * 0.25 * (e.size.width + e.size.height);
  };
  const auto plausible = [&](const cv::RotatedRect& e) {
    const double a = 0.5 * std::max(e.size.width, e.size.height),
                 b = 0.5 * std::min(e.size.width, e.size.height);
    return b >= lo && a <= hi && b >= 0.7 * a && std::isfinite(e.center.x) &&
           std::isfinite(e.center.y);
  };
  std::vector<cv::Point2f> sample(6);
  std::vector<size_t> kept;
  cv::RotatedRect best;
  Lcg next(54321);
  for (int trial = 0; trial < 200; ++trial) {
    for (cv::Point2f& q : sample) q = pts[next() % pts.size()];
    const cv::RotatedRect e = cv::fitEllipseDirect(sample);
    if (!plausible(e)) continue;
    std::vector<size_t> in;
    for (size_t i = 0; i < pts.size(); ++i)
      if (std::abs(distance(e, pts[i])) < tolerance) in.push_back(i);
    if (in.size() > kept.size()) {
      kept = in;
      best = e;
    }
  }
  for (int round = 0; round < 2 && kept.size() >= 12; ++round) {
    std::vector<cv::Point2f> in;
    for (size_t i : kept) in.emplace_back(pts[i]);
    const cv::RotatedRect e = cv::fitEllipseDirect(in);
    if (!plausible(e)) return;
    best = e;
    kept.clear();
    for (size_t i = 0; i < pts.size(); ++i)
      if (std::abs(distance(best, pts[i])) < tolerance) kept.push_back(i);
  }
  std::vector<double> kept_strength;
  for (size_t i : kept) kept_strength.push_back(strength[i]);
  if (kept_strength.size() < 12) return;
  std::nth_element(kept_strength.begin(),
                   kept_strength.begin() + static_cast<long>(kept_strength.size() / 2),
                   kept_strength.end());
  const cv::Point2d c(best.center.x, best.center.y);
  const double share = static_cast<double>(kept.size()) / n_rays;
  if (share < min_share || kept_strength[kept_strength.size() / 2] < 8 ||
      cv::norm(c - center) > max_offset_r * radius)
    return;
  const double r = 0.25 * (best.size.width + best.size.height);
  result->pupil_found = true;
  result->pupil_center_px = c;
  result->pupil_radius_px = r;
}

// The limbus seen on one side only (in side gaze the iris's far side lies
// under the canthus): a circle through one side's arc is ill-determined, and
// through a foreshortened limbus (an ellipse cos(gaze) as wide as it is tall)
// it comes out b²/a in radius, its centre (b²/a − a) off toward the hidden
// side (0.29 radii at 30°). The pupil, whose outline is seen whole, then gives
// the centre: found first from the circle's centre (up to half a radius off;
// rays from a point off the pupil's centre cross its outline unevenly, so that
// is only where to look again), then from its own. The iris's size is the
// height b of the ellipse through the limbus points centred there
// (u / a² + v / b² = 1, u, v their squared offsets), held between their
// median distance from the pupil and 1 / cos 45° of it. Nothing when no pupil
// is seen.
std::optional<IrisResult> OneSidedIris(const cv::Mat& patch, const cv::Point2d& origin,
                                       const IrisOptions& options, const IrisResult& circle) {
  IrisResult guess = circle;
  FindPupil(patch, origin, options, kOneSidedPupilOffsetR, 0, &guess);
  if (!guess.pupil_found) return std::nullopt;
  IrisResult out = circle;
  out.center_px = guess.pupil_center_px;
  FindPupil(patch, origin, options, kPupilOffsetR, options.min_pupil_share, &out);
  if (!out.pupil_found) return std::nullopt;
  out.center_px = out.pupil_center_px;
  std::vector<double> d;
  cv::Matx22d n = cv::Matx22d::zeros();
  cv::Vec2d rhs(0, 0);
  for (const cv::Point2d& p : circle.limbus_px) {
    const cv::Point2d q = p - out.center_px;
    d.push_back(cv::norm(q));
    const cv::Vec2d row(q.x * q.x, q.y * q.y);
    n += row * row.t();
    rhs += row;
  }
  std::nth_element(d.begin(), d.begin() + static_cast<long>(d.size() / 2), d.end());
  out.radius_px = d[d.size() / 2];
  cv::Vec2d k;
  if (cv::solve(n, rhs, k, cv::DECOMP_CHOLESKY) && k[0] > 0 && k[1] > 0)
    out.radius_px =
        std::clamp(1 / std::sqrt(k[1]), out.radius_px, out.radius_px / std::cos(45 * kPi / 180));
  return out;
}

}  // namespace

bool IrisOptions::IsValid(std::string* why) const {
  if (!(min_radius_frac > 0 && min_radius_frac < max_radius_frac && max_radius_frac < 0.5)) {
    if (why) *why = "need 0 < min_radius_frac < max_radius_frac < 0.5";
    return false;
  }
  if (!(min_confidence >= 0 && min_confidence <= 1)) {
    if (why) *why = "min_confidence must be in [0, 1]";
    return false;
  }
  if (!(side_arc_deg > 10 && side_arc_deg <= 90)) {
    if (why) *why = "side_arc_deg must be in (10, 90]";
    return false;
  }
  if (!(std::abs(side_arc_center_deg) <= 45)) {
    if (why) *why = "side_arc_center_deg must be in [-45, 45]";
    return false;
  }
  if (!(min_pupil_r > 0 && min_pupil_r < max_pupil_r && max_pupil_r < 1)) {
    if (why) *why = "need 0 < min_pupil_r < max_pupil_r < 1";
    return false;
  }
  if (!(alternate_min_confidence >= min_confidence && alternate_min_confidence <= 1)) {
    if (why) *why = "alternate_min_confidence must be in [min_confidence, 1]";
    return false;
  }
  if (!(min_pupil_share > 0 && min_pupil_share <= 1)) {
    if (why) *why = "min_pupil_share must be in (0, 1]";
    return false;
  }
  return true;
}

IrisResult FindIris(const cv::Mat& grey, const cv::Rect& eye_roi, const IrisOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("IrisOptions: " + why);
  IrisResult result;
  const cv::Rect roi = eye_roi & cv::Rect(0, 0, grey.cols, grey.rows);
  if (roi.width < 16 || roi.height < 8) {
    result.reason = "eye region too small (" + std::to_string(roi.width) + "x" +
                    std::to_string(roi.height) + " px)";
    return result;
  }
  // 1. Coarse centre on a copy about 160 px wide: every strong edge votes along
  //    its gradient, into the dark side, at the distances an iris can have.
  const double scale = std::min(1.0, 160.0 / roi.width);
  cv::Mat small;
  cv::resize(grey(roi), small, cv::Size(), scale, scale, cv::INTER_AREA);
  small.convertTo(small, CV_32F);
  cv::GaussianBlur(small, small, cv::Size(0, 0), 1.0);
  cv::Mat gx, gy;
  cv::Sobel(small, gx, CV_32F, 1, 0, 3);
  cv::Sobel(small, gy, CV_32F, 0, 1, 3);
  cv::Mat mag;
  cv::magnitude(gx, gy, mag);
  std::vector<float> sorted(mag.begin<float>(), mag.end<float>());
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() * 9 / 10),
                   sorted.end());
  const float strong = std::max(1.0f, sorted[sorted.size() * 9 / 10]);
  const double rmin = options.min_radius_frac * small.cols,
               rmax = options.max_radius_frac * small.cols;
  cv::Mat votes = cv::Mat::zeros(small.size(), CV_32F);
  for (int y = 0; y < small.rows; ++y) {
    for (int x = 0; x < small.cols; ++x) {
      const float m = mag.at<float>(y, x);
      if (m < strong) continue;
      const double ux = gx.at<float>(y, x) / m, uy = gy.at<float>(y, x) / m;  // toward bright
      const float vote = options.side_votes ? static_cast<float>(m * ux * ux) : m;
      for (double r = rmin; r <= rmax; r += 0.5) {
        const int cx = static_cast<int>(std::lround(x - r * ux)),
                  cy = static_cast<int>(std::lround(y - r * uy));
        if (cx < 0 || cy < 0 || cx >= small.cols || cy >= small.rows) break;
        votes.at<float>(cy, cx) += vote;
      }
    }
  }
  cv::GaussianBlur(votes, votes, cv::Size(0, 0), 1.5);
  // The vote's highest peaks, best first: the strongest dark disc is not
  // always the iris (a dark outer canthus or brow in a loosely placed region),
  // so up to three are refined, and the first that gives a clear limbus wins
  // (a clearer one than min_confidence for the second and third: in a dark,
  // blurred photo some dark blob always fits a few rays).
  double top_votes = 0;
  cv::minMaxLoc(votes, nullptr, &top_votes);
  if (top_votes <= 0) {
    result.reason = "no iris edge in the eye region (eye closed, or the region misses the eye)";
    return result;
  }
  cv::Mat dil;
  const int sep = std::max(1, static_cast<int>(std::lround(2 * rmin)));
  cv::dilate(votes, dil,
             cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * sep + 1, 2 * sep + 1)));
  std::vector<std::pair<float, cv::Point>> peaks;
  for (int y = 0; y < votes.rows; ++y)
    for (int x = 0; x < votes.cols; ++x) {
      const float v = votes.at<float>(y, x);
      if (v >= 0.3f * static_cast<float>(top_votes) && v >= dil.at<float>(y, x))
        peaks.emplace_back(v, cv::Point(x, y));
    }
  std::sort(peaks.begin(), peaks.end(), [](const auto& p, const auto& q) {
    return p.first != q.first
               ? p.first > q.first
               : (p.second.y != q.second.y ? p.second.y < q.second.y : p.second.x < q.second.x);
  });
  // A flat top leaves several equal cells: keep peaks `sep` apart.
  std::vector<std::pair<float, cv::Point>> apart;
  for (const auto& p : peaks) {
    bool near = false;
    for (const auto& q : apart) near = near || cv::norm(p.second - q.second) <= sep;
    if (!near) apart.push_back(p);
    if (apart.size() == 3) break;
  }
  peaks.swap(apart);
  const auto attempt = [&](const cv::Point& best) {
    IrisResult out;
    cv::Point2d center((best.x + 0.5) / scale - 0.5 + roi.x, (best.y + 0.5) / scale - 0.5 + roi.y);
    // Coarse radius: the radial distance most strong outward edges share.
    std::vector<double> hist(static_cast<size_t>(rmax) + 2, 0.0);
    for (int y = 0; y < small.rows; ++y) {
      for (int x = 0; x < small.cols; ++x) {
        const float m = mag.at<float>(y, x);
        if (m < strong) continue;
        const double dx = x - best.x, dy = y - best.y, d = std::hypot(dx, dy);
        if (d < rmin || d > rmax) continue;
        if ((gx.at<float>(y, x) * dx + gy.at<float>(y, x) * dy) / (m * d) < 0.9) continue;
        if (std::abs(dy) > std::abs(dx)) continue;  // sides only: the lids cover top and bottom
        hist[static_cast<size_t>(std::lround(d))] += m;
      }
    }
    const auto peak = std::max_element(hist.begin(), hist.end());
    if (*peak <= 0) {
      out.reason = "no limbus found around the darkest region (eye closed?)";
      return out;
    }
    double radius = static_cast<double>(peak - hist.begin()) / scale;

    // 2. Full resolution: limbus points on rays through the sides, then a robust
    //    circle; twice, re-centred.
    const int margin = static_cast<int>(std::ceil(radius * 1.5)) + 4;
    const cv::Rect big = cv::Rect(static_cast<int>(center.x) - margin,
                                  static_cast<int>(center.y) - margin, 2 * margin, 2 * margin) &
                         cv::Rect(0, 0, grey.cols, grey.rows);
    cv::Mat patch;
    grey(big).convertTo(patch, CV_32F);
    cv::GaussianBlur(patch, patch, cv::Size(0, 0), std::max(1.0, radius / 40));
    const cv::Point2d origin(big.x, big.y);
    int rays = 0;
    for (int round = 0; round < 3; ++round) {
      std::vector<cv::Point2d> pts;
      std::vector<double> strength;
      rays = 0;
      // Differences across ±h px, h growing with the iris like the blur.
      const double h = std::max(1.0, radius / 40);
      // A ray every 2° on irises up to 60 px, closer on bigger ones (down to
      // 0.5°): each ray's limbus point scatters with the iris texture, so more
      // rays keep the centre's precision in pixels as the photo scale rises.
      const double ray_step_deg = std::clamp(120.0 / radius, 0.5, 2.0);
      for (int side = 0; side < 2; ++side) {
        for (double a = -options.side_arc_deg; a <= options.side_arc_deg; a += ray_step_deg) {
          // Centred side_arc_center_deg below the horizontal on either side
          // (y down: a positive angle from 0° and a negative one from 180°).
          const double t = (side == 0 ? a + options.side_arc_center_deg
                                      : 180.0 + a - options.side_arc_center_deg) *
                           kPi / 180;
          const cv::Point2d u(std::cos(t), std::sin(t));
          ++rays;
          const auto grad_at = [&](double s) {
            const cv::Point2d q = center - origin + s * u;
            return Bilinear(patch, q.x + h * u.x, q.y + h * u.y) -
                   Bilinear(patch, q.x - h * u.x, q.y - h * u.y);
          };
          double best_g = 0, best_s = -1;
          const double step = 0.25;
          for (double s = 0.75 * radius; s <= 1.25 * radius; s += step) {
            const float g = grad_at(s);
            if (std::isnan(g)) break;
            if (g > best_g) {
              best_g = g;
              best_s = s;
            }
          }
          if (best_s < 0 || best_g < 2) continue;
          const double gm = grad_at(best_s - step), gp = grad_at(best_s + step);
          const double den = gm - 2 * best_g + gp;
          const double s0 = best_s + (den < 0 ? 0.5 * step * (gm - gp) / den : 0.0);
          pts.push_back(center + s0 * u);
          strength.push_back(best_g);
        }
      }
      // Weak rays (under 30 % of the median, or under 8 grey levels where the
      // edge is sharp) are lid, lash or noise, not limbus.
      if (!strength.empty()) {
        std::vector<double> by_strength = strength;
        const auto mid = by_strength.begin() + static_cast<long>(by_strength.size() / 2);
        std::nth_element(by_strength.begin(), mid, by_strength.end());
        const double floor = std::max(std::min(8.0, 4.0 * h), 0.3 * *mid);
        std::vector<cv::Point2d> kept_rays;
        for (size_t i = 0; i < pts.size(); ++i)
          if (strength[i] >= floor) kept_rays.push_back(pts[i]);
        pts.swap(kept_rays);
      }
      // RANSAC: the circle through three points that the most points agree with
      // (to max(0.7 px, 1 % of the radius): the limbus is a blurred, textured
      // edge whose points scatter with its size); a lid crossing some rays gives
      // points on another curve.
      std::vector<cv::Point2d> kept;
      cv::Point2d c;
      double r;
      if (!RansacCircle(pts, std::max(0.7, 0.01 * radius), 0.5 * radius, 1.5 * radius, &kept, &c,
                        &r))
        break;
      center = c;
      radius = r;
      out.limbus_px = kept;
    }
    if (out.limbus_px.size() < 8) {
      out.reason =
          "too few limbus points (" + std::to_string(out.limbus_px.size()) + ") for a circle";
      return out;
    }
    out.center_px = center;
    out.radius_px = radius;
    out.confidence = static_cast<double>(out.limbus_px.size()) / rays;
    if (out.confidence < options.min_confidence) {
      char buf[120];
      std::snprintf(buf, sizeof buf,
                    "no clear limbus: %.0f%% of the rays fit a circle (under %.0f%%)",
                    100 * out.confidence, 100 * options.min_confidence);
      out.reason = buf;
      return out;
    }
    out.found = true;
    out.pupil_center_px = center;
    // The limbus seen on one side only: see OneSidedIris.
    size_t left = 0;
    for (const cv::Point2d& p : out.limbus_px) left += p.x < center.x;
    const size_t fewer = std::min(left, out.limbus_px.size() - left);
    if (static_cast<double>(fewer) < kOneSidedShare * static_cast<double>(out.limbus_px.size())) {
      if (std::optional<IrisResult> centred = OneSidedIris(patch, origin, options, out))
        return *centred;
    }
    FindPupil(patch, origin, options, kPupilOffsetR, options.min_pupil_share, &out);
    return out;
  };
  IrisResult first;
  for (size_t k = 0; k < peaks.size(); ++k) {
    IrisResult r = attempt(peaks[k].second);
    if (r.found && (k == 0 || r.confidence >= options.alternate_min_confidence)) return r;
    if (k == 0) first = r;
  }
  return first;
}

}  // namespace lidcal::measure
