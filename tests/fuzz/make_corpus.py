#!/usr/bin/env python3
"""Regenerates the fuzz fixtures (tests/fuzz/fixtures) and seed corpora (tests/fuzz/corpus).

    tests/fuzz/make_corpus.py build/t/cli/glovebake

Seeds come from the sample hand (`glovebake sample`, `calibrate`, `bake`), from tests/data and
from small hand-written files, every one trimmed to a few frames / rows / triangles: libFuzzer
mutates small inputs faster, and what matters is that each reaches the reader's deep paths.
Numbers are rounded to a few decimals (the readers do not care, the seeds get shorter).
Fixtures are the files the seeds name beside themselves (reference markers, glove CSVs and
TRCs of the examples, a mesh, an OBJ's material and texture); the targets copy them into their
scratch folder.
"""

import base64
import json
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import zlib

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
FUZZ = os.path.join(ROOT, "tests", "fuzz")
DATA = os.path.join(ROOT, "tests", "data")
EXAMPLES = ["fist", "flat_hand", "spread_hand"]  # the sample's examples kept in the fixture


def write(path, data):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def read(path):
    with open(path, "rb") as f:
        return f.read()


def round_numbers(text, digits=3):
    def short(m):
        v = float(m.group(0))
        s = ("%." + str(digits) + "f") % v
        s = s.rstrip("0").rstrip(".") if "." in s else s
        return "0" if s in ("-0", "") else s

    return re.sub(r"-?\d+\.\d+(e-?\d+)?", short, text)


def trim_trc(text, frames):
    """The header and the first `frames` rows, NumFrames / OrigNumFrames set to match."""
    lines = text.split("\n")
    keys, values = lines[1].split("\t"), lines[2].split("\t")
    for key in ("NumFrames", "OrigNumFrames"):
        if key in keys:
            values[keys.index(key)] = str(frames)
    lines[2] = "\t".join(values)
    header = lines[:5]
    body = [l for l in lines[5:] if l.strip()][:frames]
    # A blank line between the header and the rows, as OpenSim writes it.
    return round_numbers("\n".join(header + [""] + body) + "\n")


def trim_csv(text, rows):
    lines = [l for l in text.split("\n") if l]
    return round_numbers("\n".join(lines[: rows + 1]) + "\n")


def trim_c3d(path, glovebake, frames):
    """The header and parameters of a C3D with its last frame moved to first + frames - 1 and
    the data cut after those frames (the reader says how many bytes they need)."""
    data = bytearray(read(path))
    first = struct.unpack_from("<H", data, 6)[0]
    struct.pack_into("<H", data, 8, first + frames - 1)
    with tempfile.TemporaryDirectory() as tmp:
        probe = os.path.join(tmp, "probe.c3d")
        data_block = struct.unpack_from("<H", data, 16)[0]
        write(probe, bytes(data[: (data_block - 1) * 512]))
        out = subprocess.run([glovebake, "inspect", probe], capture_output=True, text=True)
        need = re.search(r"need (\d+) bytes", out.stderr)
        if not need:
            raise SystemExit("cannot trim %s: %s" % (path, out.stderr))
        return bytes(data[: int(need.group(1))])


def tiny_png():
    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))

    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 1, 1, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(b"\x00\xc8\x96\x82")) + chunk(b"IEND", b""))


def ply_binary(little, normals=True):
    """A tetrahedron, binary, with normals (as the sample's meshes are written)."""
    e = "<" if little else ">"
    points = [(0, 0, 0), (10, 0, 0), (0, 10, 0), (0, 0, 10)]
    faces = [(0, 2, 1), (0, 1, 3), (1, 2, 3), (0, 3, 2)]
    header = "ply\nformat binary_%s_endian 1.0\nelement vertex 4\n" % ("little" if little else "big")
    header += "property float x\nproperty float y\nproperty float z\n"
    if normals:
        header += "property float nx\nproperty float ny\nproperty float nz\n"
    header += "element face 4\nproperty list uchar int vertex_indices\nend_header\n"
    body = b""
    for p in points:
        body += struct.pack(e + "3f", *p)
        if normals:
            n = [c - 2.5 for c in p]
            length = sum(c * c for c in n) ** 0.5
            body += struct.pack(e + "3f", *[c / length for c in n])
    for f in faces:
        body += struct.pack(e + "B3i", 3, *f)
    return header.encode() + body


def main():
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    glovebake = os.path.abspath(sys.argv[1])
    # Inputs the fuzzers found (finding-*, kept as regression seeds) and the seeds' own
    # documentation (corpus/SOURCES.md) survive a regeneration.
    findings = {}
    for folder, _, files in os.walk(os.path.join(FUZZ, "corpus")):
        for f in files:
            if f.startswith("finding-") or f == "SOURCES.md":
                findings[os.path.join(folder, f)] = read(os.path.join(folder, f))
    for folder in ("corpus", "fixtures/sample", "fixtures/mesh"):
        shutil.rmtree(os.path.join(FUZZ, folder), ignore_errors=True)
    for path, data in findings.items():
        write(path, data)
    corpus = lambda target, name: os.path.join(FUZZ, "corpus", target, name)
    fixture = lambda name: os.path.join(FUZZ, "fixtures", name)

    tmp = tempfile.mkdtemp()
    sample = os.path.join(tmp, "sample")
    subprocess.run([glovebake, "sample", "-o", sample], check=True, capture_output=True)
    sample_file = lambda name: os.path.join(sample, name)

    # --- Fixture "sample": the rig with one mesh, its reference markers, three examples.
    reference = trim_trc(read(sample_file("reference.trc")).decode(), 2)
    write(fixture("sample/reference.trc"), reference)
    hand = json.loads(read(sample_file("hand.json")))
    for segment in hand["segments"]:
        if segment["name"] == "palm":
            segment["mesh"] = "meshes/palm.ply"
        else:
            segment.pop("mesh", None)
    write(fixture("sample/hand.json"), json.dumps(hand, indent=1) + "\n")
    write(fixture("sample/meshes/palm.ply"),
          "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
          "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
          "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    for name in EXAMPLES:
        write(fixture("sample/examples/%s.glove.csv" % name),
              trim_csv(read(sample_file("examples/%s.glove.csv" % name)).decode(), 6))
        write(fixture("sample/examples/%s.trc" % name),
              trim_trc(read(sample_file("examples/%s.trc" % name)).decode(), 2))

    # --- read_hand: the fixture rig, a root-only rig, one in metres with a missing mesh key.
    write(corpus("read_hand", "sample_hand.json"), json.dumps(hand, indent=1) + "\n")
    root_only = {"format": "glovebake-hand/1", "name": "root", "units": "mm",
                 "sensors": ["s"], "reference_markers": "reference.trc",
                 "segments": [{"name": "forearm", "parent": None,
                               "markers": ["forearm_1", "forearm_2", "forearm_3"]}]}
    write(corpus("read_hand", "root_only.json"), json.dumps(root_only) + "\n")
    two = dict(root_only, units="m", sensors=["s", "t"])
    two["segments"] = root_only["segments"] + [
        {"name": "palm", "parent": "forearm", "sensor": "t", "mesh": None,
         "markers": ["palm_1", "palm_2", "palm_3"]}]
    write(corpus("read_hand", "two_segments.json"), json.dumps(two) + "\n")

    # --- read_examples: the three fixture examples (glove windows, marker frames).
    examples = {"format": "glovebake-examples/1", "hand": "hand.json", "examples": []}
    for i, name in enumerate(EXAMPLES):
        example = {"name": name, "glove": "examples/%s.glove.csv" % name,
                   "markers": "examples/%s.trc" % name}
        if i == 0:
            example["glove_window"] = [0.01, 0.04]
        if i == 1:
            example["marker_frames"] = [1, 2]
        examples["examples"].append(example)
    write(corpus("read_examples", "examples.json"), json.dumps(examples, indent=1) + "\n")

    # --- read_glove_csv: a hold, a take, and the format's corners.
    write(corpus("read_glove_csv", "hold.csv"),
          trim_csv(read(sample_file("examples/fist.glove.csv")).decode(), 4))
    write(corpus("read_glove_csv", "take.csv"),
          trim_csv(read(sample_file("takes/fist_to_open.csv")).decode(), 3))
    write(corpus("read_glove_csv", "corners.csv"),
          "# a comment\r\nb,time,a\r\n\r\n1.5,0,-2e3\r\n,0.01,nan\r\n+3,0.01,NaN\r\n# end\r\n")
    # A spreadsheet's export: byte order mark, ';', quoted header, `Time`, decimal commas.
    write(corpus("read_glove_csv", "spreadsheet.csv"),
          "\ufeff\"Time\";\"a \"\"x\"\"\";b\r\n0;1,5;\"2\"\r\n0,01;;-3,25\r\n")

    # --- Markers: TRC (sample, OpenSim), CSV (converted, and in metres), C3D (tests/data).
    write(corpus("read_trc", "reference.trc"), reference)
    upper = read(os.path.join(DATA, "trc", "UpperLimbStatic.trc")).decode("latin-1")
    write(corpus("read_trc", "upper_limb.trc"), trim_trc(upper.replace("\r\n", "\n"), 2))
    csv = os.path.join(tmp, "reference.csv")
    subprocess.run([glovebake, "convert", fixture("sample/reference.trc"), "-o", csv], check=True,
                   capture_output=True)
    write(corpus("read_marker_csv", "reference.csv"), round_numbers(read(csv).decode()))
    write(corpus("read_marker_csv", "metres.csv"),
          "# units: m\ntime,a_x,a_y,a_z,b_x,b_y,b_z\n0,0.1,0.2,0.3,,,\n0.01,0.1,0.2,0.31,1,2,3\n")
    write(corpus("read_c3d", "MyCube.c3d"), read(os.path.join(DATA, "c3d", "MyCube.c3d")))
    for name in ("Eb015pi", "Eb015pr", "kinematics_racing_static"):
        write(corpus("read_c3d", name + ".c3d"),
              trim_c3d(os.path.join(DATA, "c3d", name + ".c3d"), glovebake, 2))

    # --- Meshes: PLY (binary both ways, ascii with colours and st), OBJ (uv, normals,
    # material, negative indices), STL (ascii, binary from tests/data cut to 2 facets), OFF.
    write(fixture("mesh/skin.mtl"), "newmtl skin\nKd 1 1 1\nmap_Kd skin.png\n")
    write(fixture("mesh/skin.png"), tiny_png())
    write(corpus("read_mesh_ply", "binary_little.ply"), ply_binary(True))
    write(corpus("read_mesh_ply", "binary_big.ply"), ply_binary(False, normals=False))
    write(corpus("read_mesh_ply", "ascii_colours.ply"),
          "ply\nformat ascii 1.0\ncomment hi\nelement vertex 4\n"
          "property float x\nproperty float y\nproperty float z\n"
          "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n"
          "property float s\nproperty float t\n"
          "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
          "0 0 0 255 0 0 255 0 0\n2 0 0 0 128 0 255 1 0\n2 2 0 0 0 255 128 1 1\n"
          "0 2 0 188 188 188 0 0 1\n4 0 1 2 3\n")
    write(corpus("read_mesh_ply", "sample_palm_cut.ply"), ply_cut(read(sample_file("meshes/palm.ply"))))
    write(corpus("read_mesh_obj", "textured.obj"),
          "mtllib skin.mtl\no quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
          "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\n"
          "usemtl skin\ns off\nf 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/3/1 4/4/1\n")
    write(corpus("read_mesh_obj", "relative.obj"),
          "# negative indices, a quad, a colour per vertex\n"
          "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 1 1 0 0 0 1\nv 0 1 0 1 1 1\nvn 0 0 1\n"
          "f -4//1 -3//1 -2//1 -1//1\n")
    write(corpus("read_mesh_stl", "ascii.stl"),
          "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
          "endloop\nendfacet\nfacet normal 0 0 1\nouter loop\nvertex 1 0 0\nvertex 1 1 0\n"
          "vertex 0 1 0\nendloop\nendfacet\nendsolid t\n")
    stl = read(os.path.join(DATA, "meshes", "2distph.stl"))
    write(corpus("read_mesh_stl", "binary_2distph_cut.stl"),
          stl[:80] + struct.pack("<I", 2) + stl[84:84 + 100])
    write(corpus("read_mesh_off", "quad.off"), "OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n")
    write(corpus("read_mesh_off", "colours.off"),
          "COFF\n3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 0 0 255 255\n3 0 1 2 10 20 30\n")
    write(corpus("read_mesh_off", "normals.off"),
          "NOFF\n3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n")

    # --- Model: calibrated on five examples, per-segment choices (auto) and a paper method; and
    # small ones, a rig of three segments, with coupled and kinematic choices.
    use = ["fist", "flat_hand", "spread_hand", "hook", "tripod"]
    small = json.loads(read(sample_file("hand.json")))
    small["segments"] = [s for s in small["segments"] if s["name"] in ("forearm", "palm", "index_prox")]
    write(os.path.join(sample, "small.json"), json.dumps(small))
    for rig, method in (("hand", "auto"), ("hand", "linear"), ("small", "coupled"),
                        ("small", "kinematic"), ("small", "idw2")):
        model = os.path.join(tmp, "model-%s-%s.json" % (rig, method))
        subprocess.run([glovebake, "calibrate", sample_file(rig + ".json"),
                        sample_file("examples.json"), "-o", model, "--method", method,
                        "--use"] + use, check=True, capture_output=True)
        text = json.dumps(json.loads(read(model)), separators=(",", ":"))
        write(corpus("read_model", "%s_%s.json" % (rig, method)), round_numbers(text, 6) + "\n")

    # --- glTF: the sample rig without meshes (nodes and animation only) on a 4-frame take,
    # as .glb and .gltf; with one small mesh, skinned, as .glb, and Draco-compressed.
    take = os.path.join(tmp, "take.csv")
    write(take, trim_csv(read(sample_file("takes/fist_to_open.csv")).decode(), 4))
    bare = json.loads(read(sample_file("hand.json")))
    for segment in bare["segments"]:
        segment.pop("mesh", None)
    write(os.path.join(sample, "bare.json"), json.dumps(bare))
    one_mesh = json.loads(json.dumps(bare))
    write(os.path.join(sample, "meshes", "tiny.ply"), ply_binary(True))
    one_mesh["segments"][1]["mesh"] = "meshes/tiny.ply"
    write(os.path.join(sample, "one_mesh.json"), json.dumps(one_mesh))
    for rig, name, options in (("bare", "nodes.glb", []), ("bare", "nodes.gltf", []),
                               ("one_mesh", "skin.glb", ["--rig", "skin"]),
                               ("one_mesh", "draco.glb", ["--draco"])):
        model = os.path.join(tmp, rig + "-model.json")
        if not os.path.exists(model):
            subprocess.run([glovebake, "calibrate", os.path.join(sample, rig + ".json"),
                            sample_file("examples.json"), "-o", model, "--method", "linear"],
                           check=True, capture_output=True)
        out = os.path.join(tmp, name)
        subprocess.run([glovebake, "bake", model, take, "-o", out] + options, check=True,
                       capture_output=True)
        write(corpus("read_gltf_motion", name), read(out))

    # --- rig --sensors: sensor maps, one renaming a sensor to another template name.
    write(corpus("read_sensor_map", "rename.json"),
          json.dumps({"format": "glovebake-sensors/1",
                      "sensors": {"thumb_roll": "ThumbRotate", "wrist_flex": "WristPitch"}}) + "\n")
    write(corpus("read_sensor_map", "swap.json"),
          json.dumps({"format": "glovebake-sensors/1",
                      "sensors": {"wrist_flex": "wrist_abd", "wrist_abd": "wrist_flex"}}) + "\n")

    # --- Capture: the shipped profiles and the fuzz one; reports for the decoder; a log.
    for name in ("generic", "teensy-flex18", "vmg30", "cyberglove-18"):
        write(corpus("read_glove_profile", name + ".json"),
              read(os.path.join(ROOT, "profiles", name + ".json")))
    write(corpus("read_glove_profile", "mixed.json"), read(fixture("profiles/mixed.json")))
    generic = bytes([1]) + bytes(range(1, 38))  # report 1, counter 1, 18 channels
    teensy = bytes(range(0, 29))
    mixed = bytes([3]) + bytes(range(7, 23))
    write(corpus("decode_report", "generic"),
          bytes([0]) + b"".join(bytes([len(r)]) + r for r in
                                (generic, generic[:1] + b"\x02" + generic[2:], generic[:10],
                                 b"\x02" + generic[1:])))
    write(corpus("decode_report", "teensy"),
          bytes([1]) + b"".join(bytes([len(r)]) + r for r in (teensy, b"\x05\x00" + teensy[2:])))
    write(corpus("decode_report", "mixed"),
          bytes([2]) + b"".join(bytes([len(r)]) + r for r in (mixed, mixed[:1] + b"\xff" + mixed[2:])))
    header = ("path: /dev/hidraw0\nvendor_id: 16c0\nproduct_id: 0486\nmanufacturer: fuzz\n"
              "product: glove\nserial: 1\nusage_page: ff00\nusage: 0001\ninterface: 0\n"
              "profile: generic\nstarted_utc: 2024-01-01T00:00:00Z").encode()
    log = b"GBHIDLOG" + struct.pack("<II", 1, len(header)) + header
    for k, report in enumerate((generic, generic[:1] + b"\x02" + generic[2:], generic[:10])):
        record = struct.pack("<QH", 1000000 * k, len(report)) + report
        log += record + struct.pack("<I", zlib.crc32(record))
    write(corpus("read_hid_log", "take.hidlog"), log)
    write(corpus("read_hid_log", "torn.hidlog"), log[:-7])

    # --- World placement and the camera (fuzz_read_root): the first byte picks the reader.
    write(corpus("read_root", "body.csv"),
          b"\x00# units: m\ntime,x,y,z,qw,qx,qy,qz\n0,0.1,0.2,0.3,1,0,0,0\n0.01,,,,,,,\n"
          b"0.02,0.1,0.2,0.3,0.7071068,0,0,0.7071068\n")
    write(corpus("read_root", "transform_matrix.json"),
          b'\x01{"format": "glovebake-transform/1", "unit": "m", "matrix": '
          b'[[0,-1,0,1],[1,0,0,2],[0,0,1,3],[0,0,0,1]]}\n')
    write(corpus("read_root", "transform_quaternion.json"),
          b'\x01{"format": "glovebake-transform/1", "unit": "mm", "rotation": '
          b'{"w": 1, "x": 0, "y": 0, "z": 0}, "translation": [1, 2, 3]}\n')
    write(corpus("read_root", "camera.json"),
          b'\x02{"format": "glovebake-camera/1", "width": 1920, "height": 1080, "fx": 1500.0, '
          b'"fy": 1500.0, "cx": 967.5, "cy": 535.8, "distortion": {"k1": -0.25, "k2": 0.08, '
          b'"p1": 0.001, "p2": -0.0015, "k3": 0.0}, "world_to_camera": {"rotation": '
          b'[[1,0,0],[0,1,0],[0,0,1]], "translation": [0,0,700], "unit": "mm"}}\n')

    # Serial streams for the framer: selector byte, piece size, bytes (tests/capture/pty_glove.h).
    def vmg30(kind, payload):
        p = bytes([0x24, kind, len(payload) + 2]) + payload
        return p + bytes([sum(p) % 256, 0x23])
    sample = vmg30(0x0a, bytes([1]) + bytes(range(0x20, 0x20 + 86)))
    bad_sum = bytearray(sample)
    bad_sum[40] ^= 1
    write(corpus("frame_packets", "vmg30"),
          bytes([0, 7]) + b"VMG\r\n" + sample + bytes(bad_sum) + sample[:30] + sample +
          vmg30(0x13, bytes([1, 2, 3])) + sample[:50])
    record = b"S" + bytes(range(70, 88)) + b"\0"
    write(corpus("frame_packets", "cyberglove"),
          bytes([1, 3]) + record + record[:9] + record + record)

    shutil.rmtree(tmp)
    total = 0
    for folder, _, files in os.walk(os.path.join(FUZZ, "corpus")):
        for f in files:
            total += os.path.getsize(os.path.join(folder, f))
    print("corpus: %d bytes" % total)


def ply_cut(data):
    """The sample's binary PLY cut to its first 8 vertices and the faces among them."""
    head, body = data.split(b"end_header\n", 1)
    text = head.decode()
    vertices = int(re.search(r"element vertex (\d+)", text).group(1))
    faces = int(re.search(r"element face (\d+)", text).group(1))
    stride = 4 * len(re.findall(r"property float", text.split("element face")[0]))
    keep = body[: 8 * stride]
    at, kept = vertices * stride, []
    for _ in range(faces):
        n = body[at]
        idx = struct.unpack_from("<%di" % n, body, at + 1)
        at += 1 + 4 * n
        if max(idx) < 8:
            kept.append(body[at - 1 - 4 * n: at])
    text = text.replace("element vertex %d" % vertices, "element vertex 8")
    text = text.replace("element face %d" % faces, "element face %d" % len(kept))
    return text.encode() + b"end_header\n" + keep + b"".join(kept)


if __name__ == "__main__":
    main()
