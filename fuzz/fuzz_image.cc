// libFuzzer target: image decoding (JPEG via libjpeg with warnings as errors,
// PNG/TIFF/BMP/PNM via OpenCV, EXIF orientation, bit depths), with a 4 M pixel
// limit so that a header claiming a huge image is refused, not allocated.
// Expected outcome for bad input: lidcal::InputError; anything else is a bug.
#include <cstdint>
#include <string_view>

#include "lidcal/core/error.h"
#include "lidcal/core/image_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  lidcal::ImageLoadOptions options;
  options.max_pixels = 4'000'000;
  try {
    const lidcal::Image image = lidcal::DecodeImage(
        std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.img", options);
    (void)lidcal::ToGrey(image);
  } catch (const lidcal::InputError&) {
  }
  return 0;
}
