#include "place_overlay.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

namespace lidcal::cli {
namespace {

Eigen::Vector3d Vec(const JsonView& v) {
  return {v.At(0).Number(), v.At(1).Number(), v.At(2).Number()};
}

}  // namespace

cv::Mat DrawPlacement(const place::MeshTopology& mesh, const place::PlaceResult& placed,
                      bool right) {
  const place::PlacedEye& eye = right ? placed.right : placed.left;
  const Eigen::Vector3d &x = placed.head_x, &up = placed.head_up, &fw = placed.head_forward;
  const Eigen::Vector3d med = mesh.vertices[static_cast<size_t>(eye.medial_canthus)];
  const Eigen::Vector3d lat = mesh.vertices[static_cast<size_t>(eye.lateral_canthus)];
  const Eigen::Vector3d mid = 0.5 * (med + lat);
  const double w = eye.fissure_width;
  // The view: 2 W across, 1.4 W tall, centred on the fissure.
  const int width = 900, height = static_cast<int>(width * 0.7);
  const double scale = width / (2.0 * w);
  const auto px = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d d = p - mid;
    return cv::Point2d(width / 2.0 + d.dot(x) * scale, height / 2.0 - d.dot(up) * scale);
  };
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(40, 40, 40));
  // Faces, far to near, shaded by how squarely they face the viewer.
  std::vector<double> depth(mesh.faces.size());
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    double z = 0;
    for (const int v : mesh.faces[f]) z += mesh.vertices[static_cast<size_t>(v)].dot(fw);
    depth[f] = z / static_cast<double>(mesh.faces[f].size());
  }
  std::vector<size_t> order(mesh.faces.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return depth[a] < depth[b]; });
  for (const size_t f : order) {
    const std::vector<int>& face = mesh.faces[f];
    std::vector<cv::Point> poly;
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    bool near = false;
    for (size_t k = 0; k < face.size(); ++k) {
      const Eigen::Vector3d& a = mesh.vertices[static_cast<size_t>(face[k])];
      const Eigen::Vector3d& b = mesh.vertices[static_cast<size_t>(face[(k + 1) % face.size()])];
      n += a.cross(b);
      const cv::Point2d p = px(a);
      near = near || (p.x > -50 && p.x < width + 50 && p.y > -50 && p.y < height + 50);
      poly.emplace_back(static_cast<int>(std::lround(p.x * 4)),
                        static_cast<int>(std::lround(p.y * 4)));
    }
    if (!near || n.norm() == 0) continue;
    const double shade = std::abs(n.normalized().dot(fw));
    const int g = static_cast<int>(60 + 150 * shade);
    cv::fillConvexPoly(img, poly, cv::Scalar(g, g, g), cv::LINE_AA, 2);
  }
  const auto chain = [&](const std::vector<int>& c, const cv::Scalar& colour) {
    for (size_t i = 1; i < c.size(); ++i)
      cv::line(img, px(mesh.vertices[static_cast<size_t>(c[i - 1])]),
               px(mesh.vertices[static_cast<size_t>(c[i])]), colour, 2, cv::LINE_AA);
  };
  chain(eye.upper_margin, cv::Scalar(0, 200, 0));
  chain(eye.lower_margin, cv::Scalar(0, 220, 255));
  for (const Eigen::Vector3d& c : {med, lat}) {
    const cv::Point2d p = px(c);
    cv::rectangle(img, cv::Point2d(p.x - 5, p.y - 5), cv::Point2d(p.x + 5, p.y + 5),
                  cv::Scalar(255, 0, 255), 2);
  }
  // The muscles, from the rig definition written.
  const Json def = Json::parse(DumpJson(placed.rig_definition));
  const JsonView muscles(def["muscles"], "rig_def.json", "muscles");
  const std::string side = right ? "right" : "left";
  for (const JsonView& m : muscles.Elements()) {
    const std::string name = m.Get("name").String();
    if (name.rfind(side, 0) != 0) continue;
    const bool upper = name.find("upper") != std::string::npos;
    const cv::Scalar colour = upper ? cv::Scalar(255, 160, 60) : cv::Scalar(60, 160, 255);
    const Eigen::Vector3d v0 = Vec(m.Get("v0")), v1 = Vec(m.Get("v1"));
    if (m.Has("center")) {
      const Eigen::Vector3d c = Vec(m.Get("center"));
      const JsonView axes = m.Get("axes");
      const Eigen::Vector3d ax = Vec(axes.At(0)), ay = Vec(axes.At(1));
      for (const auto& [radii, thick] :
           {std::pair{Vec(m.Get("inner_radii")), 2}, {Vec(m.Get("outer_radii")), 1}}) {
        std::vector<cv::Point> ring;
        for (int k = 0; k < 96; ++k) {
          const double t = 2 * 3.14159265358979 * k / 96;
          const cv::Point2d p = px(c + radii.x() * std::cos(t) * ax + radii.y() * std::sin(t) * ay);
          ring.emplace_back(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
        }
        cv::polylines(img, ring, true, colour, thick, cv::LINE_AA);
      }
    }
    const Eigen::Vector3d pull = (v1 - v0).normalized();
    const Eigen::Vector3d on_screen = pull - pull.dot(fw) * fw;
    cv::arrowedLine(img, px(v0), px(v0 + 0.25 * w * on_screen.normalized() * on_screen.norm()),
                    colour, 2, cv::LINE_AA, 0, 0.2);
    const cv::Point2d f = px(Vec(m.Get("feature_point")));
    cv::circle(img, f, 7, cv::Scalar(0, 0, 255), 2, cv::LINE_AA);
  }
  const std::string legend[] = {
      side + " eye (" + eye.opening +
          "): green upper margin, yellow lower, magenta canthi, red "
          "feature points (the lids' tips)",
      "muscles, blue upper and orange lower: inner ellipsoid (thick) and outer (thin) through the "
      "centre, the pull (arrow)"};
  for (int k = 0; k < 2; ++k)
    cv::putText(img, legend[k], cv::Point(10, height - 32 + 20 * k), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  return img;
}

}  // namespace lidcal::cli
