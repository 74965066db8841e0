// Loading photos: one entry point, a stated orientation policy, hard limits.
//
// Formats: JPEG (decoded with libjpeg directly so that truncated or corrupt data
// is an error instead of a grey-filled image), PNG, TIFF, BMP and PNM (decoded by
// OpenCV after lidcal has checked the header).
//
// Orientation policy: the orientation tag (EXIF in JPEG, tag 274 in TIFF) is
// applied, so pixel coordinates everywhere in lidcal refer to the upright image
// as a photo viewer shows it. Set `apply_orientation = false` to use the stored
// pixel order instead. PNG, BMP and PNM carry no orientation.
//
// Pixel format: every image is returned as 8-bit BGR (CV_8UC3). 16-bit samples
// are scaled by 255/65535, grey is replicated into three channels and an alpha
// channel is dropped (colour values are used as stored, not composited).
// `info` says what the file held.
//
// Pixel coordinates (DESIGN.md): origin at the centre of the top-left pixel,
// x right, y down.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include <opencv2/core.hpp>

namespace lidcal {

struct ImageLoadOptions {
  // Largest accepted image, width × height in pixels, checked from the header
  // before any decoding. OpenCV's own ceiling is 2^30 (1.07 G pixels, about 3 GB
  // decoded); lidcal's default of 100 M pixels covers every current camera.
  std::int64_t max_pixels = 100'000'000;
  // Largest accepted file, in bytes.
  std::uint64_t max_file_bytes = std::uint64_t{1} << 30;
  // Apply the orientation tag (see above).
  bool apply_orientation = true;

  // True when every field is usable; otherwise `why` names the field.
  bool IsValid(std::string* why) const;
};

enum class ImageFormat { kJpeg, kPng, kTiff, kBmp, kPnm };
const char* ImageFormatName(ImageFormat format);

// What the file's header says.
struct ImageInfo {
  ImageFormat format = ImageFormat::kJpeg;
  int width = 0;   // after orientation (when applied)
  int height = 0;  // after orientation (when applied)
  int stored_width = 0;
  int stored_height = 0;
  int orientation = 1;  // 1..8 as in EXIF; 1 = upright as stored
  int bit_depth = 8;    // bits per sample in the file
  int channels = 3;     // samples per pixel in the file (1 grey, 3 colour, 2/4 with alpha)
};

struct Image {
  cv::Mat bgr;  // CV_8UC3, info.width × info.height
  ImageInfo info;
};

// Header only: format, size, orientation. Cheap; used by manifest validation.
// Throws InputError naming the file for a missing, empty, non-image, truncated
// header, unsupported or over-limit file.
ImageInfo ReadImageInfo(const std::filesystem::path& path, const ImageLoadOptions& options = {});

// Reads and decodes the whole image. Throws InputError naming the file for every
// failure above and for truncated or corrupt image data.
Image LoadImage(const std::filesystem::path& path, const ImageLoadOptions& options = {});

// As LoadImage, from bytes in memory; `name` is used in error messages.
Image DecodeImage(std::string_view bytes, const std::string& name,
                  const ImageLoadOptions& options = {});
ImageInfo ParseImageHeader(std::string_view bytes, const std::string& name,
                           const ImageLoadOptions& options = {});

// 8-bit single-channel luminance of an Image (BGR → grey, OpenCV weights).
cv::Mat ToGrey(const Image& image);

}  // namespace lidcal
