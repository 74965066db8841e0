# The lidcal rig without Blender: rig.json read and checked, k(theta) as the
# rig says (piecewise linear in the gaze, clamped outside the table), the
# shape-key weight curves, and the two muscle models' displacement fields
# (the same equations as lidcal's fit/include/lidcal/fit/muscle.h, see
# docs/method.md "fit"). Only the standard library and numpy (which Blender
# bundles), so that it can be checked outside Blender too.
import json
import math
import os

import numpy as np

MM_PER_UNIT = {"mm": 1.0, "cm": 10.0, "m": 1000.0}


class RigError(Exception):
    """A rig file that cannot be used: the message names the file and the field."""

    def __init__(self, path, field, why):
        super().__init__("%s: %s: %s" % (path, field, why) if field else "%s: %s" % (path, why))


def _vec3(path, field, value):
    if not (isinstance(value, list) and len(value) == 3 and
            all(isinstance(c, (int, float)) and math.isfinite(c) for c in value)):
        raise RigError(path, field, "expected three finite numbers")
    return np.array(value, dtype=np.float64)


class Muscle:
    """One muscle of rig.json: its geometry (mesh frame and units) and table."""

    def __init__(self, path, index, m):
        where = "muscles[%d]" % index
        if not isinstance(m, dict):
            raise RigError(path, where, "expected an object")
        self.name = m.get("name")
        if not isinstance(self.name, str) or not self.name:
            raise RigError(path, where + ".name", "expected a non-empty string")
        self.model = m.get("model", "eye_muscle")
        self.v0 = _vec3(path, where + ".v0", m.get("v0"))
        self.v1 = _vec3(path, where + ".v1", m.get("v1"))
        if self.model == "eye_muscle":
            self.center = _vec3(path, where + ".center", m.get("center"))
            axes = m.get("axes")
            if not (isinstance(axes, list) and len(axes) == 3):
                raise RigError(path, where + ".axes", "expected three axes")
            self.axes = np.array([_vec3(path, "%s.axes[%d]" % (where, i), a)
                                  for i, a in enumerate(axes)])
            if np.abs(self.axes @ self.axes.T - np.eye(3)).max() > 1e-6:
                raise RigError(path, where + ".axes", "rows must be orthonormal unit vectors")
            self.inner = _vec3(path, where + ".inner_radii", m.get("inner_radii"))
            self.outer = _vec3(path, where + ".outer_radii", m.get("outer_radii"))
            if not (np.all(self.inner > 0) and np.all(self.inner < self.outer)):
                raise RigError(path, where + ".inner_radii",
                               "must be positive and smaller than outer_radii")
        elif self.model == "waters_linear":
            self.half_angle_deg = m.get("half_angle_deg")
            self.rs = m.get("rs")
            self.rf = m.get("rf")
            if not (isinstance(self.half_angle_deg, (int, float)) and
                    0 < self.half_angle_deg < 90):
                raise RigError(path, where + ".half_angle_deg", "must be in (0, 90)")
            if not (isinstance(self.rs, (int, float)) and isinstance(self.rf, (int, float)) and
                    0 < self.rs < self.rf):
                raise RigError(path, where + ".rs", "must be positive and smaller than rf")
        else:
            raise RigError(path, where + ".model",
                           'unknown model "%s" (known: eye_muscle, waters_linear)' % self.model)
        table = m.get("table")
        if not (isinstance(table, list) and table):
            raise RigError(path, where + ".table", "expected a non-empty list of rows")
        self.table = []
        for i, row in enumerate(table):
            g, k = (row.get("gaze_deg"), row.get("k")) if isinstance(row, dict) else (None, None)
            if not all(isinstance(v, (int, float)) and math.isfinite(v) for v in (g, k)):
                raise RigError(path, "%s.table[%d]" % (where, i),
                               "expected finite gaze_deg and k")
            if self.table and g <= self.table[-1][0]:
                raise RigError(path, "%s.table[%d].gaze_deg" % (where, i),
                               "rows must be in increasing gaze")
            self.table.append((float(g), float(k)))
        fp = m.get("feature_point")
        self.feature_point = None if fp is None else _vec3(path, where + ".feature_point", fp)
        self.feature_vertex = m.get("feature_vertex")

    def k(self, gaze_deg):
        """k at a gaze: linear between the table's rows, clamped outside it."""
        t = self.table
        if gaze_deg <= t[0][0]:
            return t[0][1]
        if gaze_deg >= t[-1][0]:
            return t[-1][1]
        for (g0, k0), (g1, k1) in zip(t, t[1:]):
            if gaze_deg <= g1:
                s = (gaze_deg - g0) / (g1 - g0)
                return (1 - s) * k0 + s * k1
        return t[-1][1]

    def k_range(self):
        ks = [k for _, k in self.table]
        return min(0.0, min(ks)), max(0.0, max(ks))

    def field(self, points):
        """Displacement at k = 1 of each point (N x 3, mesh frame and units)."""
        p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        out = np.zeros_like(p)
        to_v1 = self.v1 - p
        dist = np.linalg.norm(to_v1, axis=1)
        if self.model == "waters_linear":
            axis = (self.v0 - self.v1) / np.linalg.norm(self.v0 - self.v1)
            ok = (dist > 1e-12) & (dist <= self.rf)
            cos_a2 = np.clip(-(to_v1 @ axis) / np.where(ok, dist, 1.0), -1.0, 1.0)
            a2 = np.arccos(cos_a2)
            a1 = math.radians(self.half_angle_deg)
            ok &= a2 <= a1
            a = np.cos(math.pi / 2 * a2 / a1)
            r = np.where(dist <= self.rs, np.cos(math.pi / 2 * (1 - dist / self.rs)),
                         np.cos(math.pi / 2 * (dist - self.rs) / (self.rf - self.rs)))
            scale = np.where(ok, a * r / np.where(ok, dist, 1.0), 0.0)
            return to_v1 * scale[:, None]
        c = (p - self.center) @ self.axes.T
        rho_in2 = np.sum(c * c / self.inner ** 2, axis=1)
        rho_out2 = np.sum(c * c / self.outer ** 2, axis=1)
        u = (self.v1 - self.v0) / np.linalg.norm(self.v1 - self.v0)
        inside = rho_in2 <= 1
        shell = (~inside) & (rho_out2 < 1)
        out[inside] = u
        if np.any(shell):
            inv_in = 1 / np.sqrt(rho_in2[shell])
            inv_out = 1 / np.sqrt(rho_out2[shell])
            t = (1 - inv_in) / (inv_out - inv_in)
            a = np.cos(math.pi / 2 * t)
            d = dist[shell]
            inv_d = np.where(d > 1e-12, 1 / np.where(d > 1e-12, d, 1.0), 0.0)
            w = to_v1[shell] * inv_d[:, None]
            out[shell] = a[:, None] * ((1 - t)[:, None] * u + t[:, None] * w)
        return out


class Target:
    """A shape key: a muscle's field at k_at_one, weighted by k / k_at_one where
    k has that sign (0..1), or, for export --weights k, by k itself."""

    def __init__(self, name, muscle, k_at_one, by_k=False):
        self.name, self.muscle, self.k_at_one, self.by_k = name, muscle, k_at_one, by_k

    def weight(self, gaze_deg):
        k = self.muscle.k(gaze_deg)
        if self.by_k:
            return k
        return min(max(k / self.k_at_one, 0.0), 1.0)

    def keys(self):
        """(gaze_deg, weight) points: with linear interpolation between them and
        constant extrapolation beyond them they give weight() exactly. They are
        the table's rows plus, where k changes sign between two rows, the angle
        where it is 0 (the weight's kink)."""
        pts = []
        t = self.muscle.table
        for i, (g, k) in enumerate(t):
            if i > 0:
                g0, k0 = t[i - 1]
                if (k0 < 0 < k) or (k < 0 < k0):
                    pts.append(g0 + (g - g0) * (0 - k0) / (k - k0))
            pts.append(g)
        return [(g, self.weight(g)) for g in pts]


class Rig:
    """rig.json: its muscles, units and the mesh it names."""

    def __init__(self, path):
        self.path = path
        try:
            with open(path, "rb") as f:
                raw = f.read()
        except OSError as e:
            raise RigError(path, "", "cannot read: %s" % e.strerror)
        try:
            doc = json.loads(raw.decode("utf-8"))
        except (UnicodeDecodeError, ValueError) as e:
            raise RigError(path, "", "not JSON: %s" % e)
        if not isinstance(doc, dict) or doc.get("format") != "lidcal.rig/1":
            raise RigError(path, "format", 'expected "lidcal.rig/1"')
        self.units = doc.get("units", "mm")
        if self.units not in MM_PER_UNIT:
            raise RigError(path, "units", 'expected "mm", "cm" or "m", got "%s"' % self.units)
        self.mm_per_unit = MM_PER_UNIT[self.units]
        if doc.get("extrapolation", "clamp") != "clamp":
            raise RigError(path, "extrapolation", 'only "clamp" is supported')
        muscles = doc.get("muscles")
        if not (isinstance(muscles, list) and muscles):
            raise RigError(path, "muscles", "expected a non-empty list")
        self.muscles = [Muscle(path, i, m) for i, m in enumerate(muscles)]
        mesh = doc.get("mesh")
        self.mesh = None
        if isinstance(mesh, str) and mesh:
            self.mesh = os.path.normpath(os.path.join(os.path.dirname(path), mesh))

    def feature_point(self, muscle, rest=None):
        if muscle.feature_point is not None:
            return muscle.feature_point
        if rest is not None and isinstance(muscle.feature_vertex, int) and \
                0 <= muscle.feature_vertex < len(rest):
            return np.asarray(rest[muscle.feature_vertex], dtype=np.float64)
        raise RigError(self.path, "muscles[%s].feature_point" % muscle.name,
                       "needs feature_point (or feature_vertex with the mesh)")

    def targets(self, rest=None):
        """The shape keys `lidcal export` (--weights normalized) writes, in its
        order: per muscle "<name>_raise" / "<name>_lower" at the table's largest
        and smallest k, named by the way they move the feature point (y up)."""
        out = []
        for m in self.muscles:
            k_lo, k_hi = m.k_range()
            up = m.field([self.feature_point(m, rest)])[0][1] >= 0
            if k_hi > 0:
                out.append(Target(m.name + ("_raise" if up else "_lower"), m, k_hi))
            if k_lo < 0:
                out.append(Target(m.name + ("_lower" if up else "_raise"), m, k_lo))
        return out

    def target_for_key(self, name, rest=None):
        """The target a shape key of an exported glTF stands for, or None."""
        for t in self.targets(rest):
            if t.name == name:
                return t
        for m in self.muscles:  # lidcal export --weights k: one key per muscle
            if m.name == name:
                return Target(name, m, 1.0, by_k=True)
        return None
