#!/usr/bin/env python3
"""Batch capture against one process per frame (a benchmark, not a test): N copies of a scene rendered by one
`phonglab render SCENE... --out-dir DIR` call, and by N `phonglab render SCENE --out F.png` processes, in
alternating rounds so that both see the same load.

    tools/scripts/bench/bench_batch.py [--exe build/release/phonglab] [--count 12] [--rounds 5] [--size 320x240]

Prints the median wall time of each and their ratio, with the device and thread count.
"""
import argparse
import os
import shutil
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--exe", default=str(ROOT / "build/release/phonglab"))
    ap.add_argument("--scene", default=str(ROOT / "scenes/lab08.gltf"))
    ap.add_argument("--count", type=int, default=12)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--size", default="320x240")
    args = ap.parse_args()
    work = Path(tempfile.mkdtemp(prefix="phonglab-batch-"))
    scenes = []
    for i in range(args.count):  # one name each: --out-dir names the outputs after the scenes
        copy = work / ("scene_%02d.gltf" % i)
        shutil.copy(args.scene, copy)
        scenes.append(str(copy))
    out = work / "out"
    out.mkdir()
    batch, separate = [], []
    subprocess.run([args.exe, "render", scenes[0], "--size", args.size, "--out", str(out / "warm.png")],
                   check=True, capture_output=True)  # warms the disk and pipeline caches
    for _ in range(args.rounds):
        t = time.perf_counter()
        subprocess.run([args.exe, "render", *scenes, "--size", args.size, "--out-dir", str(out)], check=True,
                       capture_output=True)
        batch.append(time.perf_counter() - t)
        t = time.perf_counter()
        for s in scenes:
            subprocess.run([args.exe, "render", s, "--size", args.size, "--out", str(out / "one.png")], check=True,
                           capture_output=True)
        separate.append(time.perf_counter() - t)
    device = subprocess.run([args.exe, "info"], capture_output=True, text=True).stdout
    chosen = next((l for l in device.splitlines() if l.startswith("chosen:")), "chosen: ?")
    print("%s, LP_NUM_THREADS=%s, %d cores" % (chosen, os.environ.get("LP_NUM_THREADS", "unset"), os.cpu_count()))
    b, s = statistics.median(batch), statistics.median(separate)
    print("%d renders at %s: one call %.0f ms, %d processes %.0f ms (medians of %d rounds): %.2fx" %
          (args.count, args.size, 1000 * b, args.count, 1000 * s, args.rounds, b / s))
    shutil.rmtree(work)


if __name__ == "__main__":
    main()
