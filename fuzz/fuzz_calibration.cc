// libFuzzer target: the calibration.json loader (board homography, scale,
// camera). Expected outcome for bad input: lidcal::InputError; anything else
// is a bug.
#include <cstdint>
#include <string>

#include "lidcal/calib/calib.h"
#include "lidcal/core/error.h"
#include "lidcal/core/json_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    const lidcal::Json doc =
        lidcal::ParseJsonDocument(bytes, "calibration.json", "lidcal.calibration", 1);
    (void)lidcal::calib::ParseCalibration(lidcal::JsonView(doc, "calibration.json"));
  } catch (const lidcal::InputError&) {
  }
  return 0;
}
