#include "lidcal/place/checks.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "lidcal/fit/deformer.h"

namespace lidcal::place {

std::vector<fit::Observation> DyObservations(const MeasuredDy& measured) {
  std::vector<fit::Observation> obs;
  for (const auto& [muscle, rows] : measured)
    for (const auto& [gaze, dy] : rows) {
      fit::Observation o;
      o.muscle = muscle;
      o.gaze_deg = gaze;
      o.d_mm = {0, dy};
      o.has_x = false;
      obs.push_back(o);
    }
  return obs;
}

PlacementCheck CheckPlacement(const fit::Rig& rig, const MeshTopology& mesh,
                              const PlaceResult& placed, const MeasuredDy& measured_dy_mm) {
  PlacementCheck out;
  const double mpu = rig.mm_per_unit;
  std::vector<float> rest;
  for (const Eigen::Vector3d& v : mesh.vertices)
    rest.insert(rest.end(),
                {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())});
  const fit::Deformer deformer(rig, rest);
  out.gaze_lo_deg = 1e9;
  out.gaze_hi_deg = -1e9;
  for (const fit::FittedMuscle& m : rig.muscles)
    for (const fit::TableRow& r : m.table) {
      out.gaze_lo_deg = std::min(out.gaze_lo_deg, r.gaze_deg);
      out.gaze_hi_deg = std::max(out.gaze_hi_deg, r.gaze_deg);
    }
  std::vector<double> angles;
  for (double g = std::ceil(out.gaze_lo_deg); g <= out.gaze_hi_deg + 1e-9; g += 1)
    angles.push_back(g);
  for (const auto& [name, rows] : measured_dy_mm)
    for (const auto& row : rows) angles.push_back(row.first);
  std::sort(angles.begin(), angles.end());
  angles.erase(std::unique(angles.begin(), angles.end()), angles.end());
  const Eigen::Vector3d up = placed.head_up;
  std::vector<float> moved(rest.size());
  const auto pos = [&](const std::vector<float>& p, int v) {
    return Eigen::Vector3d(p[3 * static_cast<size_t>(v)], p[3 * static_cast<size_t>(v) + 1],
                           p[3 * static_cast<size_t>(v) + 2]);
  };
  struct Lid {
    std::string muscle;
    const std::vector<int>* chain;
    int tip;
    const PlacedEye* eye;
  };
  std::vector<Lid> lids;
  for (const bool right : {true, false}) {
    const PlacedEye& e = right ? placed.right : placed.left;
    const std::string side = right ? "right" : "left";
    lids.push_back({side + "_upper", &e.upper_margin, e.upper_tip, &e});
    lids.push_back({side + "_lower", &e.lower_margin, e.lower_tip, &e});
  }
  // Vertices any muscle moves: the lid.
  std::set<int> lid_vertices;
  for (size_t m = 0; m < rig.muscles.size(); ++m) {
    const std::vector<float> f = deformer.UnitField(m);
    for (size_t v = 0; v < f.size() / 3; ++v)
      if (f[3 * v] != 0 || f[3 * v + 1] != 0 || f[3 * v + 2] != 0)
        lid_vertices.insert(static_cast<int>(v));
  }
  for (const Lid& lid : lids) {
    LidCheck c;
    c.muscle = lid.muscle;
    const fit::FittedMuscle* fm = nullptr;
    for (const fit::FittedMuscle& m : rig.muscles)
      if (m.def.name == lid.muscle) fm = &m;
    if (fm) {
      for (const int v : *lid.chain)
        c.feature_on_margin =
            c.feature_on_margin ||
            (mesh.vertices[static_cast<size_t>(v)] - fm->def.feature_point).norm() <=
                1e-9 * (1 + fm->def.feature_point.norm());
    }
    out.lids.push_back(c);
  }
  out.eyes = {{"right", 0, 0}, {"left", 0, 0}};
  for (const double g : angles) {
    deformer.Deform(g, moved.data());
    for (size_t k = 0; k < lids.size(); ++k) {
      const Lid& lid = lids[k];
      LidCheck& c = out.lids[k];
      const double tip_dy = (pos(moved, lid.tip) - pos(rest, lid.tip)).dot(up) * mpu;
      for (const auto& [name, rows] : measured_dy_mm) {
        if (name != lid.muscle) continue;
        for (const auto& [gaze, dy] : rows)
          if (gaze == g) c.dy_error_mm = std::max(c.dy_error_mm, std::abs(tip_dy - dy));
      }
      const std::vector<int>& chain = *lid.chain;
      for (size_t i = 0; i < chain.size(); ++i) {
        const Eigen::Vector3d d = (pos(moved, chain[i]) - pos(rest, chain[i])) * mpu;
        if (d.dot(up) * tip_dy < -1e-9) ++c.against_tip;
        if (i > 0 && i + 1 < chain.size()) {
          const Eigen::Vector3d a = (pos(moved, chain[i - 1]) - pos(rest, chain[i - 1])) * mpu;
          const Eigen::Vector3d b = (pos(moved, chain[i + 1]) - pos(rest, chain[i + 1])) * mpu;
          const double spike = (d - 0.5 * (a + b)).norm();
          if (spike > c.largest_spike_mm) {
            c.largest_spike_mm = spike;
            c.largest_spike_vertex = chain[i];
            c.largest_spike_gaze_deg = g;
          }
        }
      }
    }
    for (const bool right : {true, false}) {
      const PlacedEye& e = right ? placed.right : placed.left;
      EyeCheck& ec = out.eyes[right ? 0 : 1];
      const double r = e.eyeball_radius - 1e-6 / mpu;
      for (const int v : lid_vertices)
        if ((pos(moved, v) - e.eyeball_center).norm() < r &&
            (pos(rest, v) - e.eyeball_center).norm() >= r)
          ++ec.inside_eyeball;
      // The fissure: at every upper margin vertex, the lower margin below it.
      const Eigen::Vector3d x = placed.head_x;
      std::vector<std::pair<double, double>> lower;
      for (const int v : e.lower_margin)
        lower.emplace_back(pos(moved, v).dot(x), pos(moved, v).dot(up));
      std::sort(lower.begin(), lower.end());
      bool inverted = false;
      for (size_t i = 1; i + 1 < e.upper_margin.size(); ++i) {
        const Eigen::Vector3d p = pos(moved, e.upper_margin[i]);
        const double px = p.dot(x);
        const auto it = std::lower_bound(lower.begin(), lower.end(), std::make_pair(px, -1e300));
        if (it == lower.begin() || it == lower.end()) continue;
        const auto& [x1, y1] = *it;
        const auto& [x0, y0] = *(it - 1);
        const double yl = x1 > x0 ? y0 + (y1 - y0) * (px - x0) / (x1 - x0) : y0;
        inverted = inverted || p.dot(up) <= yl;
      }
      ec.inverted += inverted ? 1 : 0;
    }
  }
  return out;
}

}  // namespace lidcal::place
