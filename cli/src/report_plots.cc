#include "report_plots.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <sstream>

#include "report_html.h"

namespace lidcal::cli {
namespace {

// One plot's frame: gaze (deg) across, a value up, 300 x 180 px, the value
// range padded by a tenth; X clamps to the gaze range.
struct PlotFrame {
  double gmin = -20, gmax = 20, vmin = 0, vmax = 0, pad = 0;
  static constexpr double w = 300, h = 180, l = 40, b = 25;

  // Widens the ranges to a point with its ± error bar (2° beside it).
  void Cover(double gaze_deg, double v, double sigma) {
    gmin = std::min(gmin, gaze_deg - 2);
    gmax = std::max(gmax, gaze_deg + 2);
    vmin = std::min(vmin, v - sigma);
    vmax = std::max(vmax, v + sigma);
  }
  void Pad() {
    pad = 0.1 * std::max(0.5, vmax - vmin);
    vmin -= pad;
    vmax += pad;
  }
  double X(double g) const {
    return l + (std::clamp(g, gmin, gmax) - gmin) / (gmax - gmin) * (w - l - 5);
  }
  double Y(double v) const { return 5 + (vmax - v) / (vmax - vmin) * (h - b - 5); }

  // The svg element, the axes' box and the zero line.
  void Open(std::ostringstream& s) const {
    s << "<svg viewBox=\"0 0 " << w << " " << h << "\" width=\"" << w << "\" height=\"" << h
      << "\" role=\"img\"><rect x=\"" << l << "\" y=\"5\" width=\"" << (w - l - 5) << "\" height=\""
      << (h - b - 5) << "\" fill=\"#fafafa\" stroke=\"#999\"/>";
    s << "<line x1=\"" << l << "\" x2=\"" << (w - 5) << "\" y1=\"" << Y(0) << "\" y2=\"" << Y(0)
      << "\" stroke=\"#ccc\"/>";
  }
  // The gaze ticks, the value range's two labels (and a 0 label), and the end.
  void Close(std::ostringstream& s, std::initializer_list<double> ticks, bool zero_label) const {
    for (double tick : ticks) {
      s << "<text x=\"" << X(tick) << "\" y=\"" << (h - 8) << "\" font-size=\"10\" "
        << "text-anchor=\"middle\">" << Num(tick, tick == std::round(tick) ? 0 : 1) << "°</text>";
    }
    s << "<text x=\"2\" y=\"" << Y(vmax - pad) + 4 << "\" font-size=\"10\">" << Num(vmax - pad, 2)
      << "</text><text x=\"2\" y=\"" << Y(vmin + pad) << "\" font-size=\"10\">"
      << Num(vmin + pad, 2) << "</text>";
    if (zero_label) s << "<text x=\"2\" y=\"" << Y(0) + 4 << "\" font-size=\"10\">0</text>";
    s << "</svg>";
  }
};

}  // namespace

std::string KPlot(const JsonView& muscle) {
  std::vector<double> g, k, ks;
  for (const JsonView& row : muscle.Get("table").Elements()) {
    g.push_back(row.Get("gaze_deg").Number());
    k.push_back(row.Get("k").Number());
    ks.push_back(row.Has("k_sigma") ? row.Get("k_sigma").Number() : 0.0);
  }
  if (g.empty()) return "";
  PlotFrame f;
  for (size_t i = 0; i < g.size(); ++i) f.Cover(g[i], k[i], ks[i]);
  f.Pad();
  std::ostringstream s;
  f.Open(s);
  s << "<polyline fill=\"none\" stroke=\"#1565c0\" stroke-width=\"1.5\" points=\"";
  for (size_t i = 0; i < g.size(); ++i) s << f.X(g[i]) << "," << f.Y(k[i]) << " ";
  s << "\"/>";
  for (size_t i = 0; i < g.size(); ++i) {
    s << "<line x1=\"" << f.X(g[i]) << "\" x2=\"" << f.X(g[i]) << "\" y1=\"" << f.Y(k[i] - ks[i])
      << "\" y2=\"" << f.Y(k[i] + ks[i]) << "\" stroke=\"#c62828\" stroke-width=\"2\"/>";
    s << "<circle cx=\"" << f.X(g[i]) << "\" cy=\"" << f.Y(k[i]) << "\" r=\"3\" fill=\"#c62828\"/>";
  }
  f.Close(s, {-15.0, 0.0, 15.0}, false);
  return s.str();
}

std::string DisplacementPlot(const std::vector<DisplacementPoint>& points,
                             const std::vector<std::pair<double, double>>& curve) {
  PlotFrame f;
  for (const DisplacementPoint& p : points) f.Cover(p.gaze_deg, p.dy_mm, p.sigma_mm);
  for (const auto& [g, dy] : curve) {
    f.vmin = std::min(f.vmin, dy);
    f.vmax = std::max(f.vmax, dy);
  }
  f.Pad();
  std::ostringstream s;
  f.Open(s);
  if (!curve.empty()) {
    // The rig's prediction, flat beyond its table (clamped), to the plot's edges.
    s << "<polyline class=\"prediction\" fill=\"none\" stroke=\"#1565c0\" stroke-width=\"1.5\" "
         "points=\""
      << f.X(f.gmin) << "," << f.Y(curve.front().second) << " ";
    for (const auto& [g, dy] : curve) s << f.X(g) << "," << f.Y(dy) << " ";
    s << f.X(f.gmax) << "," << f.Y(curve.back().second) << "\"/>";
  }
  for (const DisplacementPoint& p : points) {
    const std::string colour = p.validation ? "#ef6c00" : "#c62828";
    s << "<line x1=\"" << f.X(p.gaze_deg) << "\" x2=\"" << f.X(p.gaze_deg) << "\" y1=\""
      << f.Y(p.dy_mm - p.sigma_mm) << "\" y2=\"" << f.Y(p.dy_mm + p.sigma_mm) << "\" stroke=\""
      << colour << "\" stroke-width=\"2\"/>";
    if (p.validation) {
      s << "<rect class=\"validation\" x=\"" << f.X(p.gaze_deg) - 3.5 << "\" y=\""
        << f.Y(p.dy_mm) - 3.5 << "\" width=\"7\" height=\"7\" fill=\"white\" stroke=\"" << colour
        << "\" stroke-width=\"1.5\"/>";
    } else {
      s << "<circle class=\"measured\" cx=\"" << f.X(p.gaze_deg) << "\" cy=\"" << f.Y(p.dy_mm)
        << "\" r=\"3\" fill=\"" << colour << "\"/>";
    }
  }
  f.Close(s, {-15.0, -7.5, 0.0, 7.5, 15.0}, true);
  return s.str();
}

}  // namespace lidcal::cli
