// Private to lidcal::cli: the picture of a placement (lidcal place --overlay).
#pragma once

#include <opencv2/core.hpp>

#include "lidcal/core/json_io.h"
#include "lidcal/place/mesh_topology.h"
#include "lidcal/place/place.h"

namespace lidcal::cli {

// One eye's region seen from the front (along the head's forward), the mesh
// flat-shaded: the upper margin green, the lower yellow, the canthi magenta
// squares, each muscle's inner ellipsoid (solid) and outer one (thin) as their
// sections through the centre, its pull (an arrow from V0 toward V1) and its
// feature point (a red ring). BGR, about 900 px wide.
cv::Mat DrawPlacement(const place::MeshTopology& mesh, const place::PlaceResult& placed,
                      bool right);

}  // namespace lidcal::cli
