// lidcal::place: a Wavefront OBJ's vertices, polygons and groups, for finding
// the eye openings of a face mesh.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace lidcal::place {

struct MeshTopology {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::vector<int>> faces;  // 0-based vertex indices, as written
  std::vector<int> face_group;          // per face: index into `groups`
  std::vector<std::string> groups;      // the "g"/"o" names in order of appearance ("" before any)
};

// Reads "v", "f" (v, v/vt, v/vt/vn, v//vn; negative indices count back from
// the last vertex), "g" and "o" lines; everything else is ignored. Throws
// InputError(name, "line N", ...) for a malformed "v" or "f" line (a face with
// fewer than 3 vertices, an index out of range), and when the file holds no
// face.
MeshTopology ParseObjTopology(std::string_view text, const std::string& name);

}  // namespace lidcal::place
