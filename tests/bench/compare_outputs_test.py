#!/usr/bin/env python3
"""bench/compare_outputs.py (compare_baseline.sh --bound) passes what is within its bounds and
fails what is not, for every kind of output it judges. Exit 0 when every case is judged as
expected."""
import json
import os
import struct
import subprocess
import sys
import tempfile

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "bench",
                      "compare_outputs.py")


def glb(floats, shorts=(1, 2, 3), translation=(0.0, 0.0, 0.0)):
    """A GLB with one float accessor (`floats`, SCALAR) and one short accessor after it."""
    data = struct.pack(f"<{len(floats)}f", *floats) + struct.pack(f"<{len(shorts)}H", *shorts)
    data += b"\0" * (-len(data) % 4)
    doc = {
        "asset": {"version": "2.0"},
        "nodes": [{"name": "palm", "translation": list(translation)}],
        "buffers": [{"byteLength": len(data)}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 4 * len(floats)},
                        {"buffer": 0, "byteOffset": 4 * len(floats), "byteLength": 2 * len(shorts)}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": len(floats), "type": "SCALAR"},
                      {"bufferView": 1, "componentType": 5123, "count": len(shorts), "type": "SCALAR"}],
    }
    text = json.dumps(doc).encode()
    text += b" " * (-len(text) % 4)
    body = struct.pack("<II", len(text), 0x4E4F534A) + text + struct.pack("<II", len(data), 0x004E4942) + data
    return struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body


def next_float(x, steps=1):
    bits = struct.unpack("<I", struct.pack("<f", x))[0]
    return struct.unpack("<f", struct.pack("<I", bits + steps))[0]


def main():
    cases = []  # (name, suffix, base content, current content, expected exit code)
    model = {"path": "/side/hand/palm.obj", "tables": [{"loo_error_mm": 1.25, "t_mm": [10.0, -3.5]}]}
    near = json.loads(json.dumps(model))
    near["tables"][0]["t_mm"][0] = 10.0 + 5e-8  # 5e-9 relative
    far = json.loads(json.dumps(model))
    far["tables"][0]["t_mm"][0] = 10.0 + 1e-6
    renamed = json.loads(json.dumps(model))
    renamed["tables"][0]["loo_mm"] = renamed["tables"][0].pop("loo_error_mm")
    cases += [("json: identical", ".json", model, model, 0),
              ("json: within 1e-8 relative", ".json", model, near, 0),
              ("json: 1e-7 relative", ".json", model, far, 1),
              ("json: a key renamed", ".json", model, renamed, 1)]

    trc = "PathFileType\t4\tx\n\n\n\n\n1\t0.0\t12.345678\t-3.25\n"
    cases += [("trc: a flip of the last digit", ".trc", trc, trc.replace("12.345678", "12.345679"), 0),
              ("trc: 1e-5 mm", ".trc", trc, trc.replace("12.345678", "12.345688"), 1),
              ("trc: a word changed", ".trc", trc, trc.replace("-3.25", "nan"), 1),
              ("obj: a float's flip at 150 mm", ".obj", "v 150.00002 1 2\n", "v 150.00003 1 2\n", 0),
              ("trc: 1e-5 mm at 150 mm (no float slack for markers)", ".trc", "1 150.000020\n",
               "1 150.000030\n", 1),
              ("obj: a line more", ".obj", "v 1 2 3\n", "v 1 2 3\nv 1 2 3\n", 1)]

    base = [0.05, 3.7e-6, 0.7071067]
    cases += [("glb: identical", ".glb", glb(base), glb(base), 0),
              ("glb: 2 ulps of a key", ".glb", glb(base), glb([base[0], base[1], next_float(base[2], 2)]), 0),
              ("glb: 1e-12 at a tiny value", ".glb", glb(base), glb([base[0], base[1] + 1e-12, base[2]]), 0),
              ("glb: 3 ulps of 0.05 m (beyond 1e-9)", ".glb", glb(base),
               glb([next_float(base[0], 3), base[1], base[2]]), 1),
              ("glb: a short changed", ".glb", glb(base), glb(base, shorts=(1, 2, 4)), 1),
              ("glb: a node moved by 1e-6", ".glb", glb(base), glb(base, translation=(1e-6, 0, 0)), 1),
              ("glb: a node at a float's flip", ".glb", glb(base, translation=(0.05, 0, 0)),
               glb(base, translation=(next_float(0.05), 0, 0)), 0),
              ("glb: one key more", ".glb", glb(base), glb(base + [0.0]), 1)]

    failures = 0
    with tempfile.TemporaryDirectory() as work:
        for n, (name, suffix, a, b, expected) in enumerate(cases):
            paths = []
            for side, content in (("base", a), ("current", b)):
                os.makedirs(os.path.join(work, side), exist_ok=True)
                path = os.path.join(work, side, f"case{n}{suffix}")
                if isinstance(content, dict):
                    content = json.dumps(content).replace("/side", os.path.join(work, side))
                with open(path, "wb" if isinstance(content, bytes) else "w") as f:
                    f.write(content)
                paths.append(path)
            run = subprocess.run([sys.executable, SCRIPT, *paths, os.path.join(work, "base"),
                                  os.path.join(work, "current")], capture_output=True, text=True)
            verdict = "ok" if run.returncode == expected else "WRONG"
            failures += verdict != "ok"
            print(f"{verdict}: {name}: exit {run.returncode}, expected {expected}: {run.stdout.strip()}")
    print(f"{len(cases) - failures} of {len(cases)} cases judged as expected")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
