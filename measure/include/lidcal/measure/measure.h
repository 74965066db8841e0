// lidcal::measure: the measure stage (DESIGN.md, measurements.json). From
// head-fixed gaze photos it finds both eyes, the iris and pupil, the upper and
// lower lid margins and their tips, registers every photo to the 0° photo on the
// skin around the eyes (head motion), and turns the tips' motion into
// millimetres on the board plane, upward positive.
//
// Pipeline of MeasureSession:
//  1. Eyes: the manifest's ROIs when given, else LocateEyes on the 0° photo
//     (eyes.h). In a head-fixed set the eyes are found once and tracked: every
//     other photo uses the 0° ROIs moved by its head shift.
//  2. Per photo and eye: FindIris (iris.h), then FindLids (lids.h).
//  3. Head shift of each photo against the 0° photo: enhanced-correlation (ECC,
//     Evangelidis & Psarakis 2008, OpenCV findTransformECC) translation on a
//     copy with iris radius ≈ 40 px, on the skin only: the eyes' boxes (lids,
//     lashes, fissure: everything that moves with the gaze) are masked out.
//  4. Displacements: every tip, minus its photo's head shift, is mapped to board
//     mm by calib::PlaneMm (undistorting first when the calibration has a
//     camera) and the 0° tip subtracted; several photos at one angle give the
//     median, with their spread.
// Libraries print nothing; outcomes that are not errors (an eye not found, a
// lid not measurable) carry a reason.
#pragma once

#include <array>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "lidcal/calib/calib.h"
#include "lidcal/core/json_io.h"
#include "lidcal/measure/eyes.h"
#include "lidcal/measure/iris.h"
#include "lidcal/measure/lids.h"

namespace lidcal::measure {

struct HeadMotionOptions {
  bool enabled = true;
  // Largest head shift looked for, in iris radii (head-fixed: small).
  double max_shift_r = 1.0;
  bool IsValid(std::string* why) const;
};

// The default MeasureOptions::low_confidence. The measure benches print how
// often a warning at it fires on lids within 3 px of the truth and on lids off
// by more than 6 px.
inline constexpr double kLowConfidence = 0.3;

struct MeasureOptions {
  EyeFinderOptions finder;
  IrisOptions iris;
  LidOptions lids;
  HeadMotionOptions head;
  // Systematic tip error added in quadrature to each tip's fit σ for the
  // displacement σ, px: the fit's σ alone is far smaller than the tip errors
  // seen against rendered truth (bench/measure_accuracy: up to about 0.5 px).
  double tip_floor_px = 0.3;
  // Eyes whose ROI is narrower than this (px) are measured on an upsampled
  // copy (bicubic), results mapped back: the finders' pixel-sized limits (the
  // 1 px smoothing above all) then stay small against the eye. At most
  // `max_upsample` times: tiny eyes gain nothing from more.
  int min_eye_width_px = 960;
  double max_upsample = 4;
  // Eyes whose ROI is wider than this (px) are measured on a reduced copy
  // (area-averaged) of that width, results mapped back: a phone or DSLR macro
  // photo (50-80 px/mm: an eye region 44 mm wide is 2200-3500 px) is then
  // measured near the scale the finders were developed at (10-40 px/mm), and
  // faster. At 70 px/mm (bench/measure_accuracy, "high scale") the fissure
  // template of one wide-open eye closed on the iris at full size (its upper
  // tip 1.6 mm off); reduced, every tip lies within 0.02 mm of the truth.
  int max_eye_width_px = 2400;
  // An eye whose fissure at the pupil line is shorter than this (photo px) is
  // too small to measure: both lids are reported not found, with the height.
  // Each margin's edge, after the 1 px smoothing and the 3-tap derivative,
  // spans about 2 px either side of it: closer than 5 px, the two margins'
  // edges merge. (At 8 px, faces about 45-80 px between the outer canthi lost
  // eyes that were measured within 1.2-1.4 px of the annotation.)
  double min_fissure_px = 5;
  // Lid-path hypotheses (LidOptions::hypotheses) only for irises at least this
  // big in the photo, px: below, the lash band (about 1 mm, 0.17 iris radii)
  // is under about 3 px, no wider than the blur, and the edges the hypotheses
  // tell apart (lash band, crease, the lower lid's skin edge) merge; the
  // strongest path is taken.
  double min_hypotheses_iris_px = 20;
  // Each eye's lids are found again on a copy of the search's region reduced
  // this many times (area-averaged; more on an iris over 133 px in radius in
  // the copy measured, down to 100 px), and how far each contour moves there
  // (LidQuality::rescale_shift_r) counts in its confidence (LidConfidence).
  // On the clinical close-ups (bench/measure_clinical) the lids that move are
  // mostly the wrong ones: with the move counted, the low-confidence warning
  // catches 77 % of the lids off by more than 6 px instead of 58 % (and fires
  // on 33 % of those within 3 px instead of 24 %). At 0.5 the copy loses the
  // lash band's detail and right lids move too. 0: no second search (a faster
  // measure, the confidence without it).
  double recheck_scale = 0.75;
  // A photo measured alone (MeasureSession with one photo and no ROIs) whose eye
  // was found as a one-eye close-up (kCloseUpMethod) is measured twice more,
  // mirrored left to right and reduced 0.8 times, its eye found anew in each,
  // and each lid's contour points, tip and pupil-line point are the median of
  // the three readings (the iris, the reasons and the other quality figures stay
  // the photo's own reading's); how far the readings disagree counts in the
  // lid's confidence (LidQuality::readings_spread_r; clinical left eyes: area
  // under the ROC curve 0.754 → 0.781). On real close-ups the choice between
  // competing edges is close enough that the photo's orientation and sampling
  // decide it on about a fifth of the lids; the median depends on them less
  // (clinical left eyes, bench/measure_clinical: 3.19 / 19.12 → 3.07 / 18.65 px,
  // median / 90th, and mirrored 3.24 / 22.17 → 3.04 / 18.70 px). A reading
  // counts only when its eye's iris centre lies within the photo's own iris
  // radius. Such a photo is measured three times (lidcal measure --image on a
  // 726 px clinical close-up: 1.38 s instead of 0.81 s).
  bool close_up_readings = true;
  // The two irises of one photo belong to one face: their radii differ by
  // little (perspective, a few per cent) and the pupils lie about 10.8 iris
  // radii apart (63 mm / 5.85 mm; less when the head is turned). When the
  // larger radius exceeds the smaller by more than `max_iris_ratio`, the eye
  // whose centre distance lies outside [min_eye_distance_r, max_eye_distance_r]
  // of its own radius is reported not found; when neither or both do, the one
  // with less of its limbus seen (both when they have as much).
  double max_iris_ratio = kMaxIrisRatio;
  double min_eye_distance_r = kMinEyeDistanceR, max_eye_distance_r = kMaxEyeDistanceR;
  // Gaze check (each photo's vertical gaze from its pupils' rise): 1σ of a
  // pupil centre, px (with the head-shift registration), and how far an
  // estimate may lie from its label, or the two eyes from each other, before a
  // warning (it must also exceed twice its σ).
  double gaze_pupil_sigma_px = 0.5;
  double gaze_tolerance_deg = 2;
  // A found lid whose confidence (LidMargin::confidence) is under this gets a
  // warning that says which of its quality figures pulled it down
  // (ConfidenceWhy), or why it is doubted (LidMargin::doubt).
  double low_confidence = kLowConfidence;
  // Head roll (MeasureSession): the line through both pupils in the 0° photo
  // is the head's horizontal. Rolled by more than this, degrees, the session is
  // measured in the head's frame: each tip is the lid's extreme along the
  // head's vertical (LidOptions::head_roll_deg) and the displacements are
  // turned to the head's axes. Less is taken as level: a tip then moves along
  // its lid by at most the roll times the lid's radius of curvature, and its
  // height by the square of that (under 0.001 mm at a 15 mm curvature).
  // A one-eye close-up shows no pupil line: there the line through the
  // canthi where its lids meet is the head's horizontal when it lies more
  // than an upright eye's canthal tilt (5°) off level (MeasureSession).
  double level_roll_deg = 0.5;
  bool IsValid(std::string* why) const;  // the message names the field
};
OrderedJson MeasureOptionsToJson(const MeasureOptions& options);

inline constexpr const char* kSideUnknown =
    "unknown: lidcal does not yet tell which eye a close-up shows; reported as the right eye "
    "(name it with --side)";

enum EyeSide { kRight = 0, kLeft = 1 };  // the subject's (DESIGN.md)
enum LidSide { kUpper = 0, kLower = 1 };
const char* EyeName(EyeSide side);
const char* LidName(LidSide lid);

struct EyeMeasurement {
  bool found = false;
  std::string reason;  // why the eye was not measured (when !found)
  cv::Rect roi;
  IrisResult iris;
  // How the iris was found: empty when from the eye's own region alone, or
  // "sized as the other eye's (...)" when the region's strongest circle was
  // implausible against the other eye's iris and the iris was sought again at
  // that size, ending ", centred on the region's darkest disc of the other
  // eye's size" when no limbus of that size was seen (MeasurePhoto;
  // MeasureSession warns of it).
  std::string iris_source;
  EyeLids lids;
  cv::Point2d medial_canthus_px, lateral_canthus_px;  // when both lids were found
  // The gaze check (MeasureSession with a plane): the vertical gaze this
  // eye's pupil rise implies, degrees up, and its 1σ; NaN when not estimated.
  double gaze_estimated_deg = std::numeric_limits<double>::quiet_NaN();
  double gaze_estimated_sigma_deg = std::numeric_limits<double>::quiet_NaN();
};

struct PhotoMeasurement {
  std::string file;
  double gaze_deg = 0;
  std::string role = "fit";
  cv::Point2d head_shift_px;           // this photo's skin minus the 0° photo's, px
  double head_shift_score = 1;         // ECC correlation (1 for the reference photo)
  std::array<EyeMeasurement, 2> eyes;  // [kRight], [kLeft]
  // A close-up of one eye (DESIGN.md "Photos with one eye"): how its side was
  // told: "--side" (EyeFinderOptions::side), or kSideUnknown (lidcal does not
  // yet tell the medial canthus from the photo: the eye is reported as the
  // right one). The other eye's reason is "not in the photo". Empty for a
  // photo of both eyes.
  std::string side_source;
  // How the eyes were found when MeasurePhoto looked for them (a ROI not
  // given): EyeLocation::method, or "not found: " and its reason. Empty when
  // both ROIs were given.
  std::string eye_source;
};

// Lid tips measured in one photo (0 to 4; 2 at most for a one-eye close-up).
int TipsFound(const PhotoMeasurement& p);

// What another photo of the same eye measured of its lids' bands, px
// (negative: unknown): the lower lid's band offset over the sclera
// (LidMargin::band_px; LidOptions::lower_band_px) and the upper lid's lash
// band thickness beside the iris (EyeLids::upper_band_px;
// LidOptions::upper_band_px).
struct BandHint {
  double lower_px = -1, upper_px = -1;
};

// One photo; `rois[e]` empty (area 0) means "find it" (LocateEyes on this photo).
// `band_hints` passes each eye's bands as another photo measured them.
PhotoMeasurement MeasurePhoto(const cv::Mat& grey, const std::array<cv::Rect, 2>& rois,
                              const MeasureOptions& options,
                              const std::array<BandHint, 2>& band_hints = {});

struct SessionPhoto {
  std::string file;  // as written to measurements.json
  double gaze_deg = 0;
  std::string role = "fit";
  cv::Mat grey;  // 8-bit
};

struct Displacement {
  double gaze_deg = 0;
  std::string role;
  int photos = 0;
  // [eye][lid]: mm on the board plane, x right, y up; nullopt when not measured.
  std::array<std::array<std::optional<cv::Point2d>, 2>, 2> mm;
  std::array<std::array<cv::Point2d, 2>, 2> sigma_mm;   // 1σ from the tip fits
  std::array<std::array<cv::Point2d, 2>, 2> spread_mm;  // half range over the photos
  std::array<std::array<std::string, 2>, 2> reason;     // why not, when nullopt
};

struct SessionMeasurement {
  std::vector<PhotoMeasurement> photos;     // in input order
  std::vector<Displacement> displacements;  // one per non-zero angle; empty without a plane
  std::string eye_source;                   // "manifest ROIs", or LocateEyes' method
  std::vector<std::string> warnings;
  // The gaze check: the eye's rotation radius fitted to the session (pupil
  // rise = R·sin gaze), and its 1σ, mm; NaN without a plane or a pupil seen in
  // the 0° photo and another.
  double eye_rotation_radius_mm = std::numeric_limits<double>::quiet_NaN();
  double eye_rotation_radius_sigma_mm = std::numeric_limits<double>::quiet_NaN();
  // The head's roll the session was measured in (MeasureOptions::level_roll_deg),
  // degrees in the photo (LidOptions::head_roll_deg); 0 when level, or when the
  // 0° photo does not show both pupils (a one-eye close-up: from its canthal
  // line, when that is tilted past 5°; see level_roll_deg).
  double head_roll_deg = 0;
};

// The head's horizontal on the board plane in a one-eye close-up measured
// rolled (SessionMeasurement::head_roll_deg, degrees in the photo, y down):
// the plane mm from the pupil at `pupil_px` to the point four iris radii
// along that direction (not normalised). The displacements' head axes, and
// those the commands read back from measurements.json.
cv::Point2d CloseUpHeadHorizontalMm(const calib::PlaneMm& plane, const cv::Point2d& pupil_px,
                                    double iris_radius_px, double roll_deg);

// `photos` must hold exactly one photo at 0° (as the first such); `rois` are the
// manifest's hints (either may be absent). Without `plane`, no displacements.
// Displacements are on the board plane, in the head's axes when the head is
// rolled in the photos (see level_roll_deg), the image's otherwise.
// Throws std::invalid_argument for invalid options or photos of different sizes.
SessionMeasurement MeasureSession(const std::vector<SessionPhoto>& photos,
                                  const std::array<std::optional<cv::Rect>, 2>& rois,
                                  const calib::PlaneMm* plane, const MeasureOptions& options = {});

// measurements.json (lidcal.measurements/1) without provenance.
OrderedJson MeasurementsToJson(const SessionMeasurement& m);

// The overlay on a copy of `bgr`: iris and pupil (blue), upper margin (green),
// lower margin (yellow), tips (red ×), pupil-line points (white ◇), canthi
// (magenta □), the eye's region (grey box). The report's legend says the same.
cv::Mat DrawMeasurement(const cv::Mat& bgr, const PhotoMeasurement& m);

}  // namespace lidcal::measure
