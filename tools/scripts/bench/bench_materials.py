#!/usr/bin/env python3
"""What material switches cost (a benchmark, not a test): tools/scripts/bench/many_materials.py's hall (75,168 triangles in
1,044 `usemtl` runs over 15 materials) against the same triangles under one material, in `phonglab view` at
1280x720 in Xvfb without vsync, each run taking turns with the others: merged draws (the default), the same
file with --separate-draws (one call per run), and the one-material copy. Medians of the scene pass's GPU time
per frame. Prints the README's row (docs/bench.md, "Material switches"). --glazed adds the hall's windows and
lamps, blended, in three glass materials (a stand-in for a cathedral's, such as Sibenik's). --scene measures a
user's OBJ file instead (Sibenik's own, where one has it): its folder is copied to a scratch folder (the loader
reads nothing outside a scene's folder) beside a copy of the file whose every face is under its first textured
material.

    tools/scripts/bench/bench_materials.py [--exe build/release/phonglab] [--runs 5] [--frames 40]
                                           [--glazed | --scene FILE.obj]
"""
import argparse
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]
sys.path.insert(0, str(Path(__file__).resolve().parent))
import many_materials  # noqa: E402


def scene_pass(exe, scene, frames, display, extra=()):
    """The scene pass's median GPU ms and the draw calls it records, from the viewer's --frames summary."""
    run = subprocess.run([exe, "view", str(scene), "--size", "1280x720", "--no-vsync", "--frames", str(frames),
                          *extra], env=dict(os.environ, DISPLAY=display), capture_output=True, text=True)
    ms = re.search(r"GPU scene ([0-9.]+)", run.stderr)
    calls = re.search(r"(\d+) draw calls a scene pass", run.stderr)
    if run.returncode or not ms or not calls:
        raise SystemExit(f"{scene}: view failed: {run.stderr.strip()[-400:]}")
    return float(ms.group(1)), int(calls.group(1))


def textured_material(obj):
    """The first material of the OBJ's libraries with a diffuse map, else the first one used."""
    first_used = None
    for line in open(obj, errors="replace"):
        if line.startswith("mtllib "):
            library = obj.parent / line.split(None, 1)[1].strip()
            name = None
            for entry in open(library, errors="replace") if library.is_file() else []:
                words = entry.split()
                if words[:1] == ["newmtl"] and len(words) > 1:
                    name = words[1]
                elif words[:1] == ["map_Kd"] and name:
                    return name
        elif line.startswith("usemtl ") and first_used is None:
            first_used = line.split(None, 1)[1].strip()
    return first_used


def user_scene(path, scratch):
    """The OBJ's folder copied into `scratch`, with the file and its one-material copy there."""
    path = Path(path).resolve()
    folder = scratch / "scene"
    shutil.copytree(path.parent, folder)
    material = textured_material(path)
    if material is None:
        raise SystemExit(f"{path}: no usemtl line: one material already")
    one = folder / (path.stem + ".one-material.obj")
    with open(folder / path.name, errors="replace") as src, open(one, "w") as out:
        for line in src:
            out.write(f"usemtl {material}\n" if line.startswith("usemtl ") else line)
    return folder / path.name, one


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--exe", default=str(ROOT / "build/release/phonglab"))
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--frames", type=int, default=40)
    ap.add_argument("--glazed", action="store_true", help="the hall with its blended windows and lamps")
    ap.add_argument("--scene", help="a user's OBJ file instead of the hall (Sibenik's, where one has it)")
    args = ap.parse_args()
    if args.glazed and args.scene:
        ap.error("--glazed glazes the hall; --scene measures a file as it is")
    scratch = Path(tempfile.mkdtemp(prefix="phonglab-materials-"))
    hall, one = (user_scene(args.scene, scratch) if args.scene else
                 many_materials.write(scratch, glazed=args.glazed))
    faces = [line.split() for line in open(hall, errors="replace") if line.startswith("f ")]
    triangles = sum(len(face) - 3 for face in faces)  # a polygon of n corners is n - 2 triangles
    runs = sum(1 for line in open(hall, errors="replace") if line.startswith("usemtl "))
    cases = [(f"{runs:,} material runs, merged", hall, ()), (f"{runs:,} material runs, --separate-draws", hall,
             ("--separate-draws",)), ("one material", one, ())]
    xvfb = subprocess.Popen(["Xvfb", "-displayfd", "1", "-screen", "0", "1920x1080x24", "-nolisten", "tcp"],
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    display = ":" + xvfb.stdout.readline().strip()
    times = {name: [] for name, _, _ in cases}
    calls = {}
    try:
        for _ in range(args.runs):
            for name, scene, extra in cases:
                ms, n = scene_pass(args.exe, scene, args.frames, display, extra)
                times[name].append(ms)
                calls[name] = n
    finally:
        xvfb.terminate()
        shutil.rmtree(scratch, ignore_errors=True)
    info = subprocess.run([args.exe, "info"], capture_output=True, text=True).stdout
    device = next((l for l in info.splitlines() if l.startswith("chosen:")), "chosen: ?")
    base = statistics.median(times["one material"])
    print(f"{device}; LP_NUM_THREADS={os.environ.get('LP_NUM_THREADS', 'unset')}, {os.cpu_count()} cores. "
          f"`phonglab view` at 1280x720 in Xvfb, GPU scene pass, medians of {args.runs} runs of {args.frames} "
          f"frames taking turns.\n")
    title = f"{Path(args.scene).name}, " if args.scene else ""
    print(f"| {title}{triangles:,} triangles{', glazed' if args.glazed else ''} | draw calls | scene pass ms | "
          "× one material |\n|---|---|---|---|")
    for name, _, _ in cases:
        ms = statistics.median(times[name])
        print(f"| {name} | {calls[name]} | {ms:.1f} | {ms / base:.2f} |")


if __name__ == "__main__":
    main()
