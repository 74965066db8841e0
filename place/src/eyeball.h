// Private to lidcal::place: eyeball spheres (place.h, step 4).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "lidcal/place/mesh_topology.h"

namespace lidcal::place::detail {

struct Sphere {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0;
};

// A least-squares sphere for each connected part of the eyeball mesh (faces
// sharing vertices), at least 10 vertices each, largest parts first.
std::vector<Sphere> EyeballSpheres(const MeshTopology& eyeballs);

// The eyeball behind an opening: a sphere of radius ≈ prior_radius (± sigma)
// fitted to the margin's vertices with a Cauchy loss (scale `loss_scale`), as
// seen from `forward`. Returns the shell through the margin (the lid's skin
// there): its radius includes the lid's thickness.
Sphere ShellThroughMargin(const std::vector<Eigen::Vector3d>& margin,
                          const Eigen::Vector3d& forward, double prior_radius, double prior_sigma,
                          double loss_scale);

}  // namespace lidcal::place::detail
