#include "report_cg.h"

#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <vector>

#include <Eigen/Core>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "head_frame.h"
#include "lidcal/calib/calib.h"
#include "lidcal/core/error.h"
#include "lidcal/core/file_io.h"
#include "lidcal/core/image_io.h"
#include "lidcal/fit/deformer.h"
#include "lidcal/fit/rig.h"
#include "lidcal/render/mesh_view.h"
#include "measurements_view.h"

namespace lidcal::cli {
namespace fs = std::filesystem;
namespace {

const char* kSides[2] = {"right", "left"};
const char* kLids[2] = {"upper", "lower"};

// measurements.json images[i].eyes.<side>.<lid>, or null.
const Json* Lid(const Json& image, int side, int lid) {
  const Json* eye = EyeOf(image, kSides[side]);
  if (!eye || !eye->contains(kLids[lid]) || !(*eye)[kLids[lid]].is_object()) return nullptr;
  return &(*eye)[kLids[lid]];
}

// A field of an object, or null.
Json Field(const Json* object, const char* key) {
  return object && object->contains(key) ? (*object)[key] : Json();
}

std::optional<cv::Point2d> TipPx(const Json& image, int side, int lid) {
  const Json* l = Lid(image, side, lid);
  return l && l->contains("tip_px") ? PointOf((*l)["tip_px"]) : std::nullopt;
}

std::vector<cv::Point2d> ContourPx(const Json& image, int side, int lid) {
  std::vector<cv::Point2d> out;
  const Json* l = Lid(image, side, lid);
  if (!l || !l->contains("contour_px") || !(*l)["contour_px"].is_array()) return out;
  for (const Json& p : (*l)["contour_px"])
    if (const auto q = PointOf(p)) out.push_back(*q);
  return out;
}

cv::Point2d ToCv(const Eigen::Vector2d& v) { return {v[0], v[1]}; }

// Colours (BGR): measured upper green, lower yellow; predicted magenta.
const cv::Scalar kMeasured[2] = {cv::Scalar(0, 200, 0), cv::Scalar(0, 220, 255)};
const cv::Scalar kPredicted(255, 0, 255);

void DrawLine(cv::Mat& img, const std::vector<cv::Point2d>& pts, const cv::Scalar& colour) {
  if (pts.size() < 2) return;
  std::vector<cv::Point> q;
  for (const cv::Point2d& p : pts)
    q.emplace_back(static_cast<int>(std::lround(p.x * 16)),
                   static_cast<int>(std::lround(p.y * 16)));
  cv::polylines(img, q, false, colour, 1, cv::LINE_AA, 4);
}

}  // namespace

struct CgViews::State {
  fit::Rig rig;
  std::vector<float> rest;  // mesh units
  std::vector<std::uint32_t> tri;
  std::unique_ptr<fit::Deformer> deformer;
  std::optional<calib::PlaneMm> plane;
  Json meas;
  fs::path photos;
  size_t ref = 0;                               // the 0° photo
  HeadFrame head;                               // plane mm = head.ToPlane(head mm)
  std::array<std::optional<cv::Point2d>, 2> t;  // per eye: head mm + t = aligned head mm
  std::array<std::string, 2> eye_why;
  std::unique_ptr<render::MeshDepth> rest_depth;  // head frame, mm

  Eigen::Vector3d Head(const Eigen::Vector3d& units) const {
    return rig.head_axes * units * rig.mm_per_unit;
  }
  Eigen::Vector3d Units(const Eigen::Vector3d& head_mm) const {
    return rig.head_axes.transpose() * head_mm / rig.mm_per_unit;
  }
  // Head-frame mm (aligned for eye `side`) to board-plane mm of the 0° photo.
  cv::Point2d ToPlane(const cv::Point2d& h, int side) const {
    return head.ToPlane(h + *t[static_cast<size_t>(side)]);
  }
  cv::Point2d FromPlane(const cv::Point2d& p, int side) const {
    return head.ToHead(p) - *t[static_cast<size_t>(side)];
  }
  const fit::FittedMuscle* Muscle(int side, int lid) const {
    const std::string name = std::string(kSides[side]) + "_" + kLids[lid];
    for (const fit::FittedMuscle& m : rig.muscles)
      if (m.def.name == name) return &m;
    return nullptr;
  }
  // The depth (head mm) of the rest surface at head point `xy`: the skin, or
  // where the mesh is open there (its fissure wider than the actor's), the
  // lid's shell over the eyeball (its radius + 1 mm of lid).
  std::optional<double> LiftZ(const cv::Point2d& xy, int side) const {
    if (const auto hit = rest_depth->At(xy.x, xy.y)) return hit->z_mm;
    const auto& ball = side == 0 ? rig.right_eyeball : rig.left_eyeball;
    if (!ball) return std::nullopt;
    const Eigen::Vector3d c = Head(ball->center);
    const double r = ball->radius_mm + 1.0;
    const double d2 = r * r - (xy.x - c[0]) * (xy.x - c[0]) - (xy.y - c[1]) * (xy.y - c[1]);
    if (d2 < 0) return std::nullopt;
    return c[2] + std::sqrt(d2);
  }
  // A rest point (mesh units) moved by every muscle at `gaze_deg`.
  Eigen::Vector3d Moved(const Eigen::Vector3d& p, double gaze_deg) const {
    Eigen::Vector3d q = p;
    for (const fit::FittedMuscle& m : rig.muscles)
      q += fit::Rig::K(m, gaze_deg) * fit::MuscleField(m.def.geometry, p);
    return q;
  }
};

CgViews::~CgViews() = default;
bool CgViews::available() const { return s_ != nullptr; }
const std::string& CgViews::why() const { return why_; }

CgViews::CgViews(const fs::path& rig_path, const fs::path& photos_dir, const Json& calibration,
                 const Json& measurements) {
  auto s = std::make_unique<State>();
  try {
    const Json rig_doc = ParseJson(ReadFileBytes(rig_path, kMaxJsonBytes), rig_path.string());
    s->rig = fit::ParseRig(JsonView(rig_doc, rig_path.string()));
    if (!rig_doc.contains("mesh") || !rig_doc["mesh"].is_string()) {
      why_ = rig_path.string() + " names no mesh";
      return;
    }
    const fs::path mesh_path = rig_path.parent_path() / rig_doc["mesh"].get<std::string>();
    const fit::ObjMesh mesh =
        fit::ParseObj(ReadFileBytes(mesh_path, 1LL << 31), mesh_path.string());
    s->rest = mesh.positions;
    s->tri = fit::ObjTriangles(mesh, mesh_path.string());
    if (s->tri.empty()) {
      why_ = mesh_path.string() + " has no faces";
      return;
    }
    const calib::CalibrationFile c =
        calib::ParseCalibration(JsonView(calibration, "calibration.json"));
    s->plane.emplace(c.board_mm_from_px, c.board_center_px, c.camera);
  } catch (const InputError& e) {
    why_ = e.what();
    return;
  }
  s->deformer = std::make_unique<fit::Deformer>(s->rig, s->rest);
  s->meas = measurements;
  s->photos = photos_dir;
  const Json& images = s->meas["images"];
  bool found_ref = false;
  for (size_t i = 0; i < images.size() && !found_ref; ++i) {
    if (images[i].contains("gaze_deg") && images[i]["gaze_deg"].is_number() &&
        images[i]["gaze_deg"].get<double>() == 0) {
      s->ref = i;
      found_ref = true;
    }
  }
  if (!found_ref) {
    why_ = "no 0° photo in measurements.json";
    return;
  }
  const Json& ref = images[s->ref];
  // The head's roll, as measure took it (head_frame.h).
  s->head = HeadFrameOf(s->meas, *s->plane);
  // Each eye's alignment: the 0° tips' midpoint on the rest tips' midpoint.
  for (int side = 0; side < 2; ++side) {
    cv::Point2d measured(0, 0), mesh(0, 0);
    int n = 0;
    for (int lid = 0; lid < 2; ++lid) {
      const fit::FittedMuscle* m = s->Muscle(side, lid);
      const auto tip = TipPx(ref, side, lid);
      if (!m || !tip) continue;
      measured += s->head.ToHead(s->plane->FromPx(*tip));
      mesh += ToCv(s->Head(m->def.feature_point).head<2>());
      ++n;
    }
    if (n == 0) {
      s->eye_why[static_cast<size_t>(side)] =
          "no lid tip of this eye measured in the 0° photo (or no muscle for it) to align the "
          "mesh by";
      continue;
    }
    s->t[static_cast<size_t>(side)] = (measured - mesh) * (1.0 / n);
  }
  std::vector<cv::Vec3d> head;
  head.reserve(s->rest.size() / 3);
  for (size_t v = 0; v + 2 < s->rest.size(); v += 3) {
    const Eigen::Vector3d q = s->Head(Eigen::Vector3d(s->rest[v], s->rest[v + 1], s->rest[v + 2]));
    head.emplace_back(q[0], q[1], q[2]);
  }
  s->rest_depth = std::make_unique<render::MeshDepth>(std::move(head), s->tri);
  s_ = std::move(s);
}

std::array<CgEye, 2> CgViews::Eyes(size_t image_index, int max_width_px) const {
  std::array<CgEye, 2> out;
  const auto fail_both = [&](const std::string& note) {
    for (CgEye& eye : out) eye.note = note;
    return out;
  };
  if (!s_) return fail_both(why_);
  const State& s = *s_;
  const Json& images = s.meas["images"];
  if (image_index >= images.size()) throw std::out_of_range("CgViews::Eyes: no such image");
  const Json& image = images[image_index];
  const Json gaze_json = Field(&image, "gaze_deg");
  if (!gaze_json.is_number()) return fail_both("no gaze angle");
  const double gaze = gaze_json.get<double>();
  cv::Mat photo;
  try {
    photo = LoadImage(s.photos / image.value("file", std::string())).bgr;
  } catch (const InputError& e) {
    return fail_both(e.what());
  }
  // The mesh deformed at this gaze, head mm: once for both eyes.
  std::vector<float> moved(s.rest.size());
  s.deformer->Deform(gaze, moved.data());
  std::vector<Eigen::Vector3d> moved_head;
  moved_head.reserve(moved.size() / 3);
  for (size_t v = 0; v + 2 < moved.size(); v += 3)
    moved_head.push_back(s.Head(Eigen::Vector3d(moved[v], moved[v + 1], moved[v + 2])));
  for (int side = 0; side < 2; ++side)
    out[static_cast<size_t>(side)] = EyeIn(image, photo, moved_head, gaze, side, max_width_px);
  return out;
}

CgEye CgViews::EyeIn(const Json& image, const cv::Mat& photo,
                     const std::vector<Eigen::Vector3d>& moved_head, double gaze, int side,
                     int max_width_px) const {
  CgEye out;
  const State& s = *s_;
  if (!s.t[static_cast<size_t>(side)]) {
    out.note = s.eye_why[static_cast<size_t>(side)];
    return out;
  }
  const Json roi_json = Field(EyeOf(image, kSides[side]), "roi");
  if (!roi_json.is_array() || roi_json.size() != 4) {
    out.note = "no region for this eye";
    return out;
  }
  for (const Json& v : roi_json) {
    if (!v.is_number()) {
      out.note = "no region for this eye";
      return out;
    }
  }
  cv::Rect roi(
      static_cast<int>(roi_json[0].get<double>()), static_cast<int>(roi_json[1].get<double>()),
      static_cast<int>(roi_json[2].get<double>()), static_cast<int>(roi_json[3].get<double>()));
  roi &= cv::Rect(0, 0, photo.cols, photo.rows);
  if (roi.area() == 0) {
    out.note = "the eye's region lies outside the photo";
    return out;
  }
  const double scale = std::min(1.0, static_cast<double>(max_width_px) / roi.width);
  out.scale = scale;
  const cv::Size size(std::max(1, static_cast<int>(std::lround(roi.width * scale))),
                      std::max(1, static_cast<int>(std::lround(roi.height * scale))));
  cv::resize(photo(roi), out.photo, size, 0, 0, cv::INTER_AREA);
  const cv::Point2d shift = HeadShiftPx(image);
  // Photo px to crop px, and the 0° photo's plane mm to crop px (the shift
  // moves the head, measure's convention: px_i = px_0 + shift).
  const auto crop = [&](const cv::Point2d& px) {
    return cv::Point2d((px.x - roi.x) * scale, (px.y - roi.y) * scale);
  };
  const auto plane_to_crop = [&](const cv::Point2d& mm) { return crop(s.plane->ToPx(mm) + shift); };
  // The crop's homography from plane mm, fitted on a 5 x 5 grid (a camera's
  // distortion is smooth over one eye's region).
  std::vector<cv::Point2f> from, to;
  for (int gy = 0; gy < 5; ++gy) {
    for (int gx = 0; gx < 5; ++gx) {
      const cv::Point2d c(size.width * gx / 4.0, size.height * gy / 4.0);
      const cv::Point2d px(roi.x + c.x / scale, roi.y + c.y / scale);
      const cv::Point2d mm = s.plane->FromPx(px - shift);
      from.emplace_back(static_cast<float>(mm.x), static_cast<float>(mm.y));
      to.emplace_back(static_cast<float>(c.x), static_cast<float>(c.y));
    }
  }
  const cv::Mat h = cv::findHomography(from, to, 0);
  if (h.empty()) {
    out.note = "the board plane does not map onto this eye's region";
    return out;
  }
  // The deformed mesh in the plane frame, and the triangles that can show in
  // the crop: those whose box in crop px meets it, and every triangle beside
  // their vertices, so that their vertex normals are the whole mesh's.
  const cv::Matx33d hm(h);
  std::vector<cv::Vec3d> verts;
  std::vector<char> near(moved_head.size(), 0);
  std::vector<cv::Point2d> in_crop;
  verts.reserve(moved_head.size());
  in_crop.reserve(moved_head.size());
  for (const Eigen::Vector3d& q : moved_head) {
    const cv::Point2d p = s.ToPlane({q[0], q[1]}, side);
    verts.emplace_back(p.x, p.y, q[2]);
    const cv::Vec3d c = hm * cv::Vec3d(p.x, p.y, 1);
    in_crop.emplace_back(c[0] / c[2], c[1] / c[2]);
  }
  const auto vertex = [&](size_t t, int k) {
    return static_cast<size_t>(s.tri[t + static_cast<size_t>(k)]);
  };
  for (size_t t = 0; t + 2 < s.tri.size(); t += 3) {
    if (vertex(t, 0) >= verts.size() || vertex(t, 1) >= verts.size() ||
        vertex(t, 2) >= verts.size())
      continue;
    double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
    for (int k = 0; k < 3; ++k) {
      const cv::Point2d& c = in_crop[vertex(t, k)];
      x0 = std::min(x0, c.x);
      x1 = std::max(x1, c.x);
      y0 = std::min(y0, c.y);
      y1 = std::max(y1, c.y);
    }
    if (x1 < -1 || y1 < -1 || x0 > size.width + 1 || y0 > size.height + 1) continue;
    for (int k = 0; k < 3; ++k) near[vertex(t, k)] = 1;
  }
  std::vector<std::uint32_t> tri;
  for (size_t t = 0; t + 2 < s.tri.size(); t += 3) {
    bool keep = false;
    for (int k = 0; k < 3; ++k) keep = keep || (vertex(t, k) < near.size() && near[vertex(t, k)]);
    if (keep)
      tri.insert(tri.end(), s.tri.begin() + static_cast<long>(t),
                 s.tri.begin() + static_cast<long>(t) + 3);
  }
  std::vector<render::MeshViewEye> eyes;
  const auto& ball = side == 0 ? s.rig.right_eyeball : s.rig.left_eyeball;
  if (ball) {
    const Eigen::Vector3d c = s.Head(ball->center);
    const cv::Point2d p = s.ToPlane({c[0], c[1]}, side);
    eyes.push_back({cv::Vec3d(p.x, p.y, c[2]), ball->radius_mm, gaze});
  }
  const render::MeshDepth depth(std::move(verts), tri);
  out.cg = render::RenderMeshView(depth, eyes, cv::Matx33d(h), size);

  const Json& ref = s.meas["images"][s.ref];
  for (int lid = 0; lid < 2; ++lid) {
    // Measured, in this photo.
    std::vector<cv::Point2d> measured;
    for (const cv::Point2d& p : ContourPx(image, side, lid)) measured.push_back(crop(p));
    if (const auto tip = TipPx(image, side, lid)) out.measured_tip[lid] = crop(*tip);
    // Predicted: the 0° margin lifted onto the rest mesh and moved by the rig.
    std::vector<cv::Point2d> predicted;
    for (const cv::Point2d& p : ContourPx(ref, side, lid)) {
      const cv::Point2d head = s.FromPlane(s.plane->FromPx(p), side);
      const std::optional<double> z = s.LiftZ(head, side);
      if (!z) continue;
      const Eigen::Vector3d q = s.Head(s.Moved(s.Units({head.x, head.y, *z}), gaze));
      predicted.push_back(plane_to_crop(s.ToPlane({q[0], q[1]}, side)));
    }
    // The predicted tip: the 0° tip moved by the rig's displacement of its
    // feature point (what validate compares), so that it differs from the
    // measured tip by the validation's error.
    const fit::FittedMuscle* m = s.Muscle(side, lid);
    const auto tip0 = TipPx(ref, side, lid);
    if (m && tip0) {
      const Eigen::Vector2d d = s.rig.ImagePlaneMm(
          fit::Rig::K(*m, gaze) * fit::MuscleField(m->def.geometry, m->def.feature_point));
      out.predicted_tip[lid] = plane_to_crop(s.plane->FromPx(*tip0) + s.head.ToPlane({d[0], d[1]}));
    }
    for (cv::Mat* img : {&out.photo, &out.cg}) {
      DrawLine(*img, measured, kMeasured[lid]);
      DrawLine(*img, predicted, kPredicted);
      const cv::Point2d& mt = out.measured_tip[lid];
      const cv::Point2d& pt = out.predicted_tip[lid];
      if (std::isfinite(mt.x))
        cv::circle(*img,
                   cv::Point(static_cast<int>(std::lround(mt.x * 16)),
                             static_cast<int>(std::lround(mt.y * 16))),
                   3 * 16, kMeasured[lid], 1, cv::LINE_AA, 4);
      if (std::isfinite(pt.x))
        cv::drawMarker(
            *img,
            cv::Point(static_cast<int>(std::lround(pt.x)), static_cast<int>(std::lround(pt.y))),
            kPredicted, cv::MARKER_CROSS, 9, 1, cv::LINE_AA);
    }
  }
  return out;
}

}  // namespace lidcal::cli
