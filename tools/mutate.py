#!/usr/bin/env python3
"""Mutation runs: applies each one-line mutation of MUTATIONS to the lighting code, the loaders or the
reference, builds, runs the tests that should notice, and reports which mutation survived (a surviving one
is a test that cannot see that feature break). A benchmark-like script, not part of CI's every run: about a
minute a mutation on two cores. The list and its last result are in docs/testing.md ("Mutation runs").

    python3 tools/mutate.py [NAME...]     # all mutations, or the named ones
Builds in build/mutate (release); the sources are restored after each mutation, also on failure or Ctrl-C.
"""
import os
import re
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BUILD = ROOT / "build" / "mutate"

# (name, file, the text as it is, the mutated text, ctest regex of the tests that must fail)
MUTATIONS = [
    ("texture transform rotation turned the other way", "engine/scene/scene.cpp",
     "R(cs, -sn, 0, sn, cs, 0, 0, 0, 1)", "R(cs, sn, 0, -sn, cs, 0, 0, 0, 1)", "^TextureTransform\\."),
    ("emissive strength ignored", "engine/scene/scene.cpp", "            m.emissive *= k;", "            (void)k;",
     "^LoaderValues\\."),
    ("a spot's direction not made unit", "engine/scene/scene.cpp", "    l.direction = dir / len;",
     "    l.direction = dir;", "^LoaderValues\\."),
    ("the occlusion map read as sRGB", "engine/scene/scene.cpp",
     "m.occlusionTexture = laterMap(gm.occlusionTexture, false,", "m.occlusionTexture = laterMap(gm.occlusionTexture, true,",
     "EveryScene.*textured|^LoaderValues\\."),
    ("the normal map read as sRGB", "engine/scene/scene.cpp",
     "m.normalTexture = laterMap(gm.normalTexture, false,", "m.normalTexture = laterMap(gm.normalTexture, true,",
     "^LoaderValues\\."),
    ("the reference samples textures upside down", "engine/scene/texture.cpp",
     "double u = uv.x * level.width, v = uv.y * level.height;",
     "double u = uv.x * level.width, v = (1.0 - uv.y) * level.height;", "EveryScene.*textured|^LoaderValues\\."),
    ("OBJ's v not flipped", "engine/scene/obj_scene.cpp", "glm::dmat3 flip(1, 0, 0, 0, -1, 0, 0, 1, 1)",
     "glm::dmat3 flip(1.0)", "^obj_textures$"),
    ("the lum gate left out of the shaders", "shaders/lighting.glsl",
     "        spec = nDotL > real(1e-5) ? spec : real(0.0);", "        spec = spec;",
     "EveryScene.*lab08|LumGate.*smooth_fragment_blinn"),
    ("the spot's falloff linear in the shaders", "shaders/lighting.glsl", "            spot = s * s;",
     "            spot = s;", "EveryScene|^GpuRender\\."),
    ("OBJ normals not generated (flat where the file has none)", "engine/scene/obj_scene.cpp",
     "    const bool autoSmooth = !grouped && attrib.normals.empty();", "    const bool autoSmooth = false;",
     "^ObjNormals\\."),
]


def run(cmd, **kw):
    return subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, **kw)


def main():
    wanted = set(sys.argv[1:])
    chosen = [m for m in MUTATIONS if not wanted or m[0] in wanted]
    # The ci preset's flags, so that ccache gives back its objects for every file not mutated.
    os.environ.update(CCACHE_BASEDIR=str(ROOT), CCACHE_NOHASHDIR="true")
    if run(["cmake", "-S", ".", "-B", str(BUILD), "-G", "Ninja", "-DCMAKE_BUILD_TYPE=Release",
            "-DPHONGLAB_WERROR=ON"]).returncode:
        sys.exit("tools/mutate.py: cmake failed")
    if run(["cmake", "--build", str(BUILD)]).returncode:
        sys.exit("tools/mutate.py: the unmutated build fails")
    survived = []
    for name, file, before, after, tests in chosen:
        path = ROOT / file
        text = path.read_text()
        if text.count(before) != 1:
            print(f"STALE  {name}: '{before}' is not in {file} exactly once; update the list")
            survived.append(name)
            continue
        start = time.monotonic()
        try:
            path.write_text(text.replace(before, after))
            built = run(["cmake", "--build", str(BUILD)])
            if built.returncode:
                print(f"KILLED {name}: it does not build")
                continue
            tested = run(["ctest", "--test-dir", str(BUILD), "-j2", "-R", tests], timeout=900)
            ran = [l for l in tested.stdout.splitlines() if re.search(r"Test +#\d+: ", l)]
            failed = [l for l in ran if "Failed" in l or "***" in l]
            if not ran:
                print(f"STALE  {name}: no test matches '{tests}'")
                survived.append(name)
            elif failed:
                print(f"KILLED {name}: {len(failed)} of {len(ran)} tests fail ({time.monotonic() - start:.0f} s)")
            else:
                print(f"SURVIVED {name}: all {len(ran)} tests of '{tests}' pass")
                survived.append(name)
        finally:
            path.write_text(text)
    run(["cmake", "--build", str(BUILD)])
    print(f"{len(chosen) - len(survived)} killed, {len(survived)} survived")
    return 1 if survived else 0


if __name__ == "__main__":
    sys.exit(main())
