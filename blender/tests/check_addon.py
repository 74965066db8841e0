# Run inside Blender (tests/blender_addon_test.cc does):
#   blender -b --factory-startup --python-exit-code 3 --python check_addon.py -- \
#     --zip lidcal_rig.zip --rig rig.json --rest face.obj \
#     --deformed 7.5=face_7.5.obj --deformed -15=face_-15.obj ... --out result.json
# Installs and enables the add-on from its zip, imports the rig both ways (the
# glTF morph targets and OBJ + rig.json), sets the gaze, and compares the
# evaluated mesh with `lidcal deform` at the same angle; then drives the gaze by
# an eye bone. Writes what it measured to --out; the C++ test judges it.
import argparse
import json
import math
import sys

import bpy
import mathutils
import numpy as np


def read_obj_vertices(path):
    out = []
    with open(path) as f:
        for line in f:
            if line.startswith("v "):
                out.append([float(t) for t in line.split()[1:4]])
    return np.array(out, dtype=np.float64)


def blender_to_lidcal_mm(co, mm_per_unit):
    co = np.asarray(co, dtype=np.float64).reshape(-1, 3)
    return np.stack([co[:, 0], co[:, 2], -co[:, 1]], axis=1) * 1000.0 / mm_per_unit


def clear_scene():
    for o in list(bpy.data.objects):
        bpy.data.objects.remove(o, do_unlink=True)
    for m in list(bpy.data.meshes):
        bpy.data.meshes.remove(m)
    for a in list(bpy.data.armatures):
        bpy.data.armatures.remove(a)


def evaluated_positions(obj):
    obj.update_tag()
    bpy.context.view_layer.update()
    dg = bpy.context.evaluated_depsgraph_get()
    eo = obj.evaluated_get(dg)
    me = eo.to_mesh()
    co = np.empty(len(me.vertices) * 3, dtype=np.float32)
    me.vertices.foreach_get("co", co)
    eo.to_mesh_clear()
    return co.reshape(-1, 3)


def main():
    argv = sys.argv[sys.argv.index("--") + 1:]
    ap = argparse.ArgumentParser()
    ap.add_argument("--zip", required=True)
    ap.add_argument("--rig", required=True)
    ap.add_argument("--rest", required=True)
    ap.add_argument("--deformed", action="append", default=[])
    ap.add_argument("--mm-per-unit", type=float, default=1.0)
    ap.add_argument("--bad-rig", default="")
    ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)

    result = {"blender": bpy.app.version_string, "modes": {}}
    bpy.ops.preferences.addon_install(filepath=a.zip, overwrite=True)
    bpy.ops.preferences.addon_enable(module="lidcal_rig")
    import lidcal_rig  # noqa: F401 (installed from the zip)
    result["addon_file"] = lidcal_rig.__file__

    rest_mm = read_obj_vertices(a.rest) * a.mm_per_unit
    deformed = {}
    for spec in a.deformed:
        angle, path = spec.split("=", 1)
        deformed[float(angle)] = read_obj_vertices(path) * a.mm_per_unit
    tree = mathutils.kdtree.KDTree(len(rest_mm))
    for i, p in enumerate(rest_mm):
        tree.insert(p, i)
    tree.balance()

    for mode in ("GLTF", "OBJ"):
        clear_scene()
        r = {}
        ret = bpy.ops.import_scene.lidcal_rig(filepath=a.rig, geometry=mode)
        r["operator"] = list(ret)
        rigs = [o for o in bpy.data.objects if "lidcal_gaze_deg" in o.keys()]
        r["rig_objects"] = len(rigs)
        if len(rigs) != 1:
            result["modes"][mode] = r
            continue
        obj = rigs[0]
        r["shape_keys"] = [k.name for k in obj.data.shape_keys.key_blocks[1:]]
        r["drivers"] = len(obj.data.shape_keys.animation_data.drivers) \
            if obj.data.shape_keys.animation_data else 0
        base_mm = blender_to_lidcal_mm(
            np.array([v.co for v in obj.data.vertices]), a.mm_per_unit)
        index = []
        worst_match = 0.0
        for p in base_mm:
            _, i, d = tree.find(p)
            index.append(i)
            worst_match = max(worst_match, d)
        index = np.array(index)
        r["vertices"] = len(index)
        r["rest_match_max_mm"] = worst_match
        # Each shape key's driven weight at each angle, from its driver's F-curve.
        r["weights"] = {}
        for fc in obj.data.shape_keys.animation_data.drivers:
            name = fc.data_path.split('"')[1]
            r["weights"][name] = {str(g): fc.evaluate(g) for g in sorted(deformed)}
        r["angles"] = {}
        for angle, want in sorted(deformed.items()):
            obj["lidcal_gaze_deg"] = angle
            got = blender_to_lidcal_mm(evaluated_positions(obj), a.mm_per_unit)
            ref = want[index]
            err = np.abs(got - ref).max()
            r["angles"][str(angle)] = {
                "max_abs_error_mm": float(err),
                "max_abs_coordinate_mm": float(np.abs(ref).max()),
                "max_displacement_mm": float(np.linalg.norm(ref - rest_mm[index], axis=1).max()),
            }
        if mode == "GLTF":
            # An eye bone pitched up by each angle drives the gaze.
            arm_data = bpy.data.armatures.new("eyes")
            arm = bpy.data.objects.new("eyes", arm_data)
            bpy.context.scene.collection.objects.link(arm)
            bpy.context.view_layer.objects.active = arm
            bpy.ops.object.mode_set(mode="EDIT")
            eb = arm_data.edit_bones.new("eye")
            eb.head = (0.0, 0.0, 0.0)
            eb.tail = (0.0, -0.02, 0.0)  # looking forward (-y in Blender)
            bpy.ops.object.mode_set(mode="OBJECT")
            bpy.context.view_layer.objects.active = obj
            ret = bpy.ops.lidcal.drive_gaze_from_bone(armature="eyes", bone="eye", axis="X")
            r["bone_operator"] = list(ret)
            r["bone"] = {}
            for angle, want in sorted(deformed.items()):
                pb = arm.pose.bones["eye"]
                pb.rotation_mode = "QUATERNION"
                pb.rotation_quaternion = mathutils.Euler(
                    (math.radians(angle), 0.0, 0.0)).to_quaternion()
                arm.update_tag()
                got = blender_to_lidcal_mm(evaluated_positions(obj), a.mm_per_unit)
                dg = bpy.context.evaluated_depsgraph_get()
                r["bone"][str(angle)] = {
                    "gaze_deg": float(obj.evaluated_get(dg)["lidcal_gaze_deg"]),
                    "max_abs_error_mm": float(np.abs(got - want[index]).max()),
                }
        result["modes"][mode] = r
    if a.bad_rig:
        clear_scene()
        try:
            result["bad_rig"] = list(bpy.ops.import_scene.lidcal_rig(filepath=a.bad_rig))
        except RuntimeError as e:  # an operator's ERROR report, in background mode
            result["bad_rig"] = str(e)
        result["bad_rig_objects"] = len(bpy.data.objects)
    with open(a.out, "w") as f:
        json.dump(result, f, indent=1)


main()
