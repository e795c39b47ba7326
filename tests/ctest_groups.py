#!/usr/bin/env python3
"""The GPU tests' ctest entries, written after each build of phonglab_gpu_tests (tests/CMakeLists.txt): a
parameterized suite gets one entry per scene, all of that scene's variants run in one process on one device
(`Scenes/SpecializedEqualsUber.BitForBit/lab08 (12 cases)`); every other test gets an entry of its own, as
gtest_discover_tests would give it. A test process starts lavapipe and the validation layer once, which took
about half the time of a one-variant test (docs/testing.md, "The cycle").

    tests/ctest_groups.py TEST_EXE OUT.cmake WORKING_DIR ENVIRONMENT [SUITES CASES]

With SUITES and CASES (regular expressions; the sanitizer build's), a test of a suite SUITES matches runs
only where its name matches CASES: one variant per scene, the same host paths, and a suite's scenes run in one
process.
"""
import os
import re
import subprocess
import sys
from collections import OrderedDict


SKIPPED = r"\[  SKIPPED \]"


def bracket(text):
    return "[==[" + text + "]==]"


def main():
    exe, out, workdir, environment = sys.argv[1:5]
    subset = (re.compile(sys.argv[5]), re.compile(sys.argv[6])) if len(sys.argv) > 6 else None
    listed = subprocess.run([exe, "--gtest_list_tests"], capture_output=True, text=True, timeout=60)
    if listed.returncode != 0:
        sys.exit(f"tests/ctest_groups.py: {exe} --gtest_list_tests failed: {listed.stderr.strip()}")
    groups = OrderedDict()  # ctest name -> gtest names
    suite = ""
    for line in listed.stdout.splitlines():
        if not line.strip():
            continue
        if not line.startswith(" "):
            suite = line.split("#")[0].strip()
            continue
        name = line.split("#")[0].strip()
        full = suite + name
        if subset and subset[0].search(full) and not subset[1].search(full):
            continue
        param = re.search(r'GetParam\(\) = \("([^"]+)"', line)
        # A scene's variants together (the scene's name is the parameter's first element); under the subset,
        # one variant per scene, the suite's scenes together.
        key = (full if not param else f"{suite}{name.split('/')[0]}" if subset
               else f"{suite}{name.split('/')[0]}/{param.group(1)}")
        groups.setdefault(key, []).append(full)
    env = " ".join(bracket(e) for e in environment.split(";") if e)
    lines = []
    for key, names in groups.items():
        ctest = names[0] if len(names) == 1 else f"{key} ({len(names)} cases)"
        lines.append(f"add_test({bracket(ctest)} {bracket(exe)} {bracket('--gtest_filter=' + ':'.join(names))} "
                     "--gtest_also_run_disabled_tests)")
        # A group's one skipped case must not hide another's failure: only a lone test is marked skipped.
        skip = " SKIP_REGULAR_EXPRESSION " + bracket(SKIPPED) if len(names) == 1 else ""
        lines.append(f"set_tests_properties({bracket(ctest)} PROPERTIES WORKING_DIRECTORY {bracket(workdir)}"
                     f"{skip} ENVIRONMENT {env})")
    with open(out + ".partial", "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(out + ".partial", out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
