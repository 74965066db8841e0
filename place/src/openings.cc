#include "openings.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

namespace lidcal::place::detail {
namespace {

// Boundary loops of the faces in `faces`: edges used once, chained along the
// faces' winding. A vertex where the boundary branches ends the chain there.
std::vector<std::vector<int>> BoundaryLoops(const MeshTopology& mesh,
                                            const std::vector<int>& faces) {
  std::map<std::pair<int, int>, int> uses;       // undirected edge → count
  std::map<std::pair<int, int>, bool> directed;  // a → b as a face has it
  for (const int f : faces) {
    const std::vector<int>& p = mesh.faces[static_cast<size_t>(f)];
    for (size_t k = 0; k < p.size(); ++k) {
      const int a = p[k], b = p[(k + 1) % p.size()];
      if (a == b) continue;
      ++uses[{std::min(a, b), std::max(a, b)}];
      directed[{a, b}] = true;
    }
  }
  std::multimap<int, int> next;
  for (const auto& [e, n] : uses) {
    if (n != 1) continue;
    if (directed.count({e.first, e.second}))
      next.emplace(e.first, e.second);
    else
      next.emplace(e.second, e.first);
  }
  std::vector<std::vector<int>> loops;
  std::set<std::pair<int, int>> used;
  for (const auto& [a0, b0] : next) {
    if (used.count({a0, b0})) continue;
    std::vector<int> loop{a0};
    int a = a0, b = b0;
    bool closed = false;
    for (size_t guard = 0; guard <= next.size(); ++guard) {
      used.insert({a, b});
      if (b == a0) {
        closed = true;
        break;
      }
      loop.push_back(b);
      const auto range = next.equal_range(b);
      if (std::distance(range.first, range.second) != 1) break;  // branching or open
      a = b;
      b = range.first->second;
      if (used.count({a, b})) break;
    }
    if (closed && loop.size() >= 3) loops.push_back(std::move(loop));
  }
  return loops;
}

struct Shape {
  Eigen::Vector3d centroid, major, normal;
  double length = 0, width = 0;  // extents along the first two principal axes
};

Shape ShapeOf(const MeshTopology& mesh, const std::vector<int>& loop) {
  Shape s;
  s.centroid.setZero();
  for (const int v : loop) s.centroid += mesh.vertices[static_cast<size_t>(v)];
  s.centroid /= static_cast<double>(loop.size());
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  for (const int v : loop) {
    const Eigen::Vector3d d = mesh.vertices[static_cast<size_t>(v)] - s.centroid;
    c += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(c);
  s.major = eig.eigenvectors().col(2);
  const Eigen::Vector3d second = eig.eigenvectors().col(1);
  s.normal = eig.eigenvectors().col(0);
  double lo1 = 1e300, hi1 = -1e300, lo2 = 1e300, hi2 = -1e300;
  for (const int v : loop) {
    const Eigen::Vector3d d = mesh.vertices[static_cast<size_t>(v)] - s.centroid;
    lo1 = std::min(lo1, d.dot(s.major));
    hi1 = std::max(hi1, d.dot(s.major));
    lo2 = std::min(lo2, d.dot(second));
    hi2 = std::max(hi2, d.dot(second));
  }
  s.length = hi1 - lo1;
  s.width = hi2 - lo2;
  return s;
}

// Area-weighted normal (Newell) of the faces touching `loop`'s vertices.
Eigen::Vector3d NormalAround(const MeshTopology& mesh, const std::vector<int>& loop) {
  const std::set<int> on(loop.begin(), loop.end());
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  for (const std::vector<int>& f : mesh.faces) {
    bool touches = false;
    for (const int v : f) touches = touches || on.count(v) > 0;
    if (!touches) continue;
    for (size_t k = 0; k < f.size(); ++k) {
      const Eigen::Vector3d& a = mesh.vertices[static_cast<size_t>(f[k])];
      const Eigen::Vector3d& b = mesh.vertices[static_cast<size_t>(f[(k + 1) % f.size()])];
      n += a.cross(b);
    }
  }
  return 0.5 * n;
}

}  // namespace

std::vector<Loop> CandidateLoops(const MeshTopology& mesh) {
  std::vector<Loop> out;
  std::set<std::set<int>> seen;
  const auto add = [&](std::vector<std::vector<int>> loops, const std::string& source) {
    for (std::vector<int>& l : loops) {
      std::set<int> key(l.begin(), l.end());
      if (!seen.insert(key).second) continue;
      out.push_back({std::move(l), source});
    }
  };
  std::vector<int> all(mesh.faces.size());
  for (size_t f = 0; f < all.size(); ++f) all[f] = static_cast<int>(f);
  add(BoundaryLoops(mesh, all), "boundary loop");
  if (mesh.groups.size() >= 2) {
    // Smaller groups first: a loop shared by a cap and the skin around it is
    // named after the cap.
    std::vector<std::vector<int>> faces(mesh.groups.size());
    for (size_t f = 0; f < mesh.faces.size(); ++f)
      faces[static_cast<size_t>(mesh.face_group[f])].push_back(static_cast<int>(f));
    std::vector<size_t> order(faces.size());
    for (size_t g = 0; g < order.size(); ++g) order[g] = g;
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return faces[a].size() < faces[b].size(); });
    std::vector<Loop> groups;
    for (const size_t g : order)
      if (!faces[g].empty())
        for (std::vector<int>& l : BoundaryLoops(mesh, faces[g]))
          groups.push_back({std::move(l), "group " + mesh.groups[g]});
    out.clear();
    seen.clear();
    for (Loop& l : groups)
      if (seen.insert(std::set<int>(l.vertices.begin(), l.vertices.end())).second)
        out.push_back(std::move(l));
    add(BoundaryLoops(mesh, all), "boundary loop");
  }
  return out;
}

Openings FindOpenings(const MeshTopology& mesh, const std::vector<Loop>& loops,
                      const std::vector<Eigen::Vector3d>& eyeball_centers) {
  Openings o;
  Eigen::Vector3d lo = mesh.vertices[0], hi = mesh.vertices[0];
  for (const Eigen::Vector3d& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const double extent = (hi - lo).norm();
  std::vector<Shape> shapes;
  std::vector<size_t> eyes_like;
  for (size_t i = 0; i < loops.size(); ++i) {
    shapes.push_back(ShapeOf(mesh, loops[i].vertices));
    const Shape& s = shapes.back();
    const double ratio = s.length / std::max(s.width, 1e-12 * extent);
    if (loops[i].vertices.size() >= 8 && ratio >= 1.3 && ratio <= 6 && s.length < 0.6 * extent)
      eyes_like.push_back(i);
  }
  double best = -1;
  size_t bi = 0, bj = 0;
  for (size_t a = 0; a < eyes_like.size(); ++a) {
    for (size_t b = a + 1; b < eyes_like.size(); ++b) {
      const Shape &p = shapes[eyes_like[a]], &q = shapes[eyes_like[b]];
      const double size = std::max(p.length, q.length) / std::min(p.length, q.length);
      const Eigen::Vector3d d = q.centroid - p.centroid;
      const double apart = d.norm() / (0.5 * (p.length + q.length));
      if (size > 1.5 || apart < 1.4 || apart > 4) continue;
      const double along =
          std::min(std::abs(p.major.dot(d.normalized())), std::abs(q.major.dot(d.normalized())));
      if (along < 0.8) continue;
      const double score = along / size;
      if (score > best) {
        best = score;
        bi = eyes_like[a];
        bj = eyes_like[b];
      }
    }
  }
  if (best < 0) {
    o.reason = "no pair of eye openings found: " + std::to_string(loops.size()) +
               " boundary loop(s) or group outline(s), " + std::to_string(eyes_like.size()) +
               " shaped like an eye opening, none two of which sit side by side like two eyes "
               "(a closed mesh needs each fissure in a group or object of its own)";
    return o;
  }
  // Forward: the winding of the faces around the openings, or the eyeballs.
  Eigen::Vector3d forward =
      NormalAround(mesh, loops[bi].vertices) + NormalAround(mesh, loops[bj].vertices);
  if (eyeball_centers.size() >= 2) {
    Eigen::Vector3d out = Eigen::Vector3d::Zero();
    for (const size_t i : {bi, bj}) {
      const Eigen::Vector3d& c = shapes[i].centroid;
      const Eigen::Vector3d* nearest = &eyeball_centers[0];
      for (const Eigen::Vector3d& e : eyeball_centers)
        if ((e - c).norm() < (*nearest - c).norm()) nearest = &e;
      out += (c - *nearest).normalized();
    }
    forward = out;  // from the eyeballs: the faces around an opening may lean
  }
  Eigen::Vector3d d = shapes[bj].centroid - shapes[bi].centroid;
  forward = (forward - forward.dot(d.normalized()) * d.normalized()).normalized();
  d = (d - d.dot(forward) * forward).normalized();
  Eigen::Vector3d up = forward.cross(d);
  bool swap = up.y() < 0;
  if (swap) {
    d = -d;
    up = -up;
  }
  o.ok = true;
  o.right = loops[swap ? bj : bi];
  o.left = loops[swap ? bi : bj];
  o.x = d;
  o.up = up;
  o.forward = forward;
  return o;
}

Margins SplitAtCanthi(const MeshTopology& mesh, const Loop& loop, const Eigen::Vector3d& medial_dir,
                      const Eigen::Vector3d& up) {
  Margins m;
  const std::vector<int>& v = loop.vertices;
  const size_t n = v.size();
  size_t im = 0, il = 0;
  for (size_t k = 0; k < n; ++k) {
    const double p = mesh.vertices[static_cast<size_t>(v[k])].dot(medial_dir);
    if (p > mesh.vertices[static_cast<size_t>(v[im])].dot(medial_dir)) im = k;
    if (p < mesh.vertices[static_cast<size_t>(v[il])].dot(medial_dir)) il = k;
  }
  m.medial = v[im];
  m.lateral = v[il];
  std::vector<int> a{v[im]}, b{v[im]};
  for (size_t k = (im + 1) % n;; k = (k + 1) % n) {
    a.push_back(v[k]);
    if (k == il) break;
  }
  for (size_t k = (im + n - 1) % n;; k = (k + n - 1) % n) {
    b.push_back(v[k]);
    if (k == il) break;
  }
  const auto mean_up = [&](const std::vector<int>& c) {
    double s = 0;
    for (const int i : c) s += mesh.vertices[static_cast<size_t>(i)].dot(up);
    return s / static_cast<double>(c.size());
  };
  if (mean_up(a) >= mean_up(b)) {
    m.upper = std::move(a);
    m.lower = std::move(b);
  } else {
    m.upper = std::move(b);
    m.lower = std::move(a);
  }
  return m;
}

}  // namespace lidcal::place::detail
