// lidcal::measure: finding both eyes in a photo without ROI hints.
//
// LocateEyes works on photos of the whole face and on photos of the eye region
// only (both eyes, perhaps the brows, no nose or mouth):
//  1. When OpenCV's frontal-face cascade (from the opencv-data package) finds a
//     face, the search is limited to the upper part of the face it is surest
//     of (the most detection windows merged into it; the larger of equals) and
//     the iris size to the face's width; otherwise the whole photo is searched
//     with iris sizes from the photo's width (an eye-region photo).
//  2. Iris candidates: on a copy about 480 px wide, strong edges vote along
//     their gradient into their dark side at every plausible iris radius (the
//     same radial-symmetry vote FindIris uses); the vote map's peaks are the
//     candidates.
//  3. The pairs: two candidates side by side (nearly level, at a distance that
//     fits the iris size), ranked by their votes.
//  4. Of the six best pairs, those whose discs are two irises of one face:
//     FindIris finds an iris around each (on a copy of the region 240 px
//     wide), the radii agree within 1.4 times, the irises lie 6-16 radii apart
//     and their size and distance fit the face (or the photo). Hair, brows and
//     canthi make well-voted pairs too; they rarely hold a limbus, and less of
//     one than the eyes when they do: the pair taken is the one on whose two
//     irises the most of FindIris's rays reach a limbus (the geometric mean of
//     the two shares), whatever its votes. The ROIs are centred on those
//     irises and sized from their distance (an eye's fissure is about 0.45
//     interpupillary distances wide).
//  1-4 run again on the copy turned by 25 degrees either way when the upright
//     search finds a face or no confirmed pair: a head rolled past about 10
//     degrees hides its face from the cascade and its eyes from the level
//     pairs. A face found there with its pair confirmed is taken when the
//     cascade merged more windows into it than into any face upright
//     (kRolledFaceMethod).
//  5. No such pair: a close-up of one eye, whose iris radius is 4-25 % of the
//     photo's width (the best of four dark discs that size whose limbus
//     FindIris confirms), or the best pair with one iris confirmed (one eye
//     closed); the close-up wins when its iris is larger than a pair's can be.
// FindIris then measures each eye inside its ROI.
//
// Optionally (LIDCAL_WITH_DLIB, on by default when dlib is installed), dlib's
// HOG face detector and 68-point shape predictor locate the eyes instead:
// `locator` "dlib", or "auto" when lidcal's own finder finds no pair, only
// a one-eye close-up in a photo where the face cascade saw no face, or a face
// seen only in a turned copy. dlib's
// model (libdlib-data) was trained on iBUG 300-W, whose terms restrict it to
// non-commercial use; lidcal works fully without it.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace lidcal::measure {

// A face's two irises: radii within kMaxIrisRatio times of each other, centres
// kMinEyeDistanceR to kMaxEyeDistanceR radii apart (about 10.8: 63 / 5.85 mm;
// fewer when the head is turned). LocateEyes checks its pairs with these;
// they are MeasureOptions' defaults for the same check on measured eyes.
inline constexpr double kMaxIrisRatio = 1.4;
inline constexpr double kMinEyeDistanceR = 6, kMaxEyeDistanceR = 16;

struct EyeFinderOptions {
  // Folder holding haarcascade_frontalface_default.xml; "" = the opencv-data
  // package's folder. A missing cascade file is not an error (no face box).
  std::string cascade_dir;
  // Width of the working copy, px.
  int work_width_px = 480;
  // "own" (cascade + iris pair), "dlib", or "auto" (own, then dlib if built:
  // see above).
  std::string locator = "auto";
  std::string dlib_model = "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";
  // A photo that shows one eye: "right" or "left" names it; "" (the default)
  // tells it from the side its medial canthus is on (see LocateEyes).
  std::string side;
  bool IsValid(std::string* why) const;
};

// EyeLocation::method (and PhotoMeasurement::eye_source) of a one-eye close-up.
inline constexpr char kCloseUpMethod[] = "one-eye close-up (iris)";
// And of a pair found in a face the cascade saw only in a turned copy of the
// photo (a rolled head).
inline constexpr char kRolledFaceMethod[] = "face cascade on a turned copy + iris pair";

struct EyeLocation {
  bool found = false;
  std::string reason;  // why not (when !found)
  // "face cascade + iris pair", "iris pair" (either with " (one iris
  // confirmed)"), kRolledFaceMethod, kCloseUpMethod or "dlib landmarks"
  std::string method;
  std::array<cv::Rect, 2> roi;  // [0] the subject's right eye (image left), [1] the left
  // A close-up of one eye: roi[0] holds it, its side not yet known (MeasurePhoto
  // names it from its medial canthus, or EyeFinderOptions::side); roi[1] is empty.
  bool one_eye = false;
  // A pair with one iris confirmed, or a confirmed pair in a photo with no face
  // seen, whose larger iris could also be that of a close-up of one eye: the
  // close-up's ROI (MeasurePhoto measures both readings).
  cv::Rect close_up_roi;
  bool face_seen = false;  // the face cascade found a face
  // Both eyes of the pair lie inside close_up_roi: one eye's close-up frames
  // them, so the "pair" may be that eye and a dark spot beside it (a face's
  // other eye lies about 10.8 iris radii away, outside it).
  bool close_up_holds_pair = false;
  // The close-up's iris radius as located (one_eye or close_up_roi), px: where
  // the iris is light, its pupil is the stronger dark disc, and the locator
  // looks round it for the iris (MeasurePhoto prefers an iris of this size).
  double close_up_radius_px = 0;
  // Its centre, px, and the share of the locator's rays on its limbus: the
  // iris taken when none of that size is found again in the eye's region.
  cv::Point2d close_up_center_px;
  double close_up_confidence = 0;
  std::array<cv::Point2d, 2> center_px;
};

// `grey` is the 8-bit photo.
EyeLocation LocateEyes(const cv::Mat& grey, const EyeFinderOptions& options = {});

// dlib's 68 face landmarks (iBUG order, 0-based; the eyes are points 36-41 and
// 42-47), photo pixels as dlib gives them (integers). For the eye locator and
// for benchmarks that compare with dlib.
struct FaceLandmarks {
  cv::Rect face;
  std::array<cv::Point2d, 68> points;
};
struct FaceLandmarksResult {
  std::vector<FaceLandmarks> faces;
  std::string reason;  // why none
};
bool DlibAvailable();
// Faces are detected on a copy at most 1280 px wide (the detector's time grows
// with the pixels), the landmarks placed on `grey` itself; the model at
// `model_path` is loaded (once per path and process) only when a face is found.
FaceLandmarksResult DetectFaceLandmarks(const cv::Mat& grey, const std::string& model_path);

}  // namespace lidcal::measure
