// RAII access to the AprilTag 3 library's tag families (private to the renderer).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace lidcal::render {

// One tag's pattern as the library draws it (apriltag_to_image): total_width ×
// total_width cells, 0 = black, 255 = white, row-major.
struct TagBitmap {
  int id = 0;
  std::vector<std::uint8_t> cells;
};

struct TagFamilyBitmaps {
  int total_width = 0;      // cells across the whole pattern
  int width_at_border = 0;  // cells across the black border square
  std::vector<TagBitmap> tags;
};

// Bitmaps of ids first_id .. first_id + count - 1 of `family`. Throws
// std::invalid_argument for an unknown family or ids beyond the family.
TagFamilyBitmaps LoadTagBitmaps(const std::string& family, int first_id, int count);

}  // namespace lidcal::render
