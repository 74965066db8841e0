#include "lidcal/fit/rig.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/Dense>

namespace lidcal::fit {
namespace {

Eigen::Vector3d Vec3(const JsonView& v) {
  const std::vector<double> n = v.Numbers(3);
  return {n[0], n[1], n[2]};
}

Eigen::Vector3d PositiveVec3(const JsonView& v) {
  const Eigen::Vector3d r = Vec3(v);
  for (int i = 0; i < 3; ++i) {
    if (!(r[i] > 0)) v.At(static_cast<size_t>(i)).Fail("radius must be positive");
  }
  return r;
}

OrderedJson Json3(const Eigen::Vector3d& v) { return {v[0], v[1], v[2]}; }

}  // namespace

const char* MuscleModelName(MuscleModel model) {
  return model == MuscleModel::kWatersLinear ? "waters_linear" : "eye_muscle";
}

RigDefinition ParseRigDefinition(const JsonView& root,
                                 const std::vector<Eigen::Vector3d>* mesh_vertices) {
  RigDefinition rig;
  if (auto u = root.Find("units")) {
    rig.units = u->String();
    if (rig.units != "mm" && rig.units != "cm" && rig.units != "m")
      u->Fail("expected \"mm\", \"cm\" or \"m\" (the mesh's units), got \"" + rig.units + "\"");
  }
  if (auto m = root.Find("mesh")) rig.mesh = m->String();
  const JsonView muscles = root.Get("muscles");
  if (muscles.Size() == 0) muscles.Fail("expected at least one muscle");
  std::vector<std::string> names;
  for (const JsonView& mv : muscles.Elements()) {
    MuscleDef m;
    m.name = mv.Get("name").String();
    if (m.name.empty()) mv.Get("name").Fail("expected a non-empty name");
    if (std::find(names.begin(), names.end(), m.name) != names.end()) {
      mv.Get("name").Fail("muscle \"" + m.name + "\" is defined twice");
    }
    names.push_back(m.name);
    MuscleGeometry& g = m.geometry;
    const std::string model = mv.Get("model").String();
    g.v0 = Vec3(mv.Get("v0"));
    g.v1 = Vec3(mv.Get("v1"));
    if ((g.v1 - g.v0).norm() < 1e-9)
      mv.Get("v1").Fail("must differ from v0 (the pull direction is undefined)");
    if (model == "eye_muscle") {
      g.model = MuscleModel::kEyeMuscle;
      g.center = Vec3(mv.Get("center"));
      const JsonView axes = mv.Get("axes");
      if (axes.Size() != 3) axes.Fail("expected three axes");
      for (int i = 0; i < 3; ++i) g.axes.row(i) = Vec3(axes.At(static_cast<size_t>(i))).transpose();
      if ((g.axes * g.axes.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() >
          1e-6) {
        axes.Fail("rows must be orthonormal unit vectors");
      }
      g.inner_radii = PositiveVec3(mv.Get("inner_radii"));
      g.outer_radii = PositiveVec3(mv.Get("outer_radii"));
      for (int i = 0; i < 3; ++i) {
        if (!(g.inner_radii[i] < g.outer_radii[i])) {
          mv.Get("inner_radii")
              .At(static_cast<size_t>(i))
              .Fail("must be smaller than outer_radii[" + std::to_string(i) + "]");
        }
      }
    } else if (model == "waters_linear") {
      g.model = MuscleModel::kWatersLinear;
      const JsonView ha = mv.Get("half_angle_deg");
      g.half_angle_deg = ha.Number();
      if (!(g.half_angle_deg > 0 && g.half_angle_deg < 90)) ha.Fail("must be in (0, 90)");
      g.rs_mm = mv.Get("rs").PositiveNumber();
      g.rf_mm = mv.Get("rf").PositiveNumber();
      if (!(g.rs_mm < g.rf_mm)) mv.Get("rs").Fail("must be smaller than rf");
    } else {
      mv.Get("model").Fail("unknown model \"" + model + "\" (known: eye_muscle, waters_linear)");
    }
    if (auto fp = mv.Find("feature_point")) {
      m.feature_point = Vec3(*fp);
    } else if (auto fv = mv.Find("feature_vertex")) {
      const int index = fv->IntInRange(0, 1 << 30);
      if (!mesh_vertices) fv->Fail("needs the mesh to resolve a vertex index");
      if (index >= static_cast<int>(mesh_vertices->size())) {
        fv->Fail("vertex " + std::to_string(index) + " is beyond the mesh's " +
                 std::to_string(mesh_vertices->size()) + " vertices");
      }
      m.feature_vertex = index;
      m.feature_point = (*mesh_vertices)[static_cast<size_t>(index)];
    } else {
      mv.Fail("needs feature_point or feature_vertex");
    }
    const Eigen::Vector3d f = MuscleField(g, m.feature_point);
    if (f.norm() < 1e-9) {
      mv.Get(mv.Has("feature_point") ? "feature_point" : "feature_vertex")
          .Fail("lies outside the muscle's zone of influence, where k is undefined");
    }
    rig.muscles.push_back(m);
  }
  if (auto h = root.Find("head_axes")) {
    if (h->Size() != 3) h->Fail("expected three axes (x, up, forward)");
    for (int i = 0; i < 3; ++i)
      rig.head_axes.row(i) = Vec3(h->At(static_cast<size_t>(i))).transpose();
    if ((rig.head_axes * rig.head_axes.transpose() - Eigen::Matrix3d::Identity())
                .cwiseAbs()
                .maxCoeff() > 1e-6 ||
        rig.head_axes.determinant() < 0)
      h->Fail("rows must be orthonormal unit vectors forming a right-handed frame");
  }
  if (auto eyes = root.Find("eyeball")) {
    for (const char* side : {"right", "left"}) {
      if (auto e = eyes->Find(side)) {
        Eyeball b;
        b.center = Vec3(e->Get("center"));
        b.radius_mm = e->Get("radius_mm").PositiveNumber();
        (std::string(side) == "right" ? rig.right_eyeball : rig.left_eyeball) = b;
      }
    }
  }
  return rig;
}

OrderedJson MuscleDefToJson(const MuscleDef& m) {
  const MuscleGeometry& g = m.geometry;
  OrderedJson j = {{"name", m.name},
                   {"model", MuscleModelName(g.model)},
                   {"v0", Json3(g.v0)},
                   {"v1", Json3(g.v1)}};
  if (g.model == MuscleModel::kEyeMuscle) {
    j["center"] = Json3(g.center);
    j["axes"] = {Json3(g.axes.row(0).transpose()), Json3(g.axes.row(1).transpose()),
                 Json3(g.axes.row(2).transpose())};
    j["inner_radii"] = Json3(g.inner_radii);
    j["outer_radii"] = Json3(g.outer_radii);
  } else {
    j["half_angle_deg"] = g.half_angle_deg;
    j["rs"] = g.rs_mm;
    j["rf"] = g.rf_mm;
  }
  j["feature_point"] = Json3(m.feature_point);
  if (m.feature_vertex) j["feature_vertex"] = *m.feature_vertex;
  return j;
}

double Rig::K(const FittedMuscle& muscle, double gaze_deg, bool* clamped) {
  const std::vector<TableRow>& t = muscle.table;
  if (clamped) *clamped = false;
  if (t.empty()) return 0;
  if (gaze_deg <= t.front().gaze_deg) {
    if (clamped) *clamped = gaze_deg < t.front().gaze_deg;
    return t.front().k;
  }
  if (gaze_deg >= t.back().gaze_deg) {
    if (clamped) *clamped = gaze_deg > t.back().gaze_deg;
    return t.back().k;
  }
  for (size_t i = 0; i + 1 < t.size(); ++i) {
    if (gaze_deg <= t[i + 1].gaze_deg) {
      const double s = (gaze_deg - t[i].gaze_deg) / (t[i + 1].gaze_deg - t[i].gaze_deg);  // (3.10)
      return (1 - s) * t[i].k + s * t[i + 1].k;
    }
  }
  return t.back().k;
}

Rig ParseRig(const JsonView& root) {
  Rig rig;
  if (auto e = root.Find("extrapolation")) {
    if (e->String() != "clamp") e->Fail("only \"clamp\" is supported");
  }
  if (auto i = root.Find("interpolation")) {
    if (i->String() != "linear") i->Fail("only \"linear\" is supported");
  }
  const RigDefinition def = ParseRigDefinition(root);
  rig.units = def.units;
  rig.mm_per_unit = def.MmPerUnit();
  rig.head_axes = def.head_axes;
  rig.right_eyeball = def.right_eyeball;
  rig.left_eyeball = def.left_eyeball;
  const JsonView muscles = root.Get("muscles");
  for (size_t m = 0; m < def.muscles.size(); ++m) {
    FittedMuscle fm;
    fm.def = def.muscles[m];
    const JsonView table = muscles.At(m).Get("table");
    if (table.Size() == 0) table.Fail("expected at least one row");
    for (const JsonView& row : table.Elements()) {
      TableRow r;
      r.gaze_deg = row.Get("gaze_deg").NumberInRange(-90, 90);
      r.k = row.Get("k").Number();
      if (auto s = row.Find("k_sigma")) r.k_sigma = s->NumberInRange(0, 1e9);
      if (!fm.table.empty() && !(r.gaze_deg > fm.table.back().gaze_deg)) {
        row.Get("gaze_deg").Fail("table rows must be in increasing gaze_deg");
      }
      fm.table.push_back(r);
    }
    rig.muscles.push_back(fm);
  }
  return rig;
}

}  // namespace lidcal::fit
