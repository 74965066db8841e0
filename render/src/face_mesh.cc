#include "lidcal/render/face_mesh.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>

#include "lidcal/render/sample_rig.h"
#include "random.h"

namespace lidcal::render {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kEyeX = 31.5, kEyeRadius = 12.0;
constexpr double kFaceX = 55, kFaceBottom = -25, kFaceTop = 30;

struct P2 {
  double x, y;
};

// One eye's fissure in its own frame: u lateral (mm from the eye centre's
// column, away from the nose), y up.
struct Fissure {
  double width, upper, lower, lift, medial_y = -0.5, apex_shift = 1.5;
  double BaseY(double u) const { return medial_y + lift * (u + 0.5 * width) / width; }
  // 0 at the canthi, 1 at the apex `s`.
  double Bump(double u, double s) const {
    const double h = 0.5 * width;
    const double xi = u < s ? (u - s) / (h + s) : (u - s) / (h - s);
    return std::pow(std::max(0.0, 1 - xi * xi), 0.75);
  }
  double UpperY(double u) const {
    const double s = -apex_shift;  // the upper apex a little medial
    return BaseY(u) + (upper - BaseY(s)) * Bump(u, s);
  }
  double LowerY(double u) const {
    const double s = apex_shift;  // the lower apex a little lateral
    return BaseY(u) - (lower + BaseY(s)) * Bump(u, s);
  }
};

Fissure FissureOf(const std::string& shape) {
  if (shape == "narrow") return {28, 3.4, 3.6, 2.0};
  if (shape == "round") return {27, 6.2, 6.0, 0.5};
  if (shape == "hooded") return {30, 4.0, 4.8, 1.0};
  return {30, 4.8, 5.0, 1.0};  // base
}

// Points along a curve y(u), u from a to b, evenly spaced in arc length, both
// ends included.
template <typename F>
std::vector<P2> ArcSamples(F y, double a, double b, int n) {
  const int fine = 4000;
  std::vector<P2> p(fine + 1);
  std::vector<double> s(fine + 1, 0);
  for (int k = 0; k <= fine; ++k) {
    const double u = a + (b - a) * k / fine;
    p[static_cast<size_t>(k)] = {u, y(u)};
    if (k > 0)
      s[static_cast<size_t>(k)] =
          s[static_cast<size_t>(k - 1)] +
          std::hypot(p[static_cast<size_t>(k)].x - p[static_cast<size_t>(k - 1)].x,
                     p[static_cast<size_t>(k)].y - p[static_cast<size_t>(k - 1)].y);
  }
  std::vector<P2> out;
  size_t k = 0;
  for (int i = 0; i < n; ++i) {
    const double target = s.back() * i / (n - 1);
    while (k + 1 < s.size() && s[k + 1] < target) ++k;
    const size_t k1 = std::min(k + 1, s.size() - 1);
    const double f = s[k1] > s[k] ? (target - s[k]) / (s[k1] - s[k]) : 0;
    out.push_back({p[k].x + f * (p[k1].x - p[k].x), p[k].y + f * (p[k1].y - p[k].y)});
  }
  return out;
}

// Where the ray from `o` through `p` leaves the rectangle [x0, x1] × [y0, y1].
P2 RayToBox(P2 o, P2 p, double x0, double x1, double y0, double y1) {
  const double dx = p.x - o.x, dy = p.y - o.y;
  double t = 1e30;
  if (dx > 1e-12) t = std::min(t, (x1 - o.x) / dx);
  if (dx < -1e-12) t = std::min(t, (x0 - o.x) / dx);
  if (dy > 1e-12) t = std::min(t, (y1 - o.y) / dy);
  if (dy < -1e-12) t = std::min(t, (y0 - o.y) / dy);
  return {o.x + t * dx, o.y + t * dy};
}

double FaceZ(double x, double y, const Fissure& f, bool hooded) {
  double z = SampleFaceZ(x, y);
  if (!hooded) return z;
  // A fold of skin over the upper lid, coming forward 2.5 mm some 3.5 mm above
  // the margin.
  for (const double ex : {-kEyeX, kEyeX}) {
    const double u = ex < 0 ? ex - x : x - ex;  // lateral positive
    const double along = 1 - SmoothStep(0.35 * f.width, 0.7 * f.width, std::abs(u));
    const double above = y - f.UpperY(std::clamp(u, -0.5 * f.width, 0.5 * f.width)) - 3.5;
    z += 2.5 * along * std::exp(-above * above / 4.0);
  }
  return z;
}

std::string Num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", std::abs(v) < 5e-12 ? 0.0 : v);
  return b;
}

}  // namespace

bool FaceMeshSpec::IsValid(std::string* why) const {
  const auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (vertices < 2000 || vertices > 400000) return fail("vertices: must be in [2000, 400000]");
  if (eye_shape != "base" && eye_shape != "narrow" && eye_shape != "round" && eye_shape != "hooded")
    return fail("eye_shape: must be base, narrow, round or hooded");
  if (units != "mm" && units != "cm" && units != "m") return fail("units: must be mm, cm or m");
  for (const double a : {yaw_deg, pitch_deg, roll_deg})
    if (!std::isfinite(a) || std::abs(a) > 80) return fail("yaw/pitch/roll: must be within ±80°");
  return true;
}

FaceMesh MakeFaceMesh(const FaceMeshSpec& spec) {
  std::string why;
  if (!spec.IsValid(&why)) throw std::invalid_argument("face mesh spec: " + why);
  const Fissure fis = FissureOf(spec.eye_shape);
  const bool hooded = spec.eye_shape == "hooded";
  // Ring mesh per eye: ns margin samples around, nr rings out to the half face.
  int ns = static_cast<int>(std::lround(std::sqrt(1.5 * spec.vertices)));
  ns += ns % 2;
  const int nr = std::max(8, ns / 3);
  const int half = ns / 2;

  // The margin loop in the eye's own frame: the upper chain medial → lateral
  // (half + 1 samples), then the lower chain lateral → medial without the canthi.
  const double h = 0.5 * fis.width;
  const std::vector<P2> up = ArcSamples([&](double u) { return fis.UpperY(u); }, -h, h, half + 1);
  const std::vector<P2> lo = ArcSamples([&](double u) { return fis.LowerY(u); }, -h, h, half + 1);
  std::vector<P2> loop(up.begin(), up.end());
  for (int k = half - 1; k >= 1; --k) loop.push_back(lo[static_cast<size_t>(k)]);
  const P2 centre{0, 0.5 * (fis.UpperY(0) + fis.LowerY(0))};

  const double mm_per_unit = spec.units == "cm" ? 10 : spec.units == "m" ? 1000 : 1;
  const double cy = std::cos(spec.yaw_deg * kPi / 180), sy = std::sin(spec.yaw_deg * kPi / 180);
  const double cp = std::cos(spec.pitch_deg * kPi / 180), sp = std::sin(spec.pitch_deg * kPi / 180);
  const double cr = std::cos(spec.roll_deg * kPi / 180), sr = std::sin(spec.roll_deg * kPi / 180);
  const auto to_file = [&](double x, double y, double z) {
    const double x1 = cy * x + sy * z, z1 = -sy * x + cy * z;     // yaw about y
    const double y2 = cp * y - sp * z1, z2 = sp * y + cp * z1;    // pitch about x
    const double x3 = cr * x1 - sr * y2, y3 = sr * x1 + cr * y2;  // roll about z
    return std::array<double, 3>{x3 / mm_per_unit, y3 / mm_per_unit, z2 / mm_per_unit};
  };

  FaceMesh out;
  for (int a = 0; a < 3; ++a) {
    const std::array<double, 3> e = to_file(a == 0, a == 1, a == 2);
    for (int c = 0; c < 3; ++c)
      out.head_axes[static_cast<size_t>(a)][static_cast<size_t>(c)] =
          e[static_cast<size_t>(c)] * mm_per_unit;
  }
  std::vector<std::array<double, 3>> head;                // head-frame positions
  std::map<std::pair<long long, long long>, int> welded;  // seam vertices shared by both eyes
  const auto add = [&](double x, double y, bool seam) {
    if (seam) {
      const std::pair<long long, long long> key{std::llround(x * 1e6), std::llround(y * 1e6)};
      if (const auto it = welded.find(key); it != welded.end()) return it->second;
      welded[key] = static_cast<int>(head.size());
    }
    head.push_back({x, y, FaceZ(x, y, fis, hooded)});
    return static_cast<int>(head.size()) - 1;
  };
  std::vector<std::vector<int>> faces, caps[2];
  for (int e = 0; e < 2; ++e) {  // 0: right eye (image left), 1: left eye
    const double ex = e == 0 ? -kEyeX : kEyeX;
    const double lateral = e == 0 ? -1 : 1;  // the lateral direction in x
    const auto x_of = [&](double u) { return ex + lateral * u; };
    const double bx0 = e == 0 ? -kFaceX : 0, bx1 = e == 0 ? 0 : kFaceX;
    const P2 c{x_of(centre.x), centre.y};
    std::vector<std::vector<int>> grid(static_cast<size_t>(ns));
    for (int i = 0; i < ns; ++i) {
      const P2 m{x_of(loop[static_cast<size_t>(i)].x), loop[static_cast<size_t>(i)].y};
      const P2 b = RayToBox(c, m, bx0, bx1, kFaceBottom, kFaceTop);
      for (int j = 0; j <= nr; ++j) {
        const double r = std::pow(static_cast<double>(j) / nr, 1.6);
        const bool seam = j == nr && std::abs(b.x) < 1e-9;
        grid[static_cast<size_t>(i)].push_back(
            add(m.x + r * (b.x - m.x), m.y + r * (b.y - m.y), seam));
      }
    }
    FaceMeshEyeTruth& t = e == 0 ? out.right : out.left;
    for (int i = 0; i <= half; ++i) t.upper_margin.push_back(grid[static_cast<size_t>(i)][0]);
    t.lower_margin.push_back(grid[0][0]);
    for (int i = ns - 1; i >= half; --i) t.lower_margin.push_back(grid[static_cast<size_t>(i)][0]);
    // (lower_margin: medial canthus, the lower chain medial → lateral, the lateral canthus)
    for (int i = 0; i < ns; ++i) {
      const int i1 = (i + 1) % ns;
      for (int j = 0; j < nr; ++j) {
        faces.push_back({grid[static_cast<size_t>(i)][static_cast<size_t>(j)],
                         grid[static_cast<size_t>(i1)][static_cast<size_t>(j)],
                         grid[static_cast<size_t>(i1)][static_cast<size_t>(j + 1)],
                         grid[static_cast<size_t>(i)][static_cast<size_t>(j + 1)]});
      }
    }
    if (spec.closed) {
      const int cv = add(c.x, c.y, false);
      for (int i = 0; i < ns; ++i)
        caps[e].push_back(
            {cv, grid[static_cast<size_t>((i + 1) % ns)][0], grid[static_cast<size_t>(i)][0]});
    }
    const auto apex = [&](const std::vector<int>& chain, bool highest) {
      int best = chain[1];
      for (const int v : chain)
        if (highest ? head[static_cast<size_t>(v)][1] > head[static_cast<size_t>(best)][1]
                    : head[static_cast<size_t>(v)][1] < head[static_cast<size_t>(best)][1])
          best = v;
      return best;
    };
    t.upper_tip_vertex = apex(t.upper_margin, true);
    t.lower_tip_vertex = apex(t.lower_margin, false);
    const auto& med = head[static_cast<size_t>(t.upper_margin.front())];
    const auto& lat = head[static_cast<size_t>(t.upper_margin.back())];
    t.medial_canthus = to_file(med[0], med[1], med[2]);
    t.lateral_canthus = to_file(lat[0], lat[1], lat[2]);
    t.fissure_width_mm = std::hypot(std::hypot(med[0] - lat[0], med[1] - lat[1]), med[2] - lat[2]);
    t.eyeball_center = to_file(ex, 0, 0);
    t.eyeball_radius = kEyeRadius / mm_per_unit;
  }
  // Every face counter-clockwise seen from the camera (+z), so that its normal
  // points out of the face.
  const auto orient = [&](std::vector<int>& f) {
    double area = 0;
    for (size_t k = 0; k < f.size(); ++k) {
      const auto& a = head[static_cast<size_t>(f[k])];
      const auto& b = head[static_cast<size_t>(f[(k + 1) % f.size()])];
      area += a[0] * b[1] - b[0] * a[1];
    }
    if (area < 0) std::reverse(f.begin(), f.end());
  };
  std::string obj = "# lidcal face mesh: eye region with both eye openings, " + spec.eye_shape +
                    " eyes, " + spec.units + "\n";
  for (const auto& p : head) {
    const auto q = to_file(p[0], p[1], p[2]);
    obj += "v " + Num(q[0]) + " " + Num(q[1]) + " " + Num(q[2]) + "\n";
  }
  const auto write_faces = [&](std::vector<std::vector<int>>& list) {
    int k = 0;
    for (std::vector<int>& f : list) {
      orient(f);
      if (spec.triangles && f.size() == 4) {
        // Alternate the diagonal so that the triangulation has no bias.
        const bool alt = (k++ % 2) != 0;
        const std::array<std::array<int, 3>, 2> tri =
            alt ? std::array<std::array<int, 3>, 2>{{{f[0], f[1], f[3]}, {f[1], f[2], f[3]}}}
                : std::array<std::array<int, 3>, 2>{{{f[0], f[1], f[2]}, {f[0], f[2], f[3]}}};
        for (const auto& t : tri)
          obj += "f " + std::to_string(t[0] + 1) + " " + std::to_string(t[1] + 1) + " " +
                 std::to_string(t[2] + 1) + "\n";
        continue;
      }
      obj += "f";
      for (const int v : f) obj += " " + std::to_string(v + 1);
      obj += "\n";
    }
  };
  if (spec.closed) obj += "g face\n";
  write_faces(faces);
  if (spec.closed) {
    obj += "g right_eye\n";
    write_faces(caps[0]);
    obj += "g left_eye\n";
    write_faces(caps[1]);
  }
  out.face_obj = obj;
  out.vertex_count = static_cast<int>(head.size());

  // The eyeballs: UV spheres, 32 segments by 16 rings.
  std::string eyes = "# lidcal eyeballs: radius 12 mm, " + spec.units + "\n";
  int base = 0;
  for (int e = 0; e < 2; ++e) {
    const double ex = e == 0 ? -kEyeX : kEyeX;
    eyes += std::string("o eyeball_") + (e == 0 ? "right" : "left") + "\n";
    const int seg = 32, rings = 16;
    for (int r = 0; r <= rings; ++r) {
      const double th = kPi * r / rings;
      for (int s = 0; s < seg; ++s) {
        const double ph = 2 * kPi * s / seg;
        const auto q = to_file(ex + kEyeRadius * std::sin(th) * std::cos(ph),
                               kEyeRadius * std::cos(th), kEyeRadius * std::sin(th) * std::sin(ph));
        eyes += "v " + Num(q[0]) + " " + Num(q[1]) + " " + Num(q[2]) + "\n";
      }
    }
    for (int r = 0; r < rings; ++r)
      for (int s = 0; s < seg; ++s) {
        const int a = base + r * seg + s + 1, b = base + r * seg + (s + 1) % seg + 1;
        eyes += "f " + std::to_string(a) + " " + std::to_string(b) + " " + std::to_string(b + seg) +
                " " + std::to_string(a + seg) + "\n";
      }
    base += (rings + 1) * seg;
  }
  out.eyeballs_obj = eyes;

  const auto eye_json = [&](const FaceMeshEyeTruth& t) {
    return OrderedJson{
        {"medial_canthus", t.medial_canthus},     {"lateral_canthus", t.lateral_canthus},
        {"upper_tip_vertex", t.upper_tip_vertex}, {"lower_tip_vertex", t.lower_tip_vertex},
        {"upper_margin", t.upper_margin},         {"lower_margin", t.lower_margin},
        {"eyeball_center", t.eyeball_center},     {"eyeball_radius", t.eyeball_radius},
        {"fissure_width_mm", t.fissure_width_mm}};
  };
  out.truth = {{"format", "lidcal.face_mesh_truth/1"},
               {"spec",
                {{"vertices", spec.vertices},
                 {"eye_shape", spec.eye_shape},
                 {"triangles", spec.triangles},
                 {"units", spec.units},
                 {"yaw_deg", spec.yaw_deg},
                 {"pitch_deg", spec.pitch_deg},
                 {"roll_deg", spec.roll_deg},
                 {"closed", spec.closed}}},
               {"vertex_count", out.vertex_count},
               {"head_axes", out.head_axes},
               {"vertex_indices", "0-based, into face.obj"},
               {"right", eye_json(out.right)},
               {"left", eye_json(out.left)}};
  return out;
}

}  // namespace lidcal::render
