// libFuzzer target: the session manifest loader (format, fields, angles, ROIs,
// board spec, file references). The bytes become session.json in a scratch
// folder holding one small photo (photo.png) that manifests may name.
// Expected outcome for bad input: lidcal::InputError; anything else is a bug.
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include <opencv2/imgcodecs.hpp>

#include "lidcal/core/error.h"
#include "lidcal/core/session.h"

namespace {

const std::filesystem::path& Scratch() {
  static const std::filesystem::path dir = [] {
    std::filesystem::path d = std::filesystem::temp_directory_path() /
                              ("lidcal_fuzz_manifest_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    cv::imwrite((d / "photo.png").string(), cv::Mat(2, 4, CV_8UC1, cv::Scalar(128)));
    return d;
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::filesystem::path manifest = Scratch() / "session.json";
  std::ofstream(manifest, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  try {
    (void)lidcal::LoadSession(manifest);
  } catch (const lidcal::InputError&) {
  }
  return 0;
}
