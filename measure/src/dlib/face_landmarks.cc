// dlib's frontal face detector (HOG) and 68-point shape predictor, behind
// lidcal's own types (STYLE.md rule 9). Built only with LIDCAL_WITH_DLIB.
#include <mutex>
#include <stdexcept>

#include <dlib/image_processing.h>
#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/opencv.h>

#include "lidcal/measure/eyes.h"

namespace lidcal::measure {
namespace {

// The predictor is 100 MB on disk; load it once per path and process.
struct Model {
  std::string path;
  dlib::frontal_face_detector detector = dlib::get_frontal_face_detector();
  dlib::shape_predictor predictor;
};

std::mutex& ModelMutex() {
  static std::mutex m;
  return m;
}

}  // namespace

bool DlibAvailable() { return true; }

FaceLandmarksResult DetectFaceLandmarks(const cv::Mat& grey, const std::string& model_path) {
  if (grey.empty() || grey.type() != CV_8UC1)
    throw std::invalid_argument("DetectFaceLandmarks: expected a non-empty 8-bit grey photo");
  FaceLandmarksResult result;
  static std::unique_ptr<Model> model;
  std::lock_guard<std::mutex> lock(ModelMutex());  // dlib's objects are not shared across threads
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
  // cv_image wraps the cv::Mat's pixels without a copy.
  const cv::Mat continuous = grey.isContinuous() ? grey : grey.clone();
  const dlib::cv_image<unsigned char> image(cvIplImage(continuous));
  const std::vector<dlib::rectangle> faces = model->detector(image);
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
