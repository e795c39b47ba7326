#!/usr/bin/env python3
"""Models nobody here wrote, as a user opens them: every model with geometry in ../shared/real-models/ and
../shared/gltf-samples/ renders with the validation layer on and no message; a file without a camera is framed
(its screen bounds inside the frame, covering at least a sixth of it); a file without lights is shaded (not
one flat colour inside its silhouette); its draws merged by material give the frame of one call per draw
(--separate-draws). Skips when ../shared is absent. docs/scenes.md has the rules.

usage: test_real_models.py PHONGLAB SOURCE_DIR
"""
import json
import os
import shutil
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


def mean_colour(rows, pixels):
    n = max(1, len(pixels))
    return [sum(rows[y][3 * x + k] for x, y in pixels) / n for k in range(3)]


def blue_share(rows, pixels):
    return sum(1 for x, y in pixels if rows[y][3 * x + 2] > 1.3 * rows[y][3 * x] + 0.02) / max(1, len(pixels))


# What the textures must show, per model (docs/scenes.md, "Textures"): colour statistics of the covered pixels.
TEXTURED = {
    "Duck.gltf": ("is yellow (its base color texture)",
                  lambda rows, px: (lambda m: m[0] > 1.5 * m[2] and m[1] > 1.2 * m[2])(mean_colour(rows, px))),
    "BoxTextured.gltf": ("shows its logo (blue texels)", lambda rows, px: blue_share(rows, px) > 0.1),
    "CesiumMan.gltf": ("shows its texture (blue texels)", lambda rows, px: blue_share(rows, px) > 0.05),
    "DamagedHelmet.glb": ("is textured, not white", lambda rows, px: max(mean_colour(rows, px)) < 0.6),
    "Fox.glb": ("is orange (its texture)",
                lambda rows, px: (lambda m: m[0] > 1.5 * m[2])(mean_colour(rows, px))),
    # map_Kd on five materials, written .\\name.jpg: brown-grey texels, not five flat colours
    "spider.obj": ("shows its map_Kd textures (hundreds of colours, warm)",
                   lambda rows, px: len({tuple(round(v * 255) for v in rows[y][3 * x:3 * x + 3]) for x, y in px}) > 300
                   and (lambda m: m[0] > m[2])(mean_colour(rows, px))),
    "MixedLightingExample.gltf": ("is lit, not black, at its exposure",
                                  lambda rows, px: max(mean_colour(rows, px)) > 0.05),
}
REFERENCE_SIZE = (160, 120)


def compare_with_reference(model, t):
    """The GPU frame against `phonglab reference` (the double-precision oracle) at a low resolution: at most
    1% of the pixels may differ by more than 0.02 in a channel (silhouettes and texture filtering at edges)."""
    w, h = REFERENCE_SIZE
    gpu, ref = Path(t) / (model.stem + "-small.pfm"), Path(t) / (model.stem + "-ref.pfm")
    common = ["--size", "%dx%d" % (w, h), "--background", ",".join(map(str, BACKGROUND))] + OPTIONS.get(model.name, [])
    a = subprocess.run([EXE, "render", str(model), "--float", str(gpu), "--validation"] + common, capture_output=True, text=True,
                       timeout=300)
    b = subprocess.run([EXE, "reference", str(model), "--float", str(ref)] + common, capture_output=True, text=True,
                       timeout=600)
    if a.returncode or b.returncode:
        check(model.name + " renders on the GPU and in the reference", False, a.stderr + b.stderr)
        return
    c = subprocess.run([EXE, "diff", str(gpu), str(ref), "--max-diff", "0.02", "--max-pixels", str(w * h // 100)],
                       capture_output=True, text=True, timeout=60)
    check("%s matches the reference: %s" % (model.name, c.stdout.strip() or c.stderr.strip()), c.returncode == 0,
          c.stdout + c.stderr)


def without_masks(model, workdir):
    """A copy of a .gltf whose MASK materials are drawn opaque, so that framing is judged on the geometry
    rather than on the texels its alpha keeps (a masked quad shows only its ornament); None when it has none."""
    if model.suffix != ".gltf":
        return None
    doc = json.loads(model.read_bytes())
    masked = [m for m in doc.get("materials", []) if m.get("alphaMode") == "MASK"]
    if not masked:
        return None
    for m in masked:
        del m["alphaMode"]
    folder = Path(workdir) / ("opaque-" + model.stem)
    shutil.copytree(model.parent, folder)
    copy = folder / model.name
    copy.write_text(json.dumps(doc))
    return copy


def covered_pixels(pfm):
    w, h, rows = read_pfm(pfm)
    return w, h, rows, [(x, y) for y in range(h) for x in range(w) if tuple(rows[y][3 * x:3 * x + 3]) != BACKGROUND]


def main():
    if not SHARED.is_dir():
        if os.environ.get("CI"):
            print("FAIL: ../shared is absent, and CI (CI is set) expects its models")
            print("0 passed, 1 failed")
            return 1
        # ctest counts it as skipped, not passed (SKIP_RETURN_CODE 77 in tests/CMakeLists.txt).
        print("SKIP: ../shared is absent")
        print("0 passed, 0 failed, 1 skipped")
        return 77
    models = sorted(list((SHARED / "real-models").glob("*/*.gl*")) + list((SHARED / "real-models").glob("*/*.obj")) +
                    list((SHARED / "gltf-samples").glob("*/*.gltf")))
    if len(models) < 20:
        check("../shared holds the models this test expects (at least 20, found %d)" % len(models), False)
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
            separate = Path(t) / (model.stem + "-separate.pfm")
            split = subprocess.run(args[:5] + ["--float", str(separate), "--separate-draws"] + args[7:],
                                   capture_output=True, text=True, timeout=300)
            check(model.name + " merged draws give the frame of one call per draw",
                  split.returncode == 0 and separate.read_bytes() == pfm.read_bytes(), split.stderr)
            w, h, rows, covered = covered_pixels(pfm)
            has_camera, has_lights = describe(model)
            geometry = covered
            if not covered:
                check(model.name + " has geometry on screen", model.name == "valid_full.gltf", "nothing drawn")
                continue
            if not has_camera:
                opaque = without_masks(model, t)
                if opaque:
                    opaque_pfm = Path(t) / (model.stem + "-opaque.pfm")
                    subprocess.run(args[:2] + [str(opaque)] + args[3:5] + ["--float", str(opaque_pfm)] + args[7:],
                                   capture_output=True, timeout=300, check=True)
                    geometry = covered_pixels(opaque_pfm)[3]
                xs = [x for x, _ in geometry]
                ys = [y for _, y in geometry]
                inside = min(xs) > 0 and min(ys) > 0 and max(xs) < w - 1 and max(ys) < h - 1
                area = (max(xs) - min(xs) + 1) * (max(ys) - min(ys) + 1) / float(w * h)
                check("%s is framed: bounds inside the frame, %.0f%% of it" % (model.name, 100 * area),
                      inside and area >= 1 / 6.0, "bounds x %d..%d y %d..%d" % (min(xs), max(xs), min(ys), max(ys)))
            if model.name in TEXTURED:
                what, ok = TEXTURED[model.name]
                check("%s %s" % (model.name, what), ok(rows, covered), "mean colour %s" % mean_colour(rows, covered))
            if model.name == "01_alpha_mask.gltf":
                holes = len(geometry) - len(covered)
                check("01_alpha_mask.gltf has holes where its alpha is under the cutoff (%d pixels)" % holes,
                      holes > len(geometry) // 4, "")
            compare_with_reference(model, t)
            if not has_lights:
                shades = {tuple(round(v * 255) for v in rows[y][3 * x:3 * x + 3]) for x, y in covered}
                check("%s is shaded: %d distinct colours inside its silhouette" % (model.name, len(shades)),
                      len(shades) >= 16, "one flat colour")
    print("%d passed, %d failed" % (results["passed"], results["failed"]))
    return 1 if results["failed"] else 0


if __name__ == "__main__":
    sys.exit(main())
