// Rig definition (rig_def.json: where the lid muscles sit on the face mesh) and
// the fitted rig (rig.json: per muscle a table gaze angle → k), DESIGN.md.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "lidcal/core/json_io.h"
#include "lidcal/fit/muscle.h"

namespace lidcal::fit {

struct MuscleDef {
  std::string name;  // "right_upper", ... : fitted to displacement "<name>_mm"
  MuscleGeometry geometry;
  Eigen::Vector3d feature_point = Eigen::Vector3d::Zero();  // mesh mm
  std::optional<int> feature_vertex;                        // when given as a vertex index
};

struct Eyeball {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius_mm = 12;
};

struct RigDefinition {
  // The mesh's units, "mm", "cm" or "m": every position and radius of the
  // muscles is in them, and so is k (a displacement at a = 1). The eyeballs'
  // radius_mm and the measured displacements stay in mm.
  std::string units = "mm";
  double MmPerUnit() const { return units == "cm" ? 10.0 : units == "m" ? 1000.0 : 1.0; }
  std::string mesh;  // as written (relative to the rig definition's folder)
  std::vector<MuscleDef> muscles;
  std::optional<Eyeball> right_eyeball, left_eyeball;
  // The head's axes in the mesh frame, rows x (toward the subject's left), up,
  // forward (toward the camera): a photo's [dx, dy] is the displacement along
  // the first two. The identity (the default, DESIGN.md's mesh frame) unless
  // the head is turned in the file ("head_axes", written by lidcal place).
  Eigen::Matrix3d head_axes = Eigen::Matrix3d::Identity();
  // A displacement in the mesh frame and units as the photo's [dx, dy] in mm.
  Eigen::Vector2d ImagePlaneMm(const Eigen::Vector3d& d) const {
    return (head_axes * d).head<2>() * MmPerUnit();
  }
};

// Parses and validates a rig definition: known model names, finite numbers,
// positive radii with inner < outer, orthonormal axes, V0 ≠ V1, a half angle in
// (0, 90), 0 < rs < rf, and a feature point inside its muscle's zone (where k
// is defined). `mesh_vertices` resolves feature_vertex (may be null when no
// muscle uses one). Throws InputError naming the file and field.
RigDefinition ParseRigDefinition(const JsonView& root,
                                 const std::vector<Eigen::Vector3d>* mesh_vertices = nullptr);
OrderedJson MuscleDefToJson(const MuscleDef& muscle);

// One row of a muscle's table.
struct TableRow {
  double gaze_deg = 0;
  double k = 0;
  double k_sigma = 0;
};

struct FittedMuscle {
  MuscleDef def;
  std::vector<TableRow> table;  // sorted by gaze_deg, includes 0° with k = 0
};

// How k(θ) is evaluated between and beyond the table's angles.
struct Rig {
  std::vector<FittedMuscle> muscles;
  std::string units = "mm";  // the mesh's (RigDefinition::units)
  double mm_per_unit = 1;
  Eigen::Matrix3d head_axes = Eigen::Matrix3d::Identity();  // RigDefinition::head_axes
  Eigen::Vector2d ImagePlaneMm(const Eigen::Vector3d& d) const {
    return (head_axes * d).head<2>() * mm_per_unit;
  }
  std::optional<Eyeball> right_eyeball, left_eyeball;  // from the rig definition
  // MODEL.md §5: linear interpolation (3.10); outside the table, clamp.
  // k at `gaze_deg`; `clamped` (optional) says whether the angle was outside.
  static double K(const FittedMuscle& muscle, double gaze_deg, bool* clamped = nullptr);
};

// rig.json: reads the muscles and tables back (format lidcal.rig/1).
Rig ParseRig(const JsonView& root);

}  // namespace lidcal::fit
