#!/usr/bin/env python3
"""Frames per second of `phonglab view` (a benchmark, not a test): lab08 at 1280x720 in Xvfb on the default device,
without vsync, for a fixed number of frames; prints the viewer's own summary (fps, CPU and GPU time per frame).
With --against-floor RUNS, the viewer (overlay on) and `view --present-floor` (its scene pass presented, nothing
else) take turns RUNS times, and it prints both frames' medians and their ratio (docs/viewer.md, "Frame pacing").

    tools/scripts/bench/bench_viewer.py [--exe build/release/phonglab] [--frames 300] [--size 1280x720] [--scene ...]
                          [--against-floor RUNS]
"""
import argparse
import os
import re
import statistics
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]

ap = argparse.ArgumentParser()
ap.add_argument("--exe", default=str(ROOT / "build/release/phonglab"))
ap.add_argument("--frames", type=int, default=300)
ap.add_argument("--size", default="1280x720")
ap.add_argument("--scene", default=str(ROOT / "scenes/lab08.gltf"))
ap.add_argument("--pipeline", default="specialized", choices=["specialized", "uber"])
ap.add_argument("--no-light-lists", action="store_true")
ap.add_argument("--against-floor", type=int, default=0, metavar="RUNS")
args = ap.parse_args()
xvfb = subprocess.Popen(["Xvfb", "-displayfd", "1", "-screen", "0", "1920x1080x24", "-nolisten", "tcp"],
                        stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
display = ":" + xvfb.stdout.readline().strip()



def frame_ms(extra):
    run = subprocess.run([args.exe, "view", args.scene, "--size", args.size, "--no-vsync", "--frames",
                          str(args.frames), *extra], env=dict(os.environ, DISPLAY=display), capture_output=True,
                         text=True)
    m = re.search(r"frame ([0-9.]+) ms", run.stderr)
    if run.returncode or not m:
        raise SystemExit("view failed: " + run.stderr.strip()[-300:])
    return float(m.group(1))


try:
    if args.against_floor:
        viewer, floor = [], []
        for _ in range(args.against_floor):
            viewer.append(frame_ms([]))
            floor.append(frame_ms(["--present-floor"]))
        v, f = statistics.median(viewer), statistics.median(floor)
        print(f"{Path(args.scene).stem} at {args.size}, {args.frames} frames, {args.against_floor} runs taking turns, "
              f"{os.cpu_count()} cores, LP_NUM_THREADS={os.environ.get('LP_NUM_THREADS', 'unset')}: viewer frame "
              f"{v:.2f} ms (runs {', '.join('%.1f' % x for x in viewer)}), present floor {f:.2f} ms "
              f"(runs {', '.join('%.1f' % x for x in floor)}): {v / f:.3f}x")
        raise SystemExit(0)
    env = dict(os.environ, DISPLAY=display)
    run = subprocess.run([args.exe, "view", args.scene, "--size", args.size, "--no-vsync", "--frames",
                          str(args.frames), "--pipeline", args.pipeline] + (["--no-light-lists"] if args.no_light_lists else []), env=env, capture_output=True, text=True)
    info = subprocess.run([args.exe, "info"], capture_output=True, text=True).stdout
    print(next((l for l in info.splitlines() if l.startswith("chosen:")), ""),
          f"LP_NUM_THREADS={os.environ.get('LP_NUM_THREADS', 'unset')}; {os.cpu_count()} cores")
    label = args.pipeline + (", no light lists" if args.no_light_lists else "")
    print(f"{Path(args.scene).stem} {label}:", run.stderr.strip())
finally:
    xvfb.terminate()
