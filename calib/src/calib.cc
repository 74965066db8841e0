#include "lidcal/calib/calib.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "apriltag_adapter.h"
#include "tag_layout.h"

namespace lidcal::calib {
namespace {

std::string SpecName(const BoardSpec& board) {
  std::ostringstream s;
  if (board.type == BoardSpec::Type::kCheckerboard) {
    s << board.checkerboard.cols << "x" << board.checkerboard.rows
      << " checkerboard (inner corners)";
  } else {
    const AprilTagGridSpec& g = board.apriltag_grid;
    s << g.cols << "x" << g.rows << " " << g.family << " grid (ids " << g.first_id << ".."
      << g.first_id + g.cols * g.rows - 1 << ")";
  }
  return s.str();
}

cv::Point2d ApplyH(const cv::Matx33d& h, const cv::Point2d& p) {
  const double w = h(2, 0) * p.x + h(2, 1) * p.y + h(2, 2);
  return {(h(0, 0) * p.x + h(0, 1) * p.y + h(0, 2)) / w,
          (h(1, 0) * p.x + h(1, 1) * p.y + h(1, 2)) / w};
}

// sqrt(|det J|) of homography `g` at point p: its local linear scale.
double LocalScale(const cv::Matx33d& g, const cv::Point2d& p) {
  const double w = g(2, 0) * p.x + g(2, 1) * p.y + g(2, 2);
  const cv::Point2d q = ApplyH(g, p);
  const double j00 = (g(0, 0) - q.x * g(2, 0)) / w, j01 = (g(0, 1) - q.x * g(2, 1)) / w;
  const double j10 = (g(1, 0) - q.y * g(2, 0)) / w, j11 = (g(1, 1) - q.y * g(2, 1)) / w;
  return std::sqrt(std::abs(j00 * j11 - j01 * j10));
}

cv::Matx33d FromParams(const double* h) {
  return cv::Matx33d(h[0], h[1], h[2], h[3], h[4], h[5], h[6], h[7], 1.0);
}

int AutoDecimate(const cv::Mat& grey) {
  const double mp = static_cast<double>(grey.total()) / 1e6;
  return mp <= 2 ? 1 : (mp <= 8 ? 2 : 3);
}

// Refines corners with cornerSubPix on a patch around each one, smoothed first
// with a Gaussian of sigma 1 px: on sharp, noisy, JPEG-compressed corners the
// smoothing halves cornerSubPix's error (bench/calib_accuracy). `half` is the
// half-size of cornerSubPix's window.
void RefineCorners(const cv::Mat& grey, int half, std::vector<cv::Point2f>& corners) {
  const int margin = half + 6;
  for (cv::Point2f& c : corners) {
    const cv::Rect roi =
        cv::Rect(static_cast<int>(std::floor(c.x)) - margin,
                 static_cast<int>(std::floor(c.y)) - margin, 2 * margin + 2, 2 * margin + 2) &
        cv::Rect(0, 0, grey.cols, grey.rows);
    if (roi.width < 2 * half + 5 || roi.height < 2 * half + 5) continue;
    cv::Mat patch;
    cv::GaussianBlur(grey(roi), patch, cv::Size(0, 0), 1.0, 1.0, cv::BORDER_REPLICATE);
    const cv::Point2f origin(static_cast<float>(roi.x), static_cast<float>(roi.y));
    std::vector<cv::Point2f> one = {c - origin};
    cv::cornerSubPix(patch, one, cv::Size(half, half), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 60, 1e-4));
    const cv::Point2f refined = one[0] + origin;
    if (cv::norm(refined - c) <= half) c = refined;
  }
}

BoardDetection DetectCheckerboard(const cv::Mat& grey, const CheckerboardSpec& spec,
                                  const CalibOptions& options) {
  BoardDetection d;
  d.image_size = grey.size();
  const cv::Size pattern(spec.cols, spec.rows);
  const int flags = cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY;
  const int long_side = std::max(grey.cols, grey.rows);
  std::vector<cv::Point2f> corners;
  bool found = false;
  double scale = 1.0;
  if (long_side > options.detect_max_side_px) {
    scale = static_cast<double>(options.detect_max_side_px) / long_side;
    cv::Mat small;
    cv::resize(grey, small, cv::Size(), scale, scale, cv::INTER_AREA);
    // Fast search first; the exhaustive one only when that fails. Accuracy comes
    // from the full-resolution refinement below, not from this pass.
    found = cv::findChessboardCornersSB(small, pattern, corners, 0) ||
            cv::findChessboardCornersSB(small, pattern, corners, cv::CALIB_CB_EXHAUSTIVE);
    if (found) {
      // INTER_AREA maps pixel centres as x_full = (x_small + 0.5) / scale - 0.5.
      for (cv::Point2f& c : corners) {
        c.x = static_cast<float>((c.x + 0.5) / scale - 0.5);
        c.y = static_cast<float>((c.y + 0.5) / scale - 0.5);
      }
      // Refine on the full photo; the window is a quarter of a square.
      double spacing = 0;
      for (int r = 0; r < spec.rows; ++r) {
        for (int c = 0; c + 1 < spec.cols; ++c) {
          spacing += cv::norm(corners[static_cast<size_t>(r * spec.cols + c + 1)] -
                              corners[static_cast<size_t>(r * spec.cols + c)]);
        }
      }
      spacing /= spec.rows * (spec.cols - 1);
      const int half = std::clamp(static_cast<int>(std::lround(spacing / 4)), 2, 15);
      RefineCorners(grey, half, corners);
    }
  }
  if (!found) {
    scale = 1.0;
    found = cv::findChessboardCornersSB(grey, pattern, corners, flags);
  }
  if (!found) {
    // Fallback for photos SB rejects (uneven light, strong distortion): the
    // classic quad detector, refined with cornerSubPix.
    found = cv::findChessboardCorners(grey, pattern, corners,
                                      cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
    if (found) {
      const double spacing = cv::norm(corners[1] - corners[0]);
      const int half = std::clamp(static_cast<int>(std::lround(spacing / 4)), 2, 15);
      cv::cornerSubPix(grey, corners, cv::Size(half, half), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 60, 1e-4));
    }
  }
  if (!found) {
    // Say what is there: the whole corner grid SB sees (CALIB_CB_LARGER from
    // a 3x3 start, on the reduced copy) points to a hidden part or a wrong
    // inner_corners. It is named in the declaration's orientation.
    cv::Mat small = grey;
    if (long_side > options.detect_max_side_px) {
      const double s = static_cast<double>(options.detect_max_side_px) / long_side;
      cv::resize(grey, small, cv::Size(), s, s, cv::INTER_AREA);
    }
    std::string seen = "no checkerboard corner grid (3x3 or larger) was seen";
    if (const std::optional<cv::Size> grid = detail::VisibleCornerGrid(small)) {
      int c = grid->width, r = grid->height;
      if (spec.cols < spec.rows) std::swap(c, r);
      seen =
          "a " + std::to_string(c) + "x" + std::to_string(r) + " grid of inner corners is visible";
    }
    d.reason = "no " + std::to_string(spec.cols) + "x" + std::to_string(spec.rows) +
               " checkerboard (inner corners) found; " + seen +
               "; check inner_corners (squares minus one in each direction) and that the whole "
               "board is in the photo";
    return d;
  }
  d.found = true;
  for (size_t k = 0; k < corners.size(); ++k) {
    d.image_px.emplace_back(corners[k].x, corners[k].y);
    d.board_mm.emplace_back(
        static_cast<double>(k % static_cast<size_t>(spec.cols)) * spec.square_mm,
        static_cast<double>(k / static_cast<size_t>(spec.cols)) * spec.square_mm);
  }
  return d;
}

// Bilinear sample of an 8-bit image (clamped at the border).
float Sample(const cv::Mat& img, double x, double y) {
  x = std::clamp(x, 0.0, img.cols - 1.001);
  y = std::clamp(y, 0.0, img.rows - 1.001);
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
  const unsigned char* r0 = img.ptr<unsigned char>(y0);
  const unsigned char* r1 = img.ptr<unsigned char>(y0 + 1);
  return (r0[x0] * (1 - fx) + r0[x0 + 1] * fx) * (1 - fy) +
         (r1[x0] * (1 - fx) + r1[x0 + 1] * fx) * fy;
}

// One profile across a tag's border: samples of the photo along the side's
// outward normal, s = 0 at the current edge estimate.
struct BorderProfile {
  cv::Point2d p, n;  // sample origin on the side, outward normal
  std::vector<double> s, v;
  double in = 0, out = 0;  // levels half a cell inside / outside
};

// Model of a profile: white outside the edge e, the black border band inside
// it, then the neighbouring data cell, all blurred by a Gaussian of sigma:
//   I(s) = B + (W - B) Phi((s - e)/sigma) + (D - B) (1 - Phi((s - e + band)/sigma))
// (the last term only while the band is thin enough to be in the window).
// Gauss-Newton on (e, sigma, B, W, D), or with sigma held at `fixed_sigma` > 0.
// A symmetric blur of the thin band does not bias e, where a threshold
// crossing would be. Returns false when the fit is unusable.
bool FitBorderProfile(const BorderProfile& pr, double band, bool thin, double cell,
                      double fixed_sigma, double* prm) {
  prm[0] = 0;
  prm[1] = fixed_sigma > 0 ? fixed_sigma : 1.0;
  prm[2] = pr.in;
  prm[3] = pr.out;
  prm[4] = pr.v.front();
  const auto model = [&](const double* q, double sp) {
    const double sg = std::max(0.2, q[1]);
    const double p1 = 0.5 * std::erfc(-(sp - q[0]) / (sg * std::sqrt(2.0)));
    const double p2 = 0.5 * std::erfc(-(sp - q[0] + band) / (sg * std::sqrt(2.0)));
    return q[2] + (q[3] - q[2]) * p1 + (thin ? (q[4] - q[2]) * (1 - p2) : 0.0);
  };
  for (int it = 0; it < 10; ++it) {
    cv::Matx<double, 5, 5> jtj = cv::Matx<double, 5, 5>::zeros();
    cv::Vec<double, 5> jtr = cv::Vec<double, 5>::all(0);
    for (size_t m = 0; m < pr.s.size(); ++m) {
      const double f = model(prm, pr.s[m]);
      const double r = f - pr.v[m];
      double jrow[5];
      for (int q = 0; q < 5; ++q) {
        if (q == 1 && fixed_sigma > 0) {
          jrow[q] = 0;
          continue;
        }
        double hp[5];
        std::copy(prm, prm + 5, hp);
        const double dq = q < 2 ? 1e-4 : 1e-2;
        hp[q] += dq;
        jrow[q] = (model(hp, pr.s[m]) - f) / dq;
      }
      for (int u = 0; u < 5; ++u) {
        jtr[u] += jrow[u] * r;
        for (int v = 0; v < 5; ++v) jtj(u, v) += jrow[u] * jrow[v];
      }
    }
    for (int u = 0; u < 5; ++u) jtj(u, u) = jtj(u, u) * (1.0 + 1e-3) + 1e-9;
    cv::Vec<double, 5> delta;
    if (!cv::solve(jtj, -jtr, delta, cv::DECOMP_CHOLESKY)) return false;
    for (int q = 0; q < 5; ++q) prm[q] += delta[q];
    prm[1] = std::clamp(prm[1], 0.2, cell);
    if (std::abs(delta[0]) < 1e-4) break;
  }
  return std::abs(prm[0]) <= 0.5 * cell && prm[3] - prm[2] >= 10;
}

// Refines a tag's four black-border corners by fitting a line to each side:
// profiles across the side's outer edge are fitted with the blurred-band model
// above, first each on its own, then again with the tag's median blur held
// fixed (one blur for the whole tag: this keeps e from trading off against
// sigma and the data cell's level); the sides stay straight under perspective,
// so adjacent lines meet at the corners. `grey` is the 8-bit photo.
void RefineTagCorners(const cv::Mat& grey, int width_at_border, int border_cells,
                      std::array<cv::Point2d, 4>& c) {
  const cv::Point2d centre = (c[0] + c[1] + c[2] + c[3]) * 0.25;
  std::array<std::vector<BorderProfile>, 4> profiles;
  std::array<double, 4> cells{};
  std::vector<double> sigmas;
  const auto band_of = [&](size_t k) { return border_cells * cells[k]; };
  for (size_t k = 0; k < 4; ++k) {
    const cv::Point2d a = c[k], b = c[(k + 1) % 4];
    const double len = cv::norm(b - a);
    cells[k] = len / width_at_border;
    if (cells[k] < 2) return;  // too small to refine
    const cv::Point2d dir = (b - a) / len;
    cv::Point2d n(-dir.y, dir.x);
    if ((a - centre).dot(n) < 0) n = -n;
    // The window: up to 8 px outside the edge; inside, across the band and 0.2
    // cell beyond it while the band is thin, else 8 px. Every 0.25 px; up to 24
    // profiles per side (the line fit needs no more).
    const double band = band_of(k);
    const bool thin = band <= 10;
    const double inner = thin ? band + 0.2 * cells[k] : 8.0;
    const double outer = std::min(0.9 * cells[k], 8.0);
    const int samples = std::clamp(static_cast<int>(len / 1.5), 8, 24);
    for (int i = 0; i <= samples; ++i) {
      BorderProfile pr;
      pr.p = a + (0.15 + 0.7 * i / samples) * (b - a);
      pr.n = n;
      const auto at = [&](double s) { return Sample(grey, pr.p.x + s * n.x, pr.p.y + s * n.y); };
      pr.in = at(-0.5 * cells[k]);
      pr.out = at(0.5 * cells[k]);
      if (pr.out - pr.in < 20) continue;
      for (double sp = -inner; sp <= outer; sp += 0.25) {
        pr.s.push_back(sp);
        pr.v.push_back(at(sp));
      }
      double prm[5];
      if (FitBorderProfile(pr, band, thin, cells[k], -1, prm)) sigmas.push_back(prm[1]);
      profiles[k].push_back(std::move(pr));
    }
  }
  if (sigmas.size() < 8) return;
  std::nth_element(sigmas.begin(), sigmas.begin() + static_cast<long>(sigmas.size() / 2),
                   sigmas.end());
  const double sigma = sigmas[sigmas.size() / 2];
  std::array<cv::Vec4d, 4> lines;  // (point x, point y, direction x, direction y)
  for (size_t k = 0; k < 4; ++k) {
    std::vector<cv::Point2f> edge;
    for (const BorderProfile& pr : profiles[k]) {
      double prm[5];
      if (!FitBorderProfile(pr, band_of(k), band_of(k) <= 10, cells[k], sigma, prm)) continue;
      edge.emplace_back(static_cast<float>(pr.p.x + prm[0] * pr.n.x),
                        static_cast<float>(pr.p.y + prm[0] * pr.n.y));
    }
    if (edge.size() < 5) return;
    cv::Vec4f line;
    cv::fitLine(edge, line, cv::DIST_L2, 0, 0.01, 0.01);
    lines[k] = cv::Vec4d(line[2], line[3], line[0], line[1]);
  }
  std::array<cv::Point2d, 4> refined;
  for (size_t k = 0; k < 4; ++k) {
    const cv::Vec4d& l1 = lines[(k + 3) % 4];  // side ending at corner k
    const cv::Vec4d& l2 = lines[k];            // side starting at corner k
    const double det = l1[2] * (-l2[3]) - l1[3] * (-l2[2]);
    if (std::abs(det) < 1e-6) return;
    const double dx = l2[0] - l1[0], dy = l2[1] - l1[1];
    const double u = (dx * (-l2[3]) - dy * (-l2[2])) / det;
    refined[k] = cv::Point2d(l1[0] + u * l1[2], l1[1] + u * l1[3]);
    if (cv::norm(refined[k] - c[k]) > 0.5 * cells[k]) return;
  }
  c = refined;
}

// Board-plane corners (mm) of grid tag k (0-based from first_id), in the
// tag's own corner order (top-left, top-right, bottom-right, bottom-left as the
// tag is drawn). Standard layout: ids row-major from the top-left. Kalibr's
// AprilGrid: ids row-major from the bottom-left (tag 0 bottom-left, rows going
// up, as Kalibr's target documents its point ordering).
std::array<cv::Point2d, 4> GridTagMm(const AprilTagGridSpec& spec, int k, bool rows_from_bottom) {
  const double spacing = spec.tag_mm + spec.gap_mm, s = spec.tag_mm;
  const int row = rows_from_bottom ? spec.rows - 1 - k / spec.cols : k / spec.cols;
  const double x = (k % spec.cols) * spacing, y = row * spacing;
  return {{{x, y}, {x + s, y}, {x + s, y + s}, {x, y + s}}};
}

// Kalibr's AprilGrid: each tag corner touches a corner square, an X junction
// that cornerSubPix locates without the inward bias a detection on a dilated
// copy leaves (and that the border-profile fit, disturbed by the corner
// squares, does not remove: the tags' side over their pitch came out 1-3 %
// short on the real AprilGrids, and within 0.2 % on the least distorted ones
// with this). `smooth` is the photo blurred by 1 px; the window is 0.4 gap.
// Returns false, leaving `c` as it was, unless every corner converged within
// half the window.
bool RefineGridJunctions(const cv::Mat& smooth, const AprilTagGridSpec& spec,
                         std::vector<cv::Point2f>& c) {
  double side = 0;
  for (size_t i = 0; i < 4; ++i) side += 0.25 * cv::norm(c[i] - c[(i + 1) % 4]);
  const int half =
      std::max(2, static_cast<int>(std::lround(0.4 * side * spec.gap_mm / spec.tag_mm)));
  const float lo = static_cast<float>(half + 2);
  for (const cv::Point2f& q : c)
    if (q.x < lo || q.y < lo || q.x > static_cast<float>(smooth.cols) - lo - 1 ||
        q.y > static_cast<float>(smooth.rows) - lo - 1)
      return false;
  std::vector<cv::Point2f> sub = c;
  cv::cornerSubPix(smooth, sub, cv::Size(half, half), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 40, 0.01));
  for (size_t i = 0; i < 4; ++i)
    if (!(cv::norm(sub[i] - c[i]) < 0.5 * half)) return false;
  c = sub;
  return true;
}

// Grid-guided recovery of tags the detector missed (a Kalibr grid's tags at the
// edge of a fisheye view, seen obliquely, fail quad finding): each missing
// position is predicted by a homography of the found tags around it (grid
// distance 1, else 2); the expected drawing there (the id's cells, the white
// gap and the grid's corner squares) is aligned to the photo by ECC on a
// homography; the tag is accepted only when the correlation exceeds 0.7 and
// the cells sampled inside the aligned quad match the id's drawing (border
// and data cells) within `max_mismatch` cells. Repeats while tags are recovered, so a recovered tag
// helps predict the next. `smooth` is `grey` blurred by 1 px (for
// RefineGridJunctions). Appends to `tags`; returns how many were recovered.
int RecoverGridTags(const cv::Mat& grey, const cv::Mat& smooth, const AprilTagGridSpec& spec,
                    const apriltag::Family& family, std::vector<apriltag::TagDetection>& tags,
                    int max_mismatch) {
  const int n = spec.cols * spec.rows;
  const auto mm_corners = [&](int k) { return GridTagMm(spec, k, true); };
  std::map<int, std::array<cv::Point2d, 4>> found;
  std::map<int, int> count;
  for (const auto& t : tags) ++count[t.id];
  for (const auto& t : tags) {
    const int k = t.id - spec.first_id;
    if (k >= 0 && k < n && count[t.id] == 1) found[k] = t.corners_px;
  }
  const int total = family.total_width(), at_border = family.width_at_border();
  const double b0 = 0.5 * (total - at_border);
  int recovered = 0;
  for (bool progress = true; progress;) {
    progress = false;
    for (int k = 0; k < n; ++k) {
      if (found.count(k)) continue;
      std::vector<cv::Point2d> mm, px;
      for (const int reach : {1, 2}) {
        mm.clear();
        px.clear();
        for (const auto& [j, c] : found) {
          if (std::abs(j % spec.cols - k % spec.cols) > reach ||
              std::abs(j / spec.cols - k / spec.cols) > reach)
            continue;
          const auto m = mm_corners(j);
          mm.insert(mm.end(), m.begin(), m.end());
          px.insert(px.end(), c.begin(), c.end());
        }
        if (mm.size() >= 12) break;
      }
      if (mm.size() < 8) continue;
      const cv::Mat H = cv::findHomography(mm, px, 0);
      if (H.empty()) continue;
      const auto m = mm_corners(k);
      std::vector<cv::Point2d> pred(m.begin(), m.end());
      cv::perspectiveTransform(pred, pred, H);
      const double side = 0.25 * (cv::norm(pred[0] - pred[1]) + cv::norm(pred[1] - pred[2]) +
                                  cv::norm(pred[2] - pred[3]) + cv::norm(pred[3] - pred[0]));
      // Align the expected drawing (the tag, the white gap around it and the
      // grid's corner squares at its corners, `margin` cells wide) to the
      // photo by ECC on a homography that starts at the prediction.
      constexpr double kMargin = 1.5;                             // cells around the border square
      const double ppc = std::clamp(side / at_border, 3.0, 8.0);  // template px per cell
      const int t_size = static_cast<int>(std::lround((at_border + 2 * kMargin) * ppc));
      const std::vector<std::uint8_t> bitmap = family.Bitmap(spec.first_id + k);
      cv::Mat templ(t_size, t_size, CV_8U);
      for (int v = 0; v < t_size; ++v) {
        for (int u = 0; u < t_size; ++u) {
          const double x = (u + 0.5) / ppc - kMargin, y = (v + 0.5) / ppc - kMargin;
          const bool in_x = x >= 0 && x < at_border, in_y = y >= 0 && y < at_border;
          uchar value = 255;
          if (in_x && in_y) {
            value = bitmap[static_cast<size_t>(static_cast<int>(b0 + y) * total +
                                               static_cast<int>(b0 + x))];
          } else if (!in_x && !in_y) {
            value = 0;  // a corner square
          }
          templ.at<uchar>(v, u) = value;
        }
      }
      // template px -> cells -> board mm (the tag's corners m[0..3]) -> photo px
      const cv::Matx33d cells_from_template(1 / ppc, 0, 0.5 / ppc - kMargin, 0, 1 / ppc,
                                            0.5 / ppc - kMargin, 0, 0, 1);
      const cv::Point2d ex = (m[1] - m[0]) / at_border, ey = (m[3] - m[0]) / at_border;
      const cv::Matx33d mm_from_cells(ex.x, ey.x, m[0].x, ex.y, ey.y, m[0].y, 0, 0, 1);
      const cv::Matx33d h(H.ptr<double>());  // findHomography returns CV_64F
      cv::Matx33f warp = cv::Matx33f(h * mm_from_cells * cells_from_template);
      warp *= 1.0f / warp(2, 2);
      double ecc = 0;
      try {
        cv::Mat warp_mat(warp);
        ecc = cv::findTransformECC(
            templ, grey, warp_mat, cv::MOTION_HOMOGRAPHY,
            cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 60, 1e-5),
            cv::noArray(), 5);
        warp = cv::Matx33f(warp_mat);
      } catch (const cv::Exception&) {
        continue;  // did not converge
      }
      if (!(ecc > 0.7)) continue;
      std::vector<cv::Point2f> c;
      for (const cv::Point2d& q : std::vector<cv::Point2d>{
               {kMargin * ppc - 0.5, kMargin * ppc - 0.5},
               {(kMargin + at_border) * ppc - 0.5, kMargin * ppc - 0.5},
               {(kMargin + at_border) * ppc - 0.5, (kMargin + at_border) * ppc - 0.5},
               {kMargin * ppc - 0.5, (kMargin + at_border) * ppc - 0.5}}) {
        const cv::Vec3d w = cv::Matx33d(warp) * cv::Vec3d(q.x, q.y, 1);
        c.emplace_back(static_cast<float>(w[0] / w[2]), static_cast<float>(w[1] / w[2]));
      }
      bool stayed = true;
      for (size_t i = 0; i < 4; ++i)
        stayed = stayed && cv::norm(cv::Point2d(c[i]) - pred[i]) < 0.3 * side;
      if (!stayed) continue;
      // The homography fits the whole patch; each corner is then refined on
      // its own.
      RefineGridJunctions(smooth, spec, c);
      // Sample every cell inside the border square's corners.
      std::vector<cv::Point2d> cell_corners = {
          {b0, b0}, {b0 + at_border, b0}, {b0 + at_border, b0 + at_border}, {b0, b0 + at_border}};
      const cv::Mat G = cv::getPerspectiveTransform(
          std::vector<cv::Point2f>(cell_corners.begin(), cell_corners.end()),
          std::vector<cv::Point2f>(c.begin(), c.end()));
      std::vector<cv::Point2d> centres;
      std::vector<int> expected;
      for (int y = static_cast<int>(b0); y < static_cast<int>(b0) + at_border; ++y) {
        for (int x = static_cast<int>(b0); x < static_cast<int>(b0) + at_border; ++x) {
          centres.emplace_back(x + 0.5, y + 0.5);
          expected.push_back(bitmap[static_cast<size_t>(y * total + x)] > 127);
        }
      }
      cv::perspectiveTransform(centres, centres, G);
      std::vector<double> level;
      double sum[2] = {0, 0};
      int num[2] = {0, 0};
      for (size_t i = 0; i < centres.size(); ++i) {
        const cv::Point2d& q = centres[i];
        const int x0 = static_cast<int>(std::floor(q.x)), y0 = static_cast<int>(std::floor(q.y));
        if (x0 < 0 || y0 < 0 || x0 + 1 >= grey.cols || y0 + 1 >= grey.rows) break;
        const double fx = q.x - x0, fy = q.y - y0;
        const double v =
            (1 - fy) * ((1 - fx) * grey.at<uchar>(y0, x0) + fx * grey.at<uchar>(y0, x0 + 1)) +
            fy * ((1 - fx) * grey.at<uchar>(y0 + 1, x0) + fx * grey.at<uchar>(y0 + 1, x0 + 1));
        level.push_back(v);
        sum[expected[i]] += v;
        ++num[expected[i]];
      }
      if (level.size() != centres.size() || !num[0] || !num[1]) continue;
      const double black = sum[0] / num[0], white = sum[1] / num[1];
      if (white - black < 20) continue;
      int mismatch = 0;
      for (size_t i = 0; i < level.size(); ++i)
        mismatch += (level[i] > 0.5 * (black + white)) != (expected[i] != 0);
      if (mismatch > max_mismatch) continue;
      apriltag::TagDetection t;
      t.id = spec.first_id + k;
      t.hamming = mismatch;
      for (size_t i = 0; i < 4; ++i) t.corners_px[i] = cv::Point2d(c[i]);
      tags.push_back(t);
      found[k] = t.corners_px;
      ++recovered;
      progress = true;
    }
  }
  return recovered;
}

BoardDetection DetectAprilGrid(const cv::Mat& grey, const AprilTagGridSpec& spec,
                               const CalibOptions& options) {
  BoardDetection d;
  d.image_size = grey.size();
  apriltag::DetectorOptions o;
  o.quad_decimate = static_cast<float>(options.apriltag_decimate > 0 ? options.apriltag_decimate
                                                                     : AutoDecimate(grey));
  o.threads = options.threads;
  o.max_hamming = options.apriltag_max_hamming;
  o.refine_edges = true;  // the library's own edge refinement; ours follows
  const auto ours = [&](const std::vector<apriltag::TagDetection>& found) {
    int n = 0;
    for (const auto& t : found)
      n += t.id >= spec.first_id && t.id < spec.first_id + spec.cols * spec.rows;
    return n;
  };
  int border_cells = 1;
  d.tag_layout = "standard";
  auto family = std::make_unique<apriltag::Family>(spec.family);
  std::vector<apriltag::TagDetection> tags = apriltag::Detector(*family, o).Detect(grey);
  if (2 * ours(tags) < spec.cols * spec.rows && spec.family == "tag36h11") {
    // Kalibr's AprilGrid: two-cell borders, and black squares touching the
    // tags' corners, which split the white ring the quad detector follows.
    // Dilating white by one or two pixels parts them; small photos are also
    // searched at twice the size. Detections of every variant are merged.
    auto wide = std::make_unique<apriltag::Family>(spec.family, 2);
    const apriltag::Detector detector(*wide, o);
    std::vector<apriltag::TagDetection> kalibr;
    const auto merge = [&](const std::vector<apriltag::TagDetection>& found, double sx, double sy) {
      for (apriltag::TagDetection t : found) {
        for (cv::Point2d& p : t.corners_px)
          p = cv::Point2d((p.x + 0.5) / sx - 0.5, (p.y + 0.5) / sy - 0.5);
        const cv::Point2d c = (t.corners_px[0] + t.corners_px[2]) * 0.5;
        bool dup = false;
        for (const auto& k : kalibr) {
          dup = dup || (k.id == t.id && cv::norm((k.corners_px[0] + k.corners_px[2]) * 0.5 - c) <
                                            0.5 * cv::norm(t.corners_px[0] - t.corners_px[2]));
        }
        if (!dup) kalibr.push_back(t);
      }
    };
    const auto dilated = [](const cv::Mat& img, int r) {
      cv::Mat out;
      cv::dilate(img, out,
                 cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * r + 1, 2 * r + 1)));
      return out;
    };
    merge(detector.Detect(grey), 1, 1);
    merge(detector.Detect(dilated(grey, 1)), 1, 1);
    if (grey.total() <= 2'000'000) {
      // Small photos: the contact between corner squares and tags spans a
      // pixel or two, so also search enlarged copies with a little more dilation.
      for (const double scale : {1.5, 2.0, 3.0}) {
        cv::Mat up;
        cv::resize(grey, up, cv::Size(), scale, scale, cv::INTER_CUBIC);
        for (const int r : {1, 2, 3}) merge(detector.Detect(dilated(up, r)), scale, scale);
      }
      if (ours(kalibr) < spec.cols * spec.rows) {
        // Tags seen obliquely (the edge of a fisheye view) are foreshortened
        // to cells under two pixels along one axis: stretch that axis.
        apriltag::DetectorOptions smooth = o;
        smooth.quad_sigma = 0.8f;
        const apriltag::Detector stretched(*wide, smooth);
        for (const auto& [sx, sy] : {std::pair{2.0, 1.0}, {1.0, 2.0}, {3.0, 2.0}, {2.0, 3.0}}) {
          cv::Mat up;
          cv::resize(grey, up, cv::Size(), sx, sy, cv::INTER_CUBIC);
          for (const int r : {1, 2}) merge(stretched.Detect(dilated(up, r)), sx, sy);
        }
      }
    }
    if (ours(kalibr) > ours(tags)) {
      tags = kalibr;
      family = std::move(wide);
      border_cells = 2;
      d.tag_layout = "kalibr";
    }
  }
  cv::Mat smooth;  // Kalibr grids: for the corner-square junctions
  if (border_cells == 2) {
    cv::GaussianBlur(grey, smooth, cv::Size(), 1.0);
    RecoverGridTags(grey, smooth, spec, *family, tags, options.apriltag_max_hamming + 1);
  }
  d.tags_seen = static_cast<int>(tags.size());
  if (const std::string layout = detail::CheckTagLayout(detail::TagsSeen(tags), spec);
      !layout.empty()) {
    d.reason = "the tags do not fit the declared grid: " + layout;
    return d;
  }
  std::map<int, int> count;
  for (const auto& t : tags) ++count[t.id];
  for (const auto& t : tags) {
    const int k = t.id - spec.first_id;
    if (k < 0 || k >= spec.cols * spec.rows || count[t.id] > 1) continue;  // not ours, or ambiguous
    std::array<cv::Point2d, 4> px = t.corners_px;
    std::vector<cv::Point2f> junctions(px.begin(), px.end());
    if (border_cells == 2 && RefineGridJunctions(smooth, spec, junctions)) {
      for (size_t i = 0; i < 4; ++i) px[i] = cv::Point2d(junctions[i]);
    } else {
      RefineTagCorners(grey, family->width_at_border(), border_cells, px);
    }
    const std::array<cv::Point2d, 4> mm = GridTagMm(spec, k, border_cells == 2);
    for (int c = 0; c < 4; ++c) {
      d.image_px.push_back(px[static_cast<size_t>(c)]);
      d.board_mm.push_back(mm[static_cast<size_t>(c)]);
      d.tag_ids.push_back(t.id);
    }
  }
  if (d.image_px.empty()) {
    std::ostringstream s;
    s << "no tag of the " << SpecName(BoardSpec{BoardSpec::Type::kAprilTagGrid, {}, spec})
      << " found; saw " << tags.size() << " " << spec.family << " tag(s) with other ids";
    d.reason = s.str();
    return d;
  }
  // A declared line no tag was seen in, off the board's paper: the grid is
  // declared too large.
  d.reason = detail::DeclaredLinesOffTheBoard(grey, spec, border_cells == 2, d.image_px, d.board_mm,
                                              d.tag_ids);
  d.found = d.reason.empty();
  return d;
}

struct HomographyFit {
  cv::Matx33d px_from_mm;
  std::vector<unsigned char> inlier;
  int inliers = 0;
  double rms_px = 0;
  double params[8] = {};
};

// Robust fit (RANSAC for outliers), then least squares with Levenberg–Marquardt
// on the inliers, minimising the reprojection error in pixels.
HomographyFit FitHomography(const std::vector<cv::Point2d>& mm, const std::vector<cv::Point2d>& px,
                            double threshold_px) {
  HomographyFit fit;
  std::vector<unsigned char> mask;
  cv::Mat h0 = cv::findHomography(mm, px, cv::RANSAC, threshold_px, mask, 2000, 0.9999);
  if (h0.empty()) return fit;
  std::vector<cv::Point2d> in_mm, in_px;
  for (size_t i = 0; i < mm.size(); ++i) {
    if (mask[i]) {
      in_mm.push_back(mm[i]);
      in_px.push_back(px[i]);
    }
  }
  cv::Mat h = in_mm.size() >= 4 ? cv::findHomography(in_mm, in_px, 0) : h0;
  if (h.empty()) h = h0;
  h /= h.at<double>(2, 2);
  fit.px_from_mm = cv::Matx33d(h);
  for (int i = 0; i < 8; ++i) fit.params[i] = h.at<double>(i / 3, i % 3);
  fit.inlier = mask;
  double ss = 0;
  for (size_t i = 0; i < mm.size(); ++i) {
    if (!mask[i]) continue;
    const cv::Point2d e = ApplyH(fit.px_from_mm, mm[i]) - px[i];
    ss += e.dot(e);
    ++fit.inliers;
  }
  fit.rms_px = fit.inliers ? std::sqrt(ss / fit.inliers) : 0;
  return fit;
}

// mm_per_px at the pattern centre, as a function of the 8 homography parameters.
double MmPerPx(const double* h, const cv::Point2d& center_mm) {
  const cv::Matx33d px_from_mm = FromParams(h);
  return LocalScale(px_from_mm.inv(), ApplyH(px_from_mm, center_mm));
}

// Central difference of f(h) with respect to homography parameter p.
template <typename F>
auto CentralDifference(const double* params, int p, const F& f) {
  double hp[8], hm[8];
  std::copy(params, params + 8, hp);
  std::copy(params, params + 8, hm);
  const double step = 1e-7 * std::max(1.0, std::abs(params[p]));
  hp[p] += step;
  hm[p] -= step;
  return (f(hp) - f(hm)) * (1.0 / (2 * step));
}

// 1σ of mm_per_px: σ² (JᵀJ)⁻¹ for the homography parameters (J: pixel residuals
// by parameters, σ² from the residuals), pushed through the gradient.
double MmPerPxSigma(const HomographyFit& fit, const std::vector<cv::Point2d>& mm,
                    const cv::Point2d& center_mm) {
  const int n = fit.inliers;
  if (2 * n <= 8) return 0;
  cv::Mat jac(2 * n, 8, CV_64F);
  int row = 0;
  for (size_t i = 0; i < mm.size(); ++i) {
    if (!fit.inlier[i]) continue;
    for (int p = 0; p < 8; ++p) {
      const cv::Point2d d = CentralDifference(
          fit.params, p, [&](const double* h) { return ApplyH(FromParams(h), mm[i]); });
      jac.at<double>(row, p) = d.x;
      jac.at<double>(row + 1, p) = d.y;
    }
    row += 2;
  }
  const double sigma2 = fit.rms_px * fit.rms_px * n / (n - 4.0);  // SSR / (2n − 8)
  cv::Mat cov;
  cv::invert(jac.t() * jac, cov, cv::DECOMP_SVD);
  cov *= sigma2;
  cv::Mat grad(8, 1, CV_64F);
  for (int p = 0; p < 8; ++p) {
    grad.at<double>(p) =
        CentralDifference(fit.params, p, [&](const double* h) { return MmPerPx(h, center_mm); });
  }
  const cv::Mat var = grad.t() * cov * grad;
  return std::sqrt(std::max(0.0, var.at<double>(0)));
}

// Smallest / largest singular value of the centred board points: 0 for a line.
double Spread(const std::vector<cv::Point2d>& mm) {
  cv::Point2d mean(0, 0);
  for (const auto& p : mm) mean += p;
  mean *= 1.0 / static_cast<double>(mm.size());
  double sxx = 0, sxy = 0, syy = 0;
  for (const auto& p : mm) {
    const cv::Point2d d = p - mean;
    sxx += d.x * d.x;
    sxy += d.x * d.y;
    syy += d.y * d.y;
  }
  const double tr = sxx + syy, det = sxx * syy - sxy * sxy;
  const double disc = std::sqrt(std::max(0.0, tr * tr / 4 - det));
  const double l1 = tr / 2 + disc, l2 = tr / 2 - disc;
  return l1 > 0 ? std::sqrt(std::max(0.0, l2) / l1) : 0;
}

}  // namespace

bool CalibOptions::IsValid(std::string* why) const {
  const auto fail = [why](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (detect_max_side_px < 320) return fail("detect_max_side_px must be at least 320");
  if (!(apriltag_decimate == 0 || (apriltag_decimate >= 1 && apriltag_decimate <= 8))) {
    return fail("apriltag_decimate must be 0 (automatic) or in [1, 8]");
  }
  if (apriltag_max_hamming < 0 || apriltag_max_hamming > 3)
    return fail("apriltag_max_hamming must be in [0, 3]");
  if (threads < 1 || threads > 64) return fail("threads must be in [1, 64]");
  if (!(outlier_threshold_px > 0 && outlier_threshold_px <= 20))
    return fail("outlier_threshold_px must be in (0, 20]");
  if (min_points < 5) return fail("min_points must be at least 5");
  if (min_views_for_camera < 3) return fail("min_views_for_camera must be at least 3");
  return true;
}

OrderedJson CalibOptions::ToJson() const {
  return {{"detect_max_side_px", detect_max_side_px},     {"apriltag_decimate", apriltag_decimate},
          {"apriltag_max_hamming", apriltag_max_hamming}, {"threads", threads},
          {"outlier_threshold_px", outlier_threshold_px}, {"min_points", min_points},
          {"min_views_for_camera", min_views_for_camera}, {"fix_aspect_ratio", fix_aspect_ratio}};
}

PlaneMm::PlaneMm(const cv::Matx33d& board_mm_from_px, const cv::Point2d& board_center_px,
                 const std::optional<CameraModel>& camera)
    : mm_from_px_(board_mm_from_px), px_from_mm_(board_mm_from_px.inv()), camera_(camera) {
  // The frame is defined in undistorted pixels at the board centre.
  const cv::Point2d c = board_center_px;
  origin_mm_ = ApplyH(mm_from_px_, c);
  const cv::Point2d right = ApplyH(mm_from_px_, c + cv::Point2d(1, 0)) - origin_mm_;
  const cv::Point2d up = ApplyH(mm_from_px_, c + cv::Point2d(0, -1)) - origin_mm_;
  ex_ = right / cv::norm(right);
  const cv::Point2d up_orth = up - ex_ * up.dot(ex_);
  ey_ = up_orth / cv::norm(up_orth);
}

cv::Point2d PlaneMm::FromPx(const cv::Point2d& px) const {
  cv::Point2d p = px;
  if (camera_) {
    std::vector<cv::Point2d> in = {px}, out;
    cv::undistortPoints(in, out, camera_->K, camera_->dist, cv::noArray(), camera_->K);
    p = out[0];
  }
  const cv::Point2d m = ApplyH(mm_from_px_, p) - origin_mm_;
  return {m.dot(ex_), m.dot(ey_)};
}

cv::Point2d PlaneMm::ToPx(const cv::Point2d& mm) const {
  const cv::Point2d p = ApplyH(px_from_mm_, origin_mm_ + ex_ * mm.x + ey_ * mm.y);
  if (!camera_) return p;
  // Distort: OpenCV's model k1 k2 p1 p2 k3 on normalised coordinates.
  const cv::Matx33d& k = camera_->K;
  const double x = (p.x - k(0, 2)) / k(0, 0), y = (p.y - k(1, 2)) / k(1, 1);
  const std::vector<double>& d = camera_->dist;
  const auto coef = [&](size_t i) { return i < d.size() ? d[i] : 0.0; };
  const double r2 = x * x + y * y;
  const double radial = 1 + coef(0) * r2 + coef(1) * r2 * r2 + coef(4) * r2 * r2 * r2;
  const double xd = x * radial + 2 * coef(2) * x * y + coef(3) * (r2 + 2 * x * x);
  const double yd = y * radial + coef(2) * (r2 + 2 * y * y) + 2 * coef(3) * x * y;
  return {xd * k(0, 0) + k(0, 2), yd * k(1, 1) + k(1, 2)};
}

CalibrationFile ParseCalibration(const JsonView& root) {
  CalibrationFile c;
  const auto matrix = [](const JsonView& v) {
    if (v.Size() != 3) v.Fail("expected a 3x3 matrix");
    cv::Matx33d m;
    for (int r = 0; r < 3; ++r) {
      const std::vector<double> row = v.At(static_cast<size_t>(r)).Numbers(3);
      for (int k = 0; k < 3; ++k) m(r, k) = row[static_cast<size_t>(k)];
    }
    return m;
  };
  c.board_mm_from_px = matrix(root.Get("board_mm_from_px"));
  if (std::abs(cv::determinant(c.board_mm_from_px)) < 1e-18)
    root.Get("board_mm_from_px").Fail("is singular");
  const std::vector<double> centre = root.Get("board_center_px").Numbers(2);
  c.board_center_px = {centre[0], centre[1]};
  c.mm_per_px = root.Get("mm_per_px").PositiveNumber();
  if (auto cam = root.Find("camera")) {
    CameraModel m;
    const std::vector<double> size = cam->Get("image_size").Numbers(2);
    m.image_size = cv::Size(static_cast<int>(size[0]), static_cast<int>(size[1]));
    m.K = matrix(cam->Get("K"));
    for (const JsonView& d : cam->Get("dist").Elements()) m.dist.push_back(d.Number());
    c.camera = m;
  }
  return c;
}

cv::Point2d PatternCenterMm(const BoardSpec& board) {
  if (board.type == BoardSpec::Type::kCheckerboard) {
    const CheckerboardSpec& c = board.checkerboard;
    return {(c.cols - 1) * c.square_mm / 2, (c.rows - 1) * c.square_mm / 2};
  }
  const AprilTagGridSpec& g = board.apriltag_grid;
  const double sp = g.tag_mm + g.gap_mm;
  return {((g.cols - 1) * sp + g.tag_mm) / 2, ((g.rows - 1) * sp + g.tag_mm) / 2};
}

BoardDetection DetectBoard(const cv::Mat& grey, const BoardSpec& board,
                           const CalibOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("CalibOptions: " + why);
  if (grey.type() != CV_8UC1 || grey.empty())
    throw std::invalid_argument("DetectBoard: expected a non-empty CV_8UC1 image");
  return board.type == BoardSpec::Type::kCheckerboard
             ? DetectCheckerboard(grey, board.checkerboard, options)
             : DetectAprilGrid(grey, board.apriltag_grid, options);
}

Calibration Calibrate(const std::vector<BoardDetection>& detections, const BoardSpec& board,
                      const CalibOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("CalibOptions: " + why);
  Calibration cal;
  if (detections.empty()) {
    cal.reason = "no board photo given";
    return cal;
  }
  if (!detections[0].found) {
    cal.reason = detections[0].reason;
    return cal;
  }
  // Intrinsics from every view with enough points.
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> image;
  for (size_t i = 0; i < detections.size(); ++i) {
    const BoardDetection& d = detections[i];
    if (!d.found) {
      cal.warnings.push_back("board photo " + std::to_string(i) + " skipped: " + d.reason);
      continue;
    }
    if (static_cast<int>(d.image_px.size()) < options.min_points) continue;
    std::vector<cv::Point3f> o;
    std::vector<cv::Point2f> p;
    for (size_t k = 0; k < d.image_px.size(); ++k) {
      o.emplace_back(static_cast<float>(d.board_mm[k].x), static_cast<float>(d.board_mm[k].y),
                     0.0f);
      p.emplace_back(static_cast<float>(d.image_px[k].x), static_cast<float>(d.image_px[k].y));
    }
    object.push_back(o);
    image.push_back(p);
  }
  if (static_cast<int>(object.size()) >= options.min_views_for_camera) {
    cv::Mat k = cv::Mat::eye(3, 3, CV_64F), dist, std_int, std_ext, per_view;
    std::vector<cv::Mat> rvecs, tvecs;
    const int flags = options.fix_aspect_ratio ? cv::CALIB_FIX_ASPECT_RATIO : 0;
    const double rms = cv::calibrateCamera(
        object, image, detections[0].image_size, k, dist, rvecs, tvecs, std_int, std_ext, per_view,
        flags, cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-12));
    const double fx = k.at<double>(0, 0), fy = k.at<double>(1, 1);
    const double cx = k.at<double>(0, 2), cy = k.at<double>(1, 2);
    const cv::Size size = detections[0].image_size;
    const bool sane = std::isfinite(rms) && rms < 3 && fx > 0 && fy > 0 && cx > 0 && cy > 0 &&
                      cx < size.width && cy < size.height && std_int.at<double>(0) < 0.05 * fx;
    if (sane) {
      CameraModel cam;
      cam.image_size = size;
      cam.K = cv::Matx33d(k);
      for (int i = 0; i < static_cast<int>(dist.total()); ++i)
        cam.dist.push_back(dist.at<double>(i));
      cam.rms_px = rms;
      for (int i = 0; i < static_cast<int>(per_view.total()); ++i)
        cam.view_rms_px.push_back(per_view.at<double>(i));
      cal.camera = cam;
    } else {
      cal.warnings.push_back(
          "camera intrinsics not estimated: the board views do not constrain them (vary the "
          "board's tilt between photos)");
    }
  }
  // Homography of each view; the first one is the calibration.
  const cv::Point2d center_mm = PatternCenterMm(board);
  for (size_t i = 0; i < detections.size(); ++i) {
    const BoardDetection& d = detections[i];
    ViewResult v;
    v.points_found = static_cast<int>(d.image_px.size());
    if (!d.found || d.image_px.size() < 4) {
      cal.views.push_back(v);
      continue;
    }
    std::vector<cv::Point2d> px = d.image_px;
    if (cal.camera) {
      cv::undistortPoints(d.image_px, px, cal.camera->K, cal.camera->dist, cv::noArray(),
                          cal.camera->K);
    }
    const HomographyFit fit = FitHomography(d.board_mm, px, options.outlier_threshold_px);
    v.inliers = fit.inliers;
    v.reprojection_rms_px = fit.rms_px;
    cal.views.push_back(v);
    if (i != 0) continue;
    if (fit.inliers < options.min_points) {
      cal.reason = "too few points: " + std::to_string(fit.inliers) + " usable of " +
                   std::to_string(d.image_px.size()) + " found (need " +
                   std::to_string(options.min_points) + ")";
      return cal;
    }
    // Points that one homography cannot place are a board that does not
    // match its declaration (or is not flat): under half of them is an error,
    // under 80 % a warning (lens distortion without intrinsics also moves
    // the outer corners off the plane's homography).
    const int found_points = static_cast<int>(d.image_px.size());
    if (2 * fit.inliers < found_points) {
      cal.reason = "only " + std::to_string(fit.inliers) + " of the " +
                   std::to_string(found_points) +
                   " board points found fit one plane: the board does not match its declaration "
                   "(board.type and its grid), or it is not flat";
      return cal;
    }
    if (5 * fit.inliers < 4 * found_points) {
      cal.warnings.push_back("only " + std::to_string(fit.inliers) + " of the " +
                             std::to_string(found_points) +
                             " board points found fit one plane: check the board declaration, its "
                             "flatness and the lens distortion");
    }
    // Whole rows or columns of a tag grid never seen, though the fitted board
    // puts them well inside the photo, and DetectBoard could not see the
    // board's paper end before them: that part hidden (or a grid declared
    // larger than it is). The scale is still right, so a warning.
    if (board.type == BoardSpec::Type::kAprilTagGrid) {
      const AprilTagGridSpec& g = board.apriltag_grid;
      std::set<int> ids(d.tag_ids.begin(), d.tag_ids.end());
      const cv::Rect2d inside(0, 0, d.image_size.width, d.image_size.height);
      const auto unseen_inside = [&](int k) {
        if (ids.count(g.first_id + k)) return false;
        const std::array<cv::Point2d, 4> mm = GridTagMm(g, k, d.tag_layout == "kalibr");
        for (const cv::Point2d& c : mm)
          if (!inside.contains(ApplyH(fit.px_from_mm, c))) return false;
        return true;
      };
      std::vector<std::string> lines;
      for (int r = 0; r < g.rows; ++r) {
        bool all = true;
        for (int c = 0; c < g.cols && all; ++c) all = unseen_inside(r * g.cols + c);
        if (all)
          lines.push_back("row " + std::to_string(r + 1) + " (ids " +
                          std::to_string(g.first_id + r * g.cols) + "-" +
                          std::to_string(g.first_id + r * g.cols + g.cols - 1) + ")");
      }
      for (int c = 0; c < g.cols; ++c) {
        bool all = true;
        for (int r = 0; r < g.rows && all; ++r) all = unseen_inside(r * g.cols + c);
        if (all) lines.push_back("column " + std::to_string(c + 1));
      }
      if (!lines.empty()) {
        std::string list;
        for (const std::string& l : lines) list += (list.empty() ? "" : ", ") + l;
        cal.warnings.push_back("no tag of the declared grid's " + list +
                               " was seen, though the board found puts it inside the photo: "
                               "board.rows or board.cols too large, or that part hidden?");
      }
    }
    std::vector<cv::Point2d> inlier_mm;
    for (size_t k = 0; k < d.board_mm.size(); ++k) {
      if (fit.inlier[k]) inlier_mm.push_back(d.board_mm[k]);
    }
    if (Spread(inlier_mm) < 0.05) {
      cal.reason = "degenerate geometry: the points found lie nearly on one line";
      return cal;
    }
    const cv::Matx33d mm_from_px = fit.px_from_mm.inv();
    cal.board_mm_from_px = mm_from_px * (1.0 / mm_from_px(2, 2));
    cal.board_center_px = ApplyH(fit.px_from_mm, center_mm);
    cal.mm_per_px = LocalScale(cal.board_mm_from_px, cal.board_center_px);
    cal.mm_per_px_sigma = MmPerPxSigma(fit, d.board_mm, center_mm);
    if (!std::isfinite(cal.mm_per_px) || cal.mm_per_px <= 0) {
      cal.reason = "degenerate geometry: the board homography is singular";
      return cal;
    }
  }
  cal.ok = true;
  return cal;
}

cv::Mat DrawDetection(const cv::Mat& bgr, const BoardDetection& d, const BoardSpec& board) {
  cv::Mat out = bgr.clone();
  const int thick = std::max(1, out.cols / 800);
  const double font = std::max(0.4, out.cols / 2000.0);
  const auto pt = [](const cv::Point2d& p) {
    return cv::Point(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
  };
  if (!d.found) {
    cv::putText(out, "board not found", cv::Point(10, 30), cv::FONT_HERSHEY_SIMPLEX, font * 1.5,
                cv::Scalar(0, 0, 255), thick * 2);
    return out;
  }
  if (board.type == BoardSpec::Type::kCheckerboard) {
    for (size_t k = 0; k < d.image_px.size(); ++k) {
      const cv::Scalar colour = k == 0 ? cv::Scalar(0, 0, 255) : cv::Scalar(0, 200, 0);
      cv::circle(out, pt(d.image_px[k]), 3 * thick, colour, thick, cv::LINE_AA);
      if (k + 1 < d.image_px.size())
        cv::line(out, pt(d.image_px[k]), pt(d.image_px[k + 1]), cv::Scalar(255, 128, 0), 1,
                 cv::LINE_AA);
      cv::putText(out, std::to_string(k), pt(d.image_px[k]) + cv::Point(4, -4),
                  cv::FONT_HERSHEY_SIMPLEX, font * 0.6, colour, 1, cv::LINE_AA);
    }
  } else {
    for (size_t k = 0; k + 3 < d.image_px.size(); k += 4) {
      for (size_t c = 0; c < 4; ++c) {
        cv::line(out, pt(d.image_px[k + c]), pt(d.image_px[k + (c + 1) % 4]), cv::Scalar(0, 200, 0),
                 thick, cv::LINE_AA);
      }
      cv::circle(out, pt(d.image_px[k]), 3 * thick, cv::Scalar(0, 0, 255), thick, cv::LINE_AA);
      const cv::Point2d centre = (d.image_px[k] + d.image_px[k + 2]) * 0.5;
      cv::putText(out, std::to_string(d.tag_ids[k]), pt(centre), cv::FONT_HERSHEY_SIMPLEX, font,
                  cv::Scalar(255, 0, 255), thick, cv::LINE_AA);
    }
  }
  return out;
}

}  // namespace lidcal::calib
