#!/usr/bin/env python3
"""Models nobody here wrote, as a user opens them: every model with geometry in ../shared/real-models/ and
../shared/gltf-samples/ renders with the validation layer on and no message; a file without a camera is framed
(its screen bounds inside the frame, covering at least a sixth of it); a file without lights is shaded (not
one flat colour inside its silhouette). Skips when ../shared is absent. docs/scenes.md has the rules.

usage: test_real_models.py PHONGLAB SOURCE_DIR
"""
import json
import struct
import subprocess
import sys
import tempfile
from pathlib import Path

EXE = sys.argv[1]
SHARED = Path(sys.argv[2]).resolve().parent / "shared"
W, H = 320, 240
BACKGROUND = (1.0, 0.0, 1.0)  # magenta: no lit pixel of these models is exactly that
results = {"passed": 0, "failed": 0}
# Exposure for files in physical light units (lux, candela), as a user would pass it.
OPTIONS = {"MixedLightingExample.gltf": ["--exposure", "auto"]}


def check(name, ok, detail=""):
    results["passed" if ok else "failed"] += 1
    print(("PASS " if ok else "FAIL ") + name + ("" if ok else "\n     " + detail))


def read_pfm(path):
    data = path.read_bytes()
    header = data.split(b"\n", 3)
    w, h = map(int, header[1].split())
    floats = struct.unpack("<%df" % (w * h * 3), header[3][: w * h * 12])
    rows = [floats[(h - 1 - y) * w * 3:(h - y) * w * 3] for y in range(h)]  # PFM is bottom row first
    return w, h, rows


def describe(path):
    """Whether the file has a camera and lights, from its JSON (or an OBJ: neither)."""
    if path.suffix == ".obj":
        return False, False
    data = path.read_bytes()
    if path.suffix == ".glb":
        length = struct.unpack("<I", data[12:16])[0]
        data = data[20:20 + length]
    doc = json.loads(data)
    lights = bool(doc.get("extensions", {}).get("KHR_lights_punctual", {}).get("lights"))
    return bool(doc.get("cameras")), lights


def main():
    if not SHARED.is_dir():
        print("SKIP: ../shared is absent")
        print("0 passed, 0 failed, 1 skipped")
        return 0
    models = sorted(list((SHARED / "real-models").glob("*/*.gl*")) + list((SHARED / "real-models").glob("*/*.obj")) +
                    list((SHARED / "gltf-samples").glob("*/*.gltf")))
    with tempfile.TemporaryDirectory() as t:
        for model in models:
            pfm = Path(t) / (model.stem + ".pfm")
            args = [EXE, "render", str(model), "--size", "%dx%d" % (W, H), "--float", str(pfm), "--validation",
                    "--background", ",".join(map(str, BACKGROUND))] + OPTIONS.get(model.name, [])
            proc = subprocess.run(args, capture_output=True, text=True, timeout=300)
            errors = [l for l in proc.stderr.splitlines() if not l.startswith("phonglab: warning: ")]
            check(model.name + " renders with validation on and no message", proc.returncode == 0 and not errors,
                  proc.stderr)
            if proc.returncode != 0:
                continue
            w, h, rows = read_pfm(pfm)
            covered = [(x, y) for y in range(h) for x in range(w)
                       if tuple(rows[y][3 * x:3 * x + 3]) != BACKGROUND]
            has_camera, has_lights = describe(model)
            if not covered:
                check(model.name + " has geometry on screen", model.name == "valid_full.gltf", "nothing drawn")
                continue
            if not has_camera:
                xs = [x for x, _ in covered]
                ys = [y for _, y in covered]
                inside = min(xs) > 0 and min(ys) > 0 and max(xs) < w - 1 and max(ys) < h - 1
                area = (max(xs) - min(xs) + 1) * (max(ys) - min(ys) + 1) / float(w * h)
                check("%s is framed: bounds inside the frame, %.0f%% of it" % (model.name, 100 * area),
                      inside and area >= 1 / 6.0, "bounds x %d..%d y %d..%d" % (min(xs), max(xs), min(ys), max(ys)))
            if not has_lights:
                shades = {tuple(round(v * 255) for v in rows[y][3 * x:3 * x + 3]) for x, y in covered}
                check("%s is shaded: %d distinct colours inside its silhouette" % (model.name, len(shades)),
                      len(shades) >= 16, "one flat colour")
    print("%d passed, %d failed" % (results["passed"], results["failed"]))
    return 1 if results["failed"] else 0


if __name__ == "__main__":
    sys.exit(main())
