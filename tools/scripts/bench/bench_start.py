#!/usr/bin/env python3
"""The whole `phonglab render scenes/lab08.gltf` process against ../shared/anchors/minimal-vk, the smallest
offscreen Vulkan program for the same kind of frame (instance, device, one pipeline, one frame, an image
written), start to exit, taking turns (a benchmark, not a test). docs/bench.md, "Start-up".

    tools/scripts/bench/bench_start.py [--build build/release] [--before OLD_BUILD] [--runs 15] [--size 320x240]
    tools/scripts/bench/bench_start.py --first-run [--build B] [--against OLD_BUILD] [--runs 15]

--first-run times a variant's first run (its specialized modules removed from a private cache's folder, the
pipeline cache kept) against the run after it, taking turns with --against's build where given
(docs/specialization.md, "Ahead of the frame").

--before times the build before's render in the same turns, and gives its ratio beside this one's. Both
builds use the same cache folder (~/.cache/phonglab), as two builds of one user's do.

It builds minimal-vk with the anchor's own build.sh when /tmp/minimal-vk is missing. Prints the medians, the
ratio (of the medians, and the median of each turn's own ratio), and phonglab's phases (PHONGLAB_PHASES=1:
load and device, renderer, frame, teardown, write), with the device and thread count. `phonglab info`
(instance and device alone) is timed beside them.
"""
import argparse
import os
import re
import shutil
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]
ANCHOR = ROOT.parent / "shared" / "anchors" / "minimal-vk"


def timed(cmd, cwd=None, env=None):
    start = time.perf_counter()
    proc = subprocess.run(cmd, cwd=cwd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                          check=True)
    return (time.perf_counter() - start) * 1000, proc.stderr


def first_run(builds, runs, size):
    """Each build's first run of lab08's variant against its second, in caches of their own."""
    out = Path(tempfile.mkdtemp(prefix="phonglab-first-run-"))
    times = {}
    for b in builds:
        env = dict(os.environ, XDG_CACHE_HOME=str(out / Path(b).name / "cache"))
        cmd = [str(Path(b) / "phonglab"), "render", str(ROOT / "scenes/lab08.gltf"), "--size", size, "--out",
               str(out / "x.png")]
        timed(cmd, env=env)  # the pipeline cache filled
        times[b] = (cmd, env, [], [])
    for _ in range(runs):
        for b, (cmd, env, cold, warm) in times.items():
            shutil.rmtree(Path(env["XDG_CACHE_HOME"]) / "phonglab" / "spirv", ignore_errors=True)
            cold.append(timed(cmd, env=env)[0])
            warm.append(timed(cmd, env=env)[0])
    for b, (_, _, cold, warm) in times.items():
        c, w = statistics.median(cold), statistics.median(warm)
        print(f"{b}: first run of the variant {c:.1f} ms, the next {w:.1f} ms: {c / w:.2f}x (medians of {runs})")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default=str(ROOT / "build/release"))
    ap.add_argument("--runs", type=int, default=15)
    ap.add_argument("--size", default="320x240")
    ap.add_argument("--first-run", action="store_true")
    ap.add_argument("--against", help="with --first-run: the build before, taking turns")
    ap.add_argument("--before", help="the build before's folder: its render timed in the same turns")
    args = ap.parse_args()
    if args.first_run and args.before:
        ap.error("--before times start-up; with --first-run, the build before is --against")
    if args.first_run:
        return first_run([args.build] + ([args.against] if args.against else []), args.runs, args.size)
    exe = Path(args.build) / "phonglab"
    if not Path("/tmp/minimal-vk").exists():
        subprocess.run(["bash", str(ANCHOR / "build.sh")], check=True, stdout=subprocess.DEVNULL)
    w, h = args.size.split("x")
    out = Path(tempfile.mkdtemp(prefix="phonglab-start-"))
    render = [str(exe), "render", str(ROOT / "scenes/lab08.gltf"), "--size", args.size, "--out", str(out / "x.png")]
    minimal = ["/tmp/minimal-vk", str(out / "x.ppm"), "0", "1", w, h, "1"]
    phased = dict(os.environ, PHONGLAB_PHASES="1")
    before = [str(Path(args.before) / "phonglab")] + render[1:-1] + [str(out / "before.png")] if args.before else None
    timed(render)  # the driver's files in the page cache, and Mesa's shader cache filled, as for any second run
    if before:
        timed(before)
    times = {"render": [], "minimal-vk": [], "info": []}
    if before:
        times["before"] = []
    phases = {}
    for _ in range(args.runs):
        ms, err = timed(render, env=phased)
        times["render"].append(ms)
        for name, value in re.findall(r"([a-z][a-z ,()]*?) ([0-9.]+) ms", err.split("phases:", 1)[-1]):
            phases.setdefault(name.strip(", "), []).append(float(value))
        times["minimal-vk"].append(timed(minimal, cwd="/tmp/minimal-vk.d")[0])
        times["info"].append(timed([str(exe), "info"])[0])
        if before:
            times["before"].append(timed(before, env=phased)[0])  # phases printed alike, not read
    device = subprocess.run([str(exe), "info"], capture_output=True, text=True).stdout
    chosen = next((l for l in device.splitlines() if l.startswith("chosen:")), "chosen: ?")
    print("%s, LP_NUM_THREADS=%s, %d cores" % (chosen, os.environ.get("LP_NUM_THREADS", "unset"), os.cpu_count()))
    m = {k: statistics.median(v) for k, v in times.items()}
    print("medians of %d at %s: render %.0f ms, minimal-vk %.0f ms, info %.0f ms" %
          (args.runs, args.size, m["render"], m["minimal-vk"], m["info"]))
    # Also the median of each turn's own ratio: the two runs of a turn are seconds apart, so a load that
    # changes over the minutes of the script moves both.
    def turn_ratio(name):
        return statistics.median(a / b for a, b in zip(times[name], times["minimal-vk"]))

    print("render / minimal-vk: %.2fx, the median turn %.2fx (info: %.2fx)" %
          (m["render"] / m["minimal-vk"], turn_ratio("render"), m["info"] / m["minimal-vk"]))
    if before:
        print("the build before (%s): render %.0f ms, %.2fx minimal-vk, the median turn %.2fx" %
              (args.before, m["before"], m["before"] / m["minimal-vk"], turn_ratio("before")))
    print("phases (medians): " + ", ".join("%s %.1f ms" % (k, statistics.median(v)) for k, v in phases.items()))


if __name__ == "__main__":
    main()
