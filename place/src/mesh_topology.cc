#include "lidcal/place/mesh_topology.h"

#include <cmath>
#include <locale>
#include <sstream>

#include "lidcal/core/error.h"

namespace lidcal::place {

MeshTopology ParseObjTopology(std::string_view text, const std::string& name) {
  MeshTopology mesh;
  int group = -1;
  size_t start = 0, line_no = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string line(text.substr(start, end - start));
    start = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.size() < 2 || (line[1] != ' ' && line[1] != '\t')) continue;
    const std::string where = "line " + std::to_string(line_no);
    std::istringstream s(line.substr(2));
    s.imbue(std::locale::classic());
    if (line[0] == 'v') {
      double x, y, z;
      if (!(s >> x >> y >> z) || !std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
        throw InputError(name, where, "expected \"v x y z\" with three finite numbers");
      mesh.vertices.emplace_back(x, y, z);
    } else if (line[0] == 'f') {
      std::vector<int> face;
      std::string token;
      while (s >> token) {
        const std::string head = token.substr(0, token.find('/'));
        long long k = 0;
        try {
          size_t used = 0;
          k = std::stoll(head, &used);
          if (used != head.size()) throw std::invalid_argument(head);
        } catch (const std::exception&) {
          throw InputError(name, where, "face vertex \"" + token + "\" is not an index");
        }
        const long long n = static_cast<long long>(mesh.vertices.size());
        const long long index = k > 0 ? k - 1 : n + k;
        if (k == 0 || index < 0 || index >= n)
          throw InputError(
              name, where,
              "face vertex " + head + " out of range (" + std::to_string(n) + " vertices so far)");
        face.push_back(static_cast<int>(index));
      }
      if (face.size() < 3) throw InputError(name, where, "a face needs at least 3 vertices");
      if (group < 0) {
        mesh.groups.emplace_back();
        group = 0;
      }
      mesh.faces.push_back(std::move(face));
      mesh.face_group.push_back(group);
    } else if (line[0] == 'g' || line[0] == 'o') {
      std::string g;
      std::getline(s >> std::ws, g);
      while (!g.empty() && (g.back() == ' ' || g.back() == '\t')) g.pop_back();
      group = -1;
      for (size_t i = 0; i < mesh.groups.size(); ++i)
        if (mesh.groups[i] == g) group = static_cast<int>(i);
      if (group < 0) {
        mesh.groups.push_back(g);
        group = static_cast<int>(mesh.groups.size()) - 1;
      }
    }
  }
  if (mesh.faces.empty()) throw InputError(name, "", "no face (\"f\" line) in the OBJ file");
  return mesh;
}

}  // namespace lidcal::place
