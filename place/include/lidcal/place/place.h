// lidcal::place: the lid muscles placed on a new actor's face mesh (a rig
// definition, DESIGN.md "Rig definition", with no hand-written coordinates).
//
// Method:
//  1. Eye openings. The mesh's boundary loops (edges used by one face), and the
//     boundaries of each OBJ group or object (a fissure closed by a cap in a
//     group of its own), are the candidates. The openings are the pair of loops
//     that look like two eyes: each elongated (longest extent 1.3-6 times the
//     next), much smaller than the mesh, the two of similar size (within 1.5×),
//     apart by 1.4-4 of their width, their long axes along the line between
//     them.
//  2. The head's frame. Forward (toward the camera) is the mean normal of the
//     faces around the openings (their winding), or, with eyeballs, from each
//     eyeball's centre to its opening; x runs from the right eye's opening to
//     the left's, square to forward; up = forward × x. Which opening is the
//     right eye follows from the file's +y being the head's up within 90°.
//     Within 5° of the file's axes, the file's axes are taken (DESIGN.md's mesh
//     frame); otherwise the head's are written to the rig definition
//     ("head_axes"), and fit maps the photos' [dx, dy] onto them.
//  3. Canthi and margins. On each opening, the medial canthus (nose side) and
//     the lateral canthus are its two extreme vertices along the head's x; they
//     split the loop into the upper margin chain (the higher one) and the lower.
//  4. Eyeballs. From an eyeball mesh: a least-squares sphere per connected
//     component, object or group, each given to the opening nearest to it.
//     Otherwise a sphere fitted to the middle 70 % of the opening's margin (the
//     canthi may leave the globe), robustly, its radius held near the human
//     eyeball's (radius 12 ± 1.5 mm) plus the lid's thickness at the margin.
//  5. Muscles, by fixed rules (MuscleRules) scaled by the fissure's width W
//     (canthus to canthus) against a 30 mm reference, s = W / 30 (README
//     "place"). The tarsal plate is 10·s mm tall on the upper lid and 4.5·s on
//     the lower. Both ellipsoids are centred 0.45 plate above (below) the
//     lid's tip, on the shell through the tip around the eyeball's centre; the
//     inner one covers the plate's height (half a plate up and down, the tip just
//     inside) and a narrow middle across (0.05 W), so that the falloff runs
//     evenly along the margin to the canthi; the outer one (the falloff zone)
//     reaches across to 1.15 times the farther canthus (the canthi, held by
//     their tendons, barely move), up toward the brow (1.2 plates) or down
//     toward the cheek (2 plates) but never past the line between the canthi,
//     so that a lid's muscle does not move the other lid, and both reach in
//     depth twice the margin's deepest vertex (at least W / 2), so that the
//     margin's curve back around the globe does not cut the falloff short. The
//     axes are the eye's horizontal, the globe's surface tangent upward and its
//     normal at the centre. V0 is the centre; the pull runs along the globe's
//     surface there, up (down), and V1 lies 1.5 W that way, behind and above
//     (below) the margin: the levator's and the retractors' origins are deep in
//     the orbit. The feature point is the margin vertex at the lid's tip (the
//     highest, lowest, vertex along the head's up in the middle 60 % of the
//     fissure). Waters' linear model instead: V0 the centre, V1 the
//     attachment, a 40° cone, Rs the distance from V1 to the centre and Rf that
//     to the tip plus W / 4.
//     The rules were checked, not fitted, on the renderer's face meshes: the
//     bench place_meshes prints the bars per mesh.
// Sizes are in the mesh's units; the rules are in mm, converted by `units`.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "lidcal/core/json_io.h"
#include "lidcal/place/mesh_topology.h"

namespace lidcal::place {

// The placement rules of step 5, as fractions of the fissure's width W or of the
// tarsal plate's height (both in the mesh's units).
struct MuscleRules {
  double upper_plate_mm = 10.0, lower_plate_mm = 4.5;  // at a 30 mm fissure
  double center_above_tip_plates = 0.45;  // the ellipsoids' centre above (below) the tip
  // Inner ellipsoid: the part of the lid that moves as one, its half-width in
  // W and its half-height in plates beyond the centre's offset (so that the
  // tip is inside).
  double inner_across_w = 0.05, inner_up_plates = 0.05;
  // Outer ellipsoid: across, to the farther canthus times this (the canthi,
  // held by their tendons, barely move); up, `*_reach_plates` but at most the
  // way to the line between the canthi (a lid's muscle never reaches the
  // other lid).
  double past_canthus = 1.15;
  double upper_reach_plates = 1.2, lower_reach_plates = 2.0;
  double short_of_canthal_line = 1.0;
  // Depth: both ellipsoids reach this many times the deepest margin vertex's
  // depth from the centre (along the globe's normal) and at least 0.5 W, so that
  // the margin's curve back around the globe does not cut the falloff short.
  double depth_margin = 2.0;
  double pull_length_w = 1.5;  // V1 from the centre along the pull (the levator's origin is deep)
};

struct PlaceOptions {
  MuscleRules rules;
  std::string units = "mm";          // the mesh's units: mm, cm or m
  std::string model = "eye_muscle";  // or "waters_linear"
  // The eyeball's radius prior when no eyeball mesh is given, and the lid's
  // thickness at the margin over the globe, mm.
  double eyeball_radius_mm = 12.0, eyeball_radius_sigma_mm = 1.5;
  double lid_thickness_mm = 1.0;
  bool IsValid(std::string* why) const;
  double MmPerUnit() const;
};

struct PlacedEye {
  std::string opening;  // where it was found: "boundary loop" or "group <name>"
  std::vector<int> upper_margin, lower_margin;  // vertex indices, medial → lateral, canthi in both
  int medial_canthus = -1, lateral_canthus = -1;
  int upper_tip = -1, lower_tip = -1;
  Eigen::Vector3d eyeball_center = Eigen::Vector3d::Zero();  // mesh units
  double eyeball_radius = 0;                                 // mesh units
  std::string eyeball;       // "eyeball mesh" or "fitted to the margin"
  double fissure_width = 0;  // mesh units
};

struct PlaceResult {
  bool ok = false;
  std::string reason;  // why not (when !ok): no pair of eye openings, ...
  PlacedEye right, left;
  Eigen::Vector3d head_x = Eigen::Vector3d::UnitX(), head_up = Eigen::Vector3d::UnitY(),
                  head_forward = Eigen::Vector3d::UnitZ();  // in the file's frame
  OrderedJson rig_definition;                               // lidcal.rig_definition/1
  std::vector<std::string> warnings;
};

// `mesh_name` is written as the rig definition's "mesh". `eyeballs`, when
// given, is the eyeball mesh (both eyes). Throws std::invalid_argument for
// invalid options; a mesh with no eye openings to find is an outcome (`ok`
// false, `reason`).
PlaceResult PlaceMuscles(const MeshTopology& mesh, const MeshTopology* eyeballs,
                         const std::string& mesh_name, const PlaceOptions& options = {});

}  // namespace lidcal::place
