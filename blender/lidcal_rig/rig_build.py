# Builds a lidcal rig in Blender: the mesh and its shape keys (from the glTF
# export, or computed from OBJ + rig.json), the gaze property and the drivers.
#
# Frames: lidcal's mesh frame is y up, z toward the viewer, in the rig's units;
# Blender's is z up, in metres. Both Blender importers used here map a file's
# (x, y, z) to Blender's (x, -z, y), and the mesh is scaled to metres, so a
# lidcal point p is Blender's (p.x, -p.z, p.y) * metres_per_unit.
#
# The drivers need no Python: each shape key's value is driven by the gaze
# property through an F-curve whose keyframes are the weight's curve (linear
# between them, constant beyond them), so the rig keeps working in a file
# opened without this add-on or with scripts auto-run off.
import os

import bpy
import numpy as np

from . import rig_model

GAZE_PROP = "lidcal_gaze_deg"


class ImportFailed(Exception):
    pass


def is_rig(obj):
    return obj is not None and obj.type == "MESH" and GAZE_PROP in obj.keys()


def _to_blender(xyz, metres_per_unit):
    xyz = np.asarray(xyz, dtype=np.float64).reshape(-1, 3)
    return np.stack([xyz[:, 0], -xyz[:, 2], xyz[:, 1]], axis=1) * metres_per_unit


def _from_blender(co, metres_per_unit):
    co = np.asarray(co, dtype=np.float64).reshape(-1, 3)
    return np.stack([co[:, 0], co[:, 2], -co[:, 1]], axis=1) / metres_per_unit


def _positions(mesh):
    co = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
    mesh.vertices.foreach_get("co", co)
    return co.reshape(-1, 3)


def _new_objects(before):
    return [o for o in bpy.data.objects if o.name not in before]


def _patch_numpy_bool():
    # Debian 12's Blender 3.4 glTF importer uses numpy.bool, an alias that
    # numpy 1.24 (Debian's) removed; without it the import fails with "module
    # 'numpy' has no attribute 'bool'". numpy.bool was the builtin bool, so it
    # is put back, only when missing.
    if "bool" not in np.__dict__:
        np.bool = bool


def _import_gltf(path):
    if not os.path.isfile(path):
        raise ImportFailed("%s: no such glTF file" % path)
    _patch_numpy_bool()
    before = {o.name for o in bpy.data.objects}
    result = bpy.ops.import_scene.gltf(filepath=path)
    if "FINISHED" not in result:
        raise ImportFailed("%s: Blender's glTF importer failed" % path)
    meshes = [o for o in _new_objects(before) if o.type == "MESH" and o.data.shape_keys]
    if len(meshes) != 1:
        raise ImportFailed("%s: expected one mesh with morph targets, found %d" %
                           (path, len(meshes)))
    return meshes[0]


def _import_obj(path, rig):
    if not os.path.isfile(path):
        raise ImportFailed("%s: no such OBJ file (rig.json \"mesh\")" % path)
    before = {o.name for o in bpy.data.objects}
    result = bpy.ops.wm.obj_import(filepath=path, forward_axis="NEGATIVE_Z", up_axis="Y",
                                   global_scale=0.001 * rig.mm_per_unit)
    if "FINISHED" not in result:
        raise ImportFailed("%s: Blender's OBJ importer failed" % path)
    meshes = [o for o in _new_objects(before) if o.type == "MESH"]
    if not meshes:
        raise ImportFailed("%s: no mesh in the OBJ file" % path)
    obj = meshes[0]
    if len(meshes) > 1:
        # The importer makes an object per "o" in the file: the rig is one
        # mesh (the fields depend only on rest positions, so the order the
        # join gives the vertices does not matter).
        with bpy.context.temp_override(active_object=obj, selected_editable_objects=meshes):
            bpy.ops.object.join()
    # The importer puts its scale on the vertices or on the object depending on
    # the version: make it the vertices' (metres), with an identity transform.
    obj.data.transform(obj.matrix_basis)
    obj.matrix_basis.identity()
    return obj


def _add_shape_keys(obj, rig):
    """One shape key per target, the muscle's field at k_at_one (computed from
    the rig at the mesh's own rest positions)."""
    m_per_unit = 0.001 * rig.mm_per_unit
    rest_bl = _positions(obj.data).astype(np.float64)
    rest = _from_blender(rest_bl, m_per_unit)
    obj.shape_key_add(name="Basis", from_mix=False)
    targets = rig.targets(rest)
    for t in targets:
        offset = _to_blender(t.muscle.field(rest) * t.k_at_one, m_per_unit)
        kb = obj.shape_key_add(name=t.name, from_mix=False)
        kb.data.foreach_set("co", (rest_bl + offset).astype(np.float32).ravel())
    return targets


def _new_driver(owner, data_path, driver_type, var_name, var_type):
    """A fresh driver on owner's data_path (any old one removed), without the
    generator modifier driver_add puts on (our F-curves carry keys or an
    expression instead), and its one variable; returns (fcurve, variable)."""
    owner.driver_remove(data_path)
    fcurve = owner.driver_add(data_path)
    for mod in list(fcurve.modifiers):
        fcurve.modifiers.remove(mod)
    fcurve.driver.type = driver_type
    var = fcurve.driver.variables.new()
    var.name = var_name
    var.type = var_type
    return fcurve, var


def _drive_key(obj, key_block, target):
    key_block.slider_min = min(0.0, min(w for _, w in target.keys())) if target.by_k else 0.0
    key_block.slider_max = max(1.0, max(w for _, w in target.keys())) if target.by_k else 1.0
    # The weight curve is the F-curve's keys, applied to the gaze property.
    fcurve, var = _new_driver(key_block, "value", "AVERAGE", "gaze_deg", "SINGLE_PROP")
    var.targets[0].id_type = "OBJECT"
    var.targets[0].id = obj
    var.targets[0].data_path = '["%s"]' % GAZE_PROP
    keys = target.keys()
    fcurve.keyframe_points.add(len(keys))
    for point, (g, w) in zip(fcurve.keyframe_points, keys):
        point.co = (g, w)
        point.interpolation = "LINEAR"
    fcurve.extrapolation = "CONSTANT"
    fcurve.update()


def import_rig(context, path, geometry="AUTO", mesh_path=""):
    """Imports the rig at `path` (rig.json, or an exported rig_morphs.glb with
    rig.json in its folder or the one above). Returns (object, how)."""
    path = os.path.abspath(path)
    glb = None
    if path.lower().endswith(".glb"):
        glb = path
        folder = os.path.dirname(path)
        candidates = [os.path.join(folder, "rig.json"),
                      os.path.join(os.path.dirname(folder), "rig.json")]
        found = [c for c in candidates if os.path.isfile(c)]
        if not found:
            raise ImportFailed("%s: no rig.json beside it or in the folder above: select the "
                               "rig.json the glTF was exported from" % path)
        path = found[0]
        geometry = "GLTF"
    rig = rig_model.Rig(path)
    if mesh_path:
        if mesh_path.lower().endswith(".glb"):
            glb, geometry = mesh_path, "GLTF"
        else:
            geometry = "OBJ"
    if geometry == "AUTO":
        beside = os.path.join(os.path.dirname(path), "export", "rig_morphs.glb")
        geometry = "GLTF" if os.path.isfile(beside) else "OBJ"
        glb = glb or beside
    if geometry == "GLTF":
        glb = glb or os.path.join(os.path.dirname(path), "export", "rig_morphs.glb")
        obj = _import_gltf(glb)
        rest = _from_blender(_positions(obj.data), 1.0)  # glTF is in metres
        rest /= 0.001 * rig.mm_per_unit
        keyed = []
        for kb in obj.data.shape_keys.key_blocks[1:]:
            target = rig.target_for_key(kb.name, rest)
            if target is None:
                raise ImportFailed("%s: shape key \"%s\" is none of %s's muscles" %
                                   (glb, kb.name, path))
            keyed.append((kb, target))
        how = "glTF " + os.path.basename(glb)
    else:
        obj_path = mesh_path or rig.mesh
        if not obj_path:
            raise rig_model.RigError(path, "mesh", "missing: give the OBJ mesh (Mesh option)")
        obj = _import_obj(obj_path, rig)
        targets = _add_shape_keys(obj, rig)
        keyed = list(zip(obj.data.shape_keys.key_blocks[1:], targets))
        how = "OBJ " + os.path.basename(obj_path) + " + rig.json"
    obj[GAZE_PROP] = 0.0
    ui = obj.id_properties_ui(GAZE_PROP)
    ui.update(min=-90.0, max=90.0, soft_min=-30.0, soft_max=30.0, step=50, precision=2,
              description="Gaze in degrees, up positive; the lids follow it by the rig's "
                          "k(theta), clamped outside its table")
    obj["lidcal_rig"] = path
    for kb, target in keyed:
        _drive_key(obj, kb, target)
    obj.update_tag()
    context.view_layer.objects.active = obj
    obj.select_set(True)
    return obj, how


def drive_gaze_from_bone(obj, armature_name, bone_name, axis="X", invert=False):
    """Drives the gaze property by the bone's local rotation about `axis` (in
    degrees, constraints included, rest pose excluded)."""
    arm = bpy.data.objects.get(armature_name)
    if arm is None or arm.type != "ARMATURE":
        raise ImportFailed("no armature object named \"%s\"" % armature_name)
    if bone_name not in arm.data.bones:
        raise ImportFailed("armature \"%s\" has no bone \"%s\"" % (armature_name, bone_name))
    data_path = '["%s"]' % GAZE_PROP
    fcurve, var = _new_driver(obj, data_path, "SCRIPTED", "pitch", "TRANSFORMS")
    t = var.targets[0]
    t.id = arm
    t.bone_target = bone_name
    t.transform_type = "ROT_" + axis
    t.transform_space = "LOCAL_SPACE"
    t.rotation_mode = "AUTO"
    # A simple expression: Blender evaluates it without Python.
    fcurve.driver.expression = ("-" if invert else "") + "degrees(pitch)"
    obj.update_tag()
