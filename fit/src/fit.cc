#include "lidcal/fit/fit.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <set>

#include <ceres/ceres.h>

#include "displacement_residual.h"

namespace lidcal::fit {
namespace {

std::string LidOf(const std::string& name) {
  const auto pos = name.find('_');
  return pos == std::string::npos ? "" : name.substr(pos + 1);
}

}  // namespace

bool FitOptions::IsValid(std::string* why) const {
  const auto fail = [why](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (smooth_degree != 0 && smooth_degree != 2 && smooth_degree != 3)
    return fail("smooth_degree must be 0, 2 or 3");
  if (!(default_sigma_mm > 0 && default_sigma_mm < 10))
    return fail("default_sigma_mm must be in (0, 10)");
  if (!(huber_scale_sigma > 0)) return fail("huber_scale_sigma must be positive");
  return true;
}

OrderedJson FitOptions::ToJson() const {
  return {{"tie_left_right", tie_left_right},
          {"smooth_degree", smooth_degree},
          {"default_sigma_mm", default_sigma_mm},
          {"huber_scale_sigma", huber_scale_sigma},
          {"use_x", use_x}};
}

namespace {

// The mean gaze check estimate of `side`'s eye over the images labelled
// `gaze` with `role` (see ReadObservations).
double MeasuredGaze(const JsonView& root, double gaze, const std::string& role,
                    const std::string& side, const JsonView& entry) {
  double sum = 0;
  int n = 0;
  if (auto images = root.Find("images")) {
    for (const JsonView& im : images->Elements()) {
      if (im.Get("gaze_deg").Number() != gaze) continue;
      if ((im.Find("role") ? im.Get("role").String() : "fit") != role) continue;
      const JsonView eye = im.Get("eyes").Get(side);
      const auto g = eye.Find("gaze_estimated_deg");
      if (!g)
        eye.Fail(
            "no gaze_estimated_deg (measure with a calibration writes it); fit --gaze "
            "measured needs it");
      sum += g->NumberInRange(-90, 90);
      ++n;
    }
  }
  if (n == 0) entry.Fail("no image with this gaze_deg and role to take the measured gaze from");
  return sum / n;
}

}  // namespace

std::vector<Observation> ReadObservations(const JsonView& root, bool validation,
                                          bool measured_gaze) {
  std::map<double, std::string> image_roles;
  if (auto images = root.Find("images")) {
    for (const JsonView& im : images->Elements()) {
      if (auto g = im.Find("gaze_deg")) {
        image_roles[g->Number()] = im.Find("role") ? im.Get("role").String() : "fit";
      }
    }
  }
  std::vector<Observation> out;
  const auto displacements = root.Find("displacements");
  if (!displacements) return out;
  for (const JsonView& entry : displacements->Elements()) {
    const double gaze = entry.Get("gaze_deg").NumberInRange(-90, 90);
    std::string role = "fit";
    if (auto r = entry.Find("role")) {
      role = r->String();
    } else if (auto it = image_roles.find(gaze); it != image_roles.end()) {
      role = it->second;
    }
    if ((role == "validation") != validation || gaze == 0) continue;
    for (auto it = entry.json().begin(); it != entry.json().end(); ++it) {
      const std::string key = it.key();
      // "<muscle>_mm"; not its "_sigma_mm" or "_spread_mm" (several photos at the angle).
      const auto ends_with = [&](const char* s) {
        const std::string e(s);
        return key.size() >= e.size() && key.compare(key.size() - e.size(), e.size(), e) == 0;
      };
      if (key.size() < 4 || !ends_with("_mm") || ends_with("_sigma_mm") ||
          ends_with("_spread_mm")) {
        continue;
      }
      const JsonView v = entry.Get(key);
      if (v.IsNull()) continue;  // not measured (eye closed, occluded)
      if (v.Size() != 2) v.Fail("expected [dx, dy]");
      Observation o;
      o.muscle = key.substr(0, key.size() - 3);
      o.gaze_deg = gaze;
      if (measured_gaze) {
        const std::string side = o.muscle.substr(0, o.muscle.find('_'));
        o.gaze_deg = MeasuredGaze(root, gaze, role, side, entry);
      }
      o.source = entry.path();
      o.has_x = !v.At(0).IsNull();
      o.d_mm = Eigen::Vector2d(o.has_x ? v.At(0).Number() : 0.0, v.At(1).Number());
      o.sigma_mm = Eigen::Vector2d::Constant(-1);
      if (auto s = entry.Find(o.muscle + "_sigma_mm")) {
        const std::vector<double> sv = s->Numbers(2);
        if (!(sv[0] > 0 && sv[1] > 0)) s->Fail("uncertainties must be positive");
        o.sigma_mm = Eigen::Vector2d(sv[0], sv[1]);
      }
      out.push_back(o);
    }
  }
  return out;
}

FitResult FitRig(const RigDefinition& def, const std::vector<Observation>& observations,
                 const FitOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("FitOptions: " + why);
  FitResult result;
  const int degree = options.smooth_degree;
  const int block_size = degree == 0 ? 1 : 3;

  // Parameter blocks: key (group, angle) → values; group is the muscle, or the
  // lid when left and right are tied; angle is 0 for a smooth k(θ).
  std::map<std::pair<std::string, double>, std::vector<double>> blocks;
  std::map<std::string, Eigen::Vector2d> field_of;
  for (const MuscleDef& m : def.muscles) {
    // In mm per unit of k (k, like the mesh, is in the mesh's units).
    const Eigen::Vector3d f = MuscleField(m.geometry, m.feature_point);
    field_of[m.name] = def.ImagePlaneMm(f);
    if (std::abs(field_of[m.name][1]) < 1e-3 * f.norm() * def.MmPerUnit()) {
      result.warnings.push_back(
          m.name +
          ": the muscle barely moves its feature point vertically; k is poorly determined");
    }
  }
  std::map<std::string, std::set<double>> angles_of;
  ceres::Problem problem;
  std::vector<const Observation*> used;
  for (const Observation& o : observations) {
    if (!field_of.count(o.muscle)) {
      result.warnings.push_back(o.source + ": no muscle named \"" + o.muscle +
                                "\" in the rig definition (ignored)");
      continue;
    }
    std::string group = o.muscle;
    if (options.tie_left_right) {
      group = LidOf(o.muscle);
      if (group.empty()) {
        result.reason = "tie_left_right needs muscles named <side>_<lid>, got \"" + o.muscle + "\"";
        return result;
      }
    }
    const double key_angle = degree == 0 ? o.gaze_deg : 0.0;
    auto& block = blocks[{group, key_angle}];
    if (block.empty()) block.assign(static_cast<size_t>(block_size), 0.0);
    angles_of[o.muscle].insert(o.gaze_deg);
    Eigen::Vector2d sigma = o.sigma_mm;
    for (int c = 0; c < 2; ++c) {
      if (!(sigma[c] > 0)) sigma[c] = options.default_sigma_mm;
    }
    Eigen::Vector2d sqrt_info(1.0 / sigma[0], 1.0 / sigma[1]);
    if (!o.has_x || !options.use_x) sqrt_info[0] = 0;
    ceres::CostFunction* cost =
        degree == 0
            ? DisplacementResidual<false>::Create(field_of[o.muscle], o.d_mm, sqrt_info, o.gaze_deg)
            : DisplacementResidual<true>::Create(field_of[o.muscle], o.d_mm, sqrt_info, o.gaze_deg);
    problem.AddResidualBlock(cost, new ceres::HuberLoss(options.huber_scale_sigma), block.data());
    used.push_back(&o);
  }
  if (used.empty()) {
    result.reason = "no displacement to fit (measurements hold none for the rig's muscles)";
    return result;
  }
  if (degree > 0) {
    for (const auto& [muscle, angles] : angles_of) {
      if (static_cast<int>(angles.size()) <= degree) {
        result.reason = "smooth_degree " + std::to_string(degree) + " needs more than " +
                        std::to_string(degree) + " non-zero angles for " + muscle + ", got " +
                        std::to_string(angles.size());
        return result;
      }
    }
    if (degree == 2) {
      for (auto& [key, block] : blocks) {
        problem.SetManifold(block.data(), new ceres::SubsetManifold(3, {2}));
      }
    }
  }
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.max_num_iterations = 50;
  solver_options.function_tolerance = 1e-14;
  solver_options.gradient_tolerance = 1e-14;
  solver_options.parameter_tolerance = 1e-14;
  solver_options.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  result.solver = summary.BriefReport();
  if (!summary.IsSolutionUsable()) {
    result.reason = "the fit did not converge: " + summary.message;
    return result;
  }
  // Covariance of every block.
  ceres::Covariance::Options cov_options;
  cov_options.algorithm_type = ceres::DENSE_SVD;
  cov_options.null_space_rank = -1;
  ceres::Covariance covariance(cov_options);
  std::vector<std::pair<const double*, const double*>> pairs;
  for (auto& [key, block] : blocks) pairs.emplace_back(block.data(), block.data());
  const bool have_cov = covariance.Compute(pairs, &problem);
  if (!have_cov) result.warnings.push_back("covariance could not be computed; k_sigma is 0");
  const auto k_and_sigma = [&](const std::vector<double>& block, double gaze) {
    if (degree == 0) {
      double var = 0;
      if (have_cov) covariance.GetCovarianceBlock(block.data(), block.data(), &var);
      return std::make_pair(block[0], std::sqrt(std::max(0.0, var)));
    }
    const Eigen::Vector3d g(gaze, gaze * gaze, gaze * gaze * gaze);
    Eigen::Matrix<double, 3, 3, Eigen::RowMajor> c = Eigen::Matrix3d::Zero();
    if (have_cov) covariance.GetCovarianceBlock(block.data(), block.data(), c.data());
    const double k = block[0] * g[0] + block[1] * g[1] + block[2] * g[2];
    return std::make_pair(k, std::sqrt(std::max(0.0, g.dot(c * g))));
  };

  result.rig.units = def.units;
  result.rig.mm_per_unit = def.MmPerUnit();
  result.rig.head_axes = def.head_axes;
  result.rig.right_eyeball = def.right_eyeball;
  result.rig.left_eyeball = def.left_eyeball;
  // Tables.
  for (const MuscleDef& m : def.muscles) {
    FittedMuscle fm;
    fm.def = m;
    fm.table.push_back({0.0, 0.0, 0.0});
    const std::string group = options.tie_left_right ? LidOf(m.name) : m.name;
    for (double gaze : angles_of[m.name]) {
      const auto& block = blocks.at({group, degree == 0 ? gaze : 0.0});
      const auto [k, sigma] = k_and_sigma(block, gaze);
      fm.table.push_back({gaze, k, sigma});
    }
    std::sort(fm.table.begin(), fm.table.end(),
              [](const TableRow& a, const TableRow& b) { return a.gaze_deg < b.gaze_deg; });
    if (fm.table.size() == 1)
      result.warnings.push_back(m.name + ": no displacement measured; its table holds only 0°");
    result.rig.muscles.push_back(fm);
  }
  // Residuals per observation (predicted − measured).
  double ss = 0, ss_dy = 0, ss_dx = 0;
  int n = 0, n_dx = 0;
  for (const Observation* o : used) {
    const FittedMuscle* fm = nullptr;
    for (const FittedMuscle& m : result.rig.muscles) {
      if (m.def.name == o->muscle) fm = &m;
    }
    double k = 0;
    for (const TableRow& r : fm->table) {
      if (r.gaze_deg == o->gaze_deg) k = r.k;
    }
    ObservationResidual res;
    res.muscle = o->muscle;
    res.gaze_deg = o->gaze_deg;
    res.source = o->source;
    res.residual_mm = k * field_of[o->muscle] - o->d_mm;
    if (!o->has_x || !options.use_x) res.residual_mm[0] = 0;
    ss += res.residual_mm.squaredNorm();
    ss_dy += res.residual_mm[1] * res.residual_mm[1];
    if (o->has_x && options.use_x) {
      ss_dx += res.residual_mm[0] * res.residual_mm[0];
      ++n_dx;
    }
    n += (o->has_x && options.use_x) ? 2 : 1;
    result.residuals.push_back(res);
  }
  result.observations = static_cast<int>(used.size());
  result.residual_rms_mm = n ? std::sqrt(ss / n) : 0;
  const int n_dy = static_cast<int>(result.residuals.size());
  result.residual_dy_rms_mm = n_dy ? std::sqrt(ss_dy / n_dy) : 0;
  result.residual_dx_rms_mm = n_dx ? std::sqrt(ss_dx / n_dx) : 0;
  result.observations_with_dx = n_dx;
  result.ok = true;
  return result;
}

OrderedJson RigToJson(const FitResult& result, const FitOptions& options) {
  OrderedJson j;
  j["format"] = "lidcal.rig/1";
  j["units"] = result.rig.units;
  j["interpolation"] = "linear";
  j["extrapolation"] = "clamp";
  OrderedJson muscles = OrderedJson::array();
  for (const FittedMuscle& m : result.rig.muscles) {
    OrderedJson mj = MuscleDefToJson(m.def);
    OrderedJson table = OrderedJson::array();
    for (const TableRow& r : m.table)
      table.push_back({{"gaze_deg", r.gaze_deg}, {"k", r.k}, {"k_sigma", r.k_sigma}});
    mj["table"] = table;
    muscles.push_back(mj);
  }
  j["muscles"] = muscles;
  OrderedJson eyes = OrderedJson::object();
  for (const auto& [side, eye] : {std::make_pair("right", result.rig.right_eyeball),
                                  std::make_pair("left", result.rig.left_eyeball)}) {
    if (eye) {
      eyes[side] = {{"center", {eye->center[0], eye->center[1], eye->center[2]}},
                    {"radius_mm", eye->radius_mm}};
    }
  }
  if (!eyes.empty()) j["eyeball"] = eyes;
  if (!result.rig.head_axes.isIdentity(0)) {
    const Eigen::Matrix3d& h = result.rig.head_axes;
    j["head_axes"] = {
        {h(0, 0), h(0, 1), h(0, 2)}, {h(1, 0), h(1, 1), h(1, 2)}, {h(2, 0), h(2, 1), h(2, 2)}};
  }
  OrderedJson residuals = OrderedJson::array();
  for (const ObservationResidual& r : result.residuals) {
    residuals.push_back({{"muscle", r.muscle},
                         {"gaze_deg", r.gaze_deg},
                         {"source", r.source},
                         {"residual_mm", {r.residual_mm[0], r.residual_mm[1]}}});
  }
  j["fit"] = {{"residual_rms_mm", result.residual_rms_mm},
              {"residual_dy_rms_mm", result.residual_dy_rms_mm},
              {"residual_dx_rms_mm", result.residual_dx_rms_mm},
              {"observations_with_dx", result.observations_with_dx},
              {"observations", result.observations},
              {"solver", result.solver},
              {"options", options.ToJson()},
              {"residuals", residuals},
              {"warnings", result.warnings}};
  return j;
}

}  // namespace lidcal::fit
