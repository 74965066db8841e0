// Muscle models at hand-computed points, rig-definition errors, the Ceres fit
// (thesis test vectors, derivatives, noisy recovery) and the deformer.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "displacement_residual.h"
#include "lidcal/core/error.h"
#include "lidcal/fit/deformer.h"
#include "lidcal/fit/fit.h"

namespace lidcal::fit {
namespace {

constexpr double kPi = 3.14159265358979323846;

MuscleGeometry Waters() {
  MuscleGeometry g;
  g.model = MuscleModel::kWatersLinear;
  g.v1 = {0, 0, 0};
  g.v0 = {10, 0, 0};
  g.half_angle_deg = 45;
  g.rs_mm = 5;
  g.rf_mm = 10;
  return g;
}

MuscleGeometry Eye() {
  MuscleGeometry g;
  g.model = MuscleModel::kEyeMuscle;
  g.center = {0, 0, 0};
  g.inner_radii = {1, 1, 1};
  g.outer_radii = {2, 2, 2};
  g.v0 = {0, 0, 0};
  g.v1 = {0, 10, 0};
  return g;
}

void ExpectNear(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double tol = 1e-9) {
  EXPECT_NEAR((a - b).norm(), 0, tol) << "got " << a.transpose() << ", expected " << b.transpose();
}

TEST(Muscle, WatersAtHandComputedPoints) {
  const MuscleGeometry w = Waters();
  // D = Rs on the axis: a = 1, r = 1, towards V1.
  ExpectNear(MuscleField(w, Eigen::Vector3d(5, 0, 0)), {-1, 0, 0});
  // D = 7.5: r = cos(pi/2 * 2.5/5) = cos(pi/4).
  ExpectNear(MuscleField(w, Eigen::Vector3d(7.5, 0, 0)), {-std::cos(kPi / 4), 0, 0});
  // D = 2.5: r = cos(pi/2 * (1 - 0.5)).
  ExpectNear(MuscleField(w, Eigen::Vector3d(2.5, 0, 0)), {-std::cos(kPi / 4), 0, 0});
  // 30° off the axis at D = Rs: a = cos(pi/2 * 30/45) = 0.5.
  const Eigen::Vector3d p(5 * std::cos(kPi / 6), 5 * std::sin(kPi / 6), 0);
  ExpectNear(MuscleField(w, p), {-0.5 * std::cos(kPi / 6), -0.5 * std::sin(kPi / 6), 0});
  // Zero on and beyond the boundaries; continuous approaching them.
  ExpectNear(MuscleField(w, Eigen::Vector3d(5 * std::cos(kPi / 4), 5 * std::sin(kPi / 4), 0)),
             {0, 0, 0});
  ExpectNear(MuscleField(w, Eigen::Vector3d(0, 5, 0)), {0, 0, 0});
  ExpectNear(MuscleField(w, Eigen::Vector3d(10.5, 0, 0)), {0, 0, 0});
  EXPECT_LT(MuscleField(w, Eigen::Vector3d(9.999, 0, 0)).norm(), 1e-3);
  EXPECT_LT(MuscleField(w, Eigen::Vector3d(1e-3, 0, 0)).norm(), 1e-3);
  const double just = 45 * kPi / 180 - 1e-6;
  EXPECT_LT(MuscleField(w, Eigen::Vector3d(5 * std::cos(just), 5 * std::sin(just), 0)).norm(),
            1e-5);
}

TEST(Muscle, EyeMuscleAtHandComputedPoints) {
  const MuscleGeometry e = Eye();
  // Inside the inner ellipsoid: the plate moves rigidly along u.
  ExpectNear(MuscleField(e, Eigen::Vector3d(0.5, 0, 0)), {0, 1, 0});
  ExpectNear(MuscleField(e, Eigen::Vector3d(0, -0.9, 0.2)), {0, 1, 0});
  // Halfway through the shell: rho_in = 1.5, rho_out = 0.75, t = 0.5.
  const Eigen::Vector3d p(1.5, 0, 0);
  const Eigen::Vector3d w = (Eigen::Vector3d(0, 10, 0) - p).normalized();
  const Eigen::Vector3d v = 0.5 * Eigen::Vector3d(0, 1, 0) + 0.5 * w;
  ExpectNear(MuscleField(e, p), std::cos(kPi / 4) * v);
  ExpectNear(MuscleField(e, p), {-0.0524463, 0.7031952, 0}, 1e-6);
  // Continuous at the inner surface (v = u, a = 1) and at the outer (a = 0).
  ExpectNear(MuscleField(e, Eigen::Vector3d(1 + 1e-9, 0, 0)), {0, 1, 0}, 1e-7);
  EXPECT_LT(MuscleField(e, Eigen::Vector3d(2 - 1e-7, 0, 0)).norm(), 1e-6);
  ExpectNear(MuscleField(e, Eigen::Vector3d(2.5, 0, 0)), {0, 0, 0});
  // An ellipsoid with rotated axes: radii follow the axes, not x/y/z.
  MuscleGeometry r = e;
  r.axes << 0, 1, 0, -1, 0, 0, 0, 0, 1;
  r.inner_radii = {3, 1, 1};
  r.outer_radii = {4, 2, 2};
  ExpectNear(MuscleField(r, Eigen::Vector3d(0, 2.9, 0)), {0, 1, 0});  // 2.9 < 3 along axis 0 (= y)
  EXPECT_LT(MuscleField(r, Eigen::Vector3d(2.9, 0, 0)).norm(),
            1e-12);  // beyond 2 along axis 1 (= -x)
}

// A rig with four eye muscles whose feature points sit in known places.
RigDefinition ThesisRig(MuscleModel model) {
  RigDefinition def;
  const char* names[] = {"right_upper", "left_upper", "right_lower", "left_lower"};
  for (int i = 0; i < 4; ++i) {
    const bool upper = i < 2;
    const double x = (i % 2 == 0) ? -31.5 : 31.5;
    MuscleDef m;
    m.name = names[i];
    if (model == MuscleModel::kEyeMuscle) {
      m.geometry = Eye();
      m.geometry.center = {x, upper ? 5.0 : -5.0, 10};
      m.geometry.inner_radii = {12, 3, 6};
      m.geometry.outer_radii = {18, 7, 10};
      m.geometry.v0 = m.geometry.center;
      m.geometry.v1 = m.geometry.center + Eigen::Vector3d(0, upper ? 12 : -12, -6);
      m.feature_point =
          m.geometry.center + Eigen::Vector3d(1.5, upper ? -2.5 : 2.5, 1);  // in the shell
    } else {
      m.geometry = Waters();
      m.geometry.v1 = {x, upper ? 14.0 : -14.0, 2};
      m.geometry.v0 = {x, upper ? 4.0 : -4.0, 10};
      m.geometry.half_angle_deg = 40;
      m.geometry.rs_mm = 8;
      m.geometry.rf_mm = 16;
      m.feature_point = {x + 1, upper ? 5.0 : -5.0, 10};
    }
    def.muscles.push_back(m);
  }
  return def;
}

// MODEL.md §6, Table 4.2: vertical tip displacement, mm, up positive.
const std::map<std::string, std::pair<double, double>> kTable42 = {{"left_upper", {1.8, -2.9}},
                                                                   {"right_upper", {2.1, -3.0}},
                                                                   {"left_lower", {1.2, -1.5}},
                                                                   {"right_lower", {0.8, -1.4}}};

std::vector<Observation> Table42Observations() {
  std::vector<Observation> obs;
  for (const auto& [name, d] : kTable42) {
    for (const auto& [gaze, dy] :
         {std::make_pair(15.0, d.first), std::make_pair(-15.0, d.second)}) {
      Observation o;
      o.muscle = name;
      o.gaze_deg = gaze;
      o.d_mm = {0, dy};
      o.has_x = false;
      obs.push_back(o);
    }
  }
  return obs;
}

void CheckThesisVectors(MuscleModel model) {
  const RigDefinition def = ThesisRig(model);
  const FitResult r = FitRig(def, Table42Observations());
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_EQ(r.observations, 8);
  EXPECT_LT(r.residual_rms_mm, 1e-6);
  for (const FittedMuscle& m : r.rig.muscles) {
    ASSERT_EQ(m.table.size(), 3u) << m.def.name;
    EXPECT_EQ(m.table[1].gaze_deg, 0);
    EXPECT_EQ(m.table[1].k, 0);
    const double fy = MuscleField(m.def.geometry, m.def.feature_point)[1];
    const auto& d = kTable42.at(m.def.name);
    EXPECT_NEAR(Rig::K(m, 15) * fy, d.first, 1e-6) << m.def.name;
    EXPECT_NEAR(Rig::K(m, -15) * fy, d.second, 1e-6) << m.def.name;
    // ±7.5° interpolates to half (3.10), and so does the displacement (3.11).
    EXPECT_NEAR(Rig::K(m, 7.5) * fy, d.first / 2, 1e-6);
    EXPECT_NEAR(Rig::K(m, -7.5) * fy, d.second / 2, 1e-6);
    // Clamped outside the table.
    bool clamped = false;
    EXPECT_EQ(Rig::K(m, 30, &clamped), Rig::K(m, 15));
    EXPECT_TRUE(clamped);
  }
}

TEST(Fit, ThesisTestVectorsEyeMuscle) { CheckThesisVectors(MuscleModel::kEyeMuscle); }
TEST(Fit, ThesisTestVectorsWaters) { CheckThesisVectors(MuscleModel::kWatersLinear); }

// Autodiff Jacobians against central finite differences, through the cost
// function's raw Evaluate (Ceres' GradientChecker returns Eigen objects across
// the library boundary, which sanitizer builds cannot free safely).
TEST(Fit, AutodiffDerivativesMatchFiniteDifferences) {
  for (bool poly : {false, true}) {
    std::unique_ptr<ceres::CostFunction> cost(
        poly ? DisplacementResidual<true>::Create({0.3, -0.9}, {0.1, 1.7}, {20, 25}, 12.5)
             : DisplacementResidual<false>::Create({0.3, -0.9}, {0.1, 1.7}, {20, 25}, 12.5));
    const int n = poly ? 3 : 1;
    double params[3] = {-1.7, 0.02, -0.001};
    const double* blocks[] = {params};
    double residual[2], jacobian[6];
    double* jacobians[] = {jacobian};
    ASSERT_TRUE(cost->Evaluate(blocks, residual, jacobians));
    for (int p = 0; p < n; ++p) {
      const double h = 1e-6 * std::max(1.0, std::abs(params[p]));
      double plus[3], minus[3], rp[2], rm[2];
      std::copy(params, params + 3, plus);
      std::copy(params, params + 3, minus);
      plus[p] += h;
      minus[p] -= h;
      const double* bp[] = {plus};
      const double* bm[] = {minus};
      ASSERT_TRUE(cost->Evaluate(bp, rp, nullptr));
      ASSERT_TRUE(cost->Evaluate(bm, rm, nullptr));
      for (int r = 0; r < 2; ++r) {
        const double numeric = (rp[r] - rm[r]) / (2 * h);
        EXPECT_NEAR(jacobian[r * n + p], numeric, 1e-6 * std::max(1.0, std::abs(numeric)))
            << (poly ? "polynomial" : "per angle") << " residual " << r << " parameter " << p;
      }
    }
  }
}

TEST(Fit, NoisyObservationsRecoverKWithHonestSigma) {
  const RigDefinition def = ThesisRig(MuscleModel::kEyeMuscle);
  const MuscleDef& m = def.muscles[0];
  const Eigen::Vector2d f = MuscleField(m.geometry, m.feature_point).head<2>();
  const double k_true = 3.0, sigma = 0.05;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0, sigma);
  double sum = 0, sum2 = 0, sigma_sum = 0;
  const int trials = 200;
  for (int t = 0; t < trials; ++t) {
    std::vector<Observation> obs;
    for (int i = 0; i < 5; ++i) {
      Observation o;
      o.muscle = m.name;
      o.gaze_deg = 15;
      o.d_mm = k_true * f + Eigen::Vector2d(noise(rng), noise(rng));
      o.sigma_mm = {sigma, sigma};
      obs.push_back(o);
    }
    RigDefinition one;
    one.muscles = {m};
    const FitResult r = FitRig(one, obs);
    ASSERT_TRUE(r.ok);
    const double k = r.rig.muscles[0].table[1].k;
    sum += k;
    sum2 += k * k;
    sigma_sum += r.rig.muscles[0].table[1].k_sigma;
  }
  const double mean = sum / trials, spread = std::sqrt(sum2 / trials - mean * mean);
  const double k_sigma = sigma_sum / trials;
  const double expected = sigma / (f.norm() * std::sqrt(5.0));
  std::printf("k recovery: bias %+.5f, spread %.5f, mean k_sigma %.5f (expected %.5f)\n",
              mean - k_true, spread, k_sigma, expected);
  EXPECT_LT(std::abs(mean - k_true), 4 * spread / std::sqrt(trials));
  EXPECT_NEAR(k_sigma, expected, 0.05 * expected);
  EXPECT_NEAR(spread, k_sigma, 0.15 * k_sigma);
}

TEST(Fit, TieLeftRightAndSmoothKOfTheta) {
  const RigDefinition def = ThesisRig(MuscleModel::kEyeMuscle);
  FitOptions tie;
  tie.tie_left_right = true;
  FitResult r = FitRig(def, Table42Observations(), tie);
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_EQ(r.rig.muscles[0].table[2].k,
            r.rig.muscles[1].table[2].k);  // right_upper == left_upper at +15
  // Smooth k(θ) from five angles of a known quadratic.
  std::vector<Observation> obs;
  const MuscleDef& m = def.muscles[0];
  const double fy = MuscleField(m.geometry, m.feature_point)[1];
  for (double g : {-15.0, -7.5, 5.0, 10.0, 15.0}) {
    Observation o;
    o.muscle = m.name;
    o.gaze_deg = g;
    o.d_mm = {0, (0.12 * g + 0.002 * g * g) * fy};
    o.has_x = false;
    obs.push_back(o);
  }
  FitOptions smooth;
  smooth.smooth_degree = 2;
  RigDefinition one;
  one.muscles = {m};
  r = FitRig(one, obs, smooth);
  ASSERT_TRUE(r.ok) << r.reason;
  for (const TableRow& row : r.rig.muscles[0].table) {
    EXPECT_NEAR(row.k, 0.12 * row.gaze_deg + 0.002 * row.gaze_deg * row.gaze_deg, 1e-6);
  }
  obs.resize(2);
  r = FitRig(one, obs, smooth);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.reason.find("needs more than 2 non-zero angles"), std::string::npos) << r.reason;
}

std::string RigDefError(const std::string& muscle_json) {
  const std::string text =
      R"({"format": "lidcal.rig_definition/1", "units": "mm", "muscles": [)" + muscle_json + "]}";
  try {
    const Json doc = ParseJson(text, "rig_def.json");
    ParseRigDefinition(JsonView(doc, "rig_def.json"));
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

// The same rig in cm: k (a displacement) comes out in cm, the residuals in mm
// as in mm; a head turned in the file (head_axes) maps [dx, dy] onto its axes.
TEST(Fit, MeshUnitsAndHeadAxesCarryThrough) {
  const RigDefinition mm = ThesisRig(MuscleModel::kEyeMuscle);
  RigDefinition cm = mm;
  cm.units = "cm";
  for (MuscleDef& m : cm.muscles) {
    MuscleGeometry& g = m.geometry;
    g.v0 /= 10;
    g.v1 /= 10;
    g.center /= 10;
    g.inner_radii /= 10;
    g.outer_radii /= 10;
    m.feature_point /= 10;
  }
  const FitResult a = FitRig(mm, Table42Observations()), b = FitRig(cm, Table42Observations());
  ASSERT_TRUE(a.ok && b.ok) << a.reason << b.reason;
  for (size_t m = 0; m < a.rig.muscles.size(); ++m)
    for (size_t r = 0; r < a.rig.muscles[m].table.size(); ++r)
      EXPECT_NEAR(b.rig.muscles[m].table[r].k, a.rig.muscles[m].table[r].k / 10, 1e-9);
  EXPECT_NEAR(a.residual_rms_mm, b.residual_rms_mm, 1e-9);
  EXPECT_EQ(b.rig.mm_per_unit, 10);
  // Turned 20° about z: the head's up is the mesh's (sin 20°, cos 20°, 0) ...
  const double t = 20 * 3.14159265358979 / 180;
  Eigen::Matrix3d r;
  r << std::cos(t), -std::sin(t), 0, std::sin(t), std::cos(t), 0, 0, 0, 1;
  RigDefinition turned = mm;
  for (MuscleDef& m : turned.muscles) {
    MuscleGeometry& g = m.geometry;
    g.v0 = r * g.v0;
    g.v1 = r * g.v1;
    g.center = r * g.center;
    g.axes = g.axes * r.transpose();
    m.feature_point = r * m.feature_point;
  }
  turned.head_axes = r.transpose();  // rows: the head's axes in the mesh frame
  const FitResult c = FitRig(turned, Table42Observations());
  ASSERT_TRUE(c.ok) << c.reason;
  for (size_t m = 0; m < a.rig.muscles.size(); ++m)
    for (size_t row = 0; row < a.rig.muscles[m].table.size(); ++row)
      EXPECT_NEAR(c.rig.muscles[m].table[row].k, a.rig.muscles[m].table[row].k, 1e-6);
  // ... and without head_axes the fit would read dy along the mesh's y.
  turned.head_axes.setIdentity();
  const FitResult d = FitRig(turned, Table42Observations());
  ASSERT_TRUE(d.ok);
  EXPECT_GT(std::abs(d.rig.muscles[0].table[0].k - a.rig.muscles[0].table[0].k), 1e-3);
}

TEST(RigDefinition, ClearErrors) {
  const std::string eye =
      R"({"name": "right_upper", "model": "eye_muscle", "v0": [0,0,0], "v1": [0,10,0], "center": [0,0,0],
          "axes": [[1,0,0],[0,1,0],[0,0,1]], "inner_radii": [1,1,1], "outer_radii": [2,2,2], "feature_point": [1.5,0,0]})";
  EXPECT_EQ(RigDefError(eye), "(no error)");
  const auto with = [&](const std::string& from, const std::string& to) {
    std::string s = eye;
    s.replace(s.find(from), from.size(), to);
    return RigDefError(s);
  };
  EXPECT_EQ(with("\"inner_radii\": [1,1,1]", "\"inner_radii\": [1,-1,1]"),
            "rig_def.json: muscles[0].inner_radii[1]: radius must be positive");
  EXPECT_EQ(with("\"inner_radii\": [1,1,1]", "\"inner_radii\": [1,1,2]"),
            "rig_def.json: muscles[0].inner_radii[2]: must be smaller than outer_radii[2]");
  EXPECT_EQ(with("\"outer_radii\": [2,2,2], ", ""),
            "rig_def.json: muscles[0].outer_radii: missing field");
  EXPECT_EQ(with("\"feature_point\": [1.5,0,0]", "\"feature_point\": [3,0,0]"),
            "rig_def.json: muscles[0].feature_point: lies outside the muscle's zone of influence, "
            "where k is undefined");
  EXPECT_EQ(with("eye_muscle", "spline"),
            "rig_def.json: muscles[0].model: unknown model \"spline\" (known: eye_muscle, "
            "waters_linear)");
  EXPECT_EQ(with("\"v1\": [0,10,0]", "\"v1\": [0,0,0]"),
            "rig_def.json: muscles[0].v1: must differ from v0 (the pull direction is undefined)");
  EXPECT_EQ(with("[[1,0,0],[0,1,0],[0,0,1]]", "[[1,0,0],[0,2,0],[0,0,1]]"),
            "rig_def.json: muscles[0].axes: rows must be orthonormal unit vectors");
  EXPECT_EQ(with("\"center\": [0,0,0]", "\"center\": [0,\"x\",0]"),
            "rig_def.json: muscles[0].center[1]: expected a number, got a string \"x\"");
  EXPECT_NE(with("\"center\": [0,0,0]", "\"center\": [0,1e999,0]").find("malformed JSON"),
            std::string::npos);
  const std::string waters =
      R"({"name": "right_lower", "model": "waters_linear", "v0": [10,0,0], "v1": [0,0,0], "half_angle_deg": 40, "rs": 5, "rf": 10, "feature_point": [5,0,0]})";
  EXPECT_EQ(RigDefError(waters), "(no error)");
  std::string w = waters;
  w.replace(w.find("\"half_angle_deg\": 40"), 20, "\"half_angle_deg\": 95");
  EXPECT_EQ(RigDefError(w), "rig_def.json: muscles[0].half_angle_deg: must be in (0, 90)");
  w = waters;
  w.replace(w.find("\"rs\": 5"), 7, "\"rs\": 12");
  EXPECT_EQ(RigDefError(w), "rig_def.json: muscles[0].rs: must be smaller than rf");
  EXPECT_EQ(RigDefError(eye + "," + eye),
            "rig_def.json: muscles[1].name: muscle \"right_upper\" is defined twice");
}

TEST(Deformer, MatchesDirectEvaluationAndKeepsTheObjFile) {
  const RigDefinition def = ThesisRig(MuscleModel::kEyeMuscle);
  const FitResult r = FitRig(def, Table42Observations());
  ASSERT_TRUE(r.ok);
  std::string obj = "# test mesh\nmtllib m.mtl\n";
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(-50, 50), uy(-15, 15), uz(5, 15);
  for (int i = 0; i < 3000; ++i) {
    char buf[96];
    std::snprintf(buf, sizeof(buf), "v %.6f %.6f %.6f\n", ux(rng), uy(rng), uz(rng));
    obj += buf;
  }
  obj += "vn 0 0 1\nvt 0.5 0.5\nf 1/1/1 2/1/1 3/1/1\n";
  const ObjMesh mesh = ParseObj(obj, "m.obj");
  ASSERT_EQ(mesh.vertex_count(), 3000u);
  const Deformer deformer(r.rig, mesh.positions);
  for (size_t n : deformer.MovedVertexCounts()) EXPECT_GT(n, 10u);
  std::vector<float> fast(mesh.positions.size()), direct(mesh.positions.size());
  for (double gaze : {-15.0, -7.5, 0.0, 4.0, 15.0}) {
    EXPECT_FALSE(deformer.Deform(gaze, fast.data()));
    DeformDirect(r.rig, mesh.positions, gaze, direct.data());
    float worst = 0;
    for (size_t i = 0; i < fast.size(); ++i) worst = std::max(worst, std::abs(fast[i] - direct[i]));
    EXPECT_LT(worst, 1e-4f) << gaze;
    if (gaze == 0) {
      EXPECT_EQ(fast, mesh.positions);
    }
  }
  std::vector<float> beyond(fast.size()), at15(fast.size());
  EXPECT_TRUE(deformer.Deform(25, beyond.data()));
  deformer.Deform(15, at15.data());
  EXPECT_EQ(beyond, at15);
  // Writing back changes only the v lines.
  const std::string out = WriteObj(mesh, at15);
  EXPECT_NE(out.find("# test mesh\nmtllib m.mtl\nv "), std::string::npos);
  EXPECT_NE(out.find("vn 0 0 1\nvt 0.5 0.5\nf 1/1/1 2/1/1 3/1/1\n"), std::string::npos);
  const ObjMesh back = ParseObj(out, "out.obj");
  for (size_t i = 0; i < at15.size(); ++i) EXPECT_NEAR(back.positions[i], at15[i], 1e-4f);
  EXPECT_THROW(ParseObj("v 1 2\n", "bad.obj"), InputError);
  EXPECT_THROW(ParseObj("# nothing\n", "empty.obj"), InputError);
}

}  // namespace
}  // namespace lidcal::fit

namespace lidcal::fit {
namespace {

TEST(Deformer, ProjectsLidVerticesBackOntoTheEyeballShell) {
  // A patch of lid on a sphere of radius 13 (eyeball 12 + 1 mm lid) in front of
  // the eye, pulled up by an eye muscle: projection keeps it on the shell.
  Rig rig;
  rig.right_eyeball = Eyeball{Eigen::Vector3d(0, 0, 0), 12.0};
  FittedMuscle m;
  m.def.name = "right_upper";
  m.def.geometry.model = MuscleModel::kEyeMuscle;
  m.def.geometry.center = {0, 5, 12};
  m.def.geometry.inner_radii = {8, 3, 6};
  m.def.geometry.outer_radii = {14, 7, 9};
  m.def.geometry.v0 = {0, 5, 12};
  m.def.geometry.v1 = {0, 15, 4};
  m.def.feature_point = {0, 4, 12.4};
  m.table = {{0, 0, 0}, {15, 2.5, 0}};
  rig.muscles = {m};
  std::vector<float> rest;
  for (int i = -10; i <= 10; ++i) {
    for (int j = -5; j <= 10; ++j) {
      const double x = i * 0.8, y = j * 0.8, r2 = 13.0 * 13.0 - x * x - y * y;
      rest.insert(rest.end(), {static_cast<float>(x), static_cast<float>(y),
                               static_cast<float>(std::sqrt(r2))});
    }
  }
  DeformerOptions with;
  with.project_to_eyeball = true;
  const Deformer plain(rig, rest), projected(rig, rest, with);
  ASSERT_GT(projected.ShellVertexCount(), 50u);
  std::vector<float> a(rest.size()), b(rest.size());
  plain.Deform(15, a.data());
  projected.Deform(15, b.data());
  double worst_shell = 0, worst_plain = 0;
  for (size_t v = 0; v < rest.size() / 3; ++v) {
    const double rb =
        std::sqrt(b[3 * v] * b[3 * v] + b[3 * v + 1] * b[3 * v + 1] + b[3 * v + 2] * b[3 * v + 2]);
    const double ra =
        std::sqrt(a[3 * v] * a[3 * v] + a[3 * v + 1] * a[3 * v + 1] + a[3 * v + 2] * a[3 * v + 2]);
    worst_shell = std::max(worst_shell, std::abs(rb - 13.0));
    worst_plain = std::max(worst_plain, std::abs(ra - 13.0));
  }
  EXPECT_LT(worst_shell, 1e-4);
  EXPECT_GT(worst_plain, 0.1);  // without projection the lid leaves the globe
  DeformerOptions bad;
  bad.lid_thickness_mm = -1;
  EXPECT_THROW(Deformer(rig, rest, bad), std::invalid_argument);
}

}  // namespace
}  // namespace lidcal::fit
