#include "lidcal/render/render.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "board.h"
#include "face.h"
#include "lidcal/core/error.h"
#include "lidcal/core/file_io.h"
#include "random.h"
#include "raster.h"

namespace lidcal::render {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr const char* kEyeNames[2] = {"right", "left"};
constexpr const char* kLidNames[2] = {"upper", "lower"};

OrderedJson Point(const cv::Vec2d& p, double step = 1e-6) {
  return OrderedJson::array({RoundTo(p[0], step), RoundTo(p[1], step)});
}

OrderedJson Matrix(const cv::Matx33d& m) {
  OrderedJson rows = OrderedJson::array();
  for (int r = 0; r < 3; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2)});
  return rows;
}

cv::Matx33d Normalized(const cv::Matx33d& m) { return m * (1.0 / m(2, 2)); }

// sqrt(|det J|) of a homography at a point: the local linear scale.
double LocalScale(const cv::Matx33d& h, const cv::Vec2d& p) {
  const double e = 1e-4;
  const cv::Vec2d a = Apply(h, p);
  const cv::Vec2d dx = (Apply(h, p + cv::Vec2d(e, 0)) - a) / e;
  const cv::Vec2d dy = (Apply(h, p + cv::Vec2d(0, e)) - a) / e;
  return std::sqrt(std::abs(dx[0] * dy[1] - dx[1] * dy[0]));
}

std::string AngleName(double deg) {
  if (deg == 0) return "gaze_000";
  char buf[32];
  const double a = std::abs(deg);
  if (a == std::floor(a)) {
    std::snprintf(buf, sizeof(buf), "gaze_%s%02d", deg > 0 ? "up" : "dn", static_cast<int>(a));
  } else {
    std::snprintf(buf, sizeof(buf), "gaze_%s%04.1f", deg > 0 ? "up" : "dn", a);
    for (char* c = buf; *c; ++c) {
      if (*c == '.') *c = 'p';
    }
  }
  return buf;
}

// Exact lid truth at one pose, from the analytic margin and the homography.
struct LidTruth {
  cv::Vec2d tip_px, tip_face_mm, pupil_line_px;
  std::vector<cv::Vec2d> contour_px;
};

// `head_x_px` is the head's horizontal in the image (a unit vector along the
// face's x axis, which is the line through both pupils at 0° gaze, as measure
// takes it): the tip is the extreme along the head's vertical,
// the pupil line runs along it (as measure reports them; the image's own axes
// when the head is level).
LidTruth ComputeLidTruth(const FaceScene& scene, const cv::Matx33d& px_from_plane, Side side,
                         Lid lid, const cv::Vec2d& pupil_px, const cv::Vec2d& head_x_px) {
  const auto px_at = [&](double s) {
    return Apply(px_from_plane, scene.PlaneFromFace(scene.MarginPoint(side, lid, s)));
  };
  const auto head_x = [&](const cv::Vec2d& p) { return head_x_px.dot(p); };
  const auto head_y = [&](const cv::Vec2d& p) {
    return -head_x_px[1] * p[0] + head_x_px[0] * p[1];
  };
  // Extreme along the head's vertical (y down): smallest for the upper lid,
  // largest for the lower.
  const double sign = lid == Lid::kUpper ? 1.0 : -1.0;
  const auto cost = [&](double s) { return sign * head_y(px_at(s)); };
  const int n = 4000;
  double best_s = 0.5, best = 1e300;
  for (int i = 1; i < n; ++i) {
    const double s = static_cast<double>(i) / n;
    if (cost(s) < best) {
      best = cost(s);
      best_s = s;
    }
  }
  double a = std::max(0.0, best_s - 1.0 / n), b = std::min(1.0, best_s + 1.0 / n);
  const double g = (std::sqrt(5.0) - 1) / 2;
  for (int it = 0; it < 80; ++it) {
    const double c = b - g * (b - a), d = a + g * (b - a);
    if (cost(c) < cost(d)) {
      b = d;
    } else {
      a = c;
    }
  }
  LidTruth t;
  const double s_tip = (a + b) / 2;
  t.tip_px = px_at(s_tip);
  t.tip_face_mm = scene.MarginPoint(side, lid, s_tip);
  // Pupil line: the margin point on the head's vertical through the pupil.
  double lo = 0, hi = 1;
  const bool increasing = head_x(px_at(1)) > head_x(px_at(0));
  for (int it = 0; it < 100; ++it) {
    const double mid = (lo + hi) / 2;
    if ((head_x(px_at(mid)) < head_x(pupil_px)) == increasing) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  t.pupil_line_px = px_at((lo + hi) / 2);
  for (int k = 0; k <= 64; ++k) t.contour_px.push_back(px_at(k / 64.0));
  return t;
}

}  // namespace

SessionSpec::SessionSpec() {
  board.type = BoardSpec::Type::kCheckerboard;
  board.checkerboard = {9, 6, 4.0};
}

bool SessionSpec::IsValid(std::string* why) const {
  const auto fail = [why](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(camera.px_per_mm >= 2 && camera.px_per_mm <= 100))
    return fail("camera.px_per_mm must be in [2, 100]");
  if (!rig_definition.empty() && !mesh.empty())
    return fail("rig_definition and mesh: name one (mesh has run place the muscles)");
  if (!eyeballs.empty() && mesh.empty()) return fail("eyeballs needs mesh");
  if (!(camera.distance_mm >= 50 && camera.distance_mm <= 5000))
    return fail("camera.distance_mm must be in [50, 5000]");
  for (double t : {camera.tilt_x_deg, camera.tilt_y_deg, camera.roll_deg}) {
    if (!(std::abs(t) <= 30)) return fail("camera tilts and roll must be within ±30°");
  }
  if (!(camera.field_width_mm >= 20 && camera.field_height_mm >= 10))
    return fail("camera field too small");
  const double pixels =
      camera.field_width_mm * camera.px_per_mm * camera.field_height_mm * camera.px_per_mm;
  if (pixels > 60e6) return fail("image would exceed 60 M pixels");
  if (!(effects.blur_sigma_px >= 0 && effects.blur_sigma_px <= 10))
    return fail("effects.blur_sigma_px must be in [0, 10]");
  if (!(effects.read_noise >= 0 && effects.shot_noise >= 0))
    return fail("effects noise must be >= 0");
  if (!(effects.vignetting >= 0 && effects.vignetting < 1))
    return fail("effects.vignetting must be in [0, 1)");
  if (effects.jpeg_quality < 0 || effects.jpeg_quality > 100)
    return fail("effects.jpeg_quality must be in [0, 100]");
  if (!(face.lash_density_per_mm >= 0 && face.lash_density_per_mm <= 10))
    return fail("face.lash_density_per_mm must be in [0, 10]");
  if (!(face.lash_length_mm >= 0 && face.lash_length_mm <= 15))
    return fail("face.lash_length_mm must be in [0, 15]");
  if (!(face.lash_hang_fraction >= 0 && face.lash_hang_fraction <= 1))
    return fail("face.lash_hang_fraction must be in [0, 1]");
  if (!(face.lid_shadow >= 0 && face.lid_shadow < 1))
    return fail("face.lid_shadow must be in [0, 1)");
  if (!(face.lash_line >= 0 && face.lash_line <= 1))
    return fail("face.lash_line must be in [0, 1]");
  if (!face.skin_tone.empty() && face.skin_tone != "light" && face.skin_tone != "medium" &&
      face.skin_tone != "tan" && face.skin_tone != "dark") {
    return fail("face.skin_tone must be light, medium, tan or dark");
  }
  const auto one_of = [](const std::string& v, std::initializer_list<const char*> names) {
    for (const char* n : names)
      if (v == n) return true;
    return false;
  };
  if (!one_of(face.eye_shape, {"", "wide", "narrow", "hooded", "ptotic"}))
    return fail("face.eye_shape must be wide, narrow, hooded or ptotic (or empty)");
  if (!one_of(face.iris_colour, {"", "dark", "brown", "hazel", "green", "blue", "grey"}))
    return fail("face.iris_colour must be dark, brown, hazel, green, blue or grey (or empty)");
  if (!one_of(face.illumination, {"", "nir"}))
    return fail("face.illumination must be nir (or empty)");
  for (auto [v, name] : {std::pair{face.limbus_softness, "face.limbus_softness"},
                         {face.eyeliner, "face.eyeliner"},
                         {face.skin_creases, "face.skin_creases"},
                         {face.glasses_glare, "face.glasses_glare"},
                         {face.epicanthic_fold, "face.epicanthic_fold"},
                         {face.upper_lid_arch, "face.upper_lid_arch"},
                         {face.ring_light, "face.ring_light"}}) {
    if (!(v >= 0 && v <= 1)) return fail(std::string(name) + " must be in [0, 1]");
  }
  if (!(std::abs(face.side_gaze_deg) <= 30)) return fail("face.side_gaze_deg must be within ±30°");
  int zeros = 0;
  for (double g : fit_gaze_deg) {
    if (!(std::abs(g) <= 30)) return fail("gaze angles must be within ±30°");
    zeros += g == 0;
  }
  for (double g : validation_gaze_deg) {
    if (!(std::abs(g) <= 30) || g == 0)
      return fail("validation gaze angles must be non-zero, within ±30°");
  }
  if (zeros != 1) return fail("fit_gaze_deg must hold 0 exactly once");
  if (!(head_motion_mm >= 0 && head_motion_mm <= 5))
    return fail("head_motion_mm must be in [0, 5]");
  if (!(board_rotation_deg >= 0 && board_rotation_deg <= 45))
    return fail("board_rotation_deg must be in [0, 45]");
  if (supersamples != 13 && supersamples != 21 && supersamples != 34 && supersamples != 55 &&
      supersamples != 89) {
    return fail("supersamples must be 13, 21, 34, 55 or 89");
  }
  return true;
}

RenderedSession RenderSession(const SessionSpec& spec) {
  std::string why;
  if (!spec.IsValid(&why)) throw std::invalid_argument("render spec: " + why);
  const SubjectShape subject = MakeSubject(spec.seed, spec.face);
  const Camera camera = MakeCamera(spec.camera);
  const std::string ext = spec.effects.jpeg_quality > 0 ? ".jpg" : ".png";
  RenderedSession out;

  // Board photo: the board at the eyelid plane, the face at 0° behind it.
  Pcg32 rng(spec.seed, 31);
  BoardPlacement placement;
  placement.rotation_rad = rng.Uniform(-1, 1) * spec.board_rotation_deg * kPi / 180;
  placement.offset_plane_mm = cv::Vec2d(rng.Uniform(-4, 4), rng.Uniform(-3, 3));
  const FaceScene board_background(subject, spec.face, FacePose{}, spec.seed);
  const BoardScene board(spec.board, placement, board_background);
  const std::string board_file = "board" + ext;
  out.images.push_back({board_file, FinishPhoto(Rasterize(board, camera, spec.supersamples),
                                                spec.effects, spec.seed * 7919 + 1)});

  OrderedJson truth;
  truth["format"] = "lidcal.truth/1";
  truth["conventions"] = {
      {"pixels", "origin at the centre of the top-left pixel, x right, y down"},
      {"face_mm",
       "eyelid plane, x toward the image right (subject's left), y up, origin between the eyes"},
      {"board_mm",
       "board frame: x along columns, y along rows; origin at the first inner corner "
       "(checkerboard) or the top-left corner of the first tag's black border"},
      {"displacement_mm",
       "tip position at the gaze minus at 0 deg, in face_mm (head motion removed), up positive"},
      {"tip", "extreme point of the margin in the image vertical (highest upper, lowest lower)"}};
  truth["camera"] = {{"image_size", {camera.width, camera.height}},
                     {"px_per_mm", spec.camera.px_per_mm},
                     {"distance_mm", spec.camera.distance_mm},
                     {"tilt_x_deg", spec.camera.tilt_x_deg},
                     {"tilt_y_deg", spec.camera.tilt_y_deg},
                     {"roll_deg", spec.camera.roll_deg},
                     {"px_from_plane_mm", Matrix(camera.px_from_plane)}};
  {
    // The appearance drawn, when it is not the base look (older truth files
    // stay as they were).
    const Appearance& look = subject.look;
    if (spec.face.varied || !look.eye_shape.empty() || !look.iris_colour.empty() ||
        look.limbus_softness > 0 || look.eyeliner > 0 || look.skin_creases > 0 ||
        look.glasses_glare > 0 || look.nir || spec.face.side_gaze_deg != 0 ||
        spec.effects.greyscale) {
      truth["appearance"] = {
          {"eye_shape", look.eye_shape.empty() ? "base" : look.eye_shape},
          {"iris_colour", look.iris_colour.empty() ? "seeded" : look.iris_colour},
          {"limbus_softness", look.limbus_softness},
          {"eyeliner", look.eyeliner},
          {"skin_creases", look.skin_creases},
          {"glasses_glare", look.glasses_glare},
          {"illumination", look.nir ? "nir" : "visible"},
          {"side_gaze_deg", spec.face.side_gaze_deg},
          {"greyscale", spec.effects.greyscale}};
    }
    // The geometry's own looks and the ring light, recorded alone when the rest is the
    // base look.
    if (look.epicanthic_fold > 0) truth["appearance"]["epicanthic_fold"] = look.epicanthic_fold;
    if (look.upper_lid_arch > 0) truth["appearance"]["upper_lid_arch"] = look.upper_lid_arch;
    if (look.ring_light > 0) truth["appearance"]["ring_light"] = look.ring_light;
  }
  const cv::Matx33d px_from_board = Normalized(camera.px_from_plane * board.PlaneFromBoard());
  const cv::Matx33d board_from_px = Normalized(px_from_board.inv());
  const cv::Vec2d center_px = Apply(px_from_board, board.PatternCenterMm());
  OrderedJson tb = BoardSpecToJson(spec.board);
  tb["file"] = board_file;
  tb["rotation_deg"] = placement.rotation_rad * 180 / kPi;
  tb["px_from_board_mm"] = Matrix(px_from_board);
  tb["board_mm_from_px"] = Matrix(board_from_px);
  tb["pattern_center_px"] = Point(center_px);
  tb["mm_per_px"] = LocalScale(board_from_px, center_px);
  tb["mm_per_px_definition"] = "sqrt(|det J|) of board_mm_from_px at the pattern centre";
  if (spec.board.type == BoardSpec::Type::kCheckerboard) {
    OrderedJson corners = OrderedJson::array();
    for (const cv::Vec2d& c : board.CheckerCornersMm())
      corners.push_back(Point(Apply(px_from_board, c)));
    tb["corners_order"] = "row-major: row 0 (board y = 0) first, columns left to right";
    tb["corners_px"] = corners;
  } else {
    OrderedJson tags = OrderedJson::array();
    for (const auto& [id, corners] : board.TagCornersMm()) {
      OrderedJson c = OrderedJson::array();
      for (const cv::Vec2d& p : corners) c.push_back(Point(Apply(px_from_board, p)));
      tags.push_back({{"id", id}, {"corners_px", c}});
    }
    tb["tag_corners_order"] =
        "black border: top-left, top-right, bottom-right, bottom-left in the board frame";
    tb["tags"] = tags;
  }
  truth["board"] = tb;

  // Gaze photos.
  struct Shot {
    double gaze_deg;
    bool validation;
  };
  std::vector<Shot> shots;
  if (!spec.board_only) {
    for (double g : spec.fit_gaze_deg) shots.push_back({g, false});
    for (double g : spec.validation_gaze_deg) shots.push_back({g, true});
  }
  OrderedJson images = OrderedJson::array();
  OrderedJson manifest_images = OrderedJson::array();
  std::array<std::array<cv::Vec2d, 2>, 2> tip0{};  // [eye][lid] face mm at 0°
  std::vector<std::array<std::array<cv::Vec2d, 2>, 2>> tips;
  std::array<cv::Vec2d, 2> box_lo = {cv::Vec2d(1e18, 1e18), cv::Vec2d(1e18, 1e18)};
  std::array<cv::Vec2d, 2> box_hi = {cv::Vec2d(-1e18, -1e18), cv::Vec2d(-1e18, -1e18)};
  cv::Vec2d origin0_px = Apply(camera.px_from_plane, cv::Vec2d(0, 0));
  Pcg32 head_rng(spec.seed, 41);
  for (size_t i = 0; i < shots.size(); ++i) {
    FacePose pose;
    pose.gaze_deg = shots[i].gaze_deg;
    if (pose.gaze_deg != 0 && spec.head_motion_mm > 0) {
      const double r = spec.head_motion_mm * std::sqrt(head_rng.Uniform());
      const double a = 2 * kPi * head_rng.Uniform();
      pose.head_shift_mm = cv::Vec2d(r * std::cos(a), r * std::sin(a));
    }
    const FaceScene scene(subject, spec.face, pose, spec.seed);
    const std::string file = AngleName(pose.gaze_deg) + ext;
    out.images.push_back({file, FinishPhoto(Rasterize(scene, camera, spec.supersamples),
                                            spec.effects, spec.seed * 7919 + 2 + i)});
    OrderedJson m = {{"file", file}, {"gaze_deg", pose.gaze_deg}};
    if (shots[i].validation) m["role"] = "validation";
    manifest_images.push_back(m);

    const cv::Matx33d plane_from_face(1, 0, pose.head_shift_mm[0], 0, -1, -pose.head_shift_mm[1], 0,
                                      0, 1);
    const cv::Matx33d px_from_face = Normalized(camera.px_from_plane * plane_from_face);
    OrderedJson img = {{"file", file},
                       {"gaze_deg", pose.gaze_deg},
                       {"role", shots[i].validation ? "validation" : "fit"},
                       {"head_shift_mm", Point(pose.head_shift_mm)},
                       {"head_shift_px", Point(Apply(px_from_face, cv::Vec2d(0, 0)) - origin0_px)},
                       {"px_from_face_mm", Matrix(px_from_face)}};
    OrderedJson eyes;
    std::array<std::array<cv::Vec2d, 2>, 2> shot_tips{};
    // The head's horizontal in the image: the face's x axis between the eyes
    // (the line through both pupils at 0° gaze).
    const cv::Vec2d across =
        Apply(px_from_face, cv::Vec2d(1, 0)) - Apply(px_from_face, cv::Vec2d(-1, 0));
    const cv::Vec2d head_x_px = across / cv::norm(across);
    for (size_t e = 0; e < 2; ++e) {
      const Side side = static_cast<Side>(e);
      const cv::Vec2d iris_face = scene.IrisCenterFaceMm(side);
      const cv::Vec2d pupil_px = Apply(px_from_face, iris_face);
      OrderedJson eye = {
          {"pupil_px", Point(pupil_px)},
          {"iris_radius_mm", scene.IrisRadiusMm(side)},
          {"iris_radius_px", scene.IrisRadiusMm(side) * LocalScale(px_from_face, iris_face)},
          {"medial_canthus_px",
           Point(Apply(px_from_face, scene.MarginPoint(side, Lid::kUpper, scene.MedialCornerS())))},
          {"lateral_canthus_px",
           Point(Apply(px_from_face, scene.MarginPoint(side, Lid::kUpper, 1)))}};
      for (size_t l = 0; l < 2; ++l) {
        const LidTruth t = ComputeLidTruth(scene, camera.px_from_plane, side, static_cast<Lid>(l),
                                           pupil_px, head_x_px);
        OrderedJson contour = OrderedJson::array();
        for (const cv::Vec2d& p : t.contour_px) {
          contour.push_back(Point(p, 1e-4));
          for (int k = 0; k < 2; ++k) {
            box_lo[e][k] = std::min(box_lo[e][k], p[k]);
            box_hi[e][k] = std::max(box_hi[e][k], p[k]);
          }
        }
        eye[kLidNames[l]] = {{"tip_px", Point(t.tip_px)},
                             {"tip_face_mm", Point(t.tip_face_mm)},
                             {"pupil_line_px", Point(t.pupil_line_px)},
                             {"contour_px", contour}};
        shot_tips[e][l] = t.tip_face_mm;
        if (pose.gaze_deg == 0) tip0[e][l] = t.tip_face_mm;
      }
      eyes[kEyeNames[e]] = eye;
    }
    img["eyes"] = eyes;
    images.push_back(img);
    tips.push_back(shot_tips);
  }
  truth["images"] = images;
  OrderedJson displacements = OrderedJson::array();
  for (size_t i = 0; i < shots.size(); ++i) {
    if (shots[i].gaze_deg == 0) continue;
    OrderedJson d = {{"gaze_deg", shots[i].gaze_deg},
                     {"role", shots[i].validation ? "validation" : "fit"}};
    for (size_t e = 0; e < 2; ++e) {
      for (size_t l = 0; l < 2; ++l) {
        d[std::string(kEyeNames[e]) + "_" + kLidNames[l] + "_mm"] =
            Point(tips[i][e][l] - tip0[e][l], 1e-9);
      }
    }
    displacements.push_back(d);
  }
  truth["displacements"] = displacements;
  OrderedJson subj;
  for (size_t e = 0; e < 2; ++e) {
    const EyeShape& eye = subject.eyes[e];
    subj[kEyeNames[e]] = {{"table_up15_mm", {eye.up15_mm[0], eye.up15_mm[1]}},
                          {"table_down15_mm", {eye.down15_mm[0], eye.down15_mm[1]}},
                          {"iris_radius_mm", eye.iris_radius_mm},
                          {"pupil_radius_mm", eye.pupil_radius_mm}};
  }
  truth["subject"] = subj;
  out.truth = truth;

  // Manifest.
  OrderedJson manifest;
  manifest["format"] = "lidcal.session/1";
  manifest["subject"] =
      spec.subject.empty() ? "synthetic_" + std::to_string(spec.seed) : spec.subject;
  OrderedJson mb = {{"image", board_file}};
  const OrderedJson board_spec = BoardSpecToJson(spec.board);
  for (const auto& [k, v] : board_spec.items()) mb[k] = v;
  manifest["board"] = mb;
  manifest["images"] = manifest_images;
  if (spec.write_rois && !spec.board_only) {
    OrderedJson eyes;
    for (size_t e = 0; e < 2; ++e) {
      // The fissure over all poses, padded by 30 % of its width and 60 % of its height.
      const cv::Vec2d size = box_hi[e] - box_lo[e];
      const int x0 = std::max(0, static_cast<int>(std::floor(box_lo[e][0] - 0.3 * size[0])));
      const int y0 = std::max(0, static_cast<int>(std::floor(box_lo[e][1] - 0.6 * size[1])));
      const int x1 =
          std::min(camera.width, static_cast<int>(std::ceil(box_hi[e][0] + 0.3 * size[0])));
      const int y1 =
          std::min(camera.height, static_cast<int>(std::ceil(box_hi[e][1] + 0.6 * size[1])));
      eyes[kEyeNames[e]] = {{"roi", {x0, y0, x1 - x0, y1 - y0}}};
    }
    manifest["eyes"] = eyes;
  }
  if (!spec.rig_definition.empty() && !spec.board_only)
    manifest["rig_definition"] = spec.rig_definition;
  if (!spec.mesh.empty() && !spec.board_only) {
    manifest["mesh"] = spec.mesh;
    if (!spec.eyeballs.empty()) manifest["eyeballs"] = spec.eyeballs;
  }
  out.manifest = manifest;
  return out;
}

void WriteSession(const RenderedSession& session, const std::string& dir) {
  const std::filesystem::path d(dir);
  for (const RenderedFile& f : session.images) WriteFileAtomic(d / f.name, f.bytes);
  WriteJsonFile(d / "truth.json", session.truth);
  WriteJsonFile(d / "session.json", session.manifest);
}

SessionSpec SessionSpecFromJson(const JsonView& root) {
  SessionSpec s;
  const auto num = [](const JsonView& v, const char* key, double& out) {
    if (auto f = v.Find(key)) out = f->Number();
  };
  if (auto f = root.Find("seed")) s.seed = static_cast<std::uint64_t>(f->IntInRange(0, 2147483647));
  if (auto f = root.Find("subject")) s.subject = f->String();
  if (auto f = root.Find("board")) s.board = ParseBoardSpec(*f, nullptr);
  num(root, "board_rotation_deg", s.board_rotation_deg);
  if (auto c = root.Find("camera")) {
    num(*c, "px_per_mm", s.camera.px_per_mm);
    num(*c, "distance_mm", s.camera.distance_mm);
    num(*c, "tilt_x_deg", s.camera.tilt_x_deg);
    num(*c, "tilt_y_deg", s.camera.tilt_y_deg);
    num(*c, "roll_deg", s.camera.roll_deg);
    num(*c, "field_width_mm", s.camera.field_width_mm);
    num(*c, "field_height_mm", s.camera.field_height_mm);
  }
  if (auto e = root.Find("effects")) {
    num(*e, "blur_sigma_px", s.effects.blur_sigma_px);
    num(*e, "read_noise", s.effects.read_noise);
    num(*e, "shot_noise", s.effects.shot_noise);
    num(*e, "vignetting", s.effects.vignetting);
    if (auto q = e->Find("jpeg_quality")) s.effects.jpeg_quality = q->IntInRange(0, 100);
    if (auto g = e->Find("greyscale")) s.effects.greyscale = g->Bool();
  }
  if (auto f = root.Find("face")) {
    if (auto t = f->Find("skin_tone")) s.face.skin_tone = t->String();
    num(*f, "lash_density_per_mm", s.face.lash_density_per_mm);
    num(*f, "lash_length_mm", s.face.lash_length_mm);
    num(*f, "lash_hang_fraction", s.face.lash_hang_fraction);
    num(*f, "lid_shadow", s.face.lid_shadow);
    num(*f, "lash_line", s.face.lash_line);
    if (auto b = f->Find("brows")) s.face.brows = b->Bool();
    if (auto t = f->Find("eye_shape")) s.face.eye_shape = t->String();
    if (auto t = f->Find("iris_colour")) s.face.iris_colour = t->String();
    num(*f, "limbus_softness", s.face.limbus_softness);
    num(*f, "eyeliner", s.face.eyeliner);
    num(*f, "skin_creases", s.face.skin_creases);
    num(*f, "glasses_glare", s.face.glasses_glare);
    if (auto t = f->Find("illumination")) s.face.illumination = t->String();
    num(*f, "side_gaze_deg", s.face.side_gaze_deg);
    num(*f, "epicanthic_fold", s.face.epicanthic_fold);
    num(*f, "upper_lid_arch", s.face.upper_lid_arch);
    num(*f, "ring_light", s.face.ring_light);
    if (auto b = f->Find("varied")) s.face.varied = b->Bool();
  }
  const auto angles = [](const JsonView& v) {
    std::vector<double> out;
    for (const JsonView& a : v.Elements()) out.push_back(a.Number());
    return out;
  };
  if (auto f = root.Find("fit_gaze_deg")) s.fit_gaze_deg = angles(*f);
  if (auto f = root.Find("validation_gaze_deg")) s.validation_gaze_deg = angles(*f);
  num(root, "head_motion_mm", s.head_motion_mm);
  if (auto f = root.Find("write_rois")) s.write_rois = f->Bool();
  if (auto f = root.Find("rig_definition")) s.rig_definition = f->String();
  if (auto f = root.Find("mesh")) s.mesh = f->String();
  if (auto f = root.Find("eyeballs")) s.eyeballs = f->String();
  if (auto f = root.Find("supersamples")) s.supersamples = f->Int();
  std::string why;
  if (!s.IsValid(&why)) root.Fail(why);
  return s;
}

}  // namespace lidcal::render
