// dlib's frontal face detector (HOG) and 68-point shape predictor, behind
// lidcal's own types (STYLE.md rule 9). Built only with LIDCAL_WITH_DLIB.
#include <algorithm>
#include <cmath>
#include <mutex>
#include <stdexcept>

#include <dlib/image_processing.h>
#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/opencv.h>

#include <opencv2/imgproc.hpp>

#include "lidcal/measure/eyes.h"

namespace lidcal::measure {
namespace {

// The predictor is 100 MB on disk (about 0.8 s to load): loaded once per path
// and process, and only once a face is found.
struct Model {
  std::string path;
  dlib::shape_predictor predictor;
};

std::mutex& ModelMutex() {
  static std::mutex m;
  return m;
}

// Faces are sought on a copy at most this wide: the detector's time grows
// with the pixels (about 1 s on a 10 MP photo), and a face it can find there
// (80 px or more) is one the landmarks then place on the photo itself.
constexpr int kMaxDetectWidthPx = 1280;

}  // namespace

bool DlibAvailable() { return true; }

FaceLandmarksResult DetectFaceLandmarks(const cv::Mat& grey, const std::string& model_path) {
  if (grey.empty() || grey.type() != CV_8UC1)
    throw std::invalid_argument("DetectFaceLandmarks: expected a non-empty 8-bit grey photo");
  FaceLandmarksResult result;
  std::lock_guard<std::mutex> lock(ModelMutex());  // dlib's objects are not shared across threads
  static dlib::frontal_face_detector detector = dlib::get_frontal_face_detector();
  // cv_image wraps a continuous cv::Mat's pixels without a copy.
  const cv::Mat continuous = grey.isContinuous() ? grey : grey.clone();
  const double shrink = std::min(1.0, static_cast<double>(kMaxDetectWidthPx) / grey.cols);
  cv::Mat seek = continuous;  // a resized copy is continuous
  if (shrink < 1) cv::resize(continuous, seek, cv::Size(), shrink, shrink, cv::INTER_AREA);
  std::vector<dlib::rectangle> faces = detector(dlib::cv_image<unsigned char>(cvIplImage(seek)));
  if (faces.empty()) {
    result.reason = "dlib's face detector found no face";
    return result;
  }
  if (shrink < 1)
    for (dlib::rectangle& r : faces)
      r = dlib::rectangle(std::lround(static_cast<double>(r.left()) / shrink),
                          std::lround(static_cast<double>(r.top()) / shrink),
                          std::lround(static_cast<double>(r.right()) / shrink),
                          std::lround(static_cast<double>(r.bottom()) / shrink));
  static std::unique_ptr<Model> model;
  if (!model || model->path != model_path) {
    auto m = std::make_unique<Model>();
    m->path = model_path;
    try {
      dlib::deserialize(model_path) >> m->predictor;
    } catch (const std::exception& e) {
      result.reason = "cannot load dlib's landmark model " + model_path + ": " + e.what();
      return result;
    }
    model = std::move(m);
  }
  const dlib::cv_image<unsigned char> image(cvIplImage(continuous));
  for (const dlib::rectangle& f : faces) {
    const dlib::full_object_detection shape = model->predictor(image, f);
    if (shape.num_parts() != 68) continue;
    FaceLandmarks lm;
    lm.face = cv::Rect(static_cast<int>(f.left()), static_cast<int>(f.top()),
                       static_cast<int>(f.width()), static_cast<int>(f.height()));
    for (unsigned long i = 0; i < 68; ++i)
      lm.points[i] = cv::Point2d(static_cast<double>(shape.part(i).x()),
                                 static_cast<double>(shape.part(i).y()));
    result.faces.push_back(lm);
  }
  if (result.faces.empty()) result.reason = "dlib's face detector found no face";
  return result;
}

}  // namespace lidcal::measure
