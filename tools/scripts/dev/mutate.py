#!/usr/bin/env python3
"""Mutation runs: applies each one-line mutation of MUTATIONS to the lighting code, the loaders, the
references or explain, builds, runs the test suite, and reports which mutation survived (a surviving one is
a feature no test can see break). The list and its last full result are in docs/testing.md ("Mutation runs").

    python3 tools/scripts/dev/mutate.py [NAME...]          # the full run: all mutations, or the named ones
    python3 tools/scripts/dev/mutate.py --check BUILD_DIR SHADERC
                                               # the cheap check ctest runs (mutations_apply)

The full run builds in build/mutate (release, warnings are errors) and, per mutation, runs first the tests
named as likeliest to notice it (the last column of the list, only an order) and, when none of them fails, the
whole suite (but mutations_apply, which fails in a mutated tree by construction): a mutation is KILLED when a
test fails, SURVIVED when the whole suite passes, and an ERROR when it does not build (a mutation that breaks the
build proves nothing about the tests) or when the tests of the whole suite that killed it fail unmutated too. The sources are restored
after each mutation, also on failure or Ctrl-C.

--check changes no source: every entry's text must be in its file exactly once (a moved line fails the suite,
not the claim), the mutated text must differ, the mutated file must still compile (C++ with the build's own
flags to -fsyntax-only, shaders through phonglab-shaderc, every variant), and the first tests' regex must name
at least one test of the build.
"""
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]
BUILD = ROOT / "build" / "mutate"

# (name, file, the text as it is, the mutated text, ctest regex of the tests run first)
MUTATIONS = [
    ("texture transform rotation turned the other way", "engine/scene/gltf_scene.cpp",
     "R(cs, -sn, 0, sn, cs, 0, 0, 0, 1)", "R(cs, sn, 0, -sn, cs, 0, 0, 0, 1)", "^TextureTransform\\."),
    ("emissive strength ignored", "engine/scene/gltf_scene.cpp", "            m.emissive *= k;",
     "            (void)k;", "^LoaderValues\\."),
    ("a spot's direction not made unit", "engine/scene/gltf_scene.cpp", "    l.direction = dir / len;",
     "    l.direction = dir;", "^LoaderValues\\."),
    ("the occlusion map read as sRGB", "engine/scene/gltf_scene.cpp",
     "m.occlusionTexture = laterMap(gm.occlusionTexture, false,",
     "m.occlusionTexture = laterMap(gm.occlusionTexture, true,", "EveryScene.*textured|^LoaderValues\\."),
    ("the normal map read as sRGB", "engine/scene/gltf_scene.cpp",
     "m.normalTexture = laterMap(gm.normalTexture, false,", "m.normalTexture = laterMap(gm.normalTexture, true,",
     "^LoaderValues\\."),
    ("the reference samples textures upside down", "engine/scene/texture.cpp",
     "double u = uv.x * level.width, v = uv.y * level.height;",
     "double u = uv.x * level.width, v = (1.0 - uv.y) * level.height;", "EveryScene.*textured|^LoaderValues\\."),
    ("OBJ's v not flipped", "engine/scene/obj_scene.cpp", "glm::dmat3 flip(1, 0, 0, 0, -1, 0, 0, 1, 1)",
     "glm::dmat3 flip(1.0)", "^obj_textures$"),
    ("the lum gate left out of the shaders", "shaders/lighting.glsl",
     "        spec = nDotL > real(PL_GUARD_LUM) ? spec : real(0.0);", "        spec = spec;",
     "EveryScene.*lab08|LumGate.*smooth_fragment_blinn"),
    ("the spot's falloff linear in the shaders", "shaders/lighting.glsl", "            spot = s * s;",
     "            spot = s;", "EveryScene|^GpuRender\\."),
    ("OBJ normals not generated (flat where the file has none)", "engine/scene/obj_scene.cpp",
     "    const bool autoSmooth = !grouped && attrib.normals.empty();", "    const bool autoSmooth = false;",
     "^ObjNormals\\."),
    # The reference formula (docs/lighting.md): the GPU tests hold the shaders against it, the formula tests
    # hold it against numbers worked out by hand.
    ("the reference's spot cone tested with L, not -L", "engine/reference/formula.cpp",
     "term.coneCos = glm::dot(-L, light.direction);", "term.coneCos = glm::dot(L, light.direction);",
     "^ReferenceFormula\\.|EveryScene.*lab08"),
    ("the reference's attenuation without kl d", "engine/reference/formula.cpp",
     "1.0 / std::max(k.x + k.y * d + k.z * d * d, PL_GUARD_DENOMINATOR);", "1.0 / std::max(k.x + k.z * d * d, PL_GUARD_DENOMINATOR);",
     "^ReferenceFormula\\.|EveryScene"),
    ("the reference's cut-off given to cos in degrees", "engine/reference/formula.cpp",
     "term.cosOuter = std::cos(light.outerCone);", "term.cosOuter = std::cos(glm::degrees(light.outerCone));",
     "^ReferenceFormula\\.|EveryScene.*lab08"),
    # The interpolation qualifier: the normal always smooth, whatever the variant asks.
    ("the normal's interpolation qualifier swapped for smooth", "shaders/interface.glsl",
     "layout(location = 1) PL_INTERP PL_VARYING vec3 vNormal;",
     "layout(location = 1) smooth PL_VARYING vec3 vNormal;", "EveryVariant.*_flat_fragment_|^Variants\\."),
    # The lab's reference, which grade holds a student's frame against (docs/lab-shaders.md).
    ("the lab reference's spot falloff linear", "engine/lab/lab_reference.cpp",
     ": x * x;", ": x;",
     "^lab_grade$"),
    ("the lab reference's falloff scaled by 1 + cos", "engine/lab/lab_reference.cpp",
     "(s - c) / std::max(1.0 - c, PL_GUARD_DENOMINATOR)", "(s - c) / std::max(1.0 + c, PL_GUARD_DENOMINATOR)", "^lab_grade$"),
    # Two of the grader's mistake references: the mistake no longer made, so a copy with it is not named.
    ("the degrees-to-cos mistake's reference uses radians", "engine/lab/lab_reference.cpp",
     "DegreesToCos   ? light.outerCone / kRadiansPerDegree", "DegreesToCos   ? light.outerCone", "^lab_grade$"),
    ("the cone-inverted mistake's reference not inverted", "engine/lab/lab_reference.cpp",
     "mistake == LabMistake::ConeInverted ? s < c : s > c", "mistake == LabMistake::ConeInverted ? s > c : s > c",
     "^lab_grade$"),
    # The grader on students' own code (docs/lab-shaders.md): what a uniform is taken for, and the rule that a
    # mistake a passing state refutes is never named.
    ("a cut-off given to radians() taken for radians", "engine/lab/lab_infer.cpp",
     "cutoffs = uses.radians                  ? std::vector{deg}",
     "cutoffs = uses.radians                  ? std::vector{rad}", "^lab_grade$"),
    ("a mistake that a passing state refutes still named", "engine/lab/lab_grade.cpp",
     "if (!labPasses(d.front())) return true;", "if (!labPasses(d.front())) return false;", "^lab_grade$"),
    # explain's per-light sum: the specular of each light taken from its diffuse.
    ("explain sums a light's diffuse as its specular", "engine/reference/pixel_report.cpp",
     "out[it->second].specular += s.weight * r.exposureScale * t.specular;",
     "out[it->second].specular += s.weight * r.exposureScale * t.diffuse;", "^explain_pixel$"),
    # Merged draws: blended draws taken never to overlap on screen, so that any two may swap.
    ("blended draws merged whatever their footprints", "engine/render/renderer.cpp",
     "    return !(a.x1 < b.x0 || b.x1 < a.x0 || a.y1 < b.y0 || b.y1 < a.y0); // NaN overlaps",
     "    return false && !(a.x1 < b.x0 || b.x1 < a.x0 || a.y1 < b.y0 || b.y1 < a.y0);", "^MergedDraws\\."),
    # Ahead of the frame: the modules the load thread prepared dropped, so the frame reads them again.
    ("the prepared modules not handed to the library", "engine/render/renderer.cpp",
     "        adoptSpecializedSpirv(r.library->spirvCache, std::move(prepared->spirv));",
     "        prepared->spirv = {};",
     "^SpecializedModules\\."),
    ("the prepared mesh passes not taken by the renderer", "engine/render/renderer.cpp",
     "        prepared && prepared->meshPassesDone && prepared->bounds.size() == scene.draws.size();",
     "        false && prepared && prepared->meshPassesDone && prepared->bounds.size() == scene.draws.size();",
     "^SpecializedModules\\."),
]

SHADER_SUFFIXES = (".glsl", ".vert", ".frag", ".h")


def run(cmd, **kw):
    return subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, **kw)


def applies_once(file, before, after):
    """None when the entry applies, else why not."""
    path = ROOT / file
    if not path.is_file():
        return f"{file} does not exist"
    n = path.read_text().count(before)
    if n != 1:
        return f"'{before}' is in {file} {n} times, not once"
    if before == after:
        return "the mutated text is the text as it is"
    return None


def test_names(build):
    listed = run(["ctest", "--test-dir", str(build), "-N"])
    return [m.group(1) for m in re.finditer(r"Test +#\d+: (\S+)", listed.stdout)]


def includes(unity, source):
    """Whether `unity` is a unity file (CMakeLists.txt, phonglab_unity_source) that includes `source`: the
    file is then compiled with the unity file's flags."""
    path = Path(unity)
    if path.parent.name != "unity" or not path.is_file():
        return False
    for line in path.read_text().splitlines():
        if line.startswith('#include "') and (path.parent / line[10:-1]).resolve() == Path(source).resolve():
            return True
    return False


def compile_cpp(build, file, mutated, scratch):
    """The mutated file compiled with its own flags from compile_commands.json, to -fsyntax-only."""
    source = str(ROOT / file)
    commands = json.loads((build / "compile_commands.json").read_text())
    entries = [e for e in commands if e["file"] == source] or [e for e in commands if includes(e["file"], source)]
    if not entries:
        return f"{file} is not in {build}/compile_commands.json, alone or in a unity file"
    copy = scratch / Path(file).name
    copy.write_text(mutated)
    args = shlex.split(entries[0]["command"])
    compiled = entries[0]["file"]
    out = [a for i, a in enumerate(args) if a != "-o" and (i == 0 or args[i - 1] != "-o") and a != "-c"]
    out = [str(copy) if a == compiled else a for a in out]
    # "..." includes resolve against the original's folder first, as they do for the original.
    out[1:1] = ["-iquote", str(Path(source).parent), "-fsyntax-only"]
    # Through ccache where the build has it: an unchanged copy with unchanged headers is not compiled again
    # (paths relative to the clone, as tools/test.sh sets them, so that a fresh clone finds them too).
    launcher = shutil.which("ccache")
    env = dict(os.environ, CCACHE_BASEDIR=str(ROOT), CCACHE_NOHASHDIR="true")
    done = subprocess.run(([launcher] if launcher else []) + out, cwd=entries[0]["directory"], capture_output=True,
                          text=True, env=env)
    return None if done.returncode == 0 else done.stderr.strip()[-2000:]


def compile_shaders(shaderc, file, mutated, scratch):
    """Every shader variant compiled from a copy of shaders/ with the mutation applied."""
    copy = scratch / "shaders"
    shutil.copytree(ROOT / "shaders", copy)
    (copy / Path(file).relative_to("shaders")).write_text(mutated)
    spv = scratch / "spv"
    spv.mkdir()
    done = subprocess.run([shaderc, str(copy), str(spv), str(scratch / "embedded.cpp")], capture_output=True,
                          text=True)
    return None if done.returncode == 0 else done.stderr.strip()[-2000:]


def check(build, shaderc):
    build = Path(build)
    names = test_names(build)
    if not names:
        sys.exit(f"tools/scripts/dev/mutate.py --check: ctest -N lists no test in {build}")
    seen, bad = set(), []
    for name, file, before, after, tests in MUTATIONS:
        why = None if name not in seen else "the name is used twice"
        seen.add(name)
        why = why or applies_once(file, before, after)
        if not why and not any(re.search(tests, t) for t in names):
            why = f"no test of the build matches '{tests}'"
        if not why:
            mutated = (ROOT / file).read_text().replace(before, after)
            if file.startswith("shaders/") and file.endswith(SHADER_SUFFIXES):
                with tempfile.TemporaryDirectory() as scratch:
                    why = compile_shaders(shaderc, file, mutated, Path(scratch))
            else:
                # The same folder for the same entry in every run, so that ccache knows a copy it has checked.
                scratch = (build / "mutations" / re.sub(r"[^a-z0-9]+", "-", name.lower())).resolve()
                scratch.mkdir(parents=True, exist_ok=True)
                why = compile_cpp(build, file, mutated, scratch)
            why = why and f"the mutated {file} does not compile:\n{why}"
        print(f"{'ok   ' if not why else 'BROKEN'} {name}" + (f": {why}" if why else ""))
        if why:
            bad.append(name)
    print(f"{len(MUTATIONS) - len(bad)} of {len(MUTATIONS)} mutations apply once and compile")
    return 1 if bad else 0


def ctest(regex=None, exclude=None):
    cmd = ["ctest", "--test-dir", str(BUILD), "-j3", "--timeout", "900"] + (["-R", regex] if regex else [])
    cmd += ["-E", exclude] if exclude else []
    tested = run(cmd)
    ran = [l for l in tested.stdout.splitlines() if re.search(r"Test +#\d+: ", l)]
    # Failed, a timeout, a crash: anything but passed; a skip (../shared absent) neither kills nor passes.
    failed = [l for l in ran if not re.search(r"[\s.](Passed|\*\*\*Skipped) +[\d.]+ sec", l)]
    return ran, failed


def full(wanted):
    chosen = [m for m in MUTATIONS if not wanted or m[0] in wanted]
    if wanted - {m[0] for m in chosen}:
        sys.exit(f"tools/scripts/dev/mutate.py: no such mutation: {sorted(wanted - {m[0] for m in chosen})}")
    # The ci preset's flags, so that ccache gives back its objects for every file not mutated.
    os.environ.update(CCACHE_BASEDIR=str(ROOT), CCACHE_NOHASHDIR="true")
    if run(["cmake", "-S", ".", "-B", str(BUILD), "-G", "Ninja", "-DCMAKE_BUILD_TYPE=Release",
            "-DPHONGLAB_WERROR=ON"]).returncode:
        sys.exit("tools/scripts/dev/mutate.py: cmake failed")
    if run(["cmake", "--build", str(BUILD)]).returncode:
        sys.exit("tools/scripts/dev/mutate.py: the unmutated build fails")
    # The tests that kill must pass without the mutation, or a kill says nothing.
    first = "|".join(sorted({m[4] for m in chosen}))
    ran, failed = ctest(first)
    if failed or not ran:
        sys.exit("tools/scripts/dev/mutate.py: without mutation these fail:\n" + "\n".join(failed or ["(no test ran)"]))
    print(f"unmutated: the {len(ran)} first tests pass")
    survived, errors = [], []
    by_whole_suite = {}  # mutation: the tests of the whole suite that failed under it
    for name, file, before, after, tests in chosen:
        why = applies_once(file, before, after)
        if why:
            print(f"ERROR  {name}: {why}; update the list")
            errors.append(name)
            continue
        path = ROOT / file
        text = path.read_text()
        start = time.monotonic()
        try:
            path.write_text(text.replace(before, after))
            built = run(["cmake", "--build", str(BUILD)])
            if built.returncode:
                print(f"ERROR  {name}: the mutation does not build; fix the list")
                errors.append(name)
                continue
            ran, failed = ctest(tests)
            whole = ""
            if not failed:
                # mutations_apply fails in a mutated tree by construction: it would kill every mutation.
                ran, failed = ctest(exclude="^mutations_apply$")
                whole = "the whole suite: "
            took = f"{time.monotonic() - start:.0f} s"
            if failed:
                names = [re.search(r"Test +#\d+: (\S+)", l).group(1) for l in failed]
                if whole:
                    by_whole_suite[name] = names
                print(f"KILLED {name}: {whole}{len(failed)} of {len(ran)} tests fail ({', '.join(names[:3])}...; "
                      f"{took})")
            else:
                print(f"SURVIVED {name}: all {len(ran)} tests of the suite pass ({took})")
                survived.append(name)
        finally:
            path.write_text(text)
    run(["cmake", "--build", str(BUILD)])
    # A kill by a test outside the first ones counts only if that test passes unmutated (a flaky or broken test
    # would kill everything).
    for name, names in by_whole_suite.items():
        _, failed = ctest("|".join("^" + n.replace(".", "\\.") + "( |$)" for n in names))
        if failed:
            print(f"ERROR  {name}: the tests that killed it fail unmutated too: {len(failed)} of {len(names)}")
            errors.append(name)
    print(f"{len(chosen) - len(survived) - len(errors)} killed, {len(survived)} survived, {len(errors)} errors")
    return 1 if survived or errors else 0


def main():
    if sys.argv[1:2] == ["--check"]:
        if len(sys.argv) != 4:
            sys.exit("usage: tools/scripts/dev/mutate.py --check BUILD_DIR SHADERC")
        return check(sys.argv[2], sys.argv[3])
    return full(set(sys.argv[1:]))


if __name__ == "__main__":
    sys.exit(main())
