// lidcal's private adapter over the AprilTag 3 C library: RAII ownership of the
// family and detector objects, every detector field set from lidcal's options,
// cv::Mat memory wrapped as image_u8_t without copying, and corners converted to
// lidcal's pixel convention. No AprilTag type leaves this header's users.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

struct apriltag_family;
struct apriltag_detector;

namespace lidcal::apriltag {

// Names of the families the library ships.
const std::vector<std::string>& FamilyNames();

class Family {
 public:
  // Throws std::invalid_argument for an unknown name. `border_cells` = 2 gives
  // the family's codes in a tag whose black border is two cells wide (Kalibr's
  // AprilGrid prints tag36h11 so); only for families with the white border
  // outside.
  explicit Family(const std::string& name, int border_cells = 1);
  ~Family();
  Family(const Family&) = delete;
  Family& operator=(const Family&) = delete;

  const std::string& name() const { return name_; }
  int codes() const;            // number of ids
  int total_width() const;      // cells across the drawn pattern
  int width_at_border() const;  // cells across the black border square
  // The library's drawing of tag `id` (apriltag_to_image): total_width² cells,
  // row-major, 0 black, 255 white.
  std::vector<std::uint8_t> Bitmap(int id) const;
  apriltag_family* raw() const { return family_; }

 private:
  std::string name_;
  apriltag_family* library_family_ = nullptr;  // as the library made it
  void (*destroy_)(apriltag_family*) = nullptr;
  std::unique_ptr<apriltag_family> wide_;  // wider-border copy, when asked for
  std::vector<std::uint32_t> wide_bit_x_, wide_bit_y_;
  apriltag_family* family_ = nullptr;  // the one in use
};

struct DetectorOptions {
  float quad_decimate =
      2.0f;  // detect quads on an image decimated by this; edges refined at full size
  float quad_sigma = 0.0f;  // Gaussian blur before quad detection (px)
  int threads = 1;
  bool refine_edges = true;
  double decode_sharpening = 0.25;
  int max_hamming = 1;  // bit errors accepted when decoding
  bool IsValid(std::string* why) const;
};

struct TagDetection {
  int id = 0;
  int hamming = 0;
  double decision_margin = 0;
  // Corners in lidcal's pixel convention (AprilTag's own is offset by +0.5 px),
  // ordered top-left, top-right, bottom-right, bottom-left in the tag's frame.
  std::array<cv::Point2d, 4> corners_px;
};

class Detector {
 public:
  Detector(const Family& family, const DetectorOptions& options);
  ~Detector();
  Detector(const Detector&) = delete;
  Detector& operator=(const Detector&) = delete;
  // `grey` must be CV_8UC1. Detections are sorted by id, then by position.
  std::vector<TagDetection> Detect(const cv::Mat& grey) const;

 private:
  apriltag_detector* detector_ = nullptr;
  int max_hamming_ = 1;
};

}  // namespace lidcal::apriltag
