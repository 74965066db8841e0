# lidcal rig: imports a lidcal rig into Blender and drives its lids by the gaze.
# See blender/README.md.
bl_info = {
    "name": "lidcal rig",
    "author": "lidcal",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "File > Import > lidcal rig; View3D > Sidebar > lidcal",
    "description": "Import a lidcal rig (glTF morph targets or OBJ + rig.json) and drive each "
                   "lid's shape key by the gaze with the rig's k(theta) curves",
    "category": "Import-Export",
}

import os

if "bpy" in locals():
    import importlib
    importlib.reload(rig_model)  # noqa: F821 (re-registering in a running Blender)
    importlib.reload(rig_build)  # noqa: F821
else:
    from . import rig_model
    from . import rig_build

import bpy
from bpy.props import BoolProperty, EnumProperty, StringProperty
from bpy_extras.io_utils import ImportHelper


class IMPORT_SCENE_OT_lidcal_rig(bpy.types.Operator, ImportHelper):
    """Import a lidcal rig: its mesh with one shape key per lid muscle direction, a
    gaze property in degrees, and drivers that set each key by the rig's k(theta)"""
    bl_idname = "import_scene.lidcal_rig"
    bl_label = "Import lidcal rig"
    bl_options = {"REGISTER", "UNDO"}

    filename_ext = ".json"
    filter_glob: StringProperty(default="*.json;*.glb", options={"HIDDEN"})
    geometry: EnumProperty(
        name="Geometry",
        items=[
            ("AUTO", "Auto", "The glTF export/rig_morphs.glb beside rig.json when there is "
                             "one, else the OBJ mesh rig.json names"),
            ("GLTF", "glTF morph targets", "rig_morphs.glb (lidcal export), read by "
                                           "Blender's own glTF importer"),
            ("OBJ", "OBJ + rig.json", "The OBJ mesh, with the shape keys computed here from "
                                      "the rig's muscles"),
        ],
        default="AUTO")
    mesh_path: StringProperty(
        name="Mesh", subtype="FILE_PATH",
        description="The glb or OBJ to use instead of the one found from rig.json")

    def execute(self, context):
        try:
            obj, how = rig_build.import_rig(context, self.filepath, self.geometry,
                                            bpy.path.abspath(self.mesh_path))
        except (rig_model.RigError, rig_build.ImportFailed) as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        self.report({"INFO"}, "lidcal: %s: %d shape keys driven by %s (%s)" % (
            obj.name, len(obj.data.shape_keys.key_blocks) - 1, rig_build.GAZE_PROP, how))
        return {"FINISHED"}


class LIDCAL_OT_drive_gaze_from_bone(bpy.types.Operator):
    """Drive the rig's gaze by an eye bone's pitch (its local rotation about the
    chosen axis, constraints included): rotating the bone then moves the lids"""
    bl_idname = "lidcal.drive_gaze_from_bone"
    bl_label = "Drive gaze from bone"
    bl_options = {"REGISTER", "UNDO"}

    armature: StringProperty(name="Armature")
    bone: StringProperty(name="Bone")
    axis: EnumProperty(name="Pitch axis", default="X",
                       items=[("X", "X", ""), ("Y", "Y", ""), ("Z", "Z", "")])
    invert: BoolProperty(name="Invert", default=False,
                         description="Gaze up is a negative rotation about the axis")

    @classmethod
    def poll(cls, context):
        return rig_build.is_rig(context.active_object)

    def invoke(self, context, event):
        s = context.scene
        self.armature = s.lidcal_armature.name if s.lidcal_armature else ""
        self.bone = s.lidcal_bone
        return self.execute(context)

    def execute(self, context):
        try:
            rig_build.drive_gaze_from_bone(context.active_object, self.armature, self.bone,
                                           self.axis, self.invert)
        except rig_build.ImportFailed as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        return {"FINISHED"}


class LIDCAL_OT_clear_gaze_driver(bpy.types.Operator):
    """Set the gaze by hand again (removes the bone's driver on it)"""
    bl_idname = "lidcal.clear_gaze_driver"
    bl_label = "Gaze by hand"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return rig_build.is_rig(context.active_object)

    def execute(self, context):
        context.active_object.driver_remove('["%s"]' % rig_build.GAZE_PROP)
        return {"FINISHED"}


class VIEW3D_PT_lidcal(bpy.types.Panel):
    bl_label = "lidcal rig"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "lidcal"

    def draw(self, context):
        layout = self.layout
        obj = context.active_object
        if not rig_build.is_rig(obj):
            layout.operator(IMPORT_SCENE_OT_lidcal_rig.bl_idname, text="Import lidcal rig...")
            return
        layout.prop(obj, '["%s"]' % rig_build.GAZE_PROP, text="Gaze (deg, up +)")
        layout.label(text="Rig: " + os.path.basename(obj.get("lidcal_rig", "")))
        box = layout.box()
        box.label(text="Eye bone")
        box.prop(context.scene, "lidcal_armature", text="Armature")
        arm = context.scene.lidcal_armature
        if arm is not None and arm.type == "ARMATURE":
            box.prop_search(context.scene, "lidcal_bone", arm.data, "bones", text="Bone")
        row = box.row()
        row.operator(LIDCAL_OT_drive_gaze_from_bone.bl_idname)
        row.operator(LIDCAL_OT_clear_gaze_driver.bl_idname)


def _menu_import(self, context):
    self.layout.operator(IMPORT_SCENE_OT_lidcal_rig.bl_idname, text="lidcal rig (.json, .glb)")


_classes = (IMPORT_SCENE_OT_lidcal_rig, LIDCAL_OT_drive_gaze_from_bone,
            LIDCAL_OT_clear_gaze_driver, VIEW3D_PT_lidcal)


def register():
    for c in _classes:
        bpy.utils.register_class(c)
    bpy.types.Scene.lidcal_armature = bpy.props.PointerProperty(
        type=bpy.types.Object, name="Armature", poll=lambda self, o: o.type == "ARMATURE")
    bpy.types.Scene.lidcal_bone = StringProperty(name="Bone")
    bpy.types.TOPBAR_MT_file_import.append(_menu_import)


def unregister():
    bpy.types.TOPBAR_MT_file_import.remove(_menu_import)
    del bpy.types.Scene.lidcal_bone
    del bpy.types.Scene.lidcal_armature
    for c in reversed(_classes):
        bpy.utils.unregister_class(c)
