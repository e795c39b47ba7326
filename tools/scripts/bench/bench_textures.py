#!/usr/bin/env python3
"""What textures cost (a benchmark, not a test): scenes of 1, 4 and 16 distinct 2048x2048 base color
textures (PNG, a pattern per texture), each rendered by `phonglab render --size 1280x720` (the whole
process: wall time, peak RSS), taking turns with lab08 at the same size so both see the same load. Medians of
--runs. Prints the README's texture rows. --scene measures the files given instead (a real model such as
DamagedHelmet); --before OLD adds another build, each of its runs taking turns with this build's.

    tools/scripts/bench/bench_textures.py [--exe build/ci/phonglab] [--runs 5] [--counts 1,4,16]
        [--scene FILE]... [--before OLD/phonglab]
"""
import argparse
import json
import os
import statistics
import struct
import subprocess
import tempfile
import time
import zlib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]
SIDE = 2048


def png(path, seed):
    """A 2048x2048 RGBA PNG: stripes whose colors and period depend on seed (not all one color, so that the
    decoder and the mip chain do real work)."""
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xffffffff)
    z = zlib.compressobj(6)
    data = b""
    for y in range(SIDE):
        band = bytes(((x * (seed + 3) // 16 + y // (8 + seed)) * 37 + seed * 11) % 256 for x in range(0, 256))
        row = (band[:64] + band[64:128] + band[128:192] + band[192:]) * (SIDE * 4 // 256)
        data += z.compress(b"\x00" + row)
    data += z.flush()
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", SIDE, SIDE, 8, 6, 0, 0, 0)) +
                     chunk(b"IDAT", data) + chunk(b"IEND", b""))


def scene(folder, count):
    """count quads in a row, each with its own texture."""
    pos, uv, idx = [], [], []
    for i in range(count):
        x0 = i * 1.1
        pos += [x0, 0, 0, x0 + 1, 0, 0, x0 + 1, 1, 0, x0, 1, 0]
        uv += [0, 1, 1, 1, 1, 0, 0, 0]
        b = 4 * i
        idx += [b, b + 1, b + 2, b, b + 2, b + 3]
    pb, tb, ib = struct.pack("<%df" % len(pos), *pos), struct.pack("<%df" % len(uv), *uv), struct.pack("<%dI" % len(idx), *idx)
    (folder / "mesh.bin").write_bytes(pb + tb + ib)
    doc = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
           "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2 + i, "material": i}
                                      for i in range(count)]}],
           "buffers": [{"uri": "mesh.bin", "byteLength": len(pb) + len(tb) + len(ib)}],
           "bufferViews": [{"buffer": 0, "byteLength": len(pb)}, {"buffer": 0, "byteOffset": len(pb), "byteLength": len(tb)}] +
                          [{"buffer": 0, "byteOffset": len(pb) + len(tb) + 24 * i, "byteLength": 24} for i in range(count)],
           "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4 * count, "type": "VEC3",
                          "min": [0, 0, 0], "max": [1.1 * count, 1, 0]},
                         {"bufferView": 1, "componentType": 5126, "count": 4 * count, "type": "VEC2"}] +
                        [{"bufferView": 2 + i, "componentType": 5125, "count": 6, "type": "SCALAR"} for i in range(count)],
           "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": i}}} for i in range(count)],
           "textures": [{"source": i} for i in range(count)],
           "images": [{"uri": "t%d.png" % i} for i in range(count)]}
    for i in range(count):
        png(folder / ("t%d.png" % i), i)
    path = folder / "textures.gltf"
    path.write_text(json.dumps(doc))
    return path


def measure(exe, scene_path, out):
    start = time.monotonic()
    pid = os.fork()
    if pid == 0:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        os.execv(exe, [exe, "render", str(scene_path), "--size", "1280x720", "--out", str(out)])
    _, status, usage = os.wait4(pid, 0)
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit("render failed: %s" % scene_path)
    return time.monotonic() - start, usage.ru_maxrss / 1024.0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--exe", default=str(ROOT / "build" / "ci" / "phonglab"))
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--counts", default="1,4,16")
    ap.add_argument("--scene", action="append", default=[], help="a scene file to measure instead")
    ap.add_argument("--before", help="another build's phonglab, measured in the same turns")
    a = ap.parse_args()
    lab = ROOT / "scenes" / "lab08.gltf"
    builds = [("this build", a.exe)] + ([("before", a.before)] if a.before else [])
    rows = []
    with tempfile.TemporaryDirectory(prefix="phonglab-bench-textures-") as t:
        scenes = [(Path(p).name, Path(p)) for p in a.scene]
        for count in [] if a.scene else map(int, a.counts.split(",")):
            folder = Path(t) / str(count)
            folder.mkdir()
            scenes.append((f"{count} textures of 2048x2048", scene(folder, count)))
        for name, path in scenes:
            times = {b: ([], [], []) for b, _ in builds}
            for _ in range(a.runs):
                for b, exe in builds:
                    seconds, peak = measure(exe, path, Path(t) / "o.png")
                    times[b][0].append(seconds)
                    times[b][1].append(peak)
                    times[b][2].append(measure(exe, lab, Path(t) / "l.png")[0])
            for b, _ in builds:
                scene_s, peaks, labs = times[b]
                ratios = [x / y for x, y in zip(scene_s, labs)]
                rows.append((name, b, statistics.median(scene_s), statistics.median(labs),
                             statistics.median(ratios), statistics.median(peaks)))
    print("| scene | build | render 1280x720 | lab08 | as a multiple of lab08's (median of the turns) | peak RSS |")
    print("|---|---|---|---|---|---|")
    for name, b, seconds, lab_seconds, ratio, peak in rows:
        print("| %s | %s | %.3f s | %.3f s | %.2fx | %.0f MiB |" % (name, b, seconds, lab_seconds, ratio, peak))
    print("(medians of %d runs taking turns with lab08%s; %d cores)" %
          (a.runs, " and between the builds" if a.before else "", os.cpu_count()))

if __name__ == "__main__":
    main()
