// The two lid muscle models of MODEL.md, written once and templated on the
// scalar type so that the Ceres fit (with Jets), the deformer and the reports
// evaluate the same code.
//
// Frames and units: mesh frame (DESIGN.md "Rig definition"), mm. A muscle moves
// a point P by d = k · field(P); field(P) is the displacement at k = 1.
//
// Waters' linear muscle (MODEL.md §3, eqs. 3.1–3.3):
//   d = k · a · r · (V1 − P) / |V1 − P|
//   a = cos(π/2 · a2 / a1), a2 = angle between V1→V0 and V1→P
//   r = cos(π/2 · (1 − D/Rs))            for D = |P − V1| ≤ Rs
//       cos(π/2 · (D − Rs) / (Rf − Rs))  for Rs < D ≤ Rf
//   d = 0 when a2 > a1 or D > Rf.
// The eye muscle model (MODEL.md §4, eqs. 3.5–3.7, continuous form):
//   d = k · a · v
//   a = 1 inside the inner ellipsoid, cos(π/2 · t) in the shell, 0 outside
//   v = u inside, (1 − t) · u + t · w in the shell
//   u = (V1 − V0)/|V1 − V0|, w = (V1 − P)/|V1 − P|
//   t = (1 − 1/ρ_in) / (1/ρ_out − 1/ρ_in), ρ the normalised ellipsoidal radius.
// Both fields are continuous across their zone boundaries and zero outside.
#pragma once

#include <cmath>
#include <string>

#include <Eigen/Core>

namespace lidcal::fit {

enum class MuscleModel { kWatersLinear, kEyeMuscle };
const char* MuscleModelName(MuscleModel model);

struct MuscleGeometry {
  MuscleModel model = MuscleModel::kEyeMuscle;
  Eigen::Vector3d v0 = Eigen::Vector3d::Zero();  // skin end (fixed point)
  Eigen::Vector3d v1 = Eigen::Vector3d::Zero();  // bone end (attachment)
  // Eye muscle: ellipsoids centred at `center`; rows of `axes` are their unit
  // axes in the mesh frame; radii along those axes, inner < outer.
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  Eigen::Vector3d inner_radii = Eigen::Vector3d::Ones();
  Eigen::Vector3d outer_radii = Eigen::Vector3d::Constant(2);
  // Waters: cone half-angle a1 and the radii Rs < Rf.
  double half_angle_deg = 40;
  double rs_mm = 6;
  double rf_mm = 12;
};

namespace internal {
template <typename T>
T Norm3(const T* v) {
  using std::sqrt;
  return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}
}  // namespace internal

// Displacement at k = 1 of the point p (mesh mm), written into out[3].
// Returns false (and zeros) where the point is outside the zone of influence.
// The scalar type T may be double or a ceres::Jet.
template <typename T>
bool MuscleField(const MuscleGeometry& m, const T* p, T* out) {
  using std::acos;
  using std::cos;
  using std::sqrt;
  constexpr double kHalfPi = 1.5707963267948966;
  out[0] = out[1] = out[2] = T(0);
  T to_v1[3] = {T(m.v1[0]) - p[0], T(m.v1[1]) - p[1], T(m.v1[2]) - p[2]};
  const T dist = internal::Norm3(to_v1);
  if (m.model == MuscleModel::kWatersLinear) {
    if (!(dist > T(1e-12)) || dist > T(m.rf_mm)) return false;
    const Eigen::Vector3d axis = (m.v0 - m.v1).normalized();
    // cos a2 between V1→V0 and V1→P.
    T cos_a2 = -(to_v1[0] * axis[0] + to_v1[1] * axis[1] + to_v1[2] * axis[2]) / dist;
    if (cos_a2 > T(1)) cos_a2 = T(1);
    if (cos_a2 < T(-1)) cos_a2 = T(-1);
    const T a2 = acos(cos_a2);
    const double a1 = m.half_angle_deg * 3.14159265358979323846 / 180.0;
    if (a2 > T(a1)) return false;
    const T a = cos(T(kHalfPi) * a2 / T(a1));
    const T r = dist <= T(m.rs_mm) ? cos(T(kHalfPi) * (T(1) - dist / T(m.rs_mm)))
                                   : cos(T(kHalfPi) * (dist - T(m.rs_mm)) / T(m.rf_mm - m.rs_mm));
    for (int i = 0; i < 3; ++i) out[i] = a * r * to_v1[i] / dist;
    return true;
  }
  // Eye muscle.
  T rel[3] = {p[0] - T(m.center[0]), p[1] - T(m.center[1]), p[2] - T(m.center[2])};
  T rho_in2 = T(0), rho_out2 = T(0);
  for (int i = 0; i < 3; ++i) {
    const T c = rel[0] * m.axes(i, 0) + rel[1] * m.axes(i, 1) + rel[2] * m.axes(i, 2);
    rho_in2 += c * c / (m.inner_radii[i] * m.inner_radii[i]);
    rho_out2 += c * c / (m.outer_radii[i] * m.outer_radii[i]);
  }
  if (rho_out2 >= T(1)) return false;
  const Eigen::Vector3d u = (m.v1 - m.v0).normalized();
  if (rho_in2 <= T(1)) {
    for (int i = 0; i < 3; ++i) out[i] = T(u[i]);
    return true;
  }
  const T inv_in = T(1) / sqrt(rho_in2), inv_out = T(1) / sqrt(rho_out2);
  const T t = (T(1) - inv_in) / (inv_out - inv_in);
  const T a = cos(T(kHalfPi) * t);
  const T inv_dist = dist > T(1e-12) ? T(1) / dist : T(0);
  for (int i = 0; i < 3; ++i) out[i] = a * ((T(1) - t) * T(u[i]) + t * to_v1[i] * inv_dist);
  return true;
}

// Convenience for doubles.
inline Eigen::Vector3d MuscleField(const MuscleGeometry& m, const Eigen::Vector3d& p) {
  Eigen::Vector3d out;
  MuscleField<double>(m, p.data(), out.data());
  return out;
}

}  // namespace lidcal::fit
