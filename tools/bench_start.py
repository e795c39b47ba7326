#!/usr/bin/env python3
"""The whole `phonglab render` process against the minimal raw-Vulkan program `phonglab-raw` (instance, device,
one pipeline, one frame, an image written), start to exit, in alternating turns (a benchmark, not a test).

    tools/bench_start.py [--build build/release] [--runs 12] [--size 320x240]

phonglab keeps a pipeline cache on disk and phonglab-raw has none, so the fair comparison is phonglab with a
cold cache (a fresh XDG_CACHE_HOME each run); the warm figure is what a user sees from the second run on.
Prints medians and ratios, with the device and thread count.
"""
import argparse
import os
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def timed(cmd, env=None):
    start = time.perf_counter()
    subprocess.run(cmd, stdout=subprocess.DEVNULL, check=True, env=env)
    return (time.perf_counter() - start) * 1000


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default=str(ROOT / "build/release"))
    ap.add_argument("--runs", type=int, default=12)
    ap.add_argument("--size", default="320x240")
    args = ap.parse_args()
    exe, raw = Path(args.build) / "phonglab", Path(args.build) / "phonglab-raw"
    w, h = args.size.split("x")
    out = Path(tempfile.mkdtemp(prefix="phonglab-start-"))
    render = [str(exe), "render", str(ROOT / "scenes/lab08.gltf"), "--size", args.size, "--out", str(out / "x.png")]
    warm, cold, minimal, info = [], [], [], []
    timed(render)  # fills the pipeline cache
    for _ in range(args.runs):
        warm.append(timed(render))
        cold.append(timed(render, dict(os.environ, XDG_CACHE_HOME=tempfile.mkdtemp(dir=out))))
        minimal.append(timed([str(raw), w, h, "1", str(out / "x.ppm")]))
        info.append(timed([str(exe), "info"]))
    device = subprocess.run([str(exe), "info"], capture_output=True, text=True).stdout
    chosen = next((l for l in device.splitlines() if l.startswith("chosen:")), "chosen: ?")
    print("%s, LP_NUM_THREADS=%s, %d cores" % (chosen, os.environ.get("LP_NUM_THREADS", "unset"), os.cpu_count()))
    m = {k: statistics.median(v) for k, v in (("warm", warm), ("cold", cold), ("raw", minimal), ("info", info))}
    print("render %s, medians of %d: warm cache %.0f ms, cold cache %.0f ms; phonglab-raw %.0f ms; info %.0f ms" %
          (args.size, args.runs, m["warm"], m["cold"], m["raw"], m["info"]))
    print("ratio to phonglab-raw: cold %.2fx, warm %.2fx" % (m["cold"] / m["raw"], m["warm"] / m["raw"]))


if __name__ == "__main__":
    main()
