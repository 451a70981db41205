#!/usr/bin/env python3
"""Whether two of glovebake's outputs differ only in floating-point rounding (compare_baseline.sh
--bound). Usage: compare_outputs.py BASE CURRENT [BASE_DIR CURRENT_DIR]

The bounds, by kind (BASE_DIR / CURRENT_DIR, when given, are replaced by one name in text, as
model files name their meshes by absolute path):
  .json         same structure and text; numbers within 1e-8 relative (to max(1, |x|)): the
                model's fitted joints are iterative fits, whose stopping point moves by more
                than the rounding of their inputs.
  .glb / .gltf  the JSON as above, but numbers as floats below (accessor bounds and rest
                TRS are floats); the binary buffers of the same length, each float of a float
                accessor within 1e-9 of the base's (1e-6 mm in metres, 1e-9 in a rotation's
                components) or 2 float ulps, every other byte identical.
  .trc / .obj   the same lines and words; numbers within 1e-6 (mm), as the issue allows, or
                one unit of their last printed digit (a rounding flip of the text); in an .obj
                also 2 float ulps (a flip of the float a mesh vertex is printed from).
Prints the largest difference seen; exit 0 within the bounds, 1 otherwise.
"""
import json
import math
import os
import struct
import sys
from array import array


class Worst:
    def __init__(self):
        self.value, self.where = 0.0, "-"

    def see(self, value, where):
        if value > self.value:
            self.value, self.where = value, where


def float_ulp(x):
    m, e = math.frexp(abs(x))
    return 2.0 ** (e - 24) if x != 0.0 else 2.0 ** -149


def same_json(x, y, where, number_ok, worst):
    if isinstance(x, bool) or isinstance(y, bool) or x is None or y is None:
        return x == y
    if isinstance(x, (int, float)) and isinstance(y, (int, float)):
        if x == y:
            return True
        ok, size = number_ok(x, y)
        worst.see(size, where)
        return ok
    if isinstance(x, list) and isinstance(y, list):
        return len(x) == len(y) and all(
            same_json(u, v, f"{where}[{i}]", number_ok, worst) for i, (u, v) in enumerate(zip(x, y)))
    if isinstance(x, dict) and isinstance(y, dict):
        return x.keys() == y.keys() and all(
            same_json(x[k], y[k], f"{where}.{k}", number_ok, worst) for k in x)
    return x == y


def relative_1e8(x, y):
    d = abs(x - y) / max(1.0, abs(x))
    return math.isfinite(d) and d <= 1e-8, d


def float_close(x, y):
    """Within 1e-9 or 2 float ulps; the size reported is the absolute difference."""
    d = abs(x - y)
    ok = d <= 1e-9 or d <= 2.0 * float_ulp(max(abs(x), abs(y)))
    return math.isfinite(d) and ok, d


def last_digit(word):
    """One unit of a decimal number's last printed digit (1e-6 for 12.345678)."""
    mantissa = word.lower().split("e")[0]
    places = len(mantissa.split(".")[1]) if "." in mantissa else 0
    exponent = int(word.lower().split("e")[1]) if "e" in word.lower() else 0
    return 10.0 ** (exponent - places)


def read_gltf(path):
    """(json, [buffer bytes]) of a .glb or a .gltf with its .bin files."""
    data = open(path, "rb").read()
    if path.endswith(".glb"):
        magic, _, length = struct.unpack_from("<4sII", data, 0)
        if magic != b"glTF" or length != len(data):
            raise ValueError(f"{path}: not a GLB")
        offset, doc, buffers = 12, None, []
        while offset < len(data):
            size, kind = struct.unpack_from("<II", data, offset)
            chunk = data[offset + 8:offset + 8 + size]
            if kind == 0x4E4F534A:
                doc = json.loads(chunk.decode())
            elif kind == 0x004E4942:
                buffers.append(chunk)
            offset += 8 + size
        return doc, buffers
    doc = json.loads(data.decode())
    folder = os.path.dirname(path)
    return doc, [open(os.path.join(folder, b["uri"]), "rb").read() for b in doc.get("buffers", [])]


def same_gltf(a, b, base_dir, current_dir, worst):
    doc_a, buf_a = read_gltf(a)
    doc_b, buf_b = read_gltf(b)
    text = json.dumps(doc_b).replace(current_dir, base_dir) if current_dir else None
    if text is not None:
        doc_b = json.loads(text)
    if not same_json(doc_a, doc_b, "json", float_close, worst):
        print(f"  {b}: its JSON differs at {worst.where}")
        return False
    if [len(x) for x in buf_a] != [len(x) for x in buf_b]:
        print(f"  {b}: its buffers differ in length")
        return False
    covered = [bytearray(len(x)) for x in buf_a]
    views = doc_a.get("bufferViews", [])
    for index, accessor in enumerate(doc_a.get("accessors", [])):
        if accessor.get("componentType") != 5126 or "bufferView" not in accessor:
            continue
        view = views[accessor["bufferView"]]
        width = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}[accessor["type"]]
        stride = view.get("byteStride", 4 * width)
        start = view.get("byteOffset", 0) + accessor.get("byteOffset", 0)
        buffer = view["buffer"]
        for element in range(accessor["count"]):
            at = start + element * stride
            fa = array("f", buf_a[buffer][at:at + 4 * width])
            fb = array("f", buf_b[buffer][at:at + 4 * width])
            for x, y in zip(fa, fb):
                if x != y:
                    ok, size = float_close(x, y)
                    worst.see(size, f"accessor {index} element {element}")
                    if not ok:
                        print(f"  {b}: accessor {index} element {element}: {x} against {y}")
                        return False
            covered[buffer][at:at + 4 * width] = b"\1" * (4 * width)
    for n, (x, y) in enumerate(zip(buf_a, buf_b)):
        for i in range(len(x)):
            if x[i] != y[i] and not covered[n][i]:
                print(f"  {b}: buffer {n} byte {i} differs outside a float accessor")
                return False
    return True


def same_text(a, b, worst, printed_floats):
    lines_a = open(a).read().splitlines()
    lines_b = open(b).read().splitlines()
    if len(lines_a) != len(lines_b):
        return False
    for n, (la, lb) in enumerate(zip(lines_a, lines_b), 1):
        if la == lb:
            continue
        wa, wb = la.split(), lb.split()
        if len(wa) != len(wb):
            return False
        for x, y in zip(wa, wb):
            if x == y:
                continue
            try:
                d = abs(float(x) - float(y))
            except ValueError:
                return False
            worst.see(d, f"line {n}")
            # A mesh's text is printed from floats: a float's rounding flip is within 2 ulps.
            room = max(1e-6, last_digit(x), last_digit(y))
            if printed_floats:
                room = max(room, 2.0 * float_ulp(float(x)))
            if not d <= room * (1.0 + 1e-6):  # the decimal text's own binary rounding
                return False
    return True


def main():
    a, b = sys.argv[1], sys.argv[2]
    base_dir, current_dir = (sys.argv[3], sys.argv[4]) if len(sys.argv) == 5 else ("", "")
    worst = Worst()
    if a.endswith(".json"):
        load = lambda path, side: json.loads(open(path).read().replace(side, "@") if side else open(path).read())
        ok = same_json(load(a, base_dir), load(b, current_dir), "", relative_1e8, worst)
        unit = "relative"
    elif a.endswith((".glb", ".gltf")):
        ok = same_gltf(a, b, base_dir, current_dir, worst)
        unit = "(absolute)"
    elif a.endswith((".trc", ".obj")):
        ok = same_text(a, b, worst, printed_floats=a.endswith(".obj"))
        unit = "mm"
    else:
        ok = open(a, "rb").read() == open(b, "rb").read()
        unit = "(bytes)"
    print(f"  {'within bound' if ok else 'differs'}: {b} (max {worst.value:.3g} {unit} at {worst.where})")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
