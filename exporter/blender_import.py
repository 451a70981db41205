# glovebake's Blender import: a baked glTF file with its take's frame rate and frame range.
# `glovebake blender-script` prints this file; docs/blender.md says more.
#
#   blender --python glovebake_import.py -- TAKE.glb [--take NAME] [--clear] [--save FILE.blend]
#
# (add -b for no window). Blender's glTF importer places a key at time t on frame
# t x scene fps and never sets the scene's rate or frame range, so a take baked at 120 Hz lands
# on the wrong frames of a 24 fps scene that ends at 250. This script reads the rate and frame
# count bake stores in each animation's extras ({"fps": 120, "frames": 480}), sets the scene to
# them first, imports (with Shading: Smooth, which Debian 12's Blender 3.4.1 needs: its numpy
# lacks what the default shading uses), makes the chosen take the active action of every
# animated object, sets the frame range to the take's frames and, when the file has the studio
# camera (bake --camera), makes it the scene camera with the image size and principal point of
# its intrinsics. A Draco-compressed file needs the decoder glovebake builds: start Blender with
# BLENDER_EXTERN_DRACO_LIBRARY_PATH set to it (glovebake demo prints the whole command).
#
#   --take NAME  the animation to make active (default: the first); the others stay as muted
#                NLA tracks, as the importer leaves them
#   --clear      remove every object of the scene first (the startup cube, camera and light)
#   --save FILE  save the result as a .blend file
#
# Exits 1 (with blender --python-exit-code 1) naming the file and what is wrong.
import argparse
import json
import struct
import sys

import bpy


class ImportFailure(Exception):
    pass


def read_gltf_json(path):
    """The glTF JSON of a .glb (its first chunk) or a .gltf file."""
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as error:
        raise ImportFailure("%s: cannot read: %s" % (path, error.strerror))
    if data[:4] == b"glTF":
        if len(data) < 20:
            raise ImportFailure("%s: byte %d: the GLB header is cut short" % (path, len(data)))
        length, kind = struct.unpack_from("<II", data, 12)
        if kind != 0x4E4F534A or 20 + length > len(data):
            raise ImportFailure("%s: byte 12: the first GLB chunk is not a whole JSON chunk" % path)
        data = data[20:20 + length]
    try:
        return json.loads(data)
    except ValueError as error:
        raise ImportFailure("%s: not glTF JSON: %s" % (path, error))


def takes_of(path, gltf):
    """(name, fps, frames) per animation, in file order, from bake's extras."""
    takes = []
    for index, animation in enumerate(gltf.get("animations", [])):
        name = animation.get("name") or "animation %d" % index
        extras = animation.get("extras") or {}
        fps, frames = extras.get("fps"), extras.get("frames")
        if not isinstance(fps, (int, float)) or not fps > 0 or not isinstance(frames, int):
            raise ImportFailure(
                "%s: animations[%d] (%s): no frame rate in its extras (a file bake wrote "
                "before they were stored; bake it again)" % (path, index, name))
        takes.append((name, float(fps), frames))
    return takes


def activate(take_name):
    """The take's action becomes the active one of every animated object; every NLA track
    is muted, so only that take plays."""
    for obj in bpy.data.objects:
        data = obj.animation_data
        if data is None:
            continue
        action = None
        for track in data.nla_tracks:
            track.mute = True
            if track.name == take_name and track.strips:
                action = track.strips[0].action
        data.action = action


def use_camera(scene, gltf):
    """The studio camera (bake --camera) as the scene camera, with its image size and
    principal point (glTF itself carries neither)."""
    for index, camera in enumerate(gltf.get("cameras", [])):
        intrinsics = (camera.get("extras") or {}).get("glovebake_intrinsics")
        if not intrinsics:
            continue
        name = camera.get("name")
        objects = [o for o in bpy.data.objects if o.type == "CAMERA" and o.data.name == name]
        if not objects:
            continue
        obj = objects[0]
        width, height = intrinsics["width"], intrinsics["height"]
        scene.camera = obj
        scene.render.resolution_x = int(round(width))
        scene.render.resolution_y = int(round(height))
        scene.render.resolution_percentage = 100
        # Blender's shift is in units of the fitted sensor side (the height: VERTICAL), y up,
        # and moves the view: a principal point right of the centre (the optical axis meets
        # the image there, so the scene appears moved right) is a shift to the left. OpenCV's
        # pixel centres are at whole numbers: its image centre is ((width - 1) / 2,
        # (height - 1) / 2).
        side = height
        obj.data.sensor_fit = "VERTICAL"
        obj.data.shift_x = (0.5 * (width - 1) - intrinsics["cx"]) / side
        obj.data.shift_y = (intrinsics["cy"] - 0.5 * (height - 1)) / side
        # Files from before glovebake wrote zfar 1000 m have zfar 0, which Blender 3.4's
        # importer takes as a clip end of 1e-6 m: nothing would be seen.
        if not (camera.get("perspective") or {}).get("zfar"):
            obj.data.clip_end = 1000.0
        return obj.name
    return None


def main(argv):
    parser = argparse.ArgumentParser(prog="glovebake_import.py")
    parser.add_argument("file")
    parser.add_argument("--take")
    parser.add_argument("--clear", action="store_true")
    parser.add_argument("--save")
    args = parser.parse_args(argv)

    gltf = read_gltf_json(args.file)
    takes = takes_of(args.file, gltf)
    take = takes[0] if takes else None
    if args.take is not None:
        chosen = [t for t in takes if t[0] == args.take]
        if not chosen:
            raise ImportFailure("%s: no take '%s' (takes: %s)" % (
                args.file, args.take, ", ".join(t[0] for t in takes) or "none"))
        take = chosen[0]

    scene = bpy.context.scene
    if args.clear:
        for obj in list(bpy.data.objects):
            bpy.data.objects.remove(obj, do_unlink=True)
    if take is not None:
        # The importer uses the integer scene.render.fps (not fps_base), so a non-integer key
        # rate (29.97) plays on the nearest whole rate's frame grid, in real time.
        scene.render.fps = max(1, int(round(take[1])))
        scene.render.fps_base = 1.0
    result = bpy.ops.import_scene.gltf(filepath=args.file, import_shading="SMOOTH")
    if result != {"FINISHED"}:
        raise ImportFailure("%s: Blender's glTF importer returned %s" % (args.file, result))

    summary = "%s: %d objects" % (args.file, len(bpy.data.objects))
    if take is not None:
        name, fps, frames = take
        activate(name)
        scene.frame_start = 0
        scene.frame_end = int(round((frames - 1) / fps * scene.render.fps))
        scene.frame_set(0)
        summary += ", take %s (%d of %d), %d fps, frames %d..%d" % (
            name, takes.index(take) + 1, len(takes), scene.render.fps, scene.frame_start,
            scene.frame_end)
    camera = use_camera(scene, gltf)
    if camera is not None:
        summary += ", camera %s %dx%d" % (camera, scene.render.resolution_x,
                                          scene.render.resolution_y)
    if args.save:
        bpy.ops.wm.save_as_mainfile(filepath=args.save)
        summary += ", saved %s" % args.save
    print("glovebake_import: " + summary)


try:
    main(sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else [])
except ImportFailure as failure:
    print("glovebake_import: error: %s" % failure, file=sys.stderr)
    sys.exit(1)
