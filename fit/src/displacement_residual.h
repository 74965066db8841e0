// The fit's Ceres cost functor (private to lidcal::fit; tests include it to
// check its derivatives).
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>

namespace lidcal::fit {

// One tip displacement: r = sqrt_information · (k · f − d), f = (a · v) at the
// feature point (MODEL.md 3.5, 3.8 with signed k), one row per image-plane
// component. kPolynomial false: the parameter is k at this angle; true: the
// parameters are (c1, c2, c3) of k(θ) = c1 θ + c2 θ² + c3 θ³, so k(0) = 0.
template <bool kPolynomial>
struct DisplacementResidual {
  static constexpr int kParams = kPolynomial ? 3 : 1;

  DisplacementResidual(const Eigen::Vector2d& field_xy, const Eigen::Vector2d& d_mm,
                       const Eigen::Vector2d& sqrt_information, double gaze_deg)
      : field_xy_(field_xy),
        d_mm_(d_mm),
        sqrt_information_(sqrt_information),
        gaze_deg_(gaze_deg) {}

  template <typename T>
  bool operator()(const T* const params, T* residual) const {
    T k = params[0];
    if constexpr (kPolynomial) {
      const T g(gaze_deg_);
      k = params[0] * g + params[1] * g * g + params[2] * g * g * g;
    }
    for (int c = 0; c < 2; ++c) {
      residual[c] = T(sqrt_information_[c]) * (k * T(field_xy_[c]) - T(d_mm_[c]));
    }
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector2d& field_xy, const Eigen::Vector2d& d_mm,
                                     const Eigen::Vector2d& sqrt_information, double gaze_deg) {
    return new ceres::AutoDiffCostFunction<DisplacementResidual, 2, kParams>(
        new DisplacementResidual(field_xy, d_mm, sqrt_information, gaze_deg));
  }

  Eigen::Vector2d field_xy_, d_mm_, sqrt_information_;
  double gaze_deg_;
};

}  // namespace lidcal::fit
