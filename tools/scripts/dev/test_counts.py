#!/usr/bin/env python3
"""The "counted honestly" table of docs/testing.md, written from `ctest -N` of a ci build: every test ctest
lists is counted in exactly one group, by its suite (the gtest suite, or the ctest name of a script's test).

    python3 tools/scripts/dev/test_counts.py BUILD_DIR           # rewrites the table in docs/testing.md
    python3 tools/scripts/dev/test_counts.py --check BUILD_DIR   # exit 1 when the table is not what BUILD_DIR lists

ctest runs the check as `test_counts_current` in the ci build. A suite that no group names, or a group's suite
that ctest does not list, is an error: a new suite gets a place in GROUPS, with what it proves.
"""
import re
import subprocess
import sys
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]
DOC = ROOT / "docs" / "testing.md"
BEGIN, END = "<!-- tools/scripts/dev/test_counts.py writes from here -->", "<!-- to here -->"

# (group, [(suite, note)], what it proves, what it cannot see)
GROUPS = [
    ("against the reference",
     [("EveryScene", ""), ("EveryVariant", ""), ("EveryHardScene", ""), ("LumGate", ""), ("Continuity", ""),
      ("Variants", ""), ("GpuRender", ""), ("Precisions", ""), ("Search", ""),
      ("real_models", "every shared model at 160x120"), ("obj_textures", "")],
     "the shaders compute what the double-precision reference computes, per variant, on every committed scene, "
     "the hard cases and the real models",
     "anything computed once on the host that both renderers share: the loaders"),
    ("equivalence",
     [("SpecializedEqualsUber", ""),
      ("SpecializedModules", "a run that reads the specialized modules draws what the run that built them drew; a renderer given what the load thread prepared redoes none of it and draws the same"),
      ("SharedVertices", ""), ("FarFromTheOrigin", ""), ("IndexedFrames", ""), ("LightLists", ""),
      ("MergedDraws", ""), ("MergedDrawsOfEveryScene", ""), ("TextureUploads", "textures in place and staged"),
      ("RawProgram", "phonglab-raw's frame against phonglab's, not against the reference")],
     "two ways of drawing give the same pixels (specialized = uber, indexed = de-indexed, camera-relative far "
     "from the origin, merged by material = one call per draw, ids too, textures written in place = staged; and "
     "in `real_models`, every shared model), and the hand-written Vulkan program draws lab08 as phonglab does",
     "a lighting error both ways share: they pass under any mutation of the formula"),
    ("loader and unit",
     [("Scene", ""), ("LoaderValues", ""), ("TextureTransform", ""), ("ObjNormals", ""),
      ("Gltf", "embedded buffers however written"), ("DerivedTexture", "bump heights to normals, map_d's alpha"),
      ("Texture", "mip bytes against the formula, sRGB and data channels"), ("Image", ""), ("Layout", ""),
      ("ReferenceFormula", ""), ("ShaderCompiler", ""), ("SpecializedSpirv", ""), ("SpecializedSpirvFolder", ""),
      ("LabShaders", ""), ("Effects", "")],
     "host values from numbers derived by hand or published by others: texture-transform UVs and tangents, the "
     "conformance model's markers, a spot's unit direction, intensities, emissive strength, which maps are sRGB, "
     "row order, generated OBJ normals, the reference formula by hand, layouts by reflection",
     "how the GPU draws them"),
    ("command line and window",
     [("Cli", ""), ("viewer_window", ""), ("explain_pixel", ""), ("engine_layers", ""), ("installed", ""),
      ("hostile_inputs", ""), ("hostile_files_reproducible", ""), ("lab_grade", ""), ("lab_grade_hostile", ""), ("grade_results", ""),
      ("bench_quick", ""), ("spirv_val", ""), ("scenes_reproducible", "")],
     "what a user sees: exit codes, one-line errors, files written or not, the viewer's window, grading "
     "verdicts, hostile files and folders",
     "the numbers inside a frame beyond what each compares"),
    ("the checks' own upkeep",
     [("mutations_apply", ""), ("fuzz_replay_scene", ""), ("fuzz_replay_obj", ""), ("fuzz_replay_image", ""),
      ("test_counts_current", "")],
     "every mutation of `tools/scripts/dev/mutate.py` applies once and compiles; the fuzz targets' entry points link with "
     "their parser lists and replay the hostile inputs and the corpus clean; this table is what ctest lists",
     "whether a mutation is killed (the full run, [below](#mutation-runs)) or what fuzzing would find "
     "(`tools/scripts/dev/fuzz.sh`)"),
]


def suites(build):
    listed = subprocess.run(["ctest", "--test-dir", str(build), "-N"], capture_output=True, text=True)
    names = re.findall(r"^\s*Test +#\d+: (.+)$", listed.stdout, re.M)
    if not names:
        sys.exit(f"tools/scripts/dev/test_counts.py: ctest -N lists no test in {build}")
    # "Prefix/Suite.Test/case" counts for Suite, "Prefix/Suite.Test/scene (N cases)" (tests/ctest_groups.py: a
    # scene's variants in one process) N times; a script's test is its own suite.
    counts = Counter()
    for n in names:
        cases = re.search(r" \((\d+) cases\)$", n)
        counts[re.match(r"(?:\w+/)?(\w+)(?:\.|$)", n.split("  #")[0]).group(1)] += int(cases.group(1)) if cases else 1
    return counts, len(names)


def table(counts, entries):
    named = [s for _, entries, _, _ in GROUPS for s, _ in entries]
    problems = [f"{s} is in GROUPS twice" for s in set(named) if named.count(s) > 1]
    problems += [f"ctest lists {s} ({n}), which no group of GROUPS names" for s, n in counts.items()
                 if s not in named]
    problems += [f"GROUPS names {s}, which ctest does not list" for s in named if s not in counts]
    if problems:
        sys.exit("tools/scripts/dev/test_counts.py:\n  " + "\n  ".join(sorted(problems)))
    total = sum(counts.values())
    lines = [f"`ctest --preset ci` runs {total:,} tests ({entries:,} ctest entries: a parameterized GPU suite runs each "
             "scene's variants in one process). They fall into groups that prove different things:", "",
             "| group | tests | what it proves | what it cannot see |", "|---|---|---|---|"]
    for group, entries, proves, blind in GROUPS:
        parts = [f"`{s}` {counts[s]}" + (f" ({note})" if note else "") for s, note in entries]
        lines.append(f"| {group} | {sum(counts[s] for s, _ in entries):,}: {', '.join(parts)} | {proves} | {blind} |")
    return "\n".join(lines) + "\n"


def main():
    args = sys.argv[1:]
    check = args[:1] == ["--check"]
    if check:
        args = args[1:]
    if len(args) != 1:
        sys.exit(__doc__)
    text = DOC.read_text()
    if text.count(BEGIN) != 1 or text.count(END) != 1:
        sys.exit(f"tools/scripts/dev/test_counts.py: {DOC} lacks the markers {BEGIN} ... {END}, once each")
    head, rest = text.split(BEGIN)
    old, tail = rest.split(END)
    new = "\n" + table(*suites(args[0]))
    if check:
        if old != new:
            print("docs/testing.md's table is not what ctest lists; run tools/scripts/dev/test_counts.py BUILD_DIR. It would be:")
            print(new)
            return 1
        print("docs/testing.md's table is what ctest lists")
        return 0
    DOC.write_text(head + BEGIN + new + END + tail)
    return 0


if __name__ == "__main__":
    sys.exit(main())
