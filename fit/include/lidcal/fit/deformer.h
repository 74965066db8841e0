// The reference deformer (MODEL.md §7) and Wavefront OBJ text I/O.
//
// With the muscle geometry fixed, a and v depend only on the vertex, so each
// muscle is a fixed per-vertex displacement field scaled by k(θ). The Deformer
// computes the fields once (keeping only the vertices a muscle moves) and then
// deforms at any gaze angle as rest + Σ_m k_m(θ) · field_m, k by the rig's
// linear interpolation, clamped outside its table.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "lidcal/fit/rig.h"

namespace lidcal::fit {

// An OBJ file kept line by line so that writing it back changes only the
// vertex positions: normals, UVs, faces, groups, materials and comments stay.
struct ObjMesh {
  std::vector<std::string> lines;
  std::vector<size_t> vertex_lines;  // index into `lines` of each "v" line
  std::vector<float> positions;      // x, y, z per vertex
  size_t vertex_count() const { return positions.size() / 3; }
};

// Throws InputError(name, "line N", ...) for a malformed "v" line, and when
// the file holds no vertex.
ObjMesh ParseObj(std::string_view text, const std::string& name);
// The mesh's faces as triangles, 3 vertex indices (0-based) each: polygons
// fan-triangulated; 1-based or negative indices and the "v/vt/vn" forms read.
// Throws InputError(name, "line N", ...) for a malformed face or an index out
// of range.
std::vector<std::uint32_t> ObjTriangles(const ObjMesh& mesh, const std::string& name);
// The mesh with `positions` (3 per vertex) in place of its own; numbers are
// printed with 7 significant digits (float precision), deterministically.
std::string WriteObj(const ObjMesh& mesh, const std::vector<float>& positions);

struct DeformerOptions {
  // Beyond the thesis (MODEL.md §4): the lid slides over the eyeball. Lid
  // vertices that a muscle moves and that lie on the shell of radius
  // eyeball radius + lid_thickness_mm (within shell_tolerance_mm) at rest are
  // put back onto that shell after the muscles move them. Needs the rig's
  // "eyeball" block.
  bool project_to_eyeball = false;
  double lid_thickness_mm = 1.0;
  double shell_tolerance_mm = 0.75;
  bool IsValid(std::string* why) const;
};

class Deformer {
 public:
  Deformer(const Rig& rig, const std::vector<float>& rest_xyz, const DeformerOptions& options = {});

  // Writes the deformed positions (3 floats per vertex) into `out_xyz`, which
  // must hold 3 · vertex_count() floats. Returns true when `gaze_deg` lay
  // outside some muscle's table (k clamped).
  bool Deform(double gaze_deg, float* out_xyz) const;

  size_t vertex_count() const { return rest_.size() / 3; }
  // Vertices each muscle moves (non-zero field), in rig order.
  std::vector<size_t> MovedVertexCounts() const;
  // Muscle `m`'s displacement field at k = 1 for every vertex (3 floats per
  // vertex, zero where it does not move the vertex): the morph target that,
  // weighted by k_m(θ) and summed, gives Deform without project_to_eyeball.
  std::vector<float> UnitField(size_t m) const;
  // Vertices kept on an eyeball shell (0 unless project_to_eyeball).
  size_t ShellVertexCount() const { return shell_.size(); }

 private:
  // The vertices a muscle moves, as runs of consecutive indices (meshes number
  // nearby vertices together), so that each run is one contiguous, vectorisable
  // multiply-add over 3 · count floats.
  struct Run {
    std::uint32_t first = 0;   // first vertex
    std::uint32_t count = 0;   // vertices in the run
    std::uint32_t offset = 0;  // into `d`, in floats
  };
  struct Field {
    std::vector<Run> runs;
    std::vector<float> d;  // 3 per moved vertex: displacement at k = 1
    size_t vertices = 0;
  };
  Rig rig_;
  DeformerOptions options_;
  std::vector<float> rest_;
  std::vector<Field> fields_;
  // Vertices kept on an eyeball shell: index, eyeball centre, shell radius.
  struct ShellVertex {
    std::uint32_t index;
    float cx, cy, cz, radius;
  };
  std::vector<ShellVertex> shell_;
};

// Direct evaluation of MODEL.md 3.5–3.7 for every vertex at every call (the
// comparison the Deformer is measured against).
void DeformDirect(const Rig& rig, const std::vector<float>& rest_xyz, double gaze_deg,
                  float* out_xyz);

}  // namespace lidcal::fit
