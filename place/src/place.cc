#include "lidcal/place/place.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>

#include "eyeball.h"
#include "openings.h"

namespace lidcal::place {
namespace {

// The anatomical reference the rules are written for (place.h step 5).
constexpr double kReferenceFissureMm = 30.0;

OrderedJson Vec(const Eigen::Vector3d& v) {
  const auto r = [](double x) { return std::abs(x) < 1e-12 ? 0.0 : x; };
  return OrderedJson::array({r(v.x()), r(v.y()), r(v.z())});
}

// The lid's tip: the margin vertex highest (upper) or lowest (lower) along
// `up` within the middle 60 % of the fissure's width.
int TipOf(const MeshTopology& mesh, const std::vector<int>& chain, const Eigen::Vector3d& medial,
          const Eigen::Vector3d& lateral, const Eigen::Vector3d& x, const Eigen::Vector3d& up,
          bool upper) {
  const double a = medial.dot(x), b = lateral.dot(x);
  const double lo = std::min(a, b), hi = std::max(a, b), w = hi - lo;
  int best = -1;
  for (const int v : chain) {
    const Eigen::Vector3d& p = mesh.vertices[static_cast<size_t>(v)];
    const double px = p.dot(x);
    if (px < lo + 0.2 * w || px > hi - 0.2 * w) continue;
    if (best < 0) best = v;
    const double h = p.dot(up), hb = mesh.vertices[static_cast<size_t>(best)].dot(up);
    if (upper ? h > hb : h < hb) best = v;
  }
  return best >= 0 ? best : chain[chain.size() / 2];
}

struct Frame {
  Eigen::Vector3d x, up, forward;
};

OrderedJson PlaceMuscle(const std::string& name, bool upper, const MeshTopology& mesh,
                        const PlacedEye& eye, const Frame& head, const PlaceOptions& options) {
  const double mpu = options.MmPerUnit();
  const MuscleRules& rules = options.rules;
  const double w = eye.fissure_width;
  const double s = w * mpu / kReferenceFissureMm;
  const double plate =
      (upper ? rules.upper_plate_mm : rules.lower_plate_mm) * s / mpu;  // mesh units
  const Eigen::Vector3d tip =
      mesh.vertices[static_cast<size_t>(upper ? eye.upper_tip : eye.lower_tip)];
  const Eigen::Vector3d sign_up = (upper ? 1.0 : -1.0) * head.up;
  // The inner ellipsoid's centre: 0.45 plate above (below) the tip, on the
  // shell through the tip around the eyeball's centre.
  const Eigen::Vector3d c0 = eye.eyeball_center;
  const double shell = (tip - c0).norm();
  const Eigen::Vector3d q0 = tip + rules.center_above_tip_plates * plate * sign_up;
  const Eigen::Vector3d center = c0 + shell * (q0 - c0).normalized();
  // Axes: the eye's horizontal, the surface tangent upward, the outward normal.
  const Eigen::Vector3d n = (center - c0).normalized();
  const Eigen::Vector3d ax = (head.x - head.x.dot(n) * n).normalized();
  const Eigen::Vector3d ay = n.cross(ax).normalized();
  const Eigen::Vector3d az = ax.cross(ay).normalized();
  // How far the falloff may reach toward the other lid: short of the line
  // between the canthi at the centre's column.
  const Eigen::Vector3d med = mesh.vertices[static_cast<size_t>(eye.medial_canthus)];
  const Eigen::Vector3d lat = mesh.vertices[static_cast<size_t>(eye.lateral_canthus)];
  const Eigen::Vector3d along = (lat - med).normalized();
  const Eigen::Vector3d on_line = med + (center - med).dot(along) * along;
  const double to_line = std::abs((center - on_line).dot(head.up));
  const double reach = (upper ? rules.upper_reach_plates : rules.lower_reach_plates) * plate;
  const double b_out = std::min(reach, rules.short_of_canthal_line * to_line);
  const double b_in =
      std::min((rules.center_above_tip_plates + rules.inner_up_plates) * plate, 0.9 * b_out);
  const std::vector<int>& chain = upper ? eye.upper_margin : eye.lower_margin;
  double deepest = 0, farther_canthus = 0;
  for (const int v : chain)
    deepest = std::max(deepest, std::abs((mesh.vertices[static_cast<size_t>(v)] - center).dot(n)));
  for (const Eigen::Vector3d& c : {med, lat})
    farther_canthus = std::max(farther_canthus, std::abs((c - center).dot(ax)));
  const double depth = std::max(rules.depth_margin * deepest, 0.5 * w);
  const Eigen::Vector3d inner(rules.inner_across_w * w, b_in, depth);
  const Eigen::Vector3d outer(std::max(rules.past_canthus * farther_canthus, 1.1 * inner.x()),
                              b_out, 1.1 * depth);
  // The pull: along the globe's surface at the centre, upward (downward), so
  // that the lid slides over the eyeball (the margin, below the centre, moves a
  // little away from it, never into it), in the head's sagittal plane (no
  // sideways pull: the tip's field has no x, so the fit's k reproduces the
  // measured dy exactly whatever dx is); the attachment V1 lies that way,
  // behind and above (below) the margin.
  Eigen::Vector3d pull = sign_up - sign_up.dot(n) * n;
  pull = (pull - pull.dot(head.x) * head.x).normalized();
  const Eigen::Vector3d v1 = center + rules.pull_length_w * w * pull;
  OrderedJson m = {{"name", name}, {"model", options.model}, {"v0", Vec(center)}, {"v1", Vec(v1)}};
  if (options.model == "eye_muscle") {
    m["center"] = Vec(center);
    m["axes"] = OrderedJson::array({Vec(ax), Vec(ay), Vec(az)});
    m["inner_radii"] = Vec(inner);
    m["outer_radii"] = Vec(outer);
  } else {
    m["half_angle_deg"] = 40.0;
    m["rs"] = (v1 - center).norm();
    m["rf"] = (v1 - tip).norm() + 0.25 * w;
  }
  m["feature_point"] = Vec(tip);
  return m;
}

}  // namespace

bool PlaceOptions::IsValid(std::string* why) const {
  const auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (units != "mm" && units != "cm" && units != "m") return fail("units: must be mm, cm or m");
  if (model != "eye_muscle" && model != "waters_linear")
    return fail("model: must be eye_muscle or waters_linear");
  if (!(eyeball_radius_mm > 5 && eyeball_radius_mm < 20))
    return fail("eyeball_radius_mm: must be in (5, 20)");
  if (!(eyeball_radius_sigma_mm > 0)) return fail("eyeball_radius_sigma_mm: must be positive");
  if (!(lid_thickness_mm >= 0 && lid_thickness_mm < 5))
    return fail("lid_thickness_mm: must be in [0, 5)");
  return true;
}

double PlaceOptions::MmPerUnit() const {
  return units == "cm" ? 10.0 : units == "m" ? 1000.0 : 1.0;
}

PlaceResult PlaceMuscles(const MeshTopology& mesh, const MeshTopology* eyeballs,
                         const std::string& mesh_name, const PlaceOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("place options: " + why);
  PlaceResult result;
  const double mpu = options.MmPerUnit();
  std::vector<detail::Sphere> spheres;
  if (eyeballs) {
    spheres = detail::EyeballSpheres(*eyeballs);
    if (spheres.size() < 2) {
      result.reason = "the eyeball mesh holds " + std::to_string(spheres.size()) +
                      " sphere-like part(s), not two eyeballs";
      return result;
    }
    spheres.resize(2);
  }
  std::vector<Eigen::Vector3d> centers;
  for (const detail::Sphere& s : spheres) centers.push_back(s.center);
  // Without an eyeball mesh, twice: the spheres fitted to the margins in the
  // first pass give forward in the second (the faces around an opening may
  // lean: a hooded lid's fold tilts them several degrees).
  const std::vector<detail::Loop> loops = detail::CandidateLoops(mesh);
  Frame head;
  bool turned = false;
  for (int pass = 0; pass < 2; ++pass) {
    result.warnings.clear();
    const detail::Openings o = detail::FindOpenings(mesh, loops, centers);
    if (!o.ok) {
      result.reason = o.reason;
      return result;
    }
    // The file's own axes when the head's agree with them within 5° (DESIGN.md's
    // mesh frame, as an artist set it); otherwise the head's, written to the rig
    // definition so that fit maps the photos' [dx, dy] onto them.
    head = {o.x, o.up, o.forward};
    const double agree = std::min({o.x.x(), o.up.y(), o.forward.z()});
    turned = agree < std::cos(5.0 * 3.14159265358979323846 / 180);
    if (!turned)
      head = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()};
    result.head_x = head.x;
    result.head_up = head.up;
    result.head_forward = head.forward;
    if (turned) {
      char b[200];
      std::snprintf(
          b, sizeof b,
          "the head is turned %.0f° from the file's axes: its own axes are written to the "
          "rig definition (head_axes), and fit maps the photos' [dx, dy] onto them",
          std::acos(std::max(-1.0, std::min(1.0, agree))) * 180 / 3.14159265358979323846);
      result.warnings.push_back(b);
    }
    for (const bool right : {true, false}) {
      const detail::Loop& loop = right ? o.right : o.left;
      PlacedEye& eye = right ? result.right : result.left;
      // The nose lies toward +x from the right eye and toward −x from the left.
      const detail::Margins m =
          detail::SplitAtCanthi(mesh, loop, right ? head.x : Eigen::Vector3d(-head.x), head.up);
      eye.opening = loop.source;
      eye.upper_margin = m.upper;
      eye.lower_margin = m.lower;
      eye.medial_canthus = m.medial;
      eye.lateral_canthus = m.lateral;
      const Eigen::Vector3d& med = mesh.vertices[static_cast<size_t>(m.medial)];
      const Eigen::Vector3d& lat = mesh.vertices[static_cast<size_t>(m.lateral)];
      eye.fissure_width = (med - lat).norm();
      eye.upper_tip = TipOf(mesh, m.upper, med, lat, head.x, head.up, true);
      eye.lower_tip = TipOf(mesh, m.lower, med, lat, head.x, head.up, false);
      // The margin over the globe: its middle part (the canthi may leave the
      // globe's sphere).
      const double mid_x = 0.5 * (med + lat).dot(head.x),
                   half_w = 0.5 * std::abs((med - lat).dot(head.x));
      const double keep = 0.7;
      std::vector<Eigen::Vector3d> margin;
      Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
      for (const int v : loop.vertices) {
        const Eigen::Vector3d& p = mesh.vertices[static_cast<size_t>(v)];
        centroid += p;
        if (std::abs(p.dot(head.x) - mid_x) <= keep * half_w) margin.push_back(p);
      }
      centroid /= static_cast<double>(loop.vertices.size());
      if (margin.size() < 4)  // a tiny or degenerate opening: all of it
        for (const int v : loop.vertices) margin.push_back(mesh.vertices[static_cast<size_t>(v)]);
      if (!spheres.empty()) {
        const detail::Sphere& s =
            (spheres[0].center - centroid).norm() <= (spheres[1].center - centroid).norm()
                ? spheres[0]
                : spheres[1];
        eye.eyeball_center = s.center;
        eye.eyeball_radius = s.radius;
        eye.eyeball = "eyeball mesh";
      } else {
        const detail::Sphere s = detail::ShellThroughMargin(
            margin, head.forward, (options.eyeball_radius_mm + options.lid_thickness_mm) / mpu,
            options.eyeball_radius_sigma_mm / mpu, 0.5 / mpu);
        eye.eyeball_center = s.center;
        eye.eyeball_radius = s.radius - options.lid_thickness_mm / mpu;
        eye.eyeball = "fitted to the margin";
      }
      const double r_mm = eye.eyeball_radius * mpu;
      if (r_mm < 9 || r_mm > 15) {
        char b[160];
        std::snprintf(
            b, sizeof b,
            "the %s eyeball's radius is %.1f mm (a human eyeball's is 11-13): check --units",
            right ? "right" : "left", r_mm);
        result.warnings.push_back(b);
      }
      const double w_mm = eye.fissure_width * mpu;
      if (w_mm < 18 || w_mm > 42) {
        char b[160];
        std::snprintf(b, sizeof b,
                      "the %s eye's fissure is %.1f mm wide (an adult's is 25-35): check --units",
                      right ? "right" : "left", w_mm);
        result.warnings.push_back(b);
      }
    }
    if (!spheres.empty()) break;
    centers = {result.right.eyeball_center, result.left.eyeball_center};
  }
  OrderedJson muscles = OrderedJson::array();
  for (const bool right : {true, false}) {
    const PlacedEye& eye = right ? result.right : result.left;
    const std::string side = right ? "right" : "left";
    muscles.push_back(PlaceMuscle(side + "_upper", true, mesh, eye, head, options));
    muscles.push_back(PlaceMuscle(side + "_lower", false, mesh, eye, head, options));
  }
  const auto eyeball = [&](const PlacedEye& e) {
    return OrderedJson{{"center", Vec(e.eyeball_center)}, {"radius_mm", e.eyeball_radius * mpu}};
  };
  result.rig_definition = {
      {"format", "lidcal.rig_definition/1"},
      {"units", options.units},
      {"mesh", mesh_name},
      {"muscles", muscles},
      {"eyeball", {{"right", eyeball(result.right)}, {"left", eyeball(result.left)}}}};
  if (turned)
    result.rig_definition["head_axes"] =
        OrderedJson::array({Vec(head.x), Vec(head.up), Vec(head.forward)});
  result.rig_definition["warnings"] = result.warnings;  // as printed, in the file they concern
  result.ok = true;
  return result;
}

}  // namespace lidcal::place
