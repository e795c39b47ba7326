#!/usr/bin/env python3
"""phonglab explain as a student runs it: on every committed scene and a few pixels each, the terms add up to
`reference`, `reference` is the reference renderer's pixel and `gpu` the float frame's (render --float), in
several variants; a pixel outside the lab spot's cone gets nothing from it, one inside does; a pixel on the
sphere's far side from the light has lum 0 and no specular; bad input gives one line and exit 2 or 1.

usage: test_explain.py PHONGLAB SOURCE_DIR [--quick]

--quick (the sanitizer build): lab08 in two variants, the cone and lum checks and the bad input; the tracer's
and the JSON's host paths without every scene's GPU frames.
"""
import json
import struct
import subprocess
import sys
import tempfile
from pathlib import Path

EXE = sys.argv[1]
QUICK = "--quick" in sys.argv[3:]
ROOT = Path(sys.argv[2]).resolve()
W, H = 96, 72
SIZE = f"{W}x{H}"
failures = []
checks = 0


def check(name, ok, detail=""):
    global checks
    checks += 1
    if not ok:
        failures.append(name)
        print("FAIL " + name + ("\n     " + detail if detail else ""))


def run(*args):
    return subprocess.run([EXE, *map(str, args)], capture_output=True, text=True, timeout=300)


def read_pfm(path):
    data = path.read_bytes()
    header = data.split(b"\n", 3)
    w, h = map(int, header[1].split())
    floats = struct.unpack("<%df" % (w * h * 3), header[3][: w * h * 12])
    return lambda x, y: floats[((h - 1 - y) * w + x) * 3:((h - 1 - y) * w + x) * 3 + 3]  # bottom row first


def f32(v):
    return struct.unpack("<f", struct.pack("<f", v))[0]


def explain(scene, x, y, *options):
    result = run("explain", scene, "--pixel", f"{x},{y}", "--size", SIZE, "--json", *options)
    if result.returncode != 0:
        raise RuntimeError(f"explain {scene} {x},{y} {options}: {result.stderr.strip()}")
    return json.loads(result.stdout)


def term_sum(e):
    total = [0.0, 0.0, 0.0]
    for key in ("emissive", "ambient", "unlit", "background"):
        total = [t + v for t, v in zip(total, e.get(key, [0, 0, 0]))]
    for light in e.get("lights", []):
        total = [t + d + s for t, d, s in zip(total, light["diffuse"], light["specular"])]
    return total


def check_scene(scene, options, temp):
    """A handful of pixels of one scene in one variant, against both renderers' frames."""
    label = f"{scene.relative_to(ROOT)} {' '.join(options)}".strip()
    gpu_pfm, ref_pfm = temp / "gpu.pfm", temp / "ref.pfm"
    r = run("render", scene, "--size", SIZE, "--float", gpu_pfm, *options)
    check(f"{label}: render", r.returncode == 0, r.stderr)
    r = run("reference", scene, "--size", SIZE, "--float", ref_pfm, *options)
    check(f"{label}: reference", r.returncode == 0, r.stderr)
    if failures:
        return
    gpu, ref = read_pfm(gpu_pfm), read_pfm(ref_pfm)
    hits = 0
    for x, y in [(W // 2, H // 2), (W // 4, H // 3), (3 * W // 4, H // 3), (W // 4, 3 * H // 4),
                 (3 * W // 4, 3 * H // 4), (W // 2, 5 * H // 6), (1, 1)]:
        e = explain(scene, x, y, *options)
        hits += e["hit"]
        where = f"{label} pixel {x},{y}"
        check(f"{where}: pixel echoed", e["pixel"] == [x, y], str(e["pixel"]))
        check(f"{where}: gpu is render --float's pixel", [f32(v) for v in e["gpu"]] == list(gpu(x, y)),
              f"{e['gpu']} vs {gpu(x, y)}")
        check(f"{where}: reference is the reference's pixel",
              [f32(v) for v in e["reference"]] == list(ref(x, y)), f"{e['reference']} vs {ref(x, y)}")
        if e["hit"]:
            total = term_sum(e)
            # reference is the float the frame stores; the terms are double.
            check(f"{where}: terms add up to reference",
                  all(abs(t - v) <= 1e-6 * max(1.0, abs(v)) for t, v in zip(total, e["reference"])),
                  f"sum {total} vs reference {e['reference']}")
            for light in e["lights"]:
                if not light["lum"]:
                    check(f"{where}: light {light['index']} without lum has no specular",
                          light["specular"] == [0.0, 0.0, 0.0], str(light))
    check(f"{label}: some sampled pixel hits a surface", hits > 0)


def check_cone_and_lum():
    lab = ROOT / "scenes" / "lab08.gltf"
    # The lab's spot (F): the floor far from its center is outside the cone, the floor below the light inside.
    inside = outside = None
    for x, y in [(W // 2, 5 * H // 6), (W // 2, H - 2), (2, H - 2), (W - 3, H - 2), (W // 2, H // 2 + 12),
                 (W // 6, 2 * H // 3), (5 * W // 6, 2 * H // 3)]:
        e = explain(lab, x, y, "--toggle-spot")
        if not e["hit"]:
            continue
        spot = e["lights"][0]
        check(f"lab08 spot pixel {x},{y}: type spot", spot["type"] == "spot", spot["type"])
        cone = spot["cone"]
        if not cone["inside"] and outside is None:
            outside = (x, y, spot)
        if cone["inside"] and spot["spot"] > 0 and inside is None:
            inside = (x, y, spot)
    check("lab08 spot: some sampled pixel lies outside the cone", outside is not None)
    check("lab08 spot: some sampled pixel lies inside the cone", inside is not None)
    if outside:
        x, y, spot = outside
        check(f"lab08 spot pixel {x},{y} outside the cone: spot 0, no diffuse or specular",
              spot["spot"] == 0 and spot["diffuse"] == [0.0, 0.0, 0.0] and spot["specular"] == [0.0, 0.0, 0.0]
              and spot["cone"]["dot_minus_l_s"] <= spot["cone"]["cos_cut_off"], str(spot))
    if inside:
        x, y, spot = inside
        check(f"lab08 spot pixel {x},{y} inside the cone: diffuse from the spot",
              spot["cone"]["dot_minus_l_s"] > spot["cone"]["cos_cut_off"] and min(spot["diffuse"]) > 0, str(spot))
    # A sphere's far side from a light: interpolation.gltf's coarse sphere, lit from one side, along a row.
    spheres = ROOT / "scenes" / "interpolation.gltf"
    dark = None
    for x in range(W // 2, W):
        e = explain(spheres, x, 40)
        if e["hit"] and "sphere" in e["object"]["material_name"]:
            light = next((l for l in e["lights"] if l["n_dot_l"] < 0), None)
            if light:
                dark = (x, light)
                break
    check("interpolation.gltf: a sphere pixel facing away from a light is found", dark is not None)
    if dark:
        x, light = dark
        check(f"interpolation.gltf pixel {x},40, the sphere's far side: lum 0, no diffuse or specular",
              light["lum"] == 0 and light["diffuse"] == [0.0, 0.0, 0.0] and light["specular"] == [0.0, 0.0, 0.0],
              str(light))


def check_bad_input():
    lab = ROOT / "scenes" / "lab08.gltf"
    for args, code, words in [
        (["--pixel", f"{W},0"], 2, "outside the"),
        (["--pixel", "3"], 2, "is not X,Y"),
        (["--pixel", "-1,4"], 2, "is not X,Y"),
        (["--pixel", "1,2x"], 2, "is not X,Y"),
        ([], 2, "needs --pixel"),
    ]:
        r = run("explain", lab, "--size", SIZE, *args)
        lines = r.stderr.strip().splitlines()
        check(f"explain {' '.join(args) or '(no pixel)'}: exit {code}, one line naming it",
              r.returncode == code and len(lines) == 1 and words in r.stderr and not r.stdout,
              f"exit {r.returncode}: {r.stderr!r}")
    r = run("explain", ROOT / "scenes" / "no_such.gltf", "--pixel", "1,1")
    check("explain on a missing scene: exit 1, one line naming the file",
          r.returncode == 1 and len(r.stderr.strip().splitlines()) == 1 and "no_such.gltf" in r.stderr,
          f"exit {r.returncode}: {r.stderr!r}")


def main():
    lab = ROOT / "scenes" / "lab08.gltf"
    scenes = sorted((ROOT / "scenes").glob("*.gltf")) + [ROOT / "scenes" / "hard" / n for n in (
        "back_faces.gltf", "spot_in_floor.gltf", "lamp_in_floor.gltf")]
    variants = (["--toggle-spot"], ["--interp", "flat"], ["--interp", "noperspective"], ["--lighting", "vertex"],
                ["--specular", "phong", "--toggle-spot"])
    if QUICK:
        scenes, variants = [ROOT / "scenes" / "textured.gltf"], (["--lighting", "vertex"],)
    with tempfile.TemporaryDirectory() as temp:
        for scene in scenes:
            check_scene(scene, [], Path(temp))
        for options in variants:
            check_scene(lab, options, Path(temp))
        if not QUICK:
            check_scene(ROOT / "scenes" / "textured.gltf", ["--interp", "noperspective"], Path(temp))
    check_cone_and_lum()
    check_bad_input()
    print(f"{checks - len(failures)} passed, {len(failures)} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
