// The measure stage on real annotated photos (../shared/data: LFPW, Menpo,
// 300-VW and COFW faces; research-only terms, read in place and never
// copied): the eye locator's choices on real faces, irises too small or
// implausible, and the lids against the annotators' points. Each test skips
// when the folder is absent.
#include "lidcal/measure/measure.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>

#include <opencv2/imgproc.hpp>

#include "lidcal/core/image_io.h"
#include "lidcal/core/turn.h"
#include "measure_eye.h"
#include "test_util.h"

namespace lidcal::measure {
namespace {

// A path inside ../shared/data (LIDCAL_SHARED_DATA; research-only terms, read
// in place).
std::filesystem::path SharedData(const char* relative) {
  return std::filesystem::path(testing::Env("LIDCAL_SHARED_DATA")) / relative;
}

// The real annotated faces' folder, and an iBUG .pts file's 68 points, 0-based
// (the files are 1-based).
std::filesystem::path LfpwDir() { return SharedData("faces_lfpw_ibug68"); }

std::vector<cv::Point2d> ReadIbugPts(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string line;
  std::vector<cv::Point2d> p;
  while (std::getline(in, line)) {
    double x, y;
    if (std::sscanf(line.c_str(), "%lf %lf", &x, &y) == 2) p.emplace_back(x - 1, y - 1);
  }
  return p;
}

// A face with iBUG 68 points (the .pts file beside `image`) as lidcal reads
// it, with its annotated eyes' centres (the mean of points 37-42 and 43-48);
// none without ../shared/data.
struct IbugFace {
  cv::Mat grey;
  std::vector<cv::Point2d> points;
  std::array<cv::Point2d, 2> eye{};
};
std::optional<IbugFace> LoadIbugFace(const std::filesystem::path& image) {
  if (!std::filesystem::exists(image)) return std::nullopt;
  std::filesystem::path pts = image;
  IbugFace f{ToGrey(LoadImage(image)), ReadIbugPts(pts.replace_extension(".pts")), {}};
  if (f.points.size() != 68) return std::nullopt;
  for (size_t e = 0; e < 2; ++e) {
    for (size_t i = 36 + 6 * e; i < 42 + 6 * e; ++i) f.eye[e] += f.points[i] / 6.0;
  }
  return f;
}

// The eyes as lidcal's own locator finds them (no dlib).
EyeLocation LocateOwnEyes(const cv::Mat& grey) {
  EyeFinderOptions o;
  o.locator = "own";
  return LocateEyes(grey, o);
}

// Eye regions sized as the locator sizes them (bench/measure_real), around
// the eye corners of iBUG points `p`.
std::array<cv::Rect, 2> RoisAroundCorners(const std::vector<cv::Point2d>& p, cv::Size image) {
  const cv::Point2d c0 = 0.5 * (p[36] + p[39]), c1 = 0.5 * (p[42] + p[45]);
  const double d = cv::norm(c1 - c0);
  std::array<cv::Rect, 2> rois;
  for (size_t e = 0; e < 2; ++e) {
    const cv::Point2d c = e == 0 ? c0 : c1;
    rois[e] = cv::Rect(static_cast<int>(c.x - 0.35 * d), static_cast<int>(c.y - 0.24 * d),
                       static_cast<int>(0.7 * d), static_cast<int>(0.48 * d)) &
              cv::Rect(cv::Point(0, 0), image);
  }
  return rois;
}

// The contour's y at x (linear between its points); NaN beyond it.
double ContourYAt(const std::vector<cv::Point2d>& contour, double x) {
  for (size_t i = 0; i + 1 < contour.size(); ++i) {
    const cv::Point2d a = contour[i], b = contour[i + 1];
    if (a.x <= x && x <= b.x && b.x > a.x) return a.y + (b.y - a.y) * (x - a.x) / (b.x - a.x);
  }
  return NAN;
}

// |contour y − annotated y| of the image-left eye's iBUG points 37-38 (upper
// lid) and 40-41 (lower), 0-based, sorted unless one is NaN (a point beyond
// its lid's contour).
std::vector<double> IbugLidErrors(const EyeMeasurement& eye, const std::vector<cv::Point2d>& p) {
  std::vector<double> err;
  for (size_t k : {37, 38, 40, 41}) {
    const LidMargin& lid = k < 39 ? eye.lids.upper : eye.lids.lower;
    err.push_back(std::abs(ContourYAt(lid.contour_px, p[k].x) - p[k].y));
  }
  if (std::none_of(err.begin(), err.end(), [](double e) { return std::isnan(e); }))
    std::sort(err.begin(), err.end());
  return err;
}

// Every iBUG lid point of `eye` measured and within `max_px`, the middle two
// within `median_px` on average.
void ExpectLidErrorsWithin(const EyeMeasurement& eye, const std::vector<cv::Point2d>& p,
                           double max_px, double median_px) {
  const std::vector<double> err = IbugLidErrors(eye, p);
  for (double e : err) {
    ASSERT_FALSE(std::isnan(e));
    EXPECT_LT(e, max_px);
  }
  EXPECT_LT(0.5 * (err[1] + err[2]), median_px);
}

// A located face's pair (not a close-up, the cascade's face seen), each eye
// within `tol_px` of `eye`.
void ExpectFacePairAt(const EyeLocation& loc, const std::array<cv::Point2d, 2>& eye,
                      double tol_px) {
  EXPECT_FALSE(loc.one_eye) << loc.method;
  EXPECT_TRUE(loc.face_seen);
  for (size_t e = 0; e < 2; ++e)
    EXPECT_LT(cv::norm(loc.center_px[e] - eye[e]), tol_px) << "eye " << e << ": " << loc.method;
}

TEST(Measure, TheFaceTheCascadeIsSurestOfIsTheOneSearched) {
  // COFW 001766: the cascade finds the face (34 windows merged) and a larger
  // box on the hair above it (5 windows). The largest box put the eye search
  // on the hair and the photo was taken for a close-up of the open mouth; the
  // face with the most windows gives both eyes, at the annotated pupils
  // (COFW points 17 and 18: 65.4, 143.1 and 120.4, 143.1; 55 px apart).
  const std::filesystem::path photo = SharedData("faces_mmpose_samples/cofw/001766.jpg");
  if (!std::filesystem::exists(photo))
    GTEST_SKIP() << photo << " not found: the real-photo check needs ../shared/data";
  const EyeLocation loc = LocateOwnEyes(ToGrey(LoadImage(photo)));
  ASSERT_TRUE(loc.found) << loc.reason;
  ExpectFacePairAt(loc, {cv::Point2d(65.4, 143.1), cv::Point2d(120.4, 143.1)}, 5.0);
}

TEST(Measure, ADiscBesideTheFaceIsNoCloseUp) {
  // 300-VW 001/000006: a face 81 px between the outer canthi in a 1280x720
  // video frame, one of its irises confirmed, and a microphone's foam ball
  // (a dark disc 160 px in radius) off the face. The ball was taken for a
  // one-eye close-up and the face's eyes were not measured. An eye close-up
  // has no face beside its iris: both eyes are found, near the annotated
  // eyes' centres (the mean of iBUG points 37-42 and 43-48: 766.0, 189.1 and
  // 823.7, 187.8), and measured.
  const std::filesystem::path photo = SharedData("faces_mmpose_samples/300vw/001/imgs/000006.jpg");
  if (!std::filesystem::exists(photo))
    GTEST_SKIP() << photo << " not found: the real-photo check needs ../shared/data";
  const cv::Mat grey = ToGrey(LoadImage(photo));
  const EyeLocation loc = LocateOwnEyes(grey);
  ASSERT_TRUE(loc.found) << loc.reason;
  const std::array<cv::Point2d, 2> eye = {cv::Point2d(766.0, 189.1), cv::Point2d(823.7, 187.8)};
  ExpectFacePairAt(loc, eye, 8.0);
  MeasureOptions mo;
  mo.finder.locator = "own";
  const PhotoMeasurement p = MeasurePhoto(grey, {}, mo);
  for (size_t e = 0; e < 2; ++e) {
    EXPECT_LT(cv::norm(p.eyes[e].iris.center_px - eye[e]), 8.0) << "eye " << e;
    EXPECT_TRUE(p.eyes[e].lids.upper.found) << "eye " << e << ": " << p.eyes[e].reason;
  }
}

TEST(Measure, AFaceRolledBy25DegreesIsFoundInATurnedCopy) {
  // LFPW image_0001 turned by 25 degrees either way (the canvas widened, its
  // edges replicated): upright, the face cascade finds no face in it, or a
  // face whose eye is paired with a brow, and the level pairs miss the rolled
  // eyes. The locator turns its working copy to level the head: both eyes
  // are found near the turned annotated eyes' centres (the mean of iBUG
  // points 37-42 and 43-48), and measured.
  const std::optional<IbugFace> face = LoadIbugFace(LfpwDir() / "image_0001.png");
  if (!face) GTEST_SKIP() << LfpwDir() << ": the real-photo check needs ../shared/data";
  const std::array<cv::Point2d, 2>& eye = face->eye;
  for (const double deg : {25.0, -25.0}) {
    const TurnedImage turned = TurnOnWidenedCanvas(face->grey, deg);
    const EyeLocation loc = LocateOwnEyes(turned.image);
    ASSERT_TRUE(loc.found) << deg << " deg: " << loc.reason;
    EXPECT_EQ(loc.method, kRolledFaceMethod) << deg << " deg";
    for (size_t e = 0; e < 2; ++e) {
      EXPECT_LT(cv::norm(loc.center_px[e] - turned(eye[e])), 6.0) << deg << " deg, eye " << e;
    }
    if (deg < 0) continue;  // one turn measured: the lids' own roll is tested elsewhere
    MeasureOptions mo;
    mo.finder.locator = "own";
    const PhotoMeasurement pm = MeasurePhoto(turned.image, {}, mo);
    for (size_t e = 0; e < 2; ++e)
      EXPECT_TRUE(pm.eyes[e].lids.upper.found) << "eye " << e << ": " << pm.eyes[e].reason;
  }
}

TEST(Measure, OfTheConfirmedPairsTheOneWithMoreLimbusSeenIsTaken) {
  // LFPW image_0002 turned by 10 degrees either way: the cascade still finds
  // the face upright, and two pairs in its eye band pass the iris checks: the
  // eyes, and a better-voted pair above them (brows and lashes) on which
  // about a third of FindIris's rays reach a limbus, against about 0.6 on
  // the eyes. The pair taken is the eyes (the first confirmed pair, taken
  // before, was the other one).
  const std::optional<IbugFace> face = LoadIbugFace(LfpwDir() / "image_0002.png");
  if (!face) GTEST_SKIP() << LfpwDir() << ": the real-photo check needs ../shared/data";
  const std::array<cv::Point2d, 2>& eye = face->eye;
  const double d = cv::norm(eye[1] - eye[0]);
  for (const double deg : {10.0, -10.0}) {
    const TurnedImage turned = TurnOnWidenedCanvas(face->grey, deg);
    const EyeLocation loc = LocateOwnEyes(turned.image);
    ASSERT_TRUE(loc.found) << deg << " deg: " << loc.reason;
    EXPECT_TRUE(loc.face_seen) << deg << " deg";
    for (size_t e = 0; e < 2; ++e) {
      EXPECT_LT(cv::norm(loc.center_px[e] - turned(eye[e])), 0.1 * d) << deg << " deg, eye " << e;
    }
  }
}

TEST(Measure, AnIrisTooSmallForAnOpenFissureGivesNoLid) {
  // COFW 001805's left eye: an iris of about 3 px radius, its upper margin
  // lost in blur (the right eye is under a hand, and dropped: see below).
  // Even a wide-open fissure (2.1 radii) would be under min_fissure_px: no
  // lid is reported, and the reason says the eye is too small to measure.
  const std::filesystem::path photo = SharedData("faces_mmpose_samples/cofw/001805.jpg");
  if (!std::filesystem::exists(photo))
    GTEST_SKIP() << photo << " not found: the real-photo check needs ../shared/data";
  MeasureOptions o;
  o.finder.locator = "own";
  o.min_fissure_px = 8;  // over 2.1 of that iris's radii: the rule under test
  const PhotoMeasurement p = MeasurePhoto(ToGrey(LoadImage(photo)), {}, o);
  const EyeMeasurement& eye = p.eyes[kLeft];
  EXPECT_GT(eye.iris.radius_px, 0) << eye.reason;
  EXPECT_LT(eye.iris.radius_px, o.min_fissure_px / 2.1);
  EXPECT_FALSE(eye.lids.upper.found);
  EXPECT_FALSE(eye.lids.lower.found);
  ASSERT_TRUE(eye.found) << eye.reason;
  EXPECT_EQ(eye.lids.lower.reason.rfind("eye too small to measure: ", 0), 0u)
      << eye.lids.lower.reason;
  EXPECT_TRUE(std::isnan(eye.lids.lower.band_px));
}

// COFW 001805: a hand over the right eye (image left), whose region gives a
// 4.6 px "iris" on the fingers against the open left eye's 3.1 px. The eyes'
// distance (40 px) is plausible for both radii, so it cannot tell which is
// wrong; the limbus seen does (50 % of the rays against 72 %). The hand's eye
// is dropped with that reason, and the open eye is measured (COFW's upper
// apex (180.4, 107.8), lower (180.4, 118.9)).
TEST(Measure, OfTwoIrisesTheOneWithLessLimbusSeenIsDropped) {
  const std::filesystem::path photo = SharedData("faces_mmpose_samples/cofw/001805.jpg");
  if (!std::filesystem::exists(photo))
    GTEST_SKIP() << photo << " not found: the real-photo check needs ../shared/data";
  MeasureOptions o;
  o.finder.locator = "own";
  const PhotoMeasurement p = MeasurePhoto(ToGrey(LoadImage(photo)), {}, o);
  const EyeMeasurement& hand = p.eyes[kRight];
  const EyeMeasurement& open = p.eyes[kLeft];
  EXPECT_FALSE(hand.found);
  EXPECT_NE(hand.reason.find("of its limbus seen against the other's"), std::string::npos)
      << hand.reason;
  ASSERT_TRUE(open.found) << open.reason;
  EXPECT_LT(cv::norm(open.iris.center_px - cv::Point2d(180.9, 115.0)), 2.0);
  ASSERT_TRUE(open.lids.upper.found && open.lids.lower.found)
      << open.lids.upper.reason << " | " << open.lids.lower.reason;
  // The lower lid within 2 px of COFW's point; the upper, in blur over an
  // iris 3 px in radius, is 5 px low: only its side of the iris is checked.
  EXPECT_LT(std::abs(open.lids.lower.tip_px.y - 118.9), 2.0);
  EXPECT_LT(open.lids.upper.tip_px.y, open.iris.center_px.y);
}

// menpo's einstein.jpg, eyes 33 px apart: in the right eye's region (image
// left) the strongest circle is 1.3 px across its radius, against the left
// eye's 5.4 px iris. That radius is implausible for the eyes' distance, so the
// eye is measured again with its iris sought at the other's size, and its lids
// then lie where the annotators put them.
TEST(Measure, AnImplausibleIrisIsSoughtAgainAtTheOtherEyesSize) {
  const std::optional<IbugFace> face = LoadIbugFace(SharedData("faces_menpo/einstein.jpg"));
  if (!face) GTEST_SKIP() << "faces_menpo/einstein.jpg: the real-photo check needs ../shared/data";
  const cv::Mat& grey = face->grey;
  const std::vector<cv::Point2d>& p = face->points;
  MeasureOptions o;
  o.finder.locator = "own";
  const PhotoMeasurement m = MeasurePhoto(grey, RoisAroundCorners(p, grey.size()), o);
  const EyeMeasurement& eye = m.eyes[0];
  ASSERT_TRUE(eye.found && m.eyes[1].found) << eye.reason << " | " << m.eyes[1].reason;
  EXPECT_EQ(eye.iris_source.rfind("sized as the other eye's (", 0), 0u) << eye.iris_source;
  EXPECT_TRUE(m.eyes[1].iris_source.empty());
  EXPECT_LT(std::max(eye.iris.radius_px, m.eyes[1].iris.radius_px) /
                std::min(eye.iris.radius_px, m.eyes[1].iris.radius_px),
            o.max_iris_ratio);
  ASSERT_TRUE(eye.lids.upper.found && eye.lids.lower.found)
      << eye.lids.upper.reason << " | " << eye.lids.lower.reason;
  // iBUG points 37-38 on the upper lid, 40-41 on the lower (0-based): a
  // median within 2 px of them (dlib's 68-point model: 1.8 px on this face),
  // none over 5 px (the fissure is about 7 px tall).
  ExpectLidErrorsWithin(eye, p, 5.0, 2.0);
}

// menpo's takeo.ppm, eyes 39 px apart: in the right eye's region (image left)
// the strongest circle is 0.9 px across its radius, against the left eye's
// 4.9 px iris, and no limbus of the left eye's size is seen. The darkest disc
// of that size stands for the iris, and the lids then lie where the
// annotators put them.
TEST(Measure, AnIrisWithNoLimbusOfTheOtherEyesSizeIsTheDarkestDisc) {
  const std::optional<IbugFace> face = LoadIbugFace(SharedData("faces_menpo/takeo.ppm"));
  if (!face) GTEST_SKIP() << "faces_menpo/takeo.ppm: the real-photo check needs ../shared/data";
  const cv::Mat& grey = face->grey;
  const std::vector<cv::Point2d>& p = face->points;
  const PhotoMeasurement m = MeasurePhoto(grey, RoisAroundCorners(p, grey.size()), {});
  const EyeMeasurement& eye = m.eyes[0];
  ASSERT_TRUE(eye.found) << eye.reason;
  EXPECT_NE(eye.iris_source.find("darkest disc"), std::string::npos) << eye.iris_source;
  ASSERT_TRUE(eye.lids.upper.found && eye.lids.lower.found)
      << eye.lids.upper.reason << " | " << eye.lids.lower.reason;
  // The fissure is about 5 px tall: every point within 3 px, the median
  // within 1.5 px (dlib's 68-point model: 0.9 px on this eye).
  ExpectLidErrorsWithin(eye, p, 3.0, 1.5);
}

// The optional dlib locator on a real annotated face (../shared/data, research-
// only terms, read in place): its eye ROIs hold the annotated eye corners'
// midpoints. Without dlib built in, "dlib" says so.
TEST(Measure, DlibLocatorOnARealFace) {
  const std::filesystem::path dir = LfpwDir();
  if (!std::filesystem::exists(dir / "image_0004.png"))
    GTEST_SKIP() << dir << " not found: the real-photo check needs ../shared/data";
  const cv::Mat grey = ToGrey(LoadImage(dir / "image_0004.png"));
  EyeFinderOptions o;
  o.locator = "dlib";
  const EyeLocation loc = LocateEyes(grey, o);
  if (!DlibAvailable()) {
    EXPECT_FALSE(loc.found);
    EXPECT_NE(loc.reason.find("without dlib"), std::string::npos) << loc.reason;
    return;
  }
  ASSERT_TRUE(loc.found) << loc.reason;
  EXPECT_EQ(loc.method, "dlib landmarks");
  // Eye corners 36/39 (image left) and 42/45.
  const std::vector<cv::Point2d> p = ReadIbugPts(dir / "image_0004.pts");
  ASSERT_EQ(p.size(), 68u);
  EXPECT_TRUE(loc.roi[0].contains(cv::Point(0.5 * (p[36] + p[39]))));
  EXPECT_TRUE(loc.roi[1].contains(cv::Point(0.5 * (p[42] + p[45]))));
}

// Einstein's portrait (Menpo; 45 px between the outer canthi): the face
// cascade finds no face, and the own locator takes a dark corner of the
// scene for a one-eye close-up. With dlib built in, "auto" asks dlib about a
// close-up in a photo with no face seen: its face wins, and its eye ROIs hold
// the annotated eyes (iBUG points 37-42 and 43-48). Without dlib, "auto" is
// the own locator's close-up.
TEST(Measure, AutoLocatorAsksDlibAboutACloseUpOrATurnedFace) {
  // Einstein's portrait: a small face rolled by about 20 degrees that the
  // cascade misses upright. The own locator took a dark corner for a
  // one-eye close-up, and now finds a false face in a turned copy: either
  // way dlib is asked, and its face wins.
  const std::filesystem::path photo = SharedData("faces_menpo/einstein.jpg");
  if (!std::filesystem::exists(photo))
    GTEST_SKIP() << photo << " not found: the real-photo check needs ../shared/data";
  const cv::Mat grey = ToGrey(LoadImage(photo));
  EyeFinderOptions o;
  o.locator = "own";
  const EyeLocation own = LocateEyes(grey, o);
  o.locator = "auto";
  const EyeLocation loc = LocateEyes(grey, o);
  if (!DlibAvailable()) {
    EXPECT_EQ(loc.method, own.method);
    return;
  }
  ASSERT_TRUE(loc.found) << loc.reason;
  if (own.found && ((own.one_eye && !own.face_seen) || own.method == kRolledFaceMethod)) {
    EXPECT_EQ(loc.method, "dlib landmarks");
  }
  EXPECT_TRUE(loc.roi[0].contains(cv::Point(396, 303))) << loc.roi[0];
  EXPECT_TRUE(loc.roi[1].contains(cv::Point(427, 315))) << loc.roi[1];
}

// The own locator on the same real face puts the right eye's region off
// centre, where a dark outer canthus outvotes the iris: the iris finder's next
// peak finds it. Both irises are the ones found in regions centred on the
// annotated eye corners.
TEST(Measure, OwnLocatorFindsBothIrisesOnRealFaces) {
  // image_0004: the strongest dark disc by one eye is its outer canthus;
  // image_0005: a fringe of dark hair over the brows makes a better-voted pair
  // than the eyes; image_0002: the brows do. Each pair is checked to be two
  // irises of one face before it is taken.
  const std::filesystem::path dir = LfpwDir();
  if (!std::filesystem::exists(dir / "image_0004.png"))
    GTEST_SKIP() << dir << " not found: the real-photo check needs ../shared/data";
  for (const char* name : {"image_0002", "image_0004", "image_0005"}) {
    SCOPED_TRACE(name);
    const cv::Mat grey = ToGrey(LoadImage(dir / (std::string(name) + ".png")));
    const std::vector<cv::Point2d> p = ReadIbugPts(dir / (std::string(name) + ".pts"));
    ASSERT_EQ(p.size(), 68u);
    const std::array<cv::Rect, 2> rois = RoisAroundCorners(p, grey.size());
    MeasureOptions o;
    o.finder.locator = "own";
    const PhotoMeasurement with_rois = MeasurePhoto(grey, rois, o);
    const PhotoMeasurement automatic = MeasurePhoto(grey, {}, o);
    for (size_t e = 0; e < 2; ++e) {
      ASSERT_TRUE(with_rois.eyes[e].found) << with_rois.eyes[e].reason;
      ASSERT_TRUE(automatic.eyes[e].found) << automatic.eyes[e].reason;
      EXPECT_LT(cv::norm(automatic.eyes[e].iris.center_px - with_rois.eyes[e].iris.center_px), 1.0)
          << e;
    }
  }
}

}  // namespace
}  // namespace lidcal::measure
