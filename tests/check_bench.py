#!/usr/bin/env python3
"""Runs `phonglab bench --quick` and checks its outputs for form and sanity (not its timings):
every file written, no NaN, every axis and variant present, and the errors ordered as physics says.

    tests/check_bench.py PHONGLAB_EXE SOURCE_DIR
"""
import json
import math
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

exe, source = sys.argv[1], Path(sys.argv[2])
out = Path(tempfile.mkdtemp(prefix="phonglab-bench-"))
run = subprocess.run([exe, "bench", "--quick", "--validation", "--out", str(out)], cwd=source, capture_output=True,
                     text=True, timeout=120)
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


check(run.returncode == 0, f"bench --quick exits 0 ({run.returncode}): {run.stderr[-300:]}")
check("phonglab bench: [1/1 interpolation]" in run.stderr, "progress is shown while it runs")
for name in ("report.json", "report.md", "pareto.svg"):
    check((out / name).exists(), f"{name} is written")
report = json.loads((out / "report.json").read_text())


def finite_numbers(node, path="report"):
    if isinstance(node, dict):
        for k, v in node.items():
            yield from finite_numbers(v, f"{path}.{k}")
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from finite_numbers(v, f"{path}[{i}]")
    elif isinstance(node, float):
        yield path, math.isfinite(node)


bad = [p for p, ok in finite_numbers(report) if not ok]
check(not bad, f"no NaN or infinity in report.json {bad[:3]}")
check(all(k in report["device"] for k in ("name", "driver", "lp_num_threads", "build_type")),
      "the device, driver, thread count and build type are reported")
cases = {(c["axis"], c["variant"]): c for c in report["cases"]}
expected = [("interpolation", v) for v in ("flat", "smooth", "noperspective")] + \
           [("lighting", "vertex"), ("lighting", "fragment"), ("pipeline", "specialized"), ("pipeline", "uber"),
            ("msaa", "1x"), ("msaa", "4x")] + \
           [("precision", p) for p in ("float16", "float32", "float64")
            if not any(s["variant"] == p for s in report["skipped"])] + [("tessellation", f"{n} segments") for n in (8, 32, 128)]
missing = [e for e in expected if e not in cases]
check(not missing, f"every variant is present {missing}")
for c in report["cases"]:
    g = c["gpu_ms"]
    check(0 < g["p10"] <= g["median"] <= g["p90"], f"{c['axis']} {c['variant']}: GPU time median within its spread")
    if c["fragment_invocations"] is not None:
        check(c["fragment_invocations"] > 0, f"{c['axis']} {c['variant']}: fragment invocations counted")
err = lambda a, v: cases[(a, v)]["error"]["mean_abs"]
check(err("interpolation", "flat") >= err("interpolation", "smooth"), "flat >= smooth on a curved surface")
check(err("lighting", "vertex") >= err("lighting", "fragment"), "per-vertex >= per-fragment lighting error")
check(err("tessellation", "8 segments") > err("tessellation", "32 segments") > err("tessellation", "128 segments"),
      "tessellation error falls as segments grow")
px = lambda a, v: cases[(a, v)]["error"]["pixels"]
# Coverage is the union of the GPU's and the exact image's: a coarse inscribed sphere falls short of the true
# silhouette, and those pixels count against it rather than drop out of the comparison.
check(px("tessellation", "8 segments") >= 0.99 * px("tessellation", "128 segments"),
      "a coarse sphere's missing silhouette is compared, not left out")
check(err("msaa", "4x") <= err("msaa", "1x"), "4x MSAA is closer to the antialiased truth than 1x")
check(err("pipeline", "specialized") == err("pipeline", "uber"), "specialized and uber draw the same image")
if ("precision", "float16") in cases:
    check(err("precision", "float16") >= err("precision", "float32"), "float16 lighting is no closer than float32")
if ("precision", "float64") in cases:
    check(err("precision", "float64") <= err("precision", "float32") * 1.01, "float64 lighting is no further than float32")
fit_lights = report["scaling"]["lights"]["fit"]
fit_res = report["scaling"]["resolution"]["fit"]
check(fit_lights["slope_ms"] > 0 and fit_res["slope_ms"] > 0, "time grows with lights and with resolution")
limit = report["limit"]
check(limit.get("raw_vulkan_gpu_ms") is not None and limit["ratio"] > 0, "the minimal Vulkan program ran beside it")
svg = ET.parse(out / "pareto.svg").getroot()
texts = " ".join(t.text or "" for t in svg.iter("{http://www.w3.org/2000/svg}text"))
check("GPU time per frame" in texts and "error" in texts, "pareto.svg has labelled axes")
check(len(list(svg.iter("{http://www.w3.org/2000/svg}circle"))) == len(report["cases"]), "one point per case")
check(len(list(svg.iter("{http://www.w3.org/2000/svg}polyline"))) == 1, "the Pareto front is drawn (one scene)")
md = (out / "report.md").read_text()
check(md.count("\n| interpolation |") == len(report["cases"]), "report.md has a row per case")
print(f"bench checks: {len(failures)} failed")
sys.exit(1 if failures else 0)
