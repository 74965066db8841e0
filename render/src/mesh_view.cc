#include "lidcal/render/mesh_view.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "raster.h"

namespace lidcal::render {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
constexpr int kMaxGridSide = 1024;

// Regions of the view (PlaneScene ids).
enum Region { kBackground = 0, kSkin = 1, kSclera = 2, kIris = 3, kPupil = 4 };

// Linear RGB albedos.
const cv::Vec3f kSkinAlbedo(0.72f, 0.56f, 0.48f);
const cv::Vec3f kScleraAlbedo(0.86f, 0.84f, 0.80f);
const cv::Vec3f kIrisAlbedo(0.16f, 0.22f, 0.30f);
const cv::Vec3f kPupilAlbedo(0.02f, 0.02f, 0.02f);
const cv::Vec3f kBackgroundColor(0.10f, 0.10f, 0.12f);

class MeshScene : public PlaneScene {
 public:
  MeshScene(const MeshDepth& mesh, const std::vector<MeshViewEye>& eyes,
            const MeshViewOptions& options)
      : mesh_(mesh), eyes_(eyes), o_(options) {
    light_ = cv::normalize(options.light_dir);
    cos_iris_.clear();
    for (const MeshViewEye& e : eyes_) {
      const double g = e.gaze_deg * kDegToRad;
      gaze_dir_.emplace_back(0.0, std::sin(g), std::cos(g));
      cos_iris_.push_back(
          std::sqrt(std::max(0.0, 1 - std::pow(o_.iris_radius_mm / e.radius_mm, 2))));
      cos_pupil_.push_back(
          std::sqrt(std::max(0.0, 1 - std::pow(o_.pupil_radius_mm / e.radius_mm, 2))));
    }
  }

  int Classify(const cv::Vec2d& p) const override {
    const std::optional<MeshDepth::Hit> skin = mesh_.At(p[0], p[1]);
    double best = skin ? skin->z_mm : -1e300;
    int region = skin ? kSkin : kBackground;
    for (size_t i = 0; i < eyes_.size(); ++i) {
      cv::Vec3d n;
      double z;
      if (!EyeHit(i, p, &z, &n) || z <= best) continue;
      best = z;
      const double c = n.dot(gaze_dir_[i]);
      region = c >= cos_pupil_[i] ? kPupil : c >= cos_iris_[i] ? kIris : kSclera;
    }
    return region;
  }

  cv::Vec3f Color(int region, const cv::Vec2d& p) const override {
    if (region == kBackground) return kBackgroundColor;
    cv::Vec3d n(0, 0, 1);
    if (region == kSkin) {
      if (const auto hit = mesh_.At(p[0], p[1])) n = hit->normal;
    } else {
      double best = -1e300, z;
      cv::Vec3d en;
      for (size_t i = 0; i < eyes_.size(); ++i) {
        if (EyeHit(i, p, &z, &en) && z > best) {
          best = z;
          n = en;
        }
      }
    }
    const float shade =
        static_cast<float>(o_.ambient + (1 - o_.ambient) * std::max(0.0, n.dot(light_)));
    const cv::Vec3f albedo = region == kSkin     ? kSkinAlbedo
                             : region == kSclera ? kScleraAlbedo
                             : region == kIris   ? kIrisAlbedo
                                                 : kPupilAlbedo;
    return albedo * shade;
  }

 private:
  // The sphere's front surface at plane point p: its z and outward normal.
  bool EyeHit(size_t i, const cv::Vec2d& p, double* z, cv::Vec3d* n) const {
    const MeshViewEye& e = eyes_[i];
    const double dx = p[0] - e.center_mm[0], dy = p[1] - e.center_mm[1];
    const double r2 = e.radius_mm * e.radius_mm - dx * dx - dy * dy;
    if (r2 <= 0) return false;
    const double dz = std::sqrt(r2);
    *z = e.center_mm[2] + dz;
    *n = cv::Vec3d(dx, dy, dz) * (1 / e.radius_mm);
    return true;
  }

  const MeshDepth& mesh_;
  const std::vector<MeshViewEye>& eyes_;
  MeshViewOptions o_;
  cv::Vec3d light_;
  std::vector<cv::Vec3d> gaze_dir_;
  std::vector<double> cos_iris_, cos_pupil_;
};

}  // namespace

MeshDepth::MeshDepth(std::vector<cv::Vec3d> positions_mm,
                     const std::vector<std::uint32_t>& triangles)
    : p_(std::move(positions_mm)), n_(p_.size(), cv::Vec3d(0, 0, 0)) {
  for (size_t t = 0; t + 2 < triangles.size(); t += 3) {
    const std::array<std::uint32_t, 3> v = {triangles[t], triangles[t + 1], triangles[t + 2]};
    if (v[0] >= p_.size() || v[1] >= p_.size() || v[2] >= p_.size()) continue;
    // Area-weighted face normal, turned toward the camera, so that the
    // shading does not depend on the faces' winding.
    cv::Vec3d fn = (p_[v[1]] - p_[v[0]]).cross(p_[v[2]] - p_[v[0]]);
    if (fn[2] < 0) fn = -fn;
    for (std::uint32_t i : v) n_[i] += fn;
    tri_.push_back(v);
  }
  for (cv::Vec3d& n : n_) {
    const double len = cv::norm(n);
    n = len > 0 ? n * (1 / len) : cv::Vec3d(0, 0, 1);
  }
  if (tri_.empty()) return;
  cv::Vec2d lo(1e300, 1e300), hi(-1e300, -1e300);
  double area = 0;
  for (const auto& t : tri_) {
    for (std::uint32_t i : t) {
      lo = cv::Vec2d(std::min(lo[0], p_[i][0]), std::min(lo[1], p_[i][1]));
      hi = cv::Vec2d(std::max(hi[0], p_[i][0]), std::max(hi[1], p_[i][1]));
    }
    const cv::Vec3d a = p_[t[1]] - p_[t[0]], b = p_[t[2]] - p_[t[0]];
    area += std::abs(a[0] * b[1] - a[1] * b[0]) / 2;
  }
  // Cells about twice a triangle's size, at most kMaxGridSide a side.
  const double side =
      std::max(1e-6, 2 * std::sqrt(std::max(area, 1e-12) / static_cast<double>(tri_.size())));
  cols_ = std::clamp(static_cast<int>(std::ceil((hi[0] - lo[0]) / side)), 1, kMaxGridSide);
  rows_ = std::clamp(static_cast<int>(std::ceil((hi[1] - lo[1]) / side)), 1, kMaxGridSide);
  lo_ = lo;
  cell_ =
      cv::Vec2d(std::max(1e-9, (hi[0] - lo[0]) / cols_), std::max(1e-9, (hi[1] - lo[1]) / rows_));
  bins_.assign(static_cast<size_t>(cols_) * static_cast<size_t>(rows_), {});
  for (size_t ti = 0; ti < tri_.size(); ++ti) {
    const auto& t = tri_[ti];
    double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
    for (std::uint32_t i : t) {
      x0 = std::min(x0, p_[i][0]);
      x1 = std::max(x1, p_[i][0]);
      y0 = std::min(y0, p_[i][1]);
      y1 = std::max(y1, p_[i][1]);
    }
    const int c0 = std::clamp(static_cast<int>((x0 - lo_[0]) / cell_[0]), 0, cols_ - 1);
    const int c1 = std::clamp(static_cast<int>((x1 - lo_[0]) / cell_[0]), 0, cols_ - 1);
    const int r0 = std::clamp(static_cast<int>((y0 - lo_[1]) / cell_[1]), 0, rows_ - 1);
    const int r1 = std::clamp(static_cast<int>((y1 - lo_[1]) / cell_[1]), 0, rows_ - 1);
    for (int r = r0; r <= r1; ++r)
      for (int c = c0; c <= c1; ++c)
        bins_[static_cast<size_t>(r) * static_cast<size_t>(cols_) + static_cast<size_t>(c)]
            .push_back(static_cast<std::uint32_t>(ti));
  }
}

std::optional<MeshDepth::Hit> MeshDepth::At(double x, double y) const {
  if (bins_.empty()) return std::nullopt;
  const double fc = (x - lo_[0]) / cell_[0], fr = (y - lo_[1]) / cell_[1];
  if (!(fc >= 0 && fr >= 0 && fc <= cols_ && fr <= rows_)) return std::nullopt;
  const int c = std::min(static_cast<int>(fc), cols_ - 1),
            r = std::min(static_cast<int>(fr), rows_ - 1);
  std::optional<Hit> best;
  for (std::uint32_t ti :
       bins_[static_cast<size_t>(r) * static_cast<size_t>(cols_) + static_cast<size_t>(c)]) {
    const auto& t = tri_[ti];
    const cv::Vec3d &a = p_[t[0]], &b = p_[t[1]], &d = p_[t[2]];
    const double det = (b[0] - a[0]) * (d[1] - a[1]) - (d[0] - a[0]) * (b[1] - a[1]);
    if (std::abs(det) < 1e-18) continue;  // seen edge-on
    const double u = ((x - a[0]) * (d[1] - a[1]) - (d[0] - a[0]) * (y - a[1])) / det;
    const double v = ((b[0] - a[0]) * (y - a[1]) - (x - a[0]) * (b[1] - a[1])) / det;
    constexpr double kEps = -1e-9;
    if (u < kEps || v < kEps || u + v > 1 - kEps) continue;
    const double z = a[2] + u * (b[2] - a[2]) + v * (d[2] - a[2]);
    if (best && z <= best->z_mm) continue;
    cv::Vec3d n = n_[t[0]] * (1 - u - v) + n_[t[1]] * u + n_[t[2]] * v;
    const double len = cv::norm(n);
    n = len > 0 ? n * (1 / len) : cv::Vec3d(0, 0, 1);
    best = Hit{z, n};
  }
  return best;
}

bool MeshViewOptions::IsValid(std::string* why) const {
  const auto fail = [&](const char* w) {
    if (why) *why = w;
    return false;
  };
  if (!(cv::norm(light_dir) > 0)) return fail("light_dir must not be zero");
  if (!(ambient >= 0 && ambient <= 1)) return fail("ambient must be in [0, 1]");
  if (!(pupil_radius_mm > 0 && pupil_radius_mm < iris_radius_mm))
    return fail("pupil_radius_mm must be positive and under iris_radius_mm");
  if (supersamples != 13 && supersamples != 21 && supersamples != 34 && supersamples != 55 &&
      supersamples != 89)
    return fail("supersamples must be 13, 21, 34, 55 or 89");
  return true;
}

cv::Mat RenderMeshView(const MeshDepth& mesh, const std::vector<MeshViewEye>& eyes,
                       const cv::Matx33d& px_from_plane, cv::Size size,
                       const MeshViewOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("MeshViewOptions: " + why);
  if (size.width <= 0 || size.height <= 0)
    throw std::invalid_argument("RenderMeshView: empty size");
  const MeshScene scene(mesh, eyes, options);
  Camera camera;
  camera.px_from_plane = px_from_plane;
  camera.plane_from_px = px_from_plane.inv();
  camera.width = size.width;
  camera.height = size.height;
  const cv::Mat rgb = Rasterize(scene, camera, options.supersamples);
  cv::Mat out(rgb.size(), CV_8UC3);
  for (int y = 0; y < rgb.rows; ++y) {
    const auto* in = rgb.ptr<cv::Vec3f>(y);
    auto* o = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < rgb.cols; ++x) {
      for (int c = 0; c < 3; ++c) {  // linear RGB -> display (gamma 2.2), BGR
        const double v = std::pow(std::clamp(static_cast<double>(in[x][c]), 0.0, 1.0), 1 / 2.2);
        o[x][2 - c] = static_cast<unsigned char>(std::lround(255 * v));
      }
    }
  }
  return out;
}

}  // namespace lidcal::render
