#include "apriltag_family.h"

#include <memory>
#include <stdexcept>

extern "C" {
#include <apriltag/apriltag.h>
#include <apriltag/common/image_u8.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagCircle21h7.h>
#include <apriltag/tagCircle49h12.h>
#include <apriltag/tagCustom48h12.h>
#include <apriltag/tagStandard41h12.h>
#include <apriltag/tagStandard52h13.h>
}

namespace lidcal::render {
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

}  // namespace

TagFamilyBitmaps LoadTagBitmaps(const std::string& family, int first_id, int count) {
  const FamilyEntry* entry = nullptr;
  for (const FamilyEntry& f : kFamilies) {
    if (family == f.name) entry = &f;
  }
  if (!entry) throw std::invalid_argument("unknown AprilTag family: " + family);
  const std::unique_ptr<apriltag_family_t, void (*)(apriltag_family_t*)> fam(entry->create(),
                                                                             entry->destroy);
  if (first_id < 0 || count < 0 ||
      static_cast<std::uint64_t>(first_id) + static_cast<std::uint64_t>(count) > fam->ncodes) {
    throw std::invalid_argument("AprilTag ids beyond family " + family);
  }
  TagFamilyBitmaps out;
  out.total_width = fam->total_width;
  out.width_at_border = fam->width_at_border;
  for (int i = 0; i < count; ++i) {
    const std::unique_ptr<image_u8_t, void (*)(image_u8_t*)> im(
        apriltag_to_image(fam.get(), first_id + i), image_u8_destroy);
    TagBitmap tag;
    tag.id = first_id + i;
    for (int y = 0; y < im->height; ++y) {
      for (int x = 0; x < im->width; ++x) tag.cells.push_back(im->buf[y * im->stride + x]);
    }
    out.tags.push_back(std::move(tag));
  }
  return out;
}

}  // namespace lidcal::render
