// The sample-session renderer: a complete head-fixed photo session rendered from
// a known ground truth (board photo, gaze photos, session.json, truth.json).
//
// Geometry. A pinhole camera looks at the eyelid plane (DESIGN.md: the board is
// held at the eyelid). Every scene point is a point of that plane, so each photo
// is a plane-to-image homography of an analytic 2-D scene: the truth (board
// corners, lid margins, tips, pupil) is exact, not measured back. Frames:
//   plane mm   X right, Y down, origin where the optical axis meets the plane;
//   face mm    x right (the subject's left), y up, origin between the eyes;
//              face = (X, -Y) minus the head shift of that photo;
//   board mm   x along the board's columns, y along its rows, origin at the first
//              inner corner (checkerboard) or the top-left corner of the first
//              tag's black border (AprilTag grid).
// Pixel convention (DESIGN.md): origin at the centre of the top-left pixel, x
// right, y down. Pixel (i, j) covers [i-0.5, i+0.5] × [j-0.5, j+0.5].
//
// Anti-aliasing. Each pixel is first sampled with a 13-point Fibonacci lattice;
// a pixel that a region boundary crosses is integrated again with a lattice of
// `supersamples` points (both axis projections uniform, so an axis-aligned edge
// is placed to 1/(2N) px: 0.006 px for the default 89). Regions (skin, lash, sclera, iris, pupil,
// board squares) are classified at every sample; a region's colour, which is smooth at pixel scale,
// is evaluated at the centroid of that region's samples. Blur, vignetting, noise and JPEG follow.
// Gaussian blur moves a curved edge by about σ²/(2R) (R the curvature radius in px): under 0.005 px
// for the lids here.
//
// Lid motion. Tip displacements follow the thesis's Table 4.2 (MODEL.md §6)
// scaled per subject (seeded), through a quadratic in the gaze angle that passes
// through 0 at 0° and the table's values at ±15°; the iris moves with the gaze.
//
// Determinism. Everything derives from `seed` through lidcal's own PCG32 and
// Box–Muller; identical options give byte-identical files.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "lidcal/core/json_io.h"
#include "lidcal/core/session.h"

namespace lidcal::render {

struct CameraOptions {
  double px_per_mm = 14.0;      // scale at the image centre
  double distance_mm = 350.0;   // camera centre to the eyelid plane
  double tilt_x_deg = 2.5;      // plane rotation about the image x axis (perspective)
  double tilt_y_deg = -1.5;     // plane rotation about the image y axis
  double roll_deg = 0.0;        // rotation about the optical axis
  double field_width_mm = 112;  // face area the image covers (sets the image size)
  double field_height_mm = 54;
};

struct PhotoEffects {
  double blur_sigma_px = 0.7;  // Gaussian optical blur
  double read_noise = 1.2;     // noise σ in 8-bit units at black
  double shot_noise = 0.012;   // variance grows by this × signal (8-bit units)
  double vignetting = 0.12;    // relative darkening at the image corners
  int jpeg_quality = 92;       // 1..100; 0 writes PNG instead
  bool greyscale = false;  // one channel (luminance), as clinical and near-infrared cameras write
};

struct FaceOptions {
  // Skin tone: "light", "medium", "tan", "dark", or "" to draw one from the seed.
  std::string skin_tone;
  double lash_density_per_mm = 3.2;  // upper lashes per mm of lid
  double lash_length_mm = 7.0;       // upper lash length
  double lash_hang_fraction = 0.0;   // share of upper lashes hanging over the globe
  double lid_shadow = 0.25;          // darkening of the globe just below the upper lid
  // Darkness of the lash roots' band along the upper margin, 0..1: 0 pale
  // lashes and no band, the lid skin meeting the globe (beside the iris the
  // sclera, over it the iris's top in the lid's shadow). Eyeliner draws its
  // band at least as dark as its own amount.
  double lash_line = 1.0;
  bool brows = true;
  // Appearance variations (the eyes people have). The defaults draw the base
  // look. The truth stays the analytic geometry: eye_shape, side_gaze_deg and
  // epicanthic_fold change that geometry (and the truth with it); the others
  // change only the pixels.
  //   eye_shape: "" base; "wide" (sclera shows above and below the iris),
  //     "narrow" (the lids cover more of the iris), "hooded" (a skin fold low
  //     over the lash line, shorter visible lashes), "ptotic" (a drooping
  //     upper lid over the pupil's top at 0°, the crease high).
  //   iris_colour: "" one of four from the seed; "dark", "brown", "hazel",
  //     "green", "blue" or "grey" (light irises have little contrast against
  //     the sclera).
  //   limbus_softness 0..1: 0 a crisp limbus with its dark ring; 1 no ring and
  //     the iris blending into the sclera over 0.12 iris radii.
  //   eyeliner 0..1: a dark liner along the upper lash line (wider and darker
  //     band), kohl under the lower wet line, and mascara (thicker lashes).
  //   skin_creases 0..1: fine wrinkles below the eye and coarser pores.
  //   glasses_glare 0..1: a spectacle lens's reflection, a bright soft band
  //     across each eye (placed from the seed).
  //   illumination: "" visible light; "nir" near-infrared (every iris light
  //     grey, pale even skin; pair it with effects.greyscale).
  //   side_gaze_deg: horizontal gaze of every photo, positive toward the image
  //     right (the iris moves by the globe's rotation radius × sin).
  //   epicanthic_fold 0..1: a fold of upper-lid skin over the medial canthus
  //     (at 1 it closes the fissure's medial 12 % and meets the upper margin
  //     at 35 % of the way to the lateral canthus, with no lash line under
  //     it); the truth's upper margin and medial canthus follow its edge.
  //   upper_lid_arch 0..1: how far the upper margin peaks over the iris. At
  //     1 and 0° gaze its middle lies 0.21-0.28 iris radii above the
  //     quadratic through its canthi and limbus crossings (0-0.03 at 0, the
  //     base shape), as the most peaked clinical lids (graders' points:
  //     maximum 0.25, 99th percentile 0.18), and 0.25-0.40 of the half-chord
  //     above the chord between its crossings (0.1 at 0; graders: median
  //     0.28, 95th percentile 0.40). The truth follows it.
  //   ring_light 0..1: a ring light's reflection on the cornea, as in clinical
  //     and macro photos lit by a ring flash: 8 bright spots, 0.12-0.3 mm in
  //     radius (growing with the amount), evenly round a ring about the iris
  //     centre of 0.45-0.75 iris radii (its radius and turn from the seed).
  //     The upper lid hides the spots it covers, so that a row of them often
  //     lies just under the margin over the iris (the renderer's one small
  //     catchlight stays too).
  //   varied: draw eye shape, iris colour, limbus softness, eyeliner, creases,
  //     glare, fold, arch and ring light from the seed, per subject (the
  //     fields above are then ignored).
  std::string eye_shape;
  std::string iris_colour;
  double limbus_softness = 0;
  double eyeliner = 0;
  double skin_creases = 0;
  double glasses_glare = 0;
  std::string illumination;
  double side_gaze_deg = 0;
  double epicanthic_fold = 0;
  double upper_lid_arch = 0;
  double ring_light = 0;
  bool varied = false;
};

struct SessionSpec {
  std::uint64_t seed = 1;
  std::string subject;  // "" → "synthetic_<seed>"
  BoardSpec board;
  double board_rotation_deg = 4.0;  // largest in-plane board rotation (drawn from the seed)
  CameraOptions camera;
  PhotoEffects effects;
  FaceOptions face;
  std::vector<double> fit_gaze_deg = {0, 15, -15};
  std::vector<double> validation_gaze_deg = {7.5, -7.5};
  double head_motion_mm = 0.0;  // largest head shift between shots
  bool write_rois = true;       // put eye ROIs into session.json
  std::string rig_definition;   // session.json's rig_definition ("" = none), as written
  std::string mesh;         // or session.json's mesh (lidcal run places the muscles), as written
  std::string eyeballs;     // session.json's eyeballs beside mesh ("" = none), as written
  bool board_only = false;  // render only the board photo (no gaze photos, no manifest images)
  int supersamples = 89;    // samples in a pixel an edge crosses: 13, 21, 34, 55 or 89

  // Default board: checkerboard 9 × 6 inner corners, 4 mm squares.
  SessionSpec();
  bool IsValid(std::string* why) const;
};

struct RenderedFile {
  std::string name;   // file name inside the session folder
  std::string bytes;  // encoded image or JSON text
};

struct RenderedSession {
  OrderedJson manifest;  // session.json
  OrderedJson truth;     // truth.json
  std::vector<RenderedFile> images;
};

// Renders the whole session. Throws std::invalid_argument for an invalid spec.
RenderedSession RenderSession(const SessionSpec& spec);

// Writes images, session.json and truth.json into `dir` (which must exist),
// each atomically. Throws OutputError.
void WriteSession(const RenderedSession& session, const std::string& dir);

// The renderer's SessionSpec from JSON ("lidcal.render_spec/1"), for the
// command-line tool; every member is optional.
SessionSpec SessionSpecFromJson(const JsonView& root);

}  // namespace lidcal::render
