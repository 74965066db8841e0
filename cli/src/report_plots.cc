#include "report_plots.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "report_html.h"

namespace lidcal::cli {

std::string KPlot(const JsonView& muscle) {
  std::vector<double> g, k, ks;
  for (const JsonView& row : muscle.Get("table").Elements()) {
    g.push_back(row.Get("gaze_deg").Number());
    k.push_back(row.Get("k").Number());
    ks.push_back(row.Has("k_sigma") ? row.Get("k_sigma").Number() : 0.0);
  }
  if (g.empty()) return "";
  double gmin = -20, gmax = 20, kmin = 0, kmax = 0;
  for (size_t i = 0; i < g.size(); ++i) {
    gmin = std::min(gmin, g[i] - 2);
    gmax = std::max(gmax, g[i] + 2);
    kmin = std::min(kmin, k[i] - ks[i]);
    kmax = std::max(kmax, k[i] + ks[i]);
  }
  const double pad = 0.1 * std::max(0.5, kmax - kmin);
  kmin -= pad;
  kmax += pad;
  const double w = 300, h = 180, l = 40, b = 25;
  const auto X = [&](double v) { return l + (v - gmin) / (gmax - gmin) * (w - l - 5); };
  const auto Y = [&](double v) { return 5 + (kmax - v) / (kmax - kmin) * (h - b - 5); };
  std::ostringstream s;
  s << "<svg viewBox=\"0 0 " << w << " " << h << "\" width=\"" << w << "\" height=\"" << h
    << "\" role=\"img\"><rect x=\"" << l << "\" y=\"5\" width=\"" << (w - l - 5) << "\" height=\""
    << (h - b - 5) << "\" fill=\"#fafafa\" stroke=\"#999\"/>";
  s << "<line x1=\"" << l << "\" x2=\"" << (w - 5) << "\" y1=\"" << Y(0) << "\" y2=\"" << Y(0)
    << "\" stroke=\"#ccc\"/>";
  s << "<polyline fill=\"none\" stroke=\"#1565c0\" stroke-width=\"1.5\" points=\"";
  for (size_t i = 0; i < g.size(); ++i) s << X(g[i]) << "," << Y(k[i]) << " ";
  s << "\"/>";
  for (size_t i = 0; i < g.size(); ++i) {
    s << "<line x1=\"" << X(g[i]) << "\" x2=\"" << X(g[i]) << "\" y1=\"" << Y(k[i] - ks[i])
      << "\" y2=\"" << Y(k[i] + ks[i]) << "\" stroke=\"#c62828\" stroke-width=\"2\"/>";
    s << "<circle cx=\"" << X(g[i]) << "\" cy=\"" << Y(k[i]) << "\" r=\"3\" fill=\"#c62828\"/>";
  }
  for (double tick : {-15.0, 0.0, 15.0}) {
    s << "<text x=\"" << X(tick) << "\" y=\"" << (h - 8) << "\" font-size=\"10\" "
      << "text-anchor=\"middle\">" << Num(tick, 0) << "°</text>";
  }
  s << "<text x=\"2\" y=\"" << Y(kmax - pad) + 4 << "\" font-size=\"10\">" << Num(kmax - pad, 2)
    << "</text><text x=\"2\" y=\"" << Y(kmin + pad) << "\" font-size=\"10\">" << Num(kmin + pad, 2)
    << "</text></svg>";
  return s.str();
}

std::string DisplacementPlot(const std::vector<DisplacementPoint>& points,
                             const std::vector<std::pair<double, double>>& curve) {
  double gmin = -20, gmax = 20, ymin = 0, ymax = 0;
  for (const DisplacementPoint& p : points) {
    gmin = std::min(gmin, p.gaze_deg - 2);
    gmax = std::max(gmax, p.gaze_deg + 2);
    ymin = std::min(ymin, p.dy_mm - p.sigma_mm);
    ymax = std::max(ymax, p.dy_mm + p.sigma_mm);
  }
  for (const auto& [g, dy] : curve) {
    ymin = std::min(ymin, dy);
    ymax = std::max(ymax, dy);
  }
  const double pad = 0.1 * std::max(0.5, ymax - ymin);
  ymin -= pad;
  ymax += pad;
  const double w = 300, h = 180, l = 40, b = 25;
  const auto X = [&](double v) {
    return l + (std::clamp(v, gmin, gmax) - gmin) / (gmax - gmin) * (w - l - 5);
  };
  const auto Y = [&](double v) { return 5 + (ymax - v) / (ymax - ymin) * (h - b - 5); };
  std::ostringstream s;
  s << "<svg viewBox=\"0 0 " << w << " " << h << "\" width=\"" << w << "\" height=\"" << h
    << "\" role=\"img\"><rect x=\"" << l << "\" y=\"5\" width=\"" << (w - l - 5) << "\" height=\""
    << (h - b - 5) << "\" fill=\"#fafafa\" stroke=\"#999\"/>";
  s << "<line x1=\"" << l << "\" x2=\"" << (w - 5) << "\" y1=\"" << Y(0) << "\" y2=\"" << Y(0)
    << "\" stroke=\"#ccc\"/>";
  if (!curve.empty()) {
    // The rig's prediction, flat beyond its table (clamped), to the plot's edges.
    s << "<polyline class=\"prediction\" fill=\"none\" stroke=\"#1565c0\" stroke-width=\"1.5\" "
         "points=\""
      << X(gmin) << "," << Y(curve.front().second) << " ";
    for (const auto& [g, dy] : curve) s << X(g) << "," << Y(dy) << " ";
    s << X(gmax) << "," << Y(curve.back().second) << "\"/>";
  }
  for (const DisplacementPoint& p : points) {
    const std::string colour = p.validation ? "#ef6c00" : "#c62828";
    s << "<line x1=\"" << X(p.gaze_deg) << "\" x2=\"" << X(p.gaze_deg) << "\" y1=\""
      << Y(p.dy_mm - p.sigma_mm) << "\" y2=\"" << Y(p.dy_mm + p.sigma_mm) << "\" stroke=\""
      << colour << "\" stroke-width=\"2\"/>";
    if (p.validation) {
      s << "<rect class=\"validation\" x=\"" << X(p.gaze_deg) - 3.5 << "\" y=\"" << Y(p.dy_mm) - 3.5
        << "\" width=\"7\" height=\"7\" fill=\"white\" stroke=\"" << colour
        << "\" stroke-width=\"1.5\"/>";
    } else {
      s << "<circle class=\"measured\" cx=\"" << X(p.gaze_deg) << "\" cy=\"" << Y(p.dy_mm)
        << "\" r=\"3\" fill=\"" << colour << "\"/>";
    }
  }
  for (double tick : {-15.0, -7.5, 0.0, 7.5, 15.0}) {
    s << "<text x=\"" << X(tick) << "\" y=\"" << (h - 8) << "\" font-size=\"10\" "
      << "text-anchor=\"middle\">" << Num(tick, tick == std::round(tick) ? 0 : 1) << "°</text>";
  }
  s << "<text x=\"2\" y=\"" << Y(ymax - pad) + 4 << "\" font-size=\"10\">" << Num(ymax - pad, 2)
    << "</text><text x=\"2\" y=\"" << Y(ymin + pad) << "\" font-size=\"10\">" << Num(ymin + pad, 2)
    << "</text><text x=\"2\" y=\"" << Y(0) + 4 << "\" font-size=\"10\">0</text></svg>";
  return s.str();
}

}  // namespace lidcal::cli
