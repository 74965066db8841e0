#include "lidcal/render/sample_rig.h"

#include <cmath>
#include <cstdio>

#include "random.h"

namespace lidcal::render {
namespace {

constexpr double kEyeX = 31.5;       // eye centres at (±31.5, 0, 0)
constexpr double kEyeRadius = 12.0;  // eyeball radius
constexpr double kLidMm = 1.0;       // lid thickness over the globe

}  // namespace

double SampleFaceZ(double x, double y) {
  const double base = 18.0 - 0.006 * x * x - 0.002 * (y - 5) * (y - 5);
  double z = base;
  for (double ex : {-kEyeX, kEyeX}) {
    const double dx = x - ex, dy = y;
    const double rho = std::sqrt((dx / 16) * (dx / 16) + (dy / 11) * (dy / 11));
    const double w = 1.0 - SmoothStep(0.7, 1.0, rho);
    if (w <= 0) continue;
    const double r2 = kEyeRadius * kEyeRadius - dx * dx - dy * dy;
    const double globe = r2 > 0 ? std::sqrt(r2) + kLidMm : kLidMm;
    z = (1 - w) * z + w * std::max(globe, base - 4);
  }
  return z;
}

SampleRig MakeSampleRig(int cols, int rows) {
  SampleRig out;
  const double x0 = -55, x1 = 55, y0 = -25, y1 = 30;
  std::string obj = "# lidcal sample face: eye region, " + std::to_string(cols * rows) +
                    " vertices, mm (x right, y up, z toward the camera)\n";
  char buf[256];
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const double x = x0 + (x1 - x0) * c / (cols - 1), y = y1 - (y1 - y0) * r / (rows - 1);
      std::snprintf(buf, sizeof(buf), "v %.3f %.3f %.4f\n", x, y, SampleFaceZ(x, y));
      obj += buf;
    }
  }
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      std::snprintf(buf, sizeof(buf), "vt %.5f %.5f\n", static_cast<double>(c) / (cols - 1),
                    1.0 - static_cast<double>(r) / (rows - 1));
      obj += buf;
    }
  }
  for (int r = 0; r + 1 < rows; ++r) {
    for (int c = 0; c + 1 < cols; ++c) {
      const int a = r * cols + c + 1, b = a + 1, d = a + cols, e = d + 1;  // 1-based, quads
      std::snprintf(buf, sizeof(buf), "f %d/%d %d/%d %d/%d %d/%d\n", a, a, d, d, e, e, b, b);
      obj += buf;
    }
  }
  out.obj = obj;

  OrderedJson muscles = OrderedJson::array();
  for (const char* side : {"right", "left"}) {
    const double ex = std::string(side) == "right" ? -kEyeX : kEyeX;
    for (const char* lid : {"upper", "lower"}) {
      const bool upper = std::string(lid) == "upper";
      const double cy = upper ? 6.5 : -6.5;
      const double cz = SampleFaceZ(ex, cy);
      const double fy = upper ? 4.8 : -5.0;
      OrderedJson m = {{"name", std::string(side) + "_" + lid},
                       {"model", "eye_muscle"},
                       {"v0", {ex, cy, cz}},
                       {"v1", {ex, cy + (upper ? 9.0 : -7.0), cz - 8.0}},
                       {"center", {ex, cy, cz}},
                       {"axes", {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}},
                       {"inner_radii", {9.0, 2.5, 6.0}},
                       {"outer_radii", {15.0, upper ? 6.0 : 5.0, 10.0}},
                       {"feature_point", {ex, fy, SampleFaceZ(ex, fy)}}};
      muscles.push_back(m);
    }
  }
  out.rig_definition = {{"format", "lidcal.rig_definition/1"},
                        {"units", "mm"},
                        {"mesh", "face.obj"},
                        {"muscles", muscles},
                        {"eyeball",
                         {{"right", {{"center", {-kEyeX, 0.0, 0.0}}, {"radius_mm", kEyeRadius}}},
                          {"left", {{"center", {kEyeX, 0.0, 0.0}}, {"radius_mm", kEyeRadius}}}}}};
  return out;
}

}  // namespace lidcal::render
