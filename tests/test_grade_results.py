#!/usr/bin/env python3
"""phonglab grade's results for CI systems and gradebooks (docs/lab-shaders.md, "Results for CI and
gradebooks"): the JSON file against its documented schema and the JUnit file field by field, for a passing, a
failing and an ungradable folder; many jobs' JSON joined into the very summary one call writes; bad results
files refused in one line; and the CI recipes in docs/ci/ run here step by step, all but the runner itself.

    tests/test_grade_results.py PHONGLAB_EXE SOURCE_DIR [--quick]

--quick (the sanitizer build): the results files and their join, not the recipes, which grade the same way.
"""
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
import lab_solutions  # noqa: E402
from checks import FAILURES, check  # noqa: E402

EXE, SOURCE = Path(sys.argv[1]).resolve(), Path(sys.argv[2]).resolve()


def run(*args, cwd=None, shell=None, env=None):
    command = shell if shell else [str(EXE), "grade", *map(str, args)]
    proc = subprocess.run(command, capture_output=True, text=True, timeout=600, stdin=subprocess.DEVNULL,
                          cwd=cwd, shell=bool(shell), env=env, executable="/bin/bash" if shell else None)
    return proc.returncode, proc.stdout, proc.stderr


# The schema as docs/lab-shaders.md documents it: each field and its type.
SOLUTION_FIELDS = {"folder": str, "shaders": str, "fragment": str, "verdict": str, "error": str,
                   "interpretation": str, "summary": str, "cause": str, "bonus": bool, "inferred": list,
                   "unfilled": list, "states": list}
STATE_FIELDS = {"name": str, "diagnostic": bool, "pass": bool, "share_off": float, "max_error": (float, type(None)),
                "cause": str, "cause_text": str, "worst_pixel": (str, type(None))}


def check_json(path, expect):
    """expect: folder name -> verdict."""
    data = json.loads(Path(path).read_text())
    check(data.get("schema") == "phonglab-grade/1" and isinstance(data.get("scene"), str)
          and data.get("size") == [320, 240], f"{path}: the header fields")
    solutions = data.get("solutions", [])
    check(data.get("total") == len(solutions) == len(expect)
          and data.get("passed") == sum(s.get("verdict") == "pass" for s in solutions), f"{path}: the counts")
    for s in solutions:
        name = Path(s.get("folder", "?")).name
        check(set(s) == set(SOLUTION_FIELDS) and all(isinstance(s[k], t) for k, t in SOLUTION_FIELDS.items()),
              f"{path}: {name}: every field, of its type: {sorted(set(s) ^ set(SOLUTION_FIELDS))}")
        check(s.get("verdict") == expect.get(name), f"{path}: {name}: verdict {s.get('verdict')}")
        for st in s.get("states", []):
            check(set(st) == set(STATE_FIELDS) and all(isinstance(st[k], t) for k, t in STATE_FIELDS.items()),
                  f"{path}: {name}: a state's fields and types: {st}")
            check(st["pass"] == (st["cause_text"] == "" and st["worst_pixel"] is None),
                  f"{path}: {name}: {st['name']}: a failed state says why and where, a passed one nothing")
        if s["verdict"] == "ungraded":
            check(s["error"] and not s["states"], f"{path}: {name}: an ungradable folder has its error, no states")
        if s["verdict"] == "fail":
            check(s["cause"] and any(not st["pass"] for st in s["states"]), f"{path}: {name}: the failing cause")
    return data


def check_junit(path, expect):
    root = ET.parse(path).getroot()
    suites = root.findall("testsuite")
    check(root.tag == "testsuites" and len(suites) == len(expect), f"{path}: one suite per folder")
    total = failures = errors = 0
    for suite in suites:
        cases = suite.findall("testcase")
        failed = [c for c in cases if c.find("failure") is not None]
        erred = [c for c in cases if c.find("error") is not None]
        name = Path(suite.get("name")).name
        check(int(suite.get("tests")) == len(cases) and int(suite.get("failures")) == len(failed)
              and int(suite.get("errors")) == len(erred), f"{path}: {name}: the suite's counts")
        check(all(c.get("classname") == suite.get("name") and c.get("name") for c in cases),
              f"{path}: {name}: each case named, in its folder's class")
        for c in failed:
            f = c.find("failure")
            check(f.get("message", "").startswith(("likeliest cause: ", "cause not recognized", "the shader writes"))
                  and f.get("type") and "worst pixel" in (f.text or ""),
                  f"{path}: {name}: {c.get('name')}: the failure's message is the cause, its text the worst pixel")
        verdict = "ungraded" if erred else "fail" if failed else "pass"
        check(verdict == expect.get(name), f"{path}: {name}: {verdict} as expected ({expect.get(name)})")
        total, failures, errors = total + len(cases), failures + len(failed), errors + len(erred)
    check((int(root.get("tests")), int(root.get("failures")), int(root.get("errors"))) == (total, failures, errors),
          f"{path}: the totals")


def results_and_join(work):
    good, bad = work / "good", work / "bad"
    for folder, options in ((good, {}), (bad, {"mistake": "reflect-sign"})):
        folder.mkdir(parents=True)
        (folder / "VertexShader.glsl").write_text(lab_solutions.STUDENT_VERTEX)
        (folder / "FragmentShader.glsl").write_text(lab_solutions.student(**options))
    broken = work / "broken"  # ungradable: no shaders
    broken.mkdir()
    expect = {"good": "pass", "bad": "fail", "broken": "ungraded"}
    status, out, err = run(good, bad, broken, "--out", work / "class", "--json", work / "class.json",
                           "--junit", work / "class.xml", "--validation")
    check(status == 1 and "validation" not in err, f"one call: exit 1 (exit {status}) {err.strip()[-200:]}")
    check_json(work / "class.json", expect)
    check_junit(work / "class.xml", expect)
    # One job per folder, as a course's CI runs them, then joined.
    jobs = []
    for folder in (good, bad, broken):
        status, _, _ = run(folder, "--json", work / f"{folder.name}.json")
        check(status == (0 if folder is good else 1), f"{folder.name} alone: exit {status}")
        jobs.append(work / f"{folder.name}.json")
    status, joined_out, err = run("--summary", *jobs, "--out", work / "joined", "--junit", work / "joined.xml",
                                  "--json", work / "joined.json")
    check(status == 1 and err == "", f"joined: exit 1, nothing on stderr: {err.strip()}")
    check((work / "joined" / "summary.md").read_text() == (work / "class" / "summary.md").read_text(),
          "joining the jobs' JSON gives the summary.md of one call, byte for byte")
    check(joined_out.splitlines() == [l for l in out.splitlines() if l.startswith(("PASS  ", "FAIL  ")) or "solutions pass" in l],
          "and the same lines")
    check_json(work / "joined.json", expect)
    check_junit(work / "joined.xml", expect)
    # Results files are another job's, so untrusted: one line each, exit 1.
    (work / "wrong.json").write_text(json.dumps({"schema": "phonglab-grade/1", "scene": 1}))
    (work / "other.json").write_text("[1, 2]")
    (work / "deep.json").write_text("[" * 100000)
    for name, says in (("wrong.json", '"scene" is not a string'), ("other.json", "not a results file"),
                       ("deep.json", "not JSON"), ("missing.json", "")):
        status, _, err = run("--summary", work / name)
        check(status == 1 and err.count("\n") == 1 and err.startswith("phonglab: ") and says in err,
              f"--summary {name}: one line: {err.strip()}")
    status, _, err = run("--summary")
    check(status == 2, f"--summary without files is bad usage: {err.strip()}")


def recipe_commands(path):
    """The phonglab steps of a recipe: `run:` lines and `script:` list items that call phonglab or clone."""
    commands = []
    for line in Path(path).read_text().splitlines():
        m = re.match(r"\s*(?:run:|-)\s+(.*\bphonglab grade\b.*)$", line)
        if m:
            commands.append(m.group(1))
    return commands


def recipes(work):
    """Each recipe's steps in a workspace laid out as its runner lays it out: the student's repository
    checked out (per push), or each student's repository cloned into submission/ with STUDENT set (class)."""
    env = dict(os.environ, PATH=f"{EXE.parent}:{os.environ['PATH']}")
    student = work / "repo"
    shaders = student / "src" / "lab_m1" / "lab8" / "shaders"
    shaders.mkdir(parents=True)
    (student / "CMakeLists.txt").write_text("# the framework\n")
    (shaders / "VertexShader.glsl").write_text(lab_solutions.STUDENT_VERTEX)
    (shaders / "FragmentShader.glsl").write_text(lab_solutions.student())
    for recipe in sorted((SOURCE / "docs" / "ci").glob("*.yml")):
        commands = recipe_commands(recipe)
        check(commands, f"{recipe.name}: has phonglab steps")
        space = work / recipe.stem
        if "class" not in recipe.stem:
            shutil.copytree(student, space)
            for command in commands:
                status, _, err = run(shell=command, cwd=space, env=env)
                check(status == 0, f"{recipe.name}: `{command}` exit {status}: {err.strip()[-200:]}")
            # The folder graded is ".", the checked-out repository.
            check_json(space / "report" / "results.json", {"": "pass"})
            check_junit(space / "report" / "junit.xml", {"": "pass"})
            check((space / "report" / "report.md").is_file(), f"{recipe.name}: the report folder is there to upload")
            continue
        space.mkdir()
        grade_step, summary_step = commands[0], commands[-1]
        for name, options in (("course/alice", {}), ("course/bob", {"mistake": "toon"})):
            shutil.rmtree(space / "submission", ignore_errors=True)
            shutil.copytree(student, space / "submission")
            (space / "submission" / "src" / "lab_m1" / "lab8" / "shaders" / "FragmentShader.glsl").write_text(
                lab_solutions.student(**options))
            status, _, err = run(shell=grade_step, cwd=space, env=dict(env, STUDENT=name))
            check(status == 0, f"{recipe.name}: {name}: the grade step never fails the job: {err.strip()[-200:]}")
        status, out, err = run(shell=summary_step, cwd=space, env=env)
        check(status == 1 and "1 of 2 solutions pass" in out, f"{recipe.name}: the summary step: {out.strip()[-200:]}")
        root = ET.parse(space / "summary" / "junit.xml").getroot()
        check(len(root.findall("testsuite")) == 2 and int(root.get("failures")) > 0,
              f"{recipe.name}: the joined JUnit file has both jobs")
        summary = (space / "summary" / "summary.md").read_text()
        check(summary.count("| PASS |") == 1 and summary.count("| FAIL |") == 1, f"{recipe.name}: summary.md")
        data = json.loads((space / "summary" / "results.json").read_text())
        check([s["verdict"] for s in data["solutions"]] == ["pass", "fail"], f"{recipe.name}: results.json")


def main():
    work = Path(tempfile.mkdtemp(prefix="phonglab-results-"))
    results_and_join(work)
    if "--quick" not in sys.argv[3:]:
        recipes(work)
    print(f"{len(FAILURES)} failures")
    if not FAILURES:
        shutil.rmtree(work, ignore_errors=True)
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
