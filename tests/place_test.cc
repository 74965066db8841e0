// lidcal::place on face meshes the renderer draws with exact truth: both
// openings, their canthi, margins and tips found; the muscles placed so that,
// once fitted to the thesis's measured displacements, the rig meets issue 16's
// bars on every mesh (feature points on the margins, dy reproduced, no margin
// vertex against its tip, no lid inside the eyeball, no inverted fissure, no
// spike along a margin).
#include <algorithm>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "lidcal/core/error.h"
#include "lidcal/fit/fit.h"
#include "lidcal/place/checks.h"
#include "lidcal/place/place.h"
#include "lidcal/render/face_mesh.h"

namespace lidcal::place {
namespace {

// MODEL.md §6, Table 4.2: the thesis's measured tip dy, mm, at +15° and −15°.
const MeasuredDy kTable42 = {{"right_upper", {{15, 2.1}, {-15, -3.0}}},
                             {"left_upper", {{15, 1.8}, {-15, -2.9}}},
                             {"right_lower", {{15, 0.8}, {-15, -1.4}}},
                             {"left_lower", {{15, 1.2}, {-15, -1.5}}}};

struct Case {
  const char* name;
  render::FaceMeshSpec spec;
  bool with_eyeballs;
};

std::string Describe(const PlacementCheck& c) {
  std::string s;
  for (const LidCheck& l : c.lids)
    s += l.muscle + ": on margin " + std::to_string(l.feature_on_margin) + ", dy error " +
         std::to_string(l.dy_error_mm) + " mm, against " + std::to_string(l.against_tip) +
         ", spike " + std::to_string(l.largest_spike_mm) + " mm; ";
  for (const EyeCheck& e : c.eyes)
    s += e.side + ": inside " + std::to_string(e.inside_eyeball) + ", inverted " +
         std::to_string(e.inverted) + "; ";
  return s;
}

void CheckCase(const Case& c) {
  SCOPED_TRACE(c.name);
  const render::FaceMesh m = render::MakeFaceMesh(c.spec);
  const MeshTopology mesh = ParseObjTopology(m.face_obj, "face.obj");
  const MeshTopology eyes = ParseObjTopology(m.eyeballs_obj, "eyes.obj");
  PlaceOptions options;
  options.units = c.spec.units;
  const PlaceResult r = PlaceMuscles(mesh, c.with_eyeballs ? &eyes : nullptr, "face.obj", options);
  ASSERT_TRUE(r.ok) << r.reason;
  const double mpu = options.MmPerUnit();
  for (const bool right : {true, false}) {
    const PlacedEye& e = right ? r.right : r.left;
    const render::FaceMeshEyeTruth& t = right ? m.right : m.left;
    SCOPED_TRACE(right ? "right eye" : "left eye");
    // The truth's tip, or a neighbour on a flat apex as high within 0.01 mm.
    const Eigen::Vector3d up =
        Eigen::Vector3d(m.head_axes[1][0], m.head_axes[1][1], m.head_axes[1][2]).normalized();
    for (const auto& [found, truth] :
         {std::pair{e.upper_tip, t.upper_tip_vertex}, {e.lower_tip, t.lower_tip_vertex}})
      EXPECT_LE(std::abs((mesh.vertices[static_cast<size_t>(found)] -
                          mesh.vertices[static_cast<size_t>(truth)])
                             .dot(up)) *
                    mpu,
                0.01)
          << found << " vs " << truth;
    EXPECT_EQ(std::set<int>(e.upper_margin.begin(), e.upper_margin.end()),
              std::set<int>(t.upper_margin.begin(), t.upper_margin.end()));
    EXPECT_EQ(std::set<int>(e.lower_margin.begin(), e.lower_margin.end()),
              std::set<int>(t.lower_margin.begin(), t.lower_margin.end()));
    const Eigen::Vector3d medial(t.medial_canthus[0], t.medial_canthus[1], t.medial_canthus[2]);
    EXPECT_LT((mesh.vertices[static_cast<size_t>(e.medial_canthus)] - medial).norm() * mpu, 1e-6);
    const Eigen::Vector3d centre(t.eyeball_center[0], t.eyeball_center[1], t.eyeball_center[2]);
    // Exact from the eyeball mesh; from the margin, within a few mm (the
    // sample face's canthi lie off the globe).
    EXPECT_LT((e.eyeball_center - centre).norm() * mpu, c.with_eyeballs ? 1e-3 : 3.0);
    EXPECT_NEAR(e.eyeball_radius * mpu, 12.0, c.with_eyeballs ? 1e-3 : 2.0);
  }
  // The rig definition reads back, with every feature point inside its zone.
  const Json def_json = Json::parse(DumpJson(r.rig_definition));
  const fit::RigDefinition def = fit::ParseRigDefinition(JsonView(def_json, "rig_def.json"));
  EXPECT_EQ(def.units, c.spec.units);
  const fit::FitResult fitted = fit::FitRig(def, DyObservations(kTable42));
  ASSERT_TRUE(fitted.ok) << fitted.reason;
  const PlacementCheck check = CheckPlacement(fitted.rig, mesh, r, kTable42);
  for (const LidCheck& l : check.lids) {
    SCOPED_TRACE(l.muscle);
    EXPECT_TRUE(l.feature_on_margin);
    EXPECT_LT(l.dy_error_mm, 1e-5);
    EXPECT_EQ(l.against_tip, 0);
    EXPECT_LE(l.largest_spike_mm, 0.2);
  }
  for (const EyeCheck& e : check.eyes) {
    EXPECT_EQ(e.inside_eyeball, 0) << e.side;
    EXPECT_EQ(e.inverted, 0) << e.side;
  }
  if (::testing::Test::HasFailure()) ADD_FAILURE() << Describe(check);
}

TEST(Place, FindsTheOpeningsAndPlacesMusclesThatBehaveOnVariedMeshes) {
  std::vector<Case> cases;
  const auto spec = [](int v, const char* shape, bool tri, const char* units, double yaw,
                       double pitch, double roll, bool closed) {
    render::FaceMeshSpec s;
    s.vertices = v;
    s.eye_shape = shape;
    s.triangles = tri;
    s.units = units;
    s.yaw_deg = yaw;
    s.pitch_deg = pitch;
    s.roll_deg = roll;
    s.closed = closed;
    return s;
  };
  cases.push_back({"5k base quads mm", spec(5000, "base", false, "mm", 0, 0, 0, false), false});
  cases.push_back(
      {"5k base quads mm, eyeballs", spec(5000, "base", false, "mm", 0, 0, 0, false), true});
  cases.push_back(
      {"20k narrow triangles cm", spec(20000, "narrow", true, "cm", 0, 0, 0, false), false});
  cases.push_back(
      {"20k round quads m, turned", spec(20000, "round", false, "m", 25, -10, 15, false), true});
  cases.push_back({"10k hooded triangles mm, closed",
                   spec(10000, "hooded", true, "mm", -20, 15, -10, true), false});
  for (const Case& c : cases) CheckCase(c);
}

TEST(Place, AMeshWithNoEyeOpeningsIsAnOutcomeThatSaysSo) {
  const std::string obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
  const PlaceResult r = PlaceMuscles(ParseObjTopology(obj, "flat.obj"), nullptr, "flat.obj");
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.reason.find("no pair of eye openings found"), std::string::npos) << r.reason;
}

TEST(Place, MalformedObjLinesNameTheLine) {
  try {
    ParseObjTopology("v 0 0 0\nv 1 0 0\nf 1 2 9\n", "bad.obj");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.obj: line 3"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace lidcal::place
