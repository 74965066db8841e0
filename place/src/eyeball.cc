#include "eyeball.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <ceres/ceres.h>
#include <Eigen/Dense>

namespace lidcal::place::detail {
namespace {

// A margin vertex off the sphere: (|p − c| − r) / scale.
struct OnSphere {
  Eigen::Vector3d p;
  double scale;
  template <typename T>
  bool operator()(const T* c, const T* r, T* residual) const {
    const T dx = T(p.x()) - c[0], dy = T(p.y()) - c[1], dz = T(p.z()) - c[2];
    residual[0] = (ceres::sqrt(dx * dx + dy * dy + dz * dz) - r[0]) / T(scale);
    return true;
  }
};

// The radius prior: (r − r0) / σ.
struct RadiusPrior {
  double r0, sigma;
  template <typename T>
  bool operator()(const T* r, T* residual) const {
    residual[0] = (r[0] - T(r0)) / T(sigma);
    return true;
  }
};

int Find(std::vector<int>& parent, int a) {
  while (parent[static_cast<size_t>(a)] != a)
    a = parent[static_cast<size_t>(a)] =
        parent[static_cast<size_t>(parent[static_cast<size_t>(a)])];
  return a;
}

}  // namespace

std::vector<Sphere> EyeballSpheres(const MeshTopology& eyeballs) {
  const size_t n = eyeballs.vertices.size();
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  for (const std::vector<int>& f : eyeballs.faces)
    for (size_t k = 1; k < f.size(); ++k)
      parent[static_cast<size_t>(Find(parent, f[k]))] = Find(parent, f[0]);
  std::vector<std::vector<size_t>> parts;
  std::vector<int> part_of(n, -1);
  std::vector<bool> used(n, false);
  for (const std::vector<int>& f : eyeballs.faces)
    for (const int v : f) used[static_cast<size_t>(v)] = true;
  for (size_t v = 0; v < n; ++v) {
    if (!used[v]) continue;
    const int r = Find(parent, static_cast<int>(v));
    if (part_of[static_cast<size_t>(r)] < 0) {
      part_of[static_cast<size_t>(r)] = static_cast<int>(parts.size());
      parts.emplace_back();
    }
    parts[static_cast<size_t>(part_of[static_cast<size_t>(r)])].push_back(v);
  }
  std::stable_sort(parts.begin(), parts.end(),
                   [](const auto& a, const auto& b) { return a.size() > b.size(); });
  std::vector<Sphere> out;
  for (const std::vector<size_t>& part : parts) {
    if (part.size() < 10) continue;
    // |p|² = 2 c·p + (r² − |c|²): linear in (c, r² − |c|²).
    Eigen::MatrixXd a(static_cast<Eigen::Index>(part.size()), 4);
    Eigen::VectorXd b(static_cast<Eigen::Index>(part.size()));
    for (size_t k = 0; k < part.size(); ++k) {
      const Eigen::Vector3d& p = eyeballs.vertices[part[k]];
      a.row(static_cast<Eigen::Index>(k)) << 2 * p.x(), 2 * p.y(), 2 * p.z(), 1;
      b(static_cast<Eigen::Index>(k)) = p.squaredNorm();
    }
    const Eigen::Vector4d x = a.colPivHouseholderQr().solve(b);
    Sphere s;
    s.center = x.head<3>();
    const double r2 = x(3) + s.center.squaredNorm();
    if (!(r2 > 0)) continue;
    s.radius = std::sqrt(r2);
    out.push_back(s);
  }
  return out;
}

Sphere ShellThroughMargin(const std::vector<Eigen::Vector3d>& margin,
                          const Eigen::Vector3d& forward, double prior_radius, double prior_sigma,
                          double loss_scale) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : margin) centroid += p;
  centroid /= static_cast<double>(margin.size());
  const Eigen::Vector3d start = centroid - 0.8 * prior_radius * forward;
  double c[3] = {start.x(), start.y(), start.z()};
  double r = prior_radius;
  ceres::Problem problem;
  for (const Eigen::Vector3d& p : margin) {
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<OnSphere, 1, 3, 1>(new OnSphere{p, loss_scale}),
        new ceres::CauchyLoss(1.0), c, &r);
  }
  problem.AddResidualBlock(new ceres::AutoDiffCostFunction<RadiusPrior, 1, 1>(
                               new RadiusPrior{prior_radius, prior_sigma}),
                           nullptr, &r);
  ceres::Solver::Options o;
  o.max_num_iterations = 200;
  o.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(o, &problem, &summary);
  Sphere s;
  s.center = Eigen::Map<Eigen::Vector3d>(c);
  s.radius = r;
  // The centre must lie behind the opening; if the fit flipped it, mirror it.
  if ((centroid - s.center).dot(forward) < 0) s.center = centroid + (centroid - s.center);
  return s;
}

}  // namespace lidcal::place::detail
