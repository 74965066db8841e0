#include "raster.h"

#include <array>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "random.h"

namespace lidcal::render {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

// Fibonacci lattice offsets within a pixel, relative to its centre.
std::vector<cv::Vec2d> LatticeOffsets(int n) {
  int step = 0;
  switch (n) {
    case 13:
      step = 8;
      break;
    case 21:
      step = 13;
      break;
    case 34:
      step = 21;
      break;
    case 55:
      step = 34;
      break;
    case 89:
      step = 55;
      break;
    default:
      throw std::invalid_argument("supersamples must be 13, 21, 34, 55 or 89");
  }
  std::vector<cv::Vec2d> out;
  for (int k = 0; k < n; ++k) {
    out.emplace_back((k + 0.5) / n - 0.5, ((k * step) % n + 0.5) / n - 0.5);
  }
  return out;
}

}  // namespace

cv::Vec2d Apply(const cv::Matx33d& h, const cv::Vec2d& p) {
  const double x = h(0, 0) * p[0] + h(0, 1) * p[1] + h(0, 2);
  const double y = h(1, 0) * p[0] + h(1, 1) * p[1] + h(1, 2);
  const double w = h(2, 0) * p[0] + h(2, 1) * p[1] + h(2, 2);
  return {x / w, y / w};
}

Camera MakeCamera(const CameraOptions& o) {
  Camera cam;
  cam.width = static_cast<int>(std::lround(o.field_width_mm * o.px_per_mm));
  cam.height = static_cast<int>(std::lround(o.field_height_mm * o.px_per_mm));
  const double f = o.px_per_mm * o.distance_mm;
  const cv::Matx33d k(f, 0, (cam.width - 1) / 2.0, 0, f, (cam.height - 1) / 2.0, 0, 0, 1);
  const double ax = o.tilt_x_deg * kDegToRad, ay = o.tilt_y_deg * kDegToRad,
               az = o.roll_deg * kDegToRad;
  const cv::Matx33d rx(1, 0, 0, 0, std::cos(ax), -std::sin(ax), 0, std::sin(ax), std::cos(ax));
  const cv::Matx33d ry(std::cos(ay), 0, std::sin(ay), 0, 1, 0, -std::sin(ay), 0, std::cos(ay));
  const cv::Matx33d rz(std::cos(az), -std::sin(az), 0, std::sin(az), std::cos(az), 0, 0, 0, 1);
  const cv::Matx33d r = rz * ry * rx;
  const cv::Matx33d rt(r(0, 0), r(0, 1), 0, r(1, 0), r(1, 1), 0, r(2, 0), r(2, 1), o.distance_mm);
  cam.px_from_plane = k * rt;
  cam.px_from_plane *= 1.0 / cam.px_from_plane(2, 2);
  cam.plane_from_px = cam.px_from_plane.inv();
  return cam;
}

namespace {

// Integrates one pixel with `offsets`; returns the colour and sets `region` to
// the single region seen, or -1 when several were.
cv::Vec3f IntegratePixel(const PlaneScene& scene, const cv::Matx33d& plane_from_px, int x, int y,
                         const std::vector<cv::Vec2d>& offsets, int* region) {
  std::array<int, PlaneScene::kMaxRegions> count{};
  std::array<cv::Vec2d, PlaneScene::kMaxRegions> sum{};
  std::array<int, PlaneScene::kMaxRegions> used{};
  int n_used = 0;
  for (const cv::Vec2d& o : offsets) {
    const cv::Vec2d p = Apply(plane_from_px, cv::Vec2d(x + o[0], y + o[1]));
    const auto r = static_cast<size_t>(scene.Classify(p));
    if (count[r]++ == 0) used[static_cast<size_t>(n_used++)] = static_cast<int>(r);
    sum[r] += p;
  }
  cv::Vec3f c(0, 0, 0);
  for (int i = 0; i < n_used; ++i) {
    const auto r = static_cast<size_t>(used[static_cast<size_t>(i)]);
    const cv::Vec2d centroid = sum[r] * (1.0 / count[r]);
    c += scene.Color(static_cast<int>(r), centroid) *
         static_cast<float>(static_cast<double>(count[r]) / static_cast<double>(offsets.size()));
  }
  *region = n_used == 1 ? used[0] : -1;
  return c;
}

}  // namespace

cv::Mat Rasterize(const PlaneScene& scene, const Camera& camera, int supersamples) {
  // Pass 1 samples every pixel with a 13-point lattice and notes the region it
  // saw (or "mixed"). Pass 2 integrates again, with `supersamples` points, every
  // pixel that is mixed or borders a pixel of another region, so that a boundary
  // clipping only a pixel's corner is not missed.
  const std::vector<cv::Vec2d> coarse = LatticeOffsets(13);
  const std::vector<cv::Vec2d> fine = LatticeOffsets(supersamples);
  const cv::Matx33d& h = camera.plane_from_px;
  cv::Mat out(camera.height, camera.width, CV_32FC3);
  cv::Mat regions(camera.height, camera.width, CV_32SC1);
  cv::parallel_for_(cv::Range(0, camera.height), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      auto* row = out.ptr<cv::Vec3f>(y);
      auto* reg = regions.ptr<int>(y);
      for (int x = 0; x < camera.width; ++x)
        row[x] = IntegratePixel(scene, h, x, y, coarse, &reg[x]);
    }
  });
  cv::parallel_for_(cv::Range(0, camera.height), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      auto* row = out.ptr<cv::Vec3f>(y);
      for (int x = 0; x < camera.width; ++x) {
        const int own = regions.at<int>(y, x);
        bool refine = own < 0;
        for (int dy = -1; dy <= 1 && !refine; ++dy) {
          for (int dx = -1; dx <= 1 && !refine; ++dx) {
            const int yy = y + dy, xx = x + dx;
            if (yy < 0 || xx < 0 || yy >= camera.height || xx >= camera.width) continue;
            refine = regions.at<int>(yy, xx) != own;
          }
        }
        int unused;
        if (refine) row[x] = IntegratePixel(scene, h, x, y, fine, &unused);
      }
    }
  });
  return out;
}

std::string FinishPhoto(const cv::Mat& rgb, const PhotoEffects& e, std::uint64_t seed) {
  cv::Mat img = rgb.clone();
  const double cx = (img.cols - 1) / 2.0, cy = (img.rows - 1) / 2.0;
  const double r2_corner = cx * cx + cy * cy;
  for (int y = 0; y < img.rows; ++y) {
    auto* row = img.ptr<cv::Vec3f>(y);
    for (int x = 0; x < img.cols; ++x) {
      const double r2 = ((x - cx) * (x - cx) + (y - cy) * (y - cy)) / r2_corner;
      row[x] *= static_cast<float>(1.0 - e.vignetting * r2);
    }
  }
  if (e.blur_sigma_px > 0) {
    cv::GaussianBlur(img, img, cv::Size(0, 0), e.blur_sigma_px, e.blur_sigma_px,
                     cv::BORDER_REFLECT101);
  }
  Pcg32 rng(seed, 977);
  if (e.greyscale) {  // luminance (Rec. 601), one channel with its own noise
    cv::Mat out8(img.rows, img.cols, CV_8UC1);
    for (int y = 0; y < img.rows; ++y) {
      const auto* row = img.ptr<cv::Vec3f>(y);
      auto* o = out8.ptr<unsigned char>(y);
      for (int x = 0; x < img.cols; ++x) {
        const double lum = 0.299 * row[x][0] + 0.587 * row[x][1] + 0.114 * row[x][2];
        const double v = 255.0 * std::clamp(lum, 0.0, 1.0);
        const double sigma = std::sqrt(e.read_noise * e.read_noise + e.shot_noise * v);
        o[x] =
            static_cast<unsigned char>(std::clamp(std::lround(v + sigma * rng.Normal()), 0L, 255L));
      }
    }
    std::vector<unsigned char> buf;
    if (e.jpeg_quality > 0)
      cv::imencode(".jpg", out8, buf, {cv::IMWRITE_JPEG_QUALITY, e.jpeg_quality});
    else
      cv::imencode(".png", out8, buf, {cv::IMWRITE_PNG_COMPRESSION, 6});
    return std::string(buf.begin(), buf.end());
  }
  cv::Mat out8(img.rows, img.cols, CV_8UC3);
  for (int y = 0; y < img.rows; ++y) {
    const auto* row = img.ptr<cv::Vec3f>(y);
    auto* o = out8.ptr<cv::Vec3b>(y);
    for (int x = 0; x < img.cols; ++x) {
      for (int c = 0; c < 3; ++c) {
        const double v = 255.0 * std::clamp(static_cast<double>(row[x][c]), 0.0, 1.0);
        const double sigma = std::sqrt(e.read_noise * e.read_noise + e.shot_noise * v);
        const double noisy = v + sigma * rng.Normal();
        o[x][2 - c] = static_cast<unsigned char>(std::clamp(std::lround(noisy), 0L, 255L));
      }
    }
  }
  std::vector<unsigned char> buf;
  if (e.jpeg_quality > 0) {
    cv::imencode(".jpg", out8, buf, {cv::IMWRITE_JPEG_QUALITY, e.jpeg_quality});
  } else {
    cv::imencode(".png", out8, buf, {cv::IMWRITE_PNG_COMPRESSION, 6});
  }
  return std::string(buf.begin(), buf.end());
}

}  // namespace lidcal::render
