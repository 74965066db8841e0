// Stand-in when lidcal is built without dlib (LIDCAL_WITH_DLIB off or dlib not
// installed): the dlib locator reports that it is not there.
#include "lidcal/measure/eyes.h"

namespace lidcal::measure {

bool DlibAvailable() { return false; }

FaceLandmarksResult DetectFaceLandmarks(const cv::Mat&, const std::string&) {
  FaceLandmarksResult r;
  r.reason = "lidcal was built without dlib (LIDCAL_WITH_DLIB)";
  return r;
}

}  // namespace lidcal::measure
