# Imports a glovebake glTF into headless Blender and checks it against what the test expects.
#   blender -b --factory-startup --python-exit-code 1 --python blender_check.py -- FILE EXPECTED.json
# EXPECTED.json (written by tests/exporter/external_tools_test.cpp), Blender frame (Z up), metres:
#   mode: "nodes" | "skin"; scene_fps; tolerance_m
#   segments: [{name, parent (name or null), rest_location, markers_world_rest, markers_local,
#               vertex_count}]
#   takes: [{name, fps, frame_count, max_keys: {segment: n (0 = no action)},
#            checks: [{key, time_s, markers: {segment: [[x, y, z], ...]}}]}]
#   pose (optional, for a static file): {markers: {segment: [[x, y, z], ...]}}, where the
#            imported scene itself (no animation) must put each segment's markers
# Prints one line per failed check and exits 1 on any failure (0 otherwise).
import json
import sys

import bpy
from mathutils import Matrix, Quaternion, Vector

failures = []
marker_checks = 0


def fail(message):
    failures.append(message)
    print("blender_check: FAIL " + message)


def main():
    global marker_checks
    argv = sys.argv[sys.argv.index("--") + 1:]
    path, expected_path = argv[0], argv[1]
    with open(expected_path) as f:
        expected = json.load(f)
    tolerance = expected["tolerance_m"]

    scene = bpy.context.scene
    # The importer maps key time t to frame t * scene.render.fps (fps_base ignored, no rounding),
    # so fix the scene rate first and evaluate at exactly t * fps (sub-frames where needed).
    scene.render.fps = expected["scene_fps"]
    scene.render.fps_base = 1.0
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj, do_unlink=True)

    # Debian's numpy 1.24 lacks np.bool, which the importer's set_poly_smoothing uses under the
    # default import_shading='NORMALS'; 'SMOOTH' avoids that code path.
    result = bpy.ops.import_scene.gltf(filepath=path, import_shading='SMOOTH')
    if result != {'FINISHED'}:
        fail("import returned %s" % result)
        return

    segments = expected["segments"]
    names = [s["name"] for s in segments]
    skin = expected["mode"] == "skin"
    meshes = [o for o in bpy.data.objects if o.type == 'MESH']
    armatures = [o for o in bpy.data.objects if o.type == 'ARMATURE']

    if skin:
        if len(armatures) != 1:
            fail("expected one armature, found %d" % len(armatures))
            return
        arm = armatures[0]
        bones = arm.data.bones
        if sorted(b.name for b in bones) != sorted(names):
            fail("bones %s != segments %s" % (sorted(b.name for b in bones), sorted(names)))
            return
        for s in segments:
            parent = bones[s["name"]].parent
            if (parent.name if parent else None) != s["parent"]:
                fail("bone %s parent %s, expected %s" % (s["name"], parent, s["parent"]))
        if len(meshes) != 1:
            fail("expected one skinned mesh object, found %d" % len(meshes))
            return
        mesh = meshes[0]
        if not any(m.type == 'ARMATURE' and m.object == arm for m in mesh.modifiers):
            fail("the mesh has no armature modifier for %s" % arm.name)
        if sorted(g.name for g in mesh.vertex_groups) != sorted(names):
            fail("vertex groups %s" % sorted(g.name for g in mesh.vertex_groups))
        total = sum(s["vertex_count"] for s in segments)
        if len(mesh.data.vertices) != total:
            fail("skinned mesh has %d vertices, expected %d" % (len(mesh.data.vertices), total))
    else:
        if sorted(o.name for o in meshes) != sorted(names):
            fail("mesh objects %s != segments %s" % (sorted(o.name for o in meshes), sorted(names)))
            return
        for s in segments:
            obj = bpy.data.objects[s["name"]]
            parent = obj.parent.name if obj.parent else None
            if parent != s["parent"]:
                fail("object %s parent %s, expected %s" % (s["name"], parent, s["parent"]))
            if len(obj.data.vertices) != s["vertex_count"]:
                fail("object %s has %d vertices, expected %d"
                     % (s["name"], len(obj.data.vertices), s["vertex_count"]))

    def animated_owner(name):
        return arm if skin else bpy.data.objects[name]

    def track_action(owner, take_name):
        if owner.animation_data is None:
            return None
        for track in owner.animation_data.nla_tracks:
            if track.name == take_name and track.strips:
                return track.strips[0].action
        return None

    def world(name):
        if skin:
            return arm.matrix_world @ arm.pose.bones[name].matrix
        return bpy.data.objects[name].matrix_world

    rest_inverse = {}
    if skin:
        for name in names:
            rest_inverse[name] = (arm.matrix_world @ arm.data.bones[name].matrix_local).inverted()

    if "pose" in expected:
        # A static pose: what the import shows, before any action is touched.
        bpy.context.view_layer.update()
        for s in segments:
            m = world(s["name"])
            points = s["markers_local"]
            if skin:
                m = m @ rest_inverse[s["name"]]
                points = s["markers_world_rest"]
            for p, want in zip(points, expected["pose"]["markers"][s["name"]]):
                marker_checks += 1
                error = (m @ Vector(p) - Vector(want)).length
                if error > tolerance:
                    fail("pose, %s: marker off by %.3g m" % (s["name"], error))

    owners = {id(animated_owner(n)): animated_owner(n) for n in names}.values()
    for take in expected["takes"]:
        # Make this take's actions active (as the importer's own animation switcher does) and
        # put whatever the take does not animate back to its rest TRS.
        for owner in owners:
            for track in (owner.animation_data.nla_tracks if owner.animation_data else []):
                track.mute = True
        if skin:
            action = track_action(arm, take["name"])
            arm.animation_data.action = action
            for pbone in arm.pose.bones:
                pbone.location = (0, 0, 0)
                pbone.rotation_mode = 'QUATERNION'
                pbone.rotation_quaternion = Quaternion()
                pbone.scale = (1, 1, 1)
        for s in segments:
            if skin:
                action = arm.animation_data.action
                prefix = 'pose.bones["%s"]' % s["name"]
                curves = [c for c in action.fcurves if c.data_path.startswith(prefix)] if action else []
            else:
                obj = bpy.data.objects[s["name"]]
                action = track_action(obj, take["name"])
                if obj.animation_data is not None:
                    obj.animation_data.action = action
                obj.location = Vector(s["rest_location"])
                obj.rotation_mode = 'QUATERNION'
                obj.rotation_quaternion = Quaternion()
                obj.scale = (1, 1, 1)
                curves = list(action.fcurves) if action else []
            keys = max((len(c.keyframe_points) for c in curves), default=0)
            if keys != take["max_keys"][s["name"]]:
                fail("take %s, %s: %d keys, expected %d"
                     % (take["name"], s["name"], keys, take["max_keys"][s["name"]]))
            if keys == take["frame_count"] and take["frame_count"] > 1:
                first = min(c.keyframe_points[0].co[0] for c in curves)
                last = max(c.keyframe_points[-1].co[0] for c in curves)
                end = take["checks"][-1]["time_s"] * scene.render.fps
                if abs(first) > 1e-4 or abs(last - end) > 1e-4:
                    fail("take %s, %s: frame range %.5f..%.5f, expected 0..%.5f"
                         % (take["name"], s["name"], first, last, end))

        for check in take["checks"]:
            frame = check["time_s"] * scene.render.fps
            whole = int(frame // 1)
            scene.frame_set(whole, subframe=frame - whole)
            for s in segments:
                m = world(s["name"])
                if skin:
                    m = m @ rest_inverse[s["name"]]
                    points = s["markers_world_rest"]
                else:
                    points = s["markers_local"]
                wanted = check["markers"][s["name"]]
                if len(wanted) != len(points):
                    fail("take %s, %s: %d expected markers for %d reference markers"
                         % (take["name"], s["name"], len(wanted), len(points)))
                for p, want in zip(points, wanted):
                    marker_checks += 1
                    got = m @ Vector(p)
                    error = (got - Vector(want)).length
                    if error > tolerance:
                        fail("take %s key %d (frame %.4f), %s: marker off by %.3g m"
                             % (take["name"], check["key"], frame, s["name"], error))
    print("blender_check: %s: %d marker checks, %d failures" % (path, marker_checks, len(failures)))


try:
    main()
except Exception as error:  # an importer crash must fail the test, not pass silently
    import traceback
    traceback.print_exc()
    fail("exception: %s" % error)
sys.exit(1 if failures else 0)
