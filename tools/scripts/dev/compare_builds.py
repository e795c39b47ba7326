#!/usr/bin/env python3
"""Behaviour unchanged, proven: every committed scene and every model in ../shared/real-models/ and
../shared/gltf-samples/ rendered by two builds of phonglab (GPU frame as PNG and PFM, and the CPU reference
as PFM at a smaller size, in four variants), then compared: PFMs byte for byte, PNGs pixel for pixel (their
compressed bytes depend on the encoder's settings, the pixels do not). Prints one line per difference and a
summary; exits 1 if any output differs or one build fails where the other does not.

    tools/scripts/dev/compare_builds.py BEFORE_EXE AFTER_EXE [--size 320x240] [--reference-size 96x72] [--keep DIR]

Build BEFORE from the commit before a change (git worktree add /tmp/before COMMIT; cmake there), AFTER
from the change. docs/testing.md says when to run it.
"""
import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]
SHARED = ROOT.parent / "shared"
sys.path.insert(0, str(ROOT / "tests"))
from checks import read_png  # noqa: E402


# The reference in each interpolation and lighting path: the tracer's every branch.
VARIANTS = {"smooth": [], "flat": ["--interp", "flat"], "noperspective": ["--interp", "noperspective"],
            "vertex-phong": ["--lighting", "vertex", "--specular", "phong"]}


def inputs():
    files = sorted(p for p in (ROOT / "scenes").rglob("*") if p.suffix in (".gltf", ".glb", ".obj"))
    for folder in ("real-models", "gltf-samples"):
        base = SHARED / folder
        if base.is_dir():
            files += sorted(p for p in base.rglob("*") if p.suffix in (".gltf", ".glb", ".obj"))
    return files


def outputs(exe, scene, folder, size, reference_size):
    """The files one build writes for one scene, and whether each command succeeded."""
    folder.mkdir(parents=True, exist_ok=True)
    runs = {
        "render": [exe, "render", str(scene), "--size", size, "--out", str(folder / "gpu.png"),
                   "--float", str(folder / "gpu.pfm")],
    }
    for variant, options in VARIANTS.items():
        runs["reference-" + variant] = [exe, "reference", str(scene), "--size", reference_size,
                                        "--float", str(folder / f"reference-{variant}.pfm")] + options
    status = {}
    for name, command in runs.items():
        result = subprocess.run(command, capture_output=True, text=True, timeout=600)
        status[name] = (result.returncode, result.stderr.strip().splitlines()[-1:] if result.returncode else [])
    return status


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("before")
    parser.add_argument("after")
    parser.add_argument("--size", default="320x240")
    parser.add_argument("--reference-size", default="96x72")
    parser.add_argument("--keep", help="write the outputs here instead of a temporary folder")
    args = parser.parse_args()
    scenes = inputs()
    differences = 0
    with tempfile.TemporaryDirectory() as temp:
        out = Path(args.keep) if args.keep else Path(temp)
        for i, scene in enumerate(scenes):
            name = f"{i:03d}-{scene.stem}"
            status = {}
            for side, exe in (("before", args.before), ("after", args.after)):
                status[side] = outputs(exe, scene, out / side / name, args.size, args.reference_size)
            if status["before"] != status["after"]:
                differences += 1
                print(f"DIFFERS {scene.relative_to(ROOT.parent)}: exit statuses {status['before']} -> "
                      f"{status['after']}")
                continue
            for file in ["gpu.png", "gpu.pfm"] + [f"reference-{v}.pfm" for v in VARIANTS]:
                a, b = out / "before" / name / file, out / "after" / name / file
                same = a.exists() == b.exists() and (not a.exists() or a.read_bytes() == b.read_bytes() or
                                                     (file.endswith(".png") and read_png(a) == read_png(b)))
                if not same:
                    differences += 1
                    print(f"DIFFERS {scene.relative_to(ROOT.parent)}: {file}")
    print(f"{len(scenes)} scenes and models, {2 + len(VARIANTS)} outputs each: {differences} difference(s)")
    return 1 if differences else 0


if __name__ == "__main__":
    sys.exit(main())
