// Private to lidcal::place: the eye openings of a face mesh, the head's frame
// and each opening's canthi and margin chains (place.h, steps 1-3).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "lidcal/place/mesh_topology.h"

namespace lidcal::place::detail {

// A closed loop of boundary edges, vertex indices in order.
struct Loop {
  std::vector<int> vertices;
  std::string source;  // "boundary loop" or "group <name>"
};

// The mesh's boundary loops and those of each group with faces (when there are
// two groups or more), duplicates (the same vertex set) once.
std::vector<Loop> CandidateLoops(const MeshTopology& mesh);

struct Openings {
  bool ok = false;
  std::string reason;
  Loop right, left;
  Eigen::Vector3d x, up, forward;  // the head's frame in the file's
};

// Chooses the pair of loops that are the eyes and the head's frame (place.h 1-2).
// `eyeball_centers`, when not empty, gives forward's sign.
Openings FindOpenings(const MeshTopology& mesh, const std::vector<Loop>& loops,
                      const std::vector<Eigen::Vector3d>& eyeball_centers);

struct Margins {
  std::vector<int> upper, lower;  // medial → lateral, canthi at both ends
  int medial = -1, lateral = -1;
};

// Splits an opening at its canthi (place.h 3). `medial_dir` is the head's x
// pointing toward the nose for this eye.
Margins SplitAtCanthi(const MeshTopology& mesh, const Loop& loop, const Eigen::Vector3d& medial_dir,
                      const Eigen::Vector3d& up);

}  // namespace lidcal::place::detail
