// The analytic eye-region face: subject geometry, gaze-dependent lid and iris
// state, the scene the rasteriser draws, and the exact truth it implies.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "lidcal/render/render.h"
#include "raster.h"

namespace lidcal::render {

enum class Side { kRight = 0, kLeft = 1 };  // the subject's eyes (right = image left)
enum class Lid { kUpper = 0, kLower = 1 };

// Per-subject constants of one eye, in the eye's local frame: u lateral (toward
// the temple), v up, origin at the globe's centre as seen at 0° gaze; mm.
struct EyeShape {
  cv::Vec2d center_face_mm;                  // origin of the local frame in face mm
  double medial_u = -13, medial_v = -0.5;    // medial canthus
  double lateral_u = 14.5, lateral_v = 1.0;  // lateral canthus
  double upper_height_mm = 4.0;              // upper margin above the canthal line at its peak, 0°
  double upper_peak_s = 0.45;                // where the bump peaks, 0 medial .. 1 lateral
  double upper_fullness = 1.0;               // bump exponent
  double lower_height_mm = 5.2;
  double lower_peak_s = 0.58;
  double lower_fullness = 1.0;
  double crease_gap_mm = 6.5;  // crease above the 0° margin at the peak
  double iris_radius_mm = 5.85;
  double pupil_radius_mm = 1.8;
  double rotation_radius_mm = 13.0;  // corneal apex moves by this × sin(gaze)
  // Tip displacement at +15° and −15° (upward positive, mm), per lid.
  std::array<double, 2> up15_mm{};
  std::array<double, 2> down15_mm{};
};

struct Lash {
  std::array<cv::Vec2d, 7> points;  // face mm, root first
  std::array<double, 7> half_width_mm;
};

// The appearance variations of FaceOptions as drawn for one subject.
struct Appearance {
  std::string eye_shape;    // "", "wide", "narrow", "hooded", "ptotic"
  std::string iris_colour;  // the name drawn or given
  double limbus_softness = 0, eyeliner = 0, skin_creases = 0, glasses_glare = 0;
  double epicanthic_fold = 0;
  double upper_lid_arch = 0;
  double ring_light = 0;            // a ring light's corneal spots (FaceOptions)
  double ring_radius_r = 0;         // their ring's radius, iris radii
  double ring_turn_rad = 0;         // the first spot's angle
  double glare_angle_rad = 0;       // the reflection band's direction
  cv::Vec2d glare_offset_mm{0, 0};  // its centre from each globe's centre (local frame)
  bool nir = false;
};

struct SubjectShape {
  std::array<EyeShape, 2> eyes;
  cv::Vec3f skin_rgb;
  cv::Vec3f iris_rgb;
  std::uint32_t texture_seed = 0;
  Appearance look;
};

// Draws a subject from the seed (Table 4.2 values scaled per lid).
SubjectShape MakeSubject(std::uint64_t seed, const FaceOptions& face);

// Tip displacement (mm, up positive) of `lid` at `gaze_deg`: the quadratic
// through (−15°, down15), (0°, 0), (+15°, up15).
double LidDisplacementMm(const EyeShape& eye, Lid lid, double gaze_deg);

// One photo's pose of the face: gaze and head shift.
struct FacePose {
  double gaze_deg = 0;
  cv::Vec2d head_shift_mm{0, 0};  // face frame moves by this on the plane (x right, y up)
};

// The face at one pose: margins, iris, lashes, and the scene for the rasteriser.
class FaceScene : public PlaneScene {
 public:
  FaceScene(const SubjectShape& subject, const FaceOptions& face, const FacePose& pose,
            std::uint64_t lash_seed);

  int Classify(const cv::Vec2d& plane_mm) const override;
  cv::Vec3f Color(int region, const cv::Vec2d& plane_mm) const override;

  // Face mm of the margin of `lid` at parameter s ∈ [0, 1] (0 medial canthus).
  cv::Vec2d MarginPoint(Side side, Lid lid, double s) const;
  cv::Vec2d IrisCenterFaceMm(Side side) const;
  // Where along the fissure (s) the lids meet on the medial side: 0, or the
  // epicanthic fold's corner.
  double MedialCornerS() const { return 0.12 * subject_.look.epicanthic_fold; }
  double IrisRadiusMm(Side side) const {
    return subject_.eyes[static_cast<size_t>(side)].iris_radius_mm;
  }
  // Plane mm from face mm at this pose, and back.
  cv::Vec2d PlaneFromFace(const cv::Vec2d& face_mm) const;
  cv::Vec2d FaceFromPlane(const cv::Vec2d& plane_mm) const;
  // Mask mode: the globe renders white and everything else black, with the same
  // geometry and anti-aliasing (used to check the truth against the raster).
  void SetMaskMode(bool on) { mask_mode_ = on; }

 private:
  struct EyeState {
    double upper_h = 0, lower_h = 0;  // bump heights at this gaze
    cv::Vec2d iris_center{0, 0};      // local frame
    double iris_ry_scale = 1;         // vertical foreshortening of the iris
    double iris_rx_scale = 1;         // horizontal foreshortening (side gaze)
    double upper_alpha = 1, lower_alpha = 1;
    double lateral_shift_mm = 0;  // lateral canthus moves with the lids
  };
  int ClassifyFace(const cv::Vec2d& f) const;
  cv::Vec3f SkinColor(const cv::Vec2d& f) const;
  cv::Vec3f GlobeColor(int region, const cv::Vec2d& f) const;
  cv::Vec3f ScleraColor(size_t e, double u, double v) const;
  // The spectacle lens's reflection over the eye nearest f, 0..1.
  double Glare(const cv::Vec2d& f) const;
  // Local frame of `side` from face mm.
  cv::Vec2d Local(Side side, const cv::Vec2d& f) const;
  double Bump(double s, double alpha, double fullness) const;
  // Margin heights at s (local v), and the canthal line.
  double UpperV(size_t e, double s) const;
  // How open the fissure is at s under the epicanthic fold: 0 closed, 1 where
  // the fold does not reach (everywhere without one).
  double FoldOpen(double s) const;
  double LowerV(size_t e, double s) const;
  double BaseV(size_t e, double s) const;
  double CreaseV(size_t e, double s) const;
  void BuildLashes(std::uint64_t seed);
  bool InLash(const cv::Vec2d& f) const;

  SubjectShape subject_;
  FaceOptions face_;
  bool mask_mode_ = false;
  FacePose pose_;
  std::array<EyeState, 2> state_;
  std::vector<Lash> lashes_;
  // Uniform grid over the lashes' bounding box: cell → lash indices.
  cv::Vec2d grid_origin_{0, 0};
  double grid_cell_mm_ = 0.25;
  int grid_w_ = 0, grid_h_ = 0;
  std::vector<int> grid_start_;
  std::vector<int> grid_items_;
};

// Region ids of the face scene.
enum FaceRegion : int {
  kSkin = 0,
  kLash = 1,
  kSclera = 2,
  kIris = 3,
  kPupil = 4,
  kCatchlight = 5,
  kCaruncle = 6,
};

}  // namespace lidcal::render
