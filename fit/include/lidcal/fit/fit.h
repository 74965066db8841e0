// The muscle-parameter fit (MODEL.md §4–5): for every lid muscle and measured
// gaze angle, the k that makes the muscle move its feature point by the
// measured tip displacement, k · a · v = d (both image-plane components where
// measured, weighted by their uncertainty, several photos per angle), solved by
// Ceres with a robust loss; k_sigma from Ceres' covariance. The 0° row is k = 0.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "lidcal/core/json_io.h"
#include "lidcal/fit/rig.h"

namespace lidcal::fit {

struct FitOptions {
  // One k per lid ("upper", "lower") and angle, shared by both eyes (muscles
  // named "<side>_<lid>").
  bool tie_left_right = false;
  // 0: k independently at each measured angle. 2 or 3: a smooth
  // k(θ) = c1 θ + c2 θ² (+ c3 θ³) through k(0) = 0, allowed when more than three
  // non-zero angles are measured; the table then holds k(θ) at those angles.
  int smooth_degree = 0;
  // Displacement uncertainty (1σ, mm) for observations that give none.
  double default_sigma_mm = 0.05;
  // Huber loss scale, in units of σ.
  double huber_scale_sigma = 3.0;
  // Fit the horizontal component too where it is measured.
  bool use_x = true;

  bool IsValid(std::string* why) const;
  OrderedJson ToJson() const;
};

// One measured tip displacement of one muscle's lid at one angle (one photo or
// one combined entry).
struct Observation {
  std::string muscle;  // "right_upper"
  double gaze_deg = 0;
  Eigen::Vector2d d_mm = Eigen::Vector2d::Zero();  // [dx, dy], up positive
  Eigen::Vector2d sigma_mm = Eigen::Vector2d::Constant(0.05);
  bool has_x = true;
  std::string source;  // e.g. "displacements[2]"
};

// Reads measurements.json's "displacements" (lidcal.measurements/1). Entries of
// role "validation" are left out (their "role", or that of the images with the
// same gaze_deg). Per lid a value may be [dx, dy], [null, dy] or null (not
// measured); "<muscle>_sigma_mm": [sx, sy] gives its uncertainty.
// With `measured_gaze`, each observation's angle is the gaze check's estimate
// instead of the label: the mean gaze_estimated_deg of that muscle's eye
// ("<side>_...") over the images of the entry's gaze_deg and role; an
// InputError names the image field when one is missing.
std::vector<Observation> ReadObservations(const JsonView& measurements, bool validation = false,
                                          bool measured_gaze = false);

struct ObservationResidual {
  std::string muscle;
  double gaze_deg = 0;
  Eigen::Vector2d residual_mm =
      Eigen::Vector2d::Zero();  // predicted − measured (x is 0 when not measured)
  std::string source;
};

struct FitResult {
  bool ok = false;
  std::string reason;
  Rig rig;
  std::vector<ObservationResidual> residuals;
  double residual_rms_mm = 0;  // both components of every observation together
  // Apart: dy over every observation, dx over those that measure it (a flat
  // lid's tip has an ill-defined x; its σ_x weights it in the fit).
  double residual_dy_rms_mm = 0, residual_dx_rms_mm = 0;
  int observations_with_dx = 0;
  int observations = 0;
  std::string solver;  // Ceres' brief report
  std::vector<std::string> warnings;
};

FitResult FitRig(const RigDefinition& definition, const std::vector<Observation>& observations,
                 const FitOptions& options = {});

// rig.json (DESIGN.md "Rig calibration"), without provenance.
OrderedJson RigToJson(const FitResult& result, const FitOptions& options);

}  // namespace lidcal::fit
