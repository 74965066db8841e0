// Face meshes with eye openings, for `lidcal place` and its tests and bench:
// the eye region of a face (the sample rig's surface, lids over two eyeballs)
// with each eye's fissure cut out as a hole bounded by the lid margins, meshed
// in rings that follow the margins, at any density, in quads or triangles, in
// mm, cm or m, with the head turned in the file, the openings open or closed
// by a cap in a group of their own, and a separate eyeballs mesh. The truth is
// exact: the canthi, the margin vertices and their tips, the eyeballs.
//
// Head frame (DESIGN.md "Rig definition"): x toward the image right (the
// subject's left), y up, z toward the camera, mm; the right eye's centre at
// (-31.5, 0, 0), eyeball radius 12 mm, the lid skin 1 mm over the globe.
// The file's frame is the head frame turned by yaw (about y), then pitch
// (about x), then roll (about z), and scaled to `units`.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "lidcal/core/json_io.h"

namespace lidcal::render {

struct FaceMeshSpec {
  int vertices = 20000;            // about this many vertices (5,000 to 100,000)
  std::string eye_shape = "base";  // base, narrow, round, hooded
  bool triangles = false;          // quads (false) or triangles
  std::string units = "mm";        // mm, cm or m
  double yaw_deg = 0, pitch_deg = 0, roll_deg = 0;
  // The openings closed by a cap (a fan from the fissure's centre) in a group
  // of its own ("g right_eye" / "g left_eye"; the skin is "g face").
  bool closed = false;
  bool IsValid(std::string* why) const;
};

struct FaceMeshEyeTruth {
  std::array<double, 3> medial_canthus{}, lateral_canthus{};  // file frame and units
  int upper_tip_vertex = 0, lower_tip_vertex = 0;             // 0-based vertex indices
  std::vector<int> upper_margin, lower_margin;  // medial to lateral, canthi included in both
  std::array<double, 3> eyeball_center{};
  double eyeball_radius = 0;  // file units
  double fissure_width_mm = 0;
};

struct FaceMesh {
  std::string face_obj;      // the face, with the two openings
  std::string eyeballs_obj;  // two UV spheres, "o eyeball_right" and "o eyeball_left"
  FaceMeshEyeTruth right, left;
  // The head's axes in the file's frame: rows x, up, forward.
  std::array<std::array<double, 3>, 3> head_axes{};
  int vertex_count = 0;
  OrderedJson truth;  // the above as JSON (lidcal.face_mesh_truth/1), with the spec
};

// Deterministic. Throws std::invalid_argument for an invalid spec.
FaceMesh MakeFaceMesh(const FaceMeshSpec& spec);

}  // namespace lidcal::render
