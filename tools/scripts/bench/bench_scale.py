#!/usr/bin/env python3
"""What a big scene costs (a benchmark, not a test): UV spheres of 10k, 100k, 1M and 4M triangles written as
.glb files, each rendered by `phonglab render --size 1280x720` (the whole process: wall time, peak RSS) and
drawn by `phonglab view` in Xvfb (the scene pass's GPU time per frame, no vsync); lab08 at the same size for
the ratios, each scene's runs taking turns with lab08's so both see the same load. Medians of --runs. Prints the README's scaling table.
--before OLD adds another build's render and lab08 to every turn, and its row under each scene's.

    tools/scripts/bench/bench_scale.py [--exe build/release/phonglab] [--runs 3] [--frames 20] [--sizes 10000,100000,1000000,4000000]
        [--before OLD/phonglab]
"""
import argparse
import json
import math
import os
import re
import statistics
import struct
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]


def sphere_glb(path, triangles):
    """A UV sphere of about `triangles` triangles (2 rings x segments each), indexed, with normals."""
    rings = max(2, int(math.sqrt(triangles / 4)))
    segments = 2 * rings
    pos = []
    for i in range(rings + 1):
        th = math.pi * i / rings
        for j in range(segments + 1):
            ph = 2 * math.pi * j / segments
            pos += [math.sin(th) * math.cos(ph), math.cos(th), math.sin(th) * math.sin(ph)]
    idx = []
    for i in range(rings):
        for j in range(segments):
            a = i * (segments + 1) + j
            b = a + segments + 1
            idx += [a, a + 1, b, a + 1, b + 1, b]
    pb = struct.pack("<%df" % len(pos), *pos)  # the unit sphere's normals are its positions: stored twice,
    ib = struct.pack("<%dI" % len(idx), *idx)  # as an exporter writes them (1M triangles: a 24 MB file)
    count = len(pos) // 3
    gltf = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
            "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2}]}],
            "buffers": [{"byteLength": 2 * len(pb) + len(ib)}],
            "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": len(pb)},
                            {"buffer": 0, "byteOffset": len(pb), "byteLength": len(pb)},
                            {"buffer": 0, "byteOffset": 2 * len(pb), "byteLength": len(ib)}],
            "accessors": [{"bufferView": 0, "componentType": 5126, "count": count, "type": "VEC3",
                           "min": [-1, -1, -1], "max": [1, 1, 1]},
                          {"bufferView": 1, "componentType": 5126, "count": count, "type": "VEC3"},
                          {"bufferView": 2, "componentType": 5125, "count": len(idx), "type": "SCALAR"}]}
    js = json.dumps(gltf).encode()
    js += b" " * (-len(js) % 4)
    body = pb + pb + ib
    Path(path).write_bytes(struct.pack("<III", 0x46546C67, 2, 28 + len(js) + len(body)) +
                           struct.pack("<II", len(js), 0x4E4F534A) + js + struct.pack("<II", len(body), 0x004E4942) + body)
    return len(idx) // 3


def render(exe, scene, out):
    """Wall seconds and peak RSS (MiB) of one `phonglab render` process."""
    start = time.monotonic()
    proc = subprocess.Popen([exe, "render", str(scene), "--size", "1280x720", "--out", str(out)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, status, usage = os.wait4(proc.pid, 0)
    if status != 0:
        raise SystemExit(f"{scene}: render failed")
    return time.monotonic() - start, usage.ru_maxrss / 1024


def frame_ms(exe, scene, frames, display):
    run = subprocess.run([exe, "view", str(scene), "--size", "1280x720", "--no-vsync", "--frames", str(frames)],
                         env=dict(os.environ, DISPLAY=display), capture_output=True, text=True)
    m = re.search(r"GPU scene ([0-9.]+)", run.stderr)
    return float(m.group(1)) if m else float("nan")


def main():
    if len(sys.argv) == 4 and sys.argv[1] == "--make":  # in a process of its own: see below
        print(sphere_glb(sys.argv[2], int(sys.argv[3])))
        return
    ap = argparse.ArgumentParser()
    ap.add_argument("--exe", default=str(ROOT / "build/release/phonglab"))
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--frames", type=int, default=20)
    ap.add_argument("--sizes", default="10000,100000,1000000,4000000")
    ap.add_argument("--before", help="another build's phonglab, measured in the same turns")
    args = ap.parse_args()
    work = Path(tempfile.mkdtemp(prefix="phonglab-scale-"))
    scenes = [("lab08", ROOT / "scenes/lab08.gltf")]
    for n in map(int, args.sizes.split(",")):
        # Made by a child process: a child's peak RSS starts from its parent's at fork, and this one's lists
        # of millions of numbers would count against every render.
        made = int(subprocess.run([sys.executable, __file__, "--make", str(work / f"sphere{n}.glb"), str(n)],
                                  check=True, capture_output=True, text=True).stdout)
        scenes.append((f"{made:,} triangles", work / f"sphere{n}.glb"))
    xvfb = subprocess.Popen(["Xvfb", "-displayfd", "1", "-screen", "0", "1920x1080x24", "-nolisten", "tcp"],
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    display = ":" + xvfb.stdout.readline().strip()
    rows = []
    try:
        for name, scene in scenes:
            builds = [("", args.exe)] + ([(" (before)", args.before)] if args.before else [])
            runs = {b: [] for b, _ in builds}
            labs = {b: [] for b, _ in builds}
            for _ in range(args.runs):
                for b, exe in builds:
                    runs[b].append(render(exe, scene, work / "out.png"))
                    labs[b].append(render(exe, scenes[0][1], work / "out.png")[0])
            for b, exe in builds:
                wall = statistics.median(r[0] for r in runs[b])
                rows.append((name + b, scene.stat().st_size / 2**20, wall, wall / statistics.median(labs[b]),
                             statistics.median(r[1] for r in runs[b]),
                             frame_ms(exe, scene, args.frames, display) if not b else float("nan")))
    finally:
        xvfb.terminate()
    print(f"`phonglab render --size 1280x720`, the whole process (load, first frame, PNG written), medians of "
          f"{args.runs}, each run taking turns with one of lab08's; per frame: `phonglab view` in Xvfb, GPU scene pass, median of {args.frames} frames. "
          f"LP_NUM_THREADS={os.environ.get('LP_NUM_THREADS', 'unset')}, {os.cpu_count()} cores.\n")
    print("| scene | file MiB | render ms | × lab08 | peak MiB | per frame ms |\n|---|---|---|---|---|---|")
    for name, size, wall, ratio, rss, ms in rows:
        print(f"| {name} | {size:.1f} | {wall * 1000:.0f} | {ratio:.2f} | {rss:.0f} | {ms:.1f} |")


if __name__ == "__main__":
    main()
