#!/usr/bin/env python3
"""Times the whole `phonglab render` process, start to exit, and its peak memory (a benchmark, not a test).

    tools/scripts/bench/bench_render.py [--exe build/release/phonglab] [--runs 20] [-- extra render args]

Prints the median, min and max wall time and the peak RSS over the runs, with the device and thread count.
"""
import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--exe", default=str(ROOT / "build/release/phonglab"))
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--scene", default=str(ROOT / "scenes/lab08.gltf"))
    ap.add_argument("--size", default="320x240")
    args, extra = ap.parse_known_args()
    out = Path(tempfile.mkdtemp()) / "x.png"
    cmd = [args.exe, "render", args.scene, "--size", args.size, "--out", str(out)] + [a for a in extra if a != "--"]
    walls, rss = [], []
    for i in range(args.runs + 1):  # the first run warms the disk caches and the pipeline cache
        start = time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL)
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - start
        if status != 0:
            sys.exit("phonglab failed: " + " ".join(cmd))
        if i:
            walls.append(wall * 1000)
            rss.append(usage.ru_maxrss / 1024)
    info = subprocess.run([args.exe, "info"], capture_output=True, text=True).stdout
    chosen = next((l for l in info.splitlines() if l.startswith("chosen:")), "chosen: ?")
    print(" ".join(cmd[1:]))
    print(f"{chosen}; LP_NUM_THREADS={os.environ.get('LP_NUM_THREADS', 'unset')}; {os.cpu_count()} cores")
    print(f"wall ms over {args.runs} runs: median {statistics.median(walls):.1f}, min {min(walls):.1f}, "
          f"max {max(walls):.1f}")
    print(f"peak RSS MiB: median {statistics.median(rss):.1f}, max {max(rss):.1f}")


if __name__ == "__main__":
    main()
