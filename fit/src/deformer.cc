#include "lidcal/fit/deformer.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "lidcal/core/error.h"

namespace lidcal::fit {

ObjMesh ParseObj(std::string_view text, const std::string& name) {
  ObjMesh mesh;
  size_t start = 0;
  size_t line_no = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string line(text.substr(start, end - start));
    if (!line.empty() && line.back() == '\r') line.pop_back();
    ++line_no;
    if (line.size() > 2 && line[0] == 'v' && (line[1] == ' ' || line[1] == '\t')) {
      std::istringstream s(line.substr(2));
      s.imbue(std::locale::classic());
      float x, y, z;
      if (!(s >> x >> y >> z) || !std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
        throw InputError(name, "line " + std::to_string(line_no),
                         "expected \"v x y z\" with three finite numbers");
      }
      mesh.vertex_lines.push_back(mesh.lines.size());
      mesh.positions.insert(mesh.positions.end(), {x, y, z});
    }
    mesh.lines.push_back(std::move(line));
    start = end + 1;
  }
  if (mesh.positions.empty()) throw InputError(name, "", "no vertex (\"v\" line) in the OBJ file");
  return mesh;
}

std::vector<std::uint32_t> ObjTriangles(const ObjMesh& mesh, const std::string& name) {
  std::vector<std::uint32_t> tri;
  const long n = static_cast<long>(mesh.vertex_count());
  for (size_t li = 0; li < mesh.lines.size(); ++li) {
    const std::string& line = mesh.lines[li];
    if (line.size() < 2 || line[0] != 'f' || (line[1] != ' ' && line[1] != '\t')) continue;
    std::istringstream s(line.substr(2));
    std::vector<std::uint32_t> poly;
    for (std::string tok; s >> tok;) {
      long v = 0;
      try {
        v = std::stol(tok.substr(0, tok.find('/')));
      } catch (const std::exception&) {
        throw InputError(name, "line " + std::to_string(li + 1), "malformed face \"" + tok + "\"");
      }
      if (v < 0) v = n + v + 1;
      if (v < 1 || v > n)
        throw InputError(name, "line " + std::to_string(li + 1),
                         "face index " + tok + " outside the " + std::to_string(n) + " vertices");
      poly.push_back(static_cast<std::uint32_t>(v - 1));
    }
    for (size_t k = 1; k + 1 < poly.size(); ++k) {
      tri.push_back(poly[0]);
      tri.push_back(poly[k]);
      tri.push_back(poly[k + 1]);
    }
  }
  return tri;
}

std::string WriteObj(const ObjMesh& mesh, const std::vector<float>& positions) {
  std::string out;
  out.reserve(mesh.lines.size() * 32);
  size_t v = 0;
  char buf[96];
  for (size_t i = 0; i < mesh.lines.size(); ++i) {
    if (v < mesh.vertex_lines.size() && mesh.vertex_lines[v] == i) {
      // Any extra values on the line (vertex colours) are kept after x y z.
      std::istringstream s(mesh.lines[i].substr(2));
      s.imbue(std::locale::classic());
      float skip;
      s >> skip >> skip >> skip;
      std::string rest;
      std::getline(s, rest);
      std::snprintf(buf, sizeof(buf), "v %.7g %.7g %.7g", static_cast<double>(positions[3 * v]),
                    static_cast<double>(positions[3 * v + 1]),
                    static_cast<double>(positions[3 * v + 2]));
      out += buf;
      out += rest;
      ++v;
    } else {
      out += mesh.lines[i];
    }
    out += '\n';
  }
  return out;
}

bool DeformerOptions::IsValid(std::string* why) const {
  if (!(lid_thickness_mm >= 0 && lid_thickness_mm < 10)) {
    if (why) *why = "lid_thickness_mm must be in [0, 10)";
    return false;
  }
  if (!(shell_tolerance_mm > 0 && shell_tolerance_mm < 5)) {
    if (why) *why = "shell_tolerance_mm must be in (0, 5)";
    return false;
  }
  return true;
}

Deformer::Deformer(const Rig& rig, const std::vector<float>& rest_xyz,
                   const DeformerOptions& options)
    : rig_(rig), options_(options), rest_(rest_xyz) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("DeformerOptions: " + why);
  for (const FittedMuscle& m : rig_.muscles) {
    Field f;
    for (size_t v = 0; v < vertex_count(); ++v) {
      const double p[3] = {rest_[3 * v], rest_[3 * v + 1], rest_[3 * v + 2]};
      double d[3];
      if (!MuscleField<double>(m.def.geometry, p, d)) continue;
      if (d[0] == 0 && d[1] == 0 && d[2] == 0) continue;
      const auto index = static_cast<std::uint32_t>(v);
      if (f.runs.empty() || f.runs.back().first + f.runs.back().count != index) {
        f.runs.push_back({index, 0, static_cast<std::uint32_t>(f.d.size())});
      }
      ++f.runs.back().count;
      ++f.vertices;
      f.d.insert(f.d.end(),
                 {static_cast<float>(d[0]), static_cast<float>(d[1]), static_cast<float>(d[2])});
    }
    fields_.push_back(std::move(f));
  }
  if (!options_.project_to_eyeball) return;
  std::vector<bool> moved(vertex_count(), false);
  for (const Field& f : fields_) {
    for (const Run& run : f.runs) {
      for (std::uint32_t v = run.first; v < run.first + run.count; ++v) moved[v] = true;
    }
  }
  for (const auto& eye : {rig_.right_eyeball, rig_.left_eyeball}) {
    if (!eye) continue;
    // In the mesh's units.
    const double shell = (eye->radius_mm + options_.lid_thickness_mm) / rig_.mm_per_unit;
    const double tolerance = options_.shell_tolerance_mm / rig_.mm_per_unit;
    for (size_t v = 0; v < vertex_count(); ++v) {
      if (!moved[v]) continue;
      const Eigen::Vector3d p(rest_[3 * v], rest_[3 * v + 1], rest_[3 * v + 2]);
      if (std::abs((p - eye->center).norm() - shell) > tolerance) continue;
      shell_.push_back({static_cast<std::uint32_t>(v), static_cast<float>(eye->center[0]),
                        static_cast<float>(eye->center[1]), static_cast<float>(eye->center[2]),
                        static_cast<float>(shell)});
    }
  }
}

std::vector<float> Deformer::UnitField(size_t m) const {
  if (m >= fields_.size()) throw std::out_of_range("Deformer::UnitField: no such muscle");
  std::vector<float> out(rest_.size(), 0.0f);
  const Field& f = fields_[m];
  for (const Run& r : f.runs) {
    std::copy(f.d.begin() + r.offset, f.d.begin() + r.offset + 3 * r.count,
              out.begin() + 3 * static_cast<std::ptrdiff_t>(r.first));
  }
  return out;
}

std::vector<size_t> Deformer::MovedVertexCounts() const {
  std::vector<size_t> n;
  for (const Field& f : fields_) n.push_back(f.vertices);
  return n;
}

bool Deformer::Deform(double gaze_deg, float* out) const {
  std::memcpy(out, rest_.data(), rest_.size() * sizeof(float));
  bool any_clamped = false;
  for (size_t m = 0; m < fields_.size(); ++m) {
    bool clamped = false;
    const auto k = static_cast<float>(Rig::K(rig_.muscles[m], gaze_deg, &clamped));
    any_clamped = any_clamped || clamped;
    if (k == 0) continue;
    const Field& f = fields_[m];
    for (const Run& run : f.runs) {
      float* __restrict o = out + 3 * static_cast<size_t>(run.first);
      const float* __restrict d = f.d.data() + run.offset;
      const size_t n = 3 * static_cast<size_t>(run.count);
      for (size_t i = 0; i < n; ++i) o[i] += k * d[i];
    }
  }
  for (const ShellVertex& s : shell_) {
    float* o = out + 3 * static_cast<size_t>(s.index);
    const float dx = o[0] - s.cx, dy = o[1] - s.cy, dz = o[2] - s.cz;
    const float r = std::sqrt(dx * dx + dy * dy + dz * dz);
    if (r <= 0) continue;
    const float scale = s.radius / r;
    o[0] = s.cx + dx * scale;
    o[1] = s.cy + dy * scale;
    o[2] = s.cz + dz * scale;
  }
  return any_clamped;
}

void DeformDirect(const Rig& rig, const std::vector<float>& rest, double gaze_deg, float* out) {
  std::vector<double> k;
  for (const FittedMuscle& m : rig.muscles) k.push_back(Rig::K(m, gaze_deg));
  for (size_t v = 0; v < rest.size() / 3; ++v) {
    const double p[3] = {rest[3 * v], rest[3 * v + 1], rest[3 * v + 2]};
    double sum[3] = {p[0], p[1], p[2]};
    for (size_t m = 0; m < rig.muscles.size(); ++m) {
      double d[3];
      if (!MuscleField<double>(rig.muscles[m].def.geometry, p, d)) continue;
      for (int c = 0; c < 3; ++c) sum[c] += k[m] * d[c];
    }
    for (int c = 0; c < 3; ++c) out[3 * v + static_cast<size_t>(c)] = static_cast<float>(sum[c]);
  }
}

}  // namespace lidcal::fit
