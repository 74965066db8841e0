// place_meshes: lidcal place on face meshes the renderer draws with exact truth
// (5k to 100k vertices; base, narrow, round and hooded eyes; quads or triangles;
// mm, cm or m; the head turned in the file; openings open or closed by caps;
// with or without an eyeball mesh). Per mesh: whether the openings, canthi,
// margins and tips found are the truth's, the eyeball's error, and issue 16's
// bars once the rig is fitted to MODEL.md Table 4.2's displacements and driven
// across the fitted range: every feature point a margin vertex, the measured
// dy reproduced, no margin vertex moving against its tip, no lid vertex going
// inside the eyeball, no inverted fissure, no spike over 0.2 mm along a margin.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <string>

#include "lidcal/core/json_io.h"
#include "lidcal/fit/fit.h"
#include "lidcal/place/checks.h"
#include "lidcal/place/place.h"
#include "lidcal/render/face_mesh.h"

using namespace lidcal;

namespace {

const place::MeasuredDy kTable42 = {{"right_upper", {{15, 2.1}, {-15, -3.0}}},
                                    {"left_upper", {{15, 1.8}, {-15, -2.9}}},
                                    {"right_lower", {{15, 0.8}, {-15, -1.4}}},
                                    {"left_lower", {{15, 1.2}, {-15, -1.5}}}};

struct Row {
  render::FaceMeshSpec spec;
  bool eyeballs;
};

}  // namespace

int main() {
  std::vector<Row> rows;
  int k = 0;
  for (const int v : {5000, 10000, 30000, 100000})
    for (const char* shape : {"base", "narrow", "round", "hooded"}) {
      render::FaceMeshSpec s;
      s.vertices = v;
      s.eye_shape = shape;
      s.triangles = k % 2 == 1;
      s.units = k % 3 == 0 ? "mm" : k % 3 == 1 ? "cm" : "m";
      s.yaw_deg = (k % 3) * 15.0 - 15;
      s.pitch_deg = (k % 5) * 5.0 - 10;
      s.roll_deg = (k % 4) * 7.0 - 10;
      if (k % 4 == 0) s.yaw_deg = s.pitch_deg = s.roll_deg = 0;
      s.closed = k % 3 == 2;
      rows.push_back({s, k % 2 == 0});
      ++k;
    }
  std::printf(
      "| mesh | vertices | found as truth | up error deg | eyeball error mm | features on margins "
      "| worst dy "
      "error mm | against tip | inside eyeball | inverted | worst spike mm | bars | place ms |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  int meets = 0;
  std::map<std::string, int> failures;
  for (const Row& row : rows) {
    const render::FaceMeshSpec& s = row.spec;
    const render::FaceMesh m = render::MakeFaceMesh(s);
    const place::MeshTopology mesh = place::ParseObjTopology(m.face_obj, "face.obj");
    const place::MeshTopology eyes = place::ParseObjTopology(m.eyeballs_obj, "eyes.obj");
    place::PlaceOptions options;
    options.units = s.units;
    const auto t0 = std::chrono::steady_clock::now();
    const place::PlaceResult r =
        place::PlaceMuscles(mesh, row.eyeballs ? &eyes : nullptr, "face.obj", options);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    char name[160];
    std::snprintf(name, sizeof name, "%s %s %s, yaw %.0f pitch %.0f roll %.0f%s%s",
                  s.eye_shape.c_str(), s.triangles ? "tris" : "quads", s.units.c_str(), s.yaw_deg,
                  s.pitch_deg, s.roll_deg, s.closed ? ", closed" : "",
                  row.eyeballs ? ", eyeballs" : "");
    if (!r.ok) {
      std::printf("| %s | %d | not placed: %s |\n", name, m.vertex_count, r.reason.c_str());
      ++failures["not placed"];
      continue;
    }
    const double mpu = options.MmPerUnit();
    bool found = true;
    double eyeball_mm = 0;
    for (const bool right : {true, false}) {
      const place::PlacedEye& e = right ? r.right : r.left;
      const render::FaceMeshEyeTruth& t = right ? m.right : m.left;
      // A tip is the truth's when it is that vertex or lies as high (low) as it
      // within 0.01 mm along the head's true up (a flat apex has neighbours).
      const Eigen::Vector3d up(m.head_axes[1][0], m.head_axes[1][1], m.head_axes[1][2]);
      const auto same_tip = [&](int found_v, int truth_v) {
        return std::abs((mesh.vertices[static_cast<size_t>(found_v)] -
                         mesh.vertices[static_cast<size_t>(truth_v)])
                            .dot(up.normalized())) *
                   mpu <=
               0.01;
      };
      found = found && same_tip(e.upper_tip, t.upper_tip_vertex) &&
              same_tip(e.lower_tip, t.lower_tip_vertex) &&
              std::set<int>(e.upper_margin.begin(), e.upper_margin.end()) ==
                  std::set<int>(t.upper_margin.begin(), t.upper_margin.end()) &&
              std::set<int>(e.lower_margin.begin(), e.lower_margin.end()) ==
                  std::set<int>(t.lower_margin.begin(), t.lower_margin.end());
      const Eigen::Vector3d c(t.eyeball_center[0], t.eyeball_center[1], t.eyeball_center[2]);
      eyeball_mm = std::max(eyeball_mm, (e.eyeball_center - c).norm() * mpu);
    }
    const Eigen::Vector3d true_up =
        Eigen::Vector3d(m.head_axes[1][0], m.head_axes[1][1], m.head_axes[1][2]).normalized();
    const double frame_deg =
        std::acos(std::min(1.0, r.head_up.dot(true_up))) * 180 / 3.14159265358979;
    const Json dj = Json::parse(DumpJson(r.rig_definition));
    const fit::RigDefinition def = fit::ParseRigDefinition(JsonView(dj, "rig_def.json"));
    const fit::FitResult fitted = fit::FitRig(def, place::DyObservations(kTable42));
    if (!fitted.ok) {
      std::printf("| %s | %d | fit failed: %s |\n", name, m.vertex_count, fitted.reason.c_str());
      ++failures["fit failed"];
      continue;
    }
    const place::PlacementCheck c = place::CheckPlacement(fitted.rig, mesh, r, kTable42);
    int on = 0, against = 0, inside = 0, inverted = 0;
    double dy = 0, spike = 0;
    for (const place::LidCheck& l : c.lids) {
      on += l.feature_on_margin ? 1 : 0;
      dy = std::max(dy, l.dy_error_mm);
      against += l.against_tip;
      spike = std::max(spike, l.largest_spike_mm);
    }
    for (const place::EyeCheck& e : c.eyes) {
      inside += e.inside_eyeball;
      inverted += e.inverted;
    }
    std::string missed;
    const auto miss = [&](bool bad, const char* what) {
      if (!bad) return;
      missed += std::string(missed.empty() ? "" : ", ") + what;
      ++failures[what];
    };
    miss(!found, "openings, margins or tips not the truth's");
    miss(on != 4, "feature point off the margin");
    miss(dy > 1e-5, "dy not reproduced");
    miss(against > 0, "margin vertex against its tip");
    miss(inside > 0, "lid vertex inside the eyeball");
    miss(inverted > 0, "fissure inverted");
    miss(spike > 0.2, "spike over 0.2 mm");
    if (missed.empty()) ++meets;
    std::printf(
        "| %s | %d | %s | %.1f | %.2f | %d of 4 | %.1e | %d | %d | %d | %.3f | %s | %.0f |\n", name,
        m.vertex_count, found ? "yes" : "no", frame_deg, eyeball_mm, on, dy, against, inside,
        inverted, spike, missed.empty() ? "meets" : ("misses: " + missed).c_str(), ms);
  }
  std::printf("\n%d of %zu meshes meet every bar\n", meets, rows.size());
  for (const auto& [what, n] : failures) std::printf("- %s: %d\n", what.c_str(), n);
  return 0;
}
