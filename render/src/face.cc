#include "face.h"

#include <algorithm>
#include <cmath>

#include "random.h"

namespace lidcal::render {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegToRad = kPi / 180.0;

cv::Vec3f Mix(const cv::Vec3f& a, const cv::Vec3f& b, double t) {
  const auto tf = static_cast<float>(std::clamp(t, 0.0, 1.0));
  return a * (1.0f - tf) + b * tf;
}

// Thesis Table 4.2 (MODEL.md §6), mm, upward positive: [right, left] eye.
constexpr double kUpperUp15[2] = {2.1, 1.8};
constexpr double kUpperDown15[2] = {-3.0, -2.9};
constexpr double kLowerUp15[2] = {0.8, 1.2};
constexpr double kLowerDown15[2] = {-1.4, -1.5};

}  // namespace

SubjectShape MakeSubject(std::uint64_t seed, const FaceOptions& face) {
  Pcg32 rng(seed, 11);
  SubjectShape s;
  const double ipd = rng.Uniform(60, 67);
  // Per-subject scale of Table 4.2, within ±20 %; with the heights below the upper
  // lid keeps at least 1 mm of arch above the canthal line at −15°.
  const auto scale = [&rng] { return std::clamp(1.0 + 0.1 * rng.Normal(), 0.8, 1.2); };
  for (size_t e = 0; e < 2; ++e) {
    EyeShape& eye = s.eyes[e];
    eye.center_face_mm = cv::Vec2d(e == 0 ? -ipd / 2 : ipd / 2, 0);
    eye.medial_u = -rng.Uniform(12.5, 13.8);
    eye.medial_v = -rng.Uniform(0.2, 0.8);
    eye.lateral_u = rng.Uniform(14.0, 15.4);
    eye.lateral_v = rng.Uniform(0.0, 0.8);
    eye.upper_height_mm = rng.Uniform(4.6, 5.4);
    eye.upper_peak_s = rng.Uniform(0.42, 0.5);
    eye.upper_fullness = rng.Uniform(0.85, 1.1);
    eye.lower_height_mm = rng.Uniform(4.4, 5.2);
    eye.lower_peak_s = rng.Uniform(0.54, 0.62);
    eye.lower_fullness = rng.Uniform(0.9, 1.2);
    eye.crease_gap_mm = rng.Uniform(5.5, 7.5);
    eye.iris_radius_mm = rng.Uniform(5.6, 6.1);
    eye.pupil_radius_mm = rng.Uniform(1.4, 2.3);
    eye.rotation_radius_mm = rng.Uniform(12.5, 13.5);
    eye.up15_mm = {kUpperUp15[e] * scale(), kLowerUp15[e] * scale()};
    eye.down15_mm = {kUpperDown15[e] * scale(), kLowerDown15[e] * scale()};
  }
  static const char* kTones[] = {"light", "medium", "tan", "dark"};
  static const cv::Vec3f kToneRgb[] = {
      {0.86f, 0.68f, 0.58f}, {0.74f, 0.54f, 0.42f}, {0.60f, 0.42f, 0.30f}, {0.38f, 0.25f, 0.18f}};
  size_t tone = static_cast<size_t>(rng.Next() % 4);
  for (size_t i = 0; i < 4; ++i) {
    if (face.skin_tone == kTones[i]) tone = i;
  }
  s.skin_rgb = kToneRgb[tone];
  static const cv::Vec3f kIrisRgb[] = {
      {0.46f, 0.29f, 0.16f}, {0.40f, 0.52f, 0.62f}, {0.40f, 0.48f, 0.30f}, {0.55f, 0.40f, 0.22f}};
  s.iris_rgb = kIrisRgb[rng.Next() % 4];
  s.texture_seed = rng.Next();

  // Appearance variations, from their own stream: the base look above stays
  // the same for a seed whatever is asked here.
  Pcg32 vr(seed, 53);
  Appearance& look = s.look;
  static const char* kShapes[] = {"", "wide", "narrow", "hooded"};
  static const char* kIrisNames[] = {"dark", "brown", "hazel", "green", "blue", "grey"};
  static const cv::Vec3f kNamedIrisRgb[] = {{0.16f, 0.10f, 0.07f}, {0.46f, 0.29f, 0.16f},
                                            {0.55f, 0.40f, 0.22f}, {0.40f, 0.48f, 0.30f},
                                            {0.48f, 0.60f, 0.72f}, {0.58f, 0.60f, 0.62f}};
  if (face.varied) {
    look.eye_shape = kShapes[vr.Next() % 4];
    look.iris_colour = kIrisNames[vr.Next() % 6];
    look.limbus_softness = vr.Uniform();
    look.eyeliner = vr.Uniform() < 0.3 ? vr.Uniform(0.5, 1.0) : 0.0;
    look.skin_creases = vr.Uniform();
    look.glasses_glare = vr.Uniform() < 0.25 ? vr.Uniform(0.3, 0.8) : 0.0;
  } else {
    look.eye_shape = face.eye_shape;
    look.iris_colour = face.iris_colour;
    look.limbus_softness = face.limbus_softness;
    look.eyeliner = face.eyeliner;
    look.skin_creases = face.skin_creases;
    look.glasses_glare = face.glasses_glare;
  }
  // From a stream of its own, so that the looks above stay as they were drawn.
  Pcg32 fold_rng(seed, 59);
  look.epicanthic_fold = face.varied
                             ? (fold_rng.Uniform() < 0.25 ? fold_rng.Uniform(0.5, 1.0) : 0.0)
                             : face.epicanthic_fold;
  // Its own stream too. The bump's exponent grows by 2 at arch 1 (about 1 → 3): at 0°
  // the margin's middle then lies 0.21-0.28 iris radii above the quadratic
  // through its canthi and limbus crossings (the base shape: 0-0.03), the
  // most peaked of the clinical graders' lids (their maximum 0.25, 99th
  // percentile 0.18), and 0.25-0.40 of the half-chord above the crossings'
  // chord (graders: median 0.28, 95th percentile 0.40). An exponent of 5 put
  // it 0.43-0.50 radii above that quadratic, twice any real lid.
  Pcg32 arch_rng(seed, 61);
  look.upper_lid_arch = face.varied ? arch_rng.Uniform() : face.upper_lid_arch;
  for (EyeShape& eye : s.eyes) eye.upper_fullness += 2.0 * look.upper_lid_arch;
  // And the ring light's, from one more stream.
  Pcg32 ring_rng(seed, 67);
  look.ring_light =
      face.varied ? (ring_rng.Uniform() < 0.3 ? ring_rng.Uniform(0.4, 1.0) : 0.0) : face.ring_light;
  look.ring_radius_r = ring_rng.Uniform(0.45, 0.75);
  look.ring_turn_rad = ring_rng.Uniform(0, 45) * kDegToRad;
  look.glare_angle_rad = vr.Uniform(-35, 35) * kDegToRad;
  look.glare_offset_mm = cv::Vec2d(vr.Uniform(-5, 5), vr.Uniform(-2.5, 2.5));
  for (size_t i = 0; i < 6; ++i) {
    if (look.iris_colour == kIrisNames[i]) s.iris_rgb = kNamedIrisRgb[i];
  }
  for (EyeShape& eye : s.eyes) {
    if (look.eye_shape == "wide") {  // sclera above and below the iris at 0°
      eye.upper_height_mm = vr.Uniform(6.6, 7.4);
      eye.lower_height_mm = vr.Uniform(6.0, 6.6);
    } else if (look.eye_shape == "narrow") {
      eye.upper_height_mm = vr.Uniform(4.0, 4.4);
      eye.lower_height_mm = vr.Uniform(3.9, 4.3);
    } else if (look.eye_shape == "hooded") {  // the fold sits just above the lash line
      eye.upper_height_mm = vr.Uniform(4.4, 5.0);
      eye.crease_gap_mm = vr.Uniform(1.0, 1.8);
    } else if (look.eye_shape == "ptotic") {
      // A drooping upper lid (ptosis): at 0° its margin lies 0.15-0.35 iris
      // radii above the pupil's centre, over the pupil's top; the crease sits
      // high, as when the levator's aponeurosis has slipped.
      eye.upper_height_mm = vr.Uniform(1.0, 2.0);
      eye.crease_gap_mm = vr.Uniform(7.5, 9.5);
    }
  }
  look.nir = face.illumination == "nir";
  if (look.nir) {
    // Near-infrared: melanin barely absorbs, so every iris is a light grey and
    // skin is pale and even; the pupil and lashes stay dark.
    s.iris_rgb = cv::Vec3f(0.56f, 0.56f, 0.56f);
    s.skin_rgb = cv::Vec3f(0.80f, 0.78f, 0.77f);
  }
  return s;
}

double LidDisplacementMm(const EyeShape& eye, Lid lid, double gaze_deg) {
  const auto l = static_cast<size_t>(lid);
  const double up = eye.up15_mm[l], down = eye.down15_mm[l];
  const double a = (up - down) / 30.0;
  const double b = (up + down) / 450.0;
  return a * gaze_deg + b * gaze_deg * gaze_deg;
}

FaceScene::FaceScene(const SubjectShape& subject, const FaceOptions& face, const FacePose& pose,
                     std::uint64_t lash_seed)
    : subject_(subject), face_(face), pose_(pose) {
  for (size_t e = 0; e < 2; ++e) {
    const EyeShape& eye = subject_.eyes[e];
    EyeState& st = state_[e];
    st.upper_h =
        std::max(0.3, eye.upper_height_mm + LidDisplacementMm(eye, Lid::kUpper, pose.gaze_deg));
    st.lower_h =
        std::max(0.3, eye.lower_height_mm - LidDisplacementMm(eye, Lid::kLower, pose.gaze_deg));
    // The lateral canthus follows the lids a little (the medial one is tethered).
    st.lateral_shift_mm = 0.35 * 0.5 *
                          (LidDisplacementMm(eye, Lid::kUpper, pose.gaze_deg) +
                           LidDisplacementMm(eye, Lid::kLower, pose.gaze_deg));
    // Side gaze toward the image right moves the left eye's iris laterally
    // (local u up) and the right eye's medially.
    const double side_sign = e == 0 ? -1.0 : 1.0;
    const double side_rad = face.side_gaze_deg * kDegToRad;
    st.iris_center = cv::Vec2d(side_sign * eye.rotation_radius_mm * std::sin(side_rad),
                               eye.rotation_radius_mm * std::sin(pose.gaze_deg * kDegToRad));
    st.iris_ry_scale = std::cos(pose.gaze_deg * kDegToRad);
    st.iris_rx_scale = std::cos(side_rad);
    st.upper_alpha = std::log(0.5) / std::log(eye.upper_peak_s);
    st.lower_alpha = std::log(0.5) / std::log(eye.lower_peak_s);
  }
  BuildLashes(lash_seed);
}

cv::Vec2d FaceScene::PlaneFromFace(const cv::Vec2d& f) const {
  return {f[0] + pose_.head_shift_mm[0], -(f[1] + pose_.head_shift_mm[1])};
}

cv::Vec2d FaceScene::FaceFromPlane(const cv::Vec2d& p) const {
  return {p[0] - pose_.head_shift_mm[0], -p[1] - pose_.head_shift_mm[1]};
}

cv::Vec2d FaceScene::Local(Side side, const cv::Vec2d& f) const {
  const cv::Vec2d d = f - subject_.eyes[static_cast<size_t>(side)].center_face_mm;
  return {side == Side::kRight ? -d[0] : d[0], d[1]};
}

double FaceScene::Bump(double s, double alpha, double fullness) const {
  if (s <= 0 || s >= 1) return 0;
  return std::pow(std::sin(kPi * std::pow(s, alpha)), fullness);
}

double FaceScene::BaseV(size_t e, double s) const {
  const EyeShape& eye = subject_.eyes[e];
  return eye.medial_v + s * (eye.lateral_v + state_[e].lateral_shift_mm - eye.medial_v);
}

double FaceScene::UpperV(size_t e, double s) const {
  const double up = BaseV(e, s) + state_[e].upper_h * Bump(s, state_[e].upper_alpha,
                                                           subject_.eyes[e].upper_fullness);
  const double open = FoldOpen(s);
  if (!(open < 1)) return up;
  const double lo = LowerV(e, s);
  return lo + open * (up - lo);
}

double FaceScene::FoldOpen(double s) const {
  const double fold = subject_.look.epicanthic_fold;
  if (!(fold > 0)) return 1;
  // The fold's edge sweeps from the lower lid at its corner (MedialCornerS:
  // 12 % of the fissure times the fold's amount) up to the upper margin at 35 %.
  return SmoothStep(MedialCornerS(), 0.35 * fold, s);
}

double FaceScene::LowerV(size_t e, double s) const {
  return BaseV(e, s) -
         state_[e].lower_h * Bump(s, state_[e].lower_alpha, subject_.eyes[e].lower_fullness);
}

double FaceScene::CreaseV(size_t e, double s) const {
  const EyeShape& eye = subject_.eyes[e];
  return BaseV(e, s) +
         (eye.upper_height_mm + eye.crease_gap_mm) * Bump(s, state_[e].upper_alpha, 0.7);
}

cv::Vec2d FaceScene::MarginPoint(Side side, Lid lid, double s) const {
  const auto e = static_cast<size_t>(side);
  const EyeShape& eye = subject_.eyes[e];
  const double u = eye.medial_u + s * (eye.lateral_u - eye.medial_u);
  const double v = lid == Lid::kUpper ? UpperV(e, s) : LowerV(e, s);
  return {eye.center_face_mm[0] + (side == Side::kRight ? -u : u), eye.center_face_mm[1] + v};
}

cv::Vec2d FaceScene::IrisCenterFaceMm(Side side) const {
  const auto e = static_cast<size_t>(side);
  const cv::Vec2d c = state_[e].iris_center;
  const cv::Vec2d& o = subject_.eyes[e].center_face_mm;
  return {o[0] + (side == Side::kRight ? -c[0] : c[0]), o[1] + c[1]};
}

void FaceScene::BuildLashes(std::uint64_t seed) {
  Pcg32 rng(seed, 23);
  const double k_up = std::clamp(0.55 + 0.015 * pose_.gaze_deg, 0.25, 0.8);
  for (size_t e = 0; e < 2; ++e) {
    const EyeShape& eye = subject_.eyes[e];
    const Side side = static_cast<Side>(e);
    const double width = eye.lateral_u - eye.medial_u;
    const double sign = side == Side::kRight ? -1.0 : 1.0;
    const auto to_face = [&](double u, double v) {
      return cv::Vec2d(eye.center_face_mm[0] + sign * u, eye.center_face_mm[1] + v);
    };
    const auto add = [&](const cv::Vec2d& p0, const cv::Vec2d& p1, const cv::Vec2d& p2, double w0,
                         double w1) {
      Lash lash;
      for (size_t i = 0; i < lash.points.size(); ++i) {
        const double t = static_cast<double>(i) / (lash.points.size() - 1);
        const cv::Vec2d local = (1 - t) * (1 - t) * p0 + 2 * (1 - t) * t * p1 + t * t * p2;
        lash.points[i] = to_face(local[0], local[1]);
        lash.half_width_mm[i] = (w0 + (w1 - w0) * t) * (1.0 + subject_.look.eyeliner);  // mascara
      }
      lashes_.push_back(lash);
    };
    // Upper lashes: rooted just above the margin, up and out.
    const int n_upper =
        std::max(0, static_cast<int>(std::lround(face_.lash_density_per_mm * width * 1.05)));
    for (int i = 0; i < n_upper; ++i) {
      const double s = 0.04 + 0.93 * (i + rng.Uniform()) / std::max(1, n_upper);
      if (FoldOpen(s) < 0.999) continue;  // under the epicanthic fold
      const double u = eye.medial_u + s * width;
      const cv::Vec2d p0(u, UpperV(e, s) + rng.Uniform(0.1, 0.18));
      const double phi = ((s - 0.3) * 60.0 + 6.0 * rng.Normal()) * kDegToRad;
      const double len = face_.lash_length_mm * rng.Uniform(0.6, 1.0) *
                         (0.55 + 0.45 * std::sin(kPi * s)) *
                         (subject_.look.eye_shape == "hooded" ? 0.6 : 1.0);  // under the fold
      if (rng.Uniform() < face_.lash_hang_fraction) {
        const cv::Vec2d p1 = p0 + cv::Vec2d(0.3 * len * std::sin(phi), -0.28 * len);
        const cv::Vec2d p2 = p0 + cv::Vec2d(0.8 * len * std::sin(phi), 0.05 * len);
        add(p0, p1, p2, 0.04, 0.012);
      } else {
        const cv::Vec2d p1 = p0 + 0.5 * len * cv::Vec2d(std::sin(phi), k_up * std::cos(phi));
        const cv::Vec2d p2 =
            p0 + len * cv::Vec2d(1.05 * std::sin(phi), k_up * std::cos(phi) + 0.15);
        add(p0, p1, p2, 0.04, 0.012);
      }
    }
    // Lower lashes: sparse and short, rooted below the lower margin.
    const int n_lower = static_cast<int>(std::lround(0.3 * n_upper));
    for (int i = 0; i < n_lower; ++i) {
      const double s = 0.25 + 0.7 * (i + rng.Uniform()) / std::max(1, n_lower);
      const double u = eye.medial_u + s * width;
      const cv::Vec2d p0(u, LowerV(e, s) - rng.Uniform(0.3, 0.5));
      const double phi = (20.0 + (s - 0.5) * 40.0 + 8.0 * rng.Normal()) * kDegToRad;
      const double len = 2.2 * rng.Uniform(0.6, 1.0);
      const cv::Vec2d p1 = p0 + 0.5 * len * cv::Vec2d(std::sin(phi), -std::cos(phi));
      const cv::Vec2d p2 = p0 + len * cv::Vec2d(1.1 * std::sin(phi), -0.9 * std::cos(phi));
      add(p0, p1, p2, 0.025, 0.008);
    }
  }
  // Grid.
  if (lashes_.empty()) return;
  cv::Vec2d lo(1e9, 1e9), hi(-1e9, -1e9);
  for (const Lash& l : lashes_) {
    for (const cv::Vec2d& p : l.points) {
      lo = cv::Vec2d(std::min(lo[0], p[0]), std::min(lo[1], p[1]));
      hi = cv::Vec2d(std::max(hi[0], p[0]), std::max(hi[1], p[1]));
    }
  }
  grid_origin_ = lo - cv::Vec2d(0.1, 0.1);
  grid_w_ = static_cast<int>((hi[0] - lo[0] + 0.2) / grid_cell_mm_) + 1;
  grid_h_ = static_cast<int>((hi[1] - lo[1] + 0.2) / grid_cell_mm_) + 1;
  std::vector<std::vector<int>> cells(static_cast<size_t>(grid_w_ * grid_h_));
  for (size_t li = 0; li < lashes_.size(); ++li) {
    const Lash& l = lashes_[li];
    int last_cell = -1;
    for (size_t j = 0; j + 1 < l.points.size(); ++j) {
      const cv::Vec2d a = l.points[j], b = l.points[j + 1];
      const double r = l.half_width_mm[j];
      const int x0 = static_cast<int>((std::min(a[0], b[0]) - r - grid_origin_[0]) / grid_cell_mm_);
      const int x1 = static_cast<int>((std::max(a[0], b[0]) + r - grid_origin_[0]) / grid_cell_mm_);
      const int y0 = static_cast<int>((std::min(a[1], b[1]) - r - grid_origin_[1]) / grid_cell_mm_);
      const int y1 = static_cast<int>((std::max(a[1], b[1]) + r - grid_origin_[1]) / grid_cell_mm_);
      for (int y = std::max(0, y0); y <= std::min(grid_h_ - 1, y1); ++y) {
        for (int x = std::max(0, x0); x <= std::min(grid_w_ - 1, x1); ++x) {
          const int c = y * grid_w_ + x;
          auto& cell = cells[static_cast<size_t>(c)];
          if (c != last_cell && (cell.empty() || cell.back() != static_cast<int>(li))) {
            cell.push_back(static_cast<int>(li));
          }
        }
      }
    }
  }
  grid_start_.assign(cells.size() + 1, 0);
  for (size_t c = 0; c < cells.size(); ++c) {
    grid_start_[c + 1] = grid_start_[c] + static_cast<int>(cells[c].size());
    grid_items_.insert(grid_items_.end(), cells[c].begin(), cells[c].end());
  }
}

bool FaceScene::InLash(const cv::Vec2d& f) const {
  if (grid_w_ == 0) return false;
  const int x = static_cast<int>(std::floor((f[0] - grid_origin_[0]) / grid_cell_mm_));
  const int y = static_cast<int>(std::floor((f[1] - grid_origin_[1]) / grid_cell_mm_));
  if (x < 0 || y < 0 || x >= grid_w_ || y >= grid_h_) return false;
  const auto c = static_cast<size_t>(y * grid_w_ + x);
  for (int k = grid_start_[c]; k < grid_start_[c + 1]; ++k) {
    const Lash& l = lashes_[static_cast<size_t>(grid_items_[static_cast<size_t>(k)])];
    for (size_t j = 0; j + 1 < l.points.size(); ++j) {
      const cv::Vec2d a = l.points[j], ab = l.points[j + 1] - a;
      const double len2 = ab.dot(ab);
      const double t = len2 > 0 ? std::clamp((f - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
      const cv::Vec2d d = f - (a + t * ab);
      const double w = l.half_width_mm[j] + t * (l.half_width_mm[j + 1] - l.half_width_mm[j]);
      if (d.dot(d) < w * w) return true;
    }
  }
  return false;
}

int FaceScene::Classify(const cv::Vec2d& plane_mm) const {
  return ClassifyFace(FaceFromPlane(plane_mm));
}

int FaceScene::ClassifyFace(const cv::Vec2d& f) const {
  if (InLash(f)) return kLash;
  const size_t e = f[0] < 0 ? 0 : 1;  // right eye on the image left (face x < 0)
  const Side side = static_cast<Side>(e);
  const EyeShape& eye = subject_.eyes[e];
  const cv::Vec2d l = Local(side, f);
  if (l[0] <= eye.medial_u || l[0] >= eye.lateral_u || std::abs(l[1]) > 14) return kSkin;
  const double s = (l[0] - eye.medial_u) / (eye.lateral_u - eye.medial_u);
  const double v = l[1];
  if (v >= UpperV(e, s) || v <= LowerV(e, s)) return kSkin;
  // Inside the palpebral fissure: the globe.
  const cv::Vec2d iris_c = IrisCenterFaceMm(side);
  const cv::Vec2d cl = iris_c + cv::Vec2d(-1.2, 1.3);
  if ((f - cl).dot(f - cl) < 0.32 * 0.32) return kCatchlight;
  if (subject_.look.ring_light > 0) {
    // The ring light's spots: its reflection follows the cornea, so the iris.
    const Appearance& look = subject_.look;
    const double ring_mm = look.ring_radius_r * eye.iris_radius_mm;
    const double spot_mm = 0.12 + 0.18 * look.ring_light;
    const cv::Vec2d d = f - iris_c;
    if (std::abs(std::sqrt(d.dot(d)) - ring_mm) < spot_mm) {
      for (int k = 0; k < 8; ++k) {
        const double t = look.ring_turn_rad + k * kPi / 4;
        const cv::Vec2d spot = ring_mm * cv::Vec2d(std::cos(t), std::sin(t));
        if ((d - spot).dot(d - spot) < spot_mm * spot_mm) return kCatchlight;
      }
    }
  }
  const cv::Vec2d ic = state_[e].iris_center;
  const double du = (l[0] - ic[0]) / state_[e].iris_rx_scale,
               dv = (l[1] - ic[1]) / state_[e].iris_ry_scale;
  const double r2 = du * du + dv * dv;
  if (r2 < eye.pupil_radius_mm * eye.pupil_radius_mm) return kPupil;
  if (r2 < eye.iris_radius_mm * eye.iris_radius_mm) return kIris;
  const double cu = (l[0] - eye.medial_u) / 2.4, cv_ = (l[1] - BaseV(e, 0) - 0.1) / 1.5;
  if (cu * cu + cv_ * cv_ < 1) return kCaruncle;
  return kSclera;
}

cv::Vec3f FaceScene::Color(int region, const cv::Vec2d& plane_mm) const {
  const cv::Vec2d f = FaceFromPlane(plane_mm);
  if (mask_mode_) {
    const bool globe = region == kSclera || region == kIris || region == kPupil ||
                       region == kCatchlight || region == kCaruncle;
    return globe ? cv::Vec3f(1, 1, 1) : cv::Vec3f(0, 0, 0);
  }
  cv::Vec3f c;
  switch (region) {
    case kSkin:
      c = SkinColor(f);
      break;
    case kLash: {
      const float n = ValueNoise(f[0] / 0.7, f[1] / 0.7, subject_.texture_seed + 7);
      c = cv::Vec3f(0.05f, 0.037f, 0.03f) * (0.8f + 0.4f * n);
      break;
    }
    default:
      c = GlobeColor(region, f);
      break;
  }
  if (subject_.look.glasses_glare > 0)
    c = Mix(c, cv::Vec3f(0.92f, 0.93f, 0.95f), subject_.look.glasses_glare * Glare(f));
  return c;
}

double FaceScene::Glare(const cv::Vec2d& f) const {
  const size_t e = f[0] < 0 ? 0 : 1;
  const cv::Vec2d l = Local(static_cast<Side>(e), f) - subject_.look.glare_offset_mm;
  const double a = subject_.look.glare_angle_rad;
  // A band 4 mm wide and 24 mm long with soft sides, brightest at its centre line.
  const double along = l[0] * std::cos(a) + l[1] * std::sin(a);
  const double across = -l[0] * std::sin(a) + l[1] * std::cos(a);
  return (1.0 - SmoothStep(1.0, 2.0, std::abs(across))) *
         (1.0 - SmoothStep(8, 12, std::abs(along)));
}

cv::Vec3f FaceScene::SkinColor(const cv::Vec2d& f) const {
  const std::uint32_t seed = subject_.texture_seed;
  const Appearance& look = subject_.look;
  const double texture = look.nir ? 0.5 : 1.0;  // skin looks even in near-infrared
  double shade = 1.0 + 0.09 * texture * Fbm(f[0] / 3.0, f[1] / 3.0, 3, seed) +
                 (0.05 + 0.08 * look.skin_creases) * texture *
                     (ValueNoise(f[0] / 0.35, f[1] / 0.35, seed + 1) - 0.5);
  if (look.skin_creases > 0)
    shade += 0.06 * look.skin_creases * (ValueNoise(f[0] / 0.12, f[1] / 0.12, seed + 9) - 0.5);
  shade -= 0.07 * SmoothStep(0.72, 0.92, ValueNoise(f[0] / 0.14, f[1] / 0.14, seed + 2));
  // Broad lighting from above, darker toward the bottom of the field.
  shade *= 1.0 + 0.004 * f[1];
  cv::Vec3f c = subject_.skin_rgb;
  const size_t e = f[0] < 0 ? 0 : 1;
  const Side side = static_cast<Side>(e);
  const EyeShape& eye = subject_.eyes[e];
  const cv::Vec2d l = Local(side, f);
  const double u = l[0], v = l[1];
  // Orbital hollow.
  shade *= 1.0 - 0.10 * std::exp(-2.0 * ((u / 17) * (u / 17) + ((v - 3) / 12) * ((v - 3) / 12)));
  const double s = (u - eye.medial_u) / (eye.lateral_u - eye.medial_u);
  if (s > 0 && s < 1) {
    const double up = UpperV(e, s), lo = LowerV(e, s);
    // Every lid feature fades out toward the canthi (weight w → 0 at s = 0, 1),
    // so nothing jumps where the fissure's column range ends.
    const double w = std::sqrt(std::sin(kPi * s));
    if (v >= up) {
      const double crease = CreaseV(e, s);
      if (look.eye_shape == "hooded") {
        // The fold's shadow, from the lash line up to the fold's edge.
        const double z = (v - crease) / 0.9;
        shade *= 1.0 - 0.40 * w * (v < crease ? 1.0 : std::exp(-z * z));
      } else {
        shade *= 1.0 - 0.22 * w * std::exp(-((v - crease) / 0.55) * ((v - crease) / 0.55));
      }
    } else if (v <= lo) {
      const double d = lo - v;
      shade *= 1.0 - 0.06 * w * std::exp(-((d - 2.5) / 2) * ((d - 2.5) / 2));
      if (look.skin_creases > 0) {
        // Fine wrinkles roughly parallel to the lower lid, broken by noise.
        double lines = 0;
        for (double dk : {2.0, 3.3, 4.7}) {
          const double wob = dk + 0.4 * (ValueNoise(u / 2.5, dk, seed + 10) - 0.5);
          lines += std::exp(-((d - wob) / 0.12) * ((d - wob) / 0.12)) *
                   SmoothStep(0.3, 0.6, ValueNoise(u / 1.5, dk * 3, seed + 11));
        }
        shade *= 1.0 - 0.18 * look.skin_creases * w * std::min(1.0, lines);
      }
    }
    c *= static_cast<float>(shade);
    if (v >= up) {
      // Lash line: dark band of lash roots along the margin, soft on top.
      const double d = v - up;
      const double liner = look.eyeliner;
      const double dark = std::min(1.0, (0.95 + 0.05 * liner) * w) *
                          (1.0 - SmoothStep(0.35 + 0.8 * liner, 0.75 + 1.0 * liner, d)) *
                          std::max(face_.lash_line, liner) * FoldOpen(s);
      c = Mix(c, cv::Vec3f(0.04f, 0.03f, 0.025f) * static_cast<float>(1.0 - 0.5 * liner), dark);
    } else if (v <= lo) {
      // Lower lid: pink rim, with the bright wet line just below the globe.
      const double d = lo - v;
      c = Mix(c, cv::Vec3f(0.72f, 0.45f, 0.42f) * static_cast<float>(shade),
              0.45 * w * (1.0 - SmoothStep(0.25, 1.0, d)));
      c = Mix(c, cv::Vec3f(0.93f, 0.88f, 0.88f),
              0.55 * w * std::exp(-((d - 0.1) / 0.07) * ((d - 0.1) / 0.07)));
      if (look.eyeliner > 0)  // kohl just under the wet line
        c = Mix(c, cv::Vec3f(0.05f, 0.04f, 0.035f),
                0.85 * look.eyeliner * w * SmoothStep(0.18, 0.25, d) *
                    (1.0 - SmoothStep(0.25 + 0.5 * look.eyeliner, 0.4 + 0.6 * look.eyeliner, d)));
    }
  } else {
    c *= static_cast<float>(shade);
  }
  if (face_.brows) {
    // Brow: a band of slanted hair strands above each eye.
    const double vb = 16.5 + 2.5 * std::sin(kPi * (u + 14) / 33);
    const double half = 2.2 * (1.0 - 0.5 * SmoothStep(5, 19, u));
    const double across = (v - vb) / half;
    if (u > -15 && u < 20 && std::abs(across) < 1.2) {
      const double band = (1.0 - SmoothStep(0.6, 1.1, std::abs(across))) * SmoothStep(-15, -11, u) *
                          (1.0 - SmoothStep(16, 20, u));
      const double hair =
          SmoothStep(0.4, 0.62, ValueNoise((u + 0.5 * v) / 1.4, (v - 0.25 * u) / 0.16, seed + 3));
      c = Mix(c, cv::Vec3f(0.12f, 0.08f, 0.06f), 0.85 * band * hair);
    }
  }
  return c;
}

cv::Vec3f FaceScene::GlobeColor(int region, const cv::Vec2d& f) const {
  const size_t e = f[0] < 0 ? 0 : 1;
  const Side side = static_cast<Side>(e);
  const EyeShape& eye = subject_.eyes[e];
  const cv::Vec2d l = Local(side, f);
  const double u = l[0], v = l[1];
  const double s = std::clamp((u - eye.medial_u) / (eye.lateral_u - eye.medial_u), 0.0, 1.0);
  const double up = UpperV(e, s), lo = LowerV(e, s);
  const double shadow = (1.0 - face_.lid_shadow * std::exp(-std::max(0.0, up - v) / 0.8)) *
                        (1.0 - 0.12 * std::exp(-std::max(0.0, v - lo) / 0.5));
  const std::uint32_t seed = subject_.texture_seed;
  const cv::Vec2d ic = state_[e].iris_center;
  const double du = (u - ic[0]) / state_[e].iris_rx_scale,
               dv = (v - ic[1]) / state_[e].iris_ry_scale;
  const double rho = std::sqrt(du * du + dv * dv) / eye.iris_radius_mm;
  const double ang = std::atan2(dv, du);
  cv::Vec3f c;
  switch (region) {
    case kCatchlight:
      return cv::Vec3f(0.97f, 0.97f, 0.97f);
    case kPupil:
      c = cv::Vec3f(0.025f, 0.02f, 0.02f);
      break;
    case kIris: {
      const double soft = subject_.look.limbus_softness;
      const double fiber = 0.6 * ValueNoise(ang * 20, rho * 4, seed + 4) +
                           0.4 * ValueNoise(ang * 47, rho * 9, seed + 5);
      const double collarette = std::exp(-((rho - 0.42) / 0.06) * ((rho - 0.42) / 0.06));
      const double k = (0.7 + 0.5 * (fiber - 0.5) + 0.25 * collarette) *
                       (1.0 - 0.55 * (1.0 - soft) * SmoothStep(0.78, 1.0, rho));
      c = subject_.iris_rgb * static_cast<float>(k);
      if (soft > 0)  // a soft limbus: the iris fades toward the sclera at its edge
        c = Mix(c, ScleraColor(e, u, v), 0.5 * SmoothStep(1.0 - 0.12 * soft, 1.0, rho));
      break;
    }
    case kCaruncle: {
      const double n = ValueNoise(u / 0.3, v / 0.3, seed + 6);
      c = cv::Vec3f(0.78f, 0.48f, 0.45f) * static_cast<float>(0.9 + 0.2 * n);
      break;
    }
    default: {
      c = ScleraColor(e, u, v);
      const double soft = subject_.look.limbus_softness;
      if (soft > 0 && rho < 1.0 + 0.12 * soft)  // ... and the sclera toward the iris
        c = Mix(c, subject_.iris_rgb * 0.7f, 0.5 * (1.0 - SmoothStep(1.0, 1.0 + 0.12 * soft, rho)));
      break;
    }
  }
  return c * static_cast<float>(shadow);
}

cv::Vec3f FaceScene::ScleraColor(size_t e, double u, double v) const {
  const EyeShape& eye = subject_.eyes[e];
  const double mid = 0.5 * (eye.medial_u + eye.lateral_u);
  const double half = 0.5 * (eye.lateral_u - eye.medial_u);
  const double corner = 1.0 - 0.3 * ((u - mid) / half) * ((u - mid) / half);
  const double vein =
      SmoothStep(0.2, 0.45, std::abs(Fbm(u / 1.5, v / 1.5, 2, subject_.texture_seed + 8))) *
      std::min(1.0, std::abs(u) / 14);
  return cv::Vec3f(0.86f, static_cast<float>(0.84 * (1 - 0.12 * vein)),
                   static_cast<float>(0.80 * (1 - 0.12 * vein))) *
         static_cast<float>(corner);
}

}  // namespace lidcal::render
