#include "apriltag_adapter.h"

#include <algorithm>
#include <stdexcept>

extern "C" {
#include <apriltag/apriltag.h>
#include <apriltag/common/image_u8.h>
#include <apriltag/common/zarray.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagCircle21h7.h>
#include <apriltag/tagCircle49h12.h>
#include <apriltag/tagCustom48h12.h>
#include <apriltag/tagStandard41h12.h>
#include <apriltag/tagStandard52h13.h>
}

namespace lidcal::apriltag {
namespace {

struct FamilyEntry {
  const char* name;
  apriltag_family_t* (*create)();
  void (*destroy)(apriltag_family_t*);
};

const FamilyEntry kFamilies[] = {
    {"tag36h11", tag36h11_create, tag36h11_destroy},
    {"tag25h9", tag25h9_create, tag25h9_destroy},
    {"tag16h5", tag16h5_create, tag16h5_destroy},
    {"tagCircle21h7", tagCircle21h7_create, tagCircle21h7_destroy},
    {"tagCircle49h12", tagCircle49h12_create, tagCircle49h12_destroy},
    {"tagStandard41h12", tagStandard41h12_create, tagStandard41h12_destroy},
    {"tagStandard52h13", tagStandard52h13_create, tagStandard52h13_destroy},
    {"tagCustom48h12", tagCustom48h12_create, tagCustom48h12_destroy},
};

// AprilTag's pixel convention puts the top-left pixel's centre at (0.5, 0.5)
// (measured against rendered truth in tests/render_test.cc).
constexpr double kAprilTagToLidcalPx = -0.5;

}  // namespace

const std::vector<std::string>& FamilyNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const FamilyEntry& f : kFamilies) n.emplace_back(f.name);
    return n;
  }();
  return names;
}

Family::Family(const std::string& name, int border_cells) : name_(name) {
  for (const FamilyEntry& f : kFamilies) {
    if (name == f.name) {
      library_family_ = f.create();
      destroy_ = f.destroy;
    }
  }
  if (!library_family_) throw std::invalid_argument("unknown AprilTag family: " + name);
  family_ = library_family_;
  if (border_cells == 1) return;
  if (border_cells != 2 || library_family_->reversed_border) {
    destroy_(library_family_);
    throw std::invalid_argument("a " + std::to_string(border_cells) +
                                "-cell border is not available for " + name);
  }
  // Same codes; every bit one cell further in, the border square two cells wider.
  wide_ = std::make_unique<apriltag_family>(*library_family_);
  for (std::uint32_t i = 0; i < library_family_->nbits; ++i) {
    wide_bit_x_.push_back(library_family_->bit_x[i] + 1);
    wide_bit_y_.push_back(library_family_->bit_y[i] + 1);
  }
  wide_->bit_x = wide_bit_x_.data();
  wide_->bit_y = wide_bit_y_.data();
  wide_->width_at_border += 2;
  wide_->total_width += 2;
  wide_->impl = nullptr;
  family_ = wide_.get();
}

Family::~Family() {
  if (library_family_) destroy_(library_family_);
}

int Family::codes() const { return static_cast<int>(family_->ncodes); }
int Family::total_width() const { return family_->total_width; }
int Family::width_at_border() const { return family_->width_at_border; }

std::vector<std::uint8_t> Family::Bitmap(int id) const {
  if (id < 0 || id >= codes()) throw std::invalid_argument("AprilTag id beyond family " + name_);
  const std::unique_ptr<image_u8_t, void (*)(image_u8_t*)> im(apriltag_to_image(family_, id),
                                                              image_u8_destroy);
  std::vector<std::uint8_t> cells;
  for (int y = 0; y < im->height; ++y) {
    for (int x = 0; x < im->width; ++x) cells.push_back(im->buf[y * im->stride + x]);
  }
  return cells;
}

bool DetectorOptions::IsValid(std::string* why) const {
  const auto fail = [why](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(quad_decimate >= 1 && quad_decimate <= 8)) return fail("quad_decimate must be in [1, 8]");
  if (!(quad_sigma >= 0 && quad_sigma <= 5)) return fail("quad_sigma must be in [0, 5]");
  if (threads < 1 || threads > 64) return fail("threads must be in [1, 64]");
  if (!(decode_sharpening >= 0 && decode_sharpening <= 2))
    return fail("decode_sharpening must be in [0, 2]");
  if (max_hamming < 0 || max_hamming > 3) return fail("max_hamming must be in [0, 3]");
  return true;
}

Detector::Detector(const Family& family, const DetectorOptions& options)
    : max_hamming_(options.max_hamming) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("AprilTag DetectorOptions: " + why);
  detector_ = apriltag_detector_create();
  apriltag_detector_add_family_bits(detector_, family.raw(), options.max_hamming);
  detector_->quad_decimate = options.quad_decimate;
  detector_->quad_sigma = options.quad_sigma;
  detector_->nthreads = options.threads;
  detector_->refine_edges = options.refine_edges;
  detector_->decode_sharpening = options.decode_sharpening;
  detector_->debug = false;
}

Detector::~Detector() {
  if (detector_) apriltag_detector_destroy(detector_);
}

std::vector<TagDetection> Detector::Detect(const cv::Mat& grey) const {
  if (grey.type() != CV_8UC1) throw std::invalid_argument("AprilTag Detect: expected CV_8UC1");
  cv::Mat contiguous = grey.isContinuous() ? grey : grey.clone();
  image_u8_t im = {contiguous.cols, contiguous.rows, static_cast<int32_t>(contiguous.step[0]),
                   contiguous.data};
  const std::unique_ptr<zarray_t, void (*)(zarray_t*)> found(
      apriltag_detector_detect(detector_, &im), apriltag_detections_destroy);
  std::vector<TagDetection> out;
  for (int i = 0; i < zarray_size(found.get()); ++i) {
    apriltag_detection_t* d = nullptr;
    zarray_get(found.get(), i, &d);
    if (d->hamming > max_hamming_) continue;
    TagDetection t;
    t.id = d->id;
    t.hamming = d->hamming;
    t.decision_margin = d->decision_margin;
    // The library's p[] wraps counter-clockwise from the tag's bottom-left.
    for (int k = 0; k < 4; ++k) {
      t.corners_px[static_cast<size_t>(k)] =
          cv::Point2d(d->p[3 - k][0] + kAprilTagToLidcalPx, d->p[3 - k][1] + kAprilTagToLidcalPx);
    }
    out.push_back(t);
  }
  std::sort(out.begin(), out.end(), [](const TagDetection& a, const TagDetection& b) {
    if (a.id != b.id) return a.id < b.id;
    if (a.corners_px[0].y != b.corners_px[0].y) return a.corners_px[0].y < b.corners_px[0].y;
    return a.corners_px[0].x < b.corners_px[0].x;
  });
  return out;
}

}  // namespace lidcal::apriltag
