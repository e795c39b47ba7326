#!/usr/bin/env python3
"""phonglab grade as a teacher runs it (docs/lab-shaders.md): phonglab's own lab solution passes every state;
a copy in each interpretation the lab allows passes and is named; a copy with each known mistake fails with
that mistake named; a class of folders grades in one call; bad input gets one line and the right exit status.
The validation layer is on throughout: any message fails.

    tests/test_grade.py PHONGLAB_EXE SOURCE_DIR [--quick]
"""
import re
import subprocess
import shutil
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
import lab_solutions  # noqa: E402
from checks import FAILURES, check, read_png  # noqa: E402

EXE, SOURCE = sys.argv[1], Path(sys.argv[2])
# --quick (the sanitizer build): fewer folders of each kind. Every folder that fails is held against every
# mistake's reference and every folder against every interpretation, so a few of each still run all of the
# grader's host paths; the ci build grades them all.
if "--quick" in sys.argv[3:]:
    for group, kept in ((lab_solutions.INTERPRETATIONS, {"correct", "cos-cutoff"}),
                        (lab_solutions.MISTAKES, {"no-lum-gate", "linear-falloff", "cone-inverted"}),
                        (lab_solutions.BONUS_MISTAKES, {"bonus-ka-is-kd", "bonus-emissive-left-out"})):
        for name in [n for n in group if n not in kept]:
            del group[name]
    # Of the students' styles: inference, a fitted attenuation, an array, a mistake proven by reference and
    # one by evidence.
    for name in [n for n in lab_solutions.STUDENTS
                 if n not in {"s-int-0-radians", "s-own-constants", "s-array", "s-spot-added", "s-toon"}]:
        del lab_solutions.STUDENTS[name]


def grade(*args):
    proc = subprocess.run([EXE, "grade", *map(str, args), "--validation"], capture_output=True, text=True,
                          timeout=600, stdin=subprocess.DEVNULL)
    return proc.returncode, proc.stdout, proc.stderr


def png_mean(path):
    """The mean of an image's red, green and blue bytes."""
    _, _, rows = read_png(path)
    values = [v for row in rows for pixel in row for v in pixel]
    return sum(values) / len(values)




def students_and_layouts(work):
    """Solutions in the styles students write, with no mapping file: each gets the verdict its author meant,
    a correct one names no cause, a failing one only the cause it has (or the term that differs)."""
    students = lab_solutions.write_students(work / "students")
    status, out, err = grade(*[folder for folder, _ in students.values()], "--out", work / "students-report")
    check("validation" not in err, "students: no validation message: " + err.strip()[-300:])
    verdicts = {}
    for line in out.splitlines():
        m = re.match(r"(PASS|FAIL)  (\S+): (.*)", line)
        if m:
            verdicts[Path(m.group(2)).name] = (m.group(1), m.group(3))
    inferred = {Path(l.split(": warning: ")[1].split(": inferred: ")[0]).name for l in err.splitlines()
                if ": inferred: " in l}
    reports = {p.parent.name.split("-", 1)[1]: p.read_text() for p in (work / "students-report").glob("*/report.md")}
    causes = {}
    for name, (folder, (verdict, expect)) in students.items():
        got = verdicts.get(name, ("missing", ""))
        text = reports.get(name.replace(".", "-"), "")
        named = set(re.findall(r"likeliest cause: ([^(|]*?)(?: \(|\s*\|)", text))
        if verdict == "PASS":
            check(got[0] == "PASS" and expect in got[1], f"{name} passes as '{expect}': {got}")
            check(not named and "cause not recognized" not in text, f"{name}: a correct solution is told of no mistake: {named}")
        else:
            short = got[1].rsplit("likeliest cause: ", 1)[-1]
            check(got[0] == "FAIL" and (expect is None or short == expect), f"{name} fails with '{expect}': {got}")
            causes[name] = named
        check(name in inferred or "hard-coded" in name, f"{name}: its own uniforms are inferred and said: {sorted(inferred)[:3]}")
        check("Inferred from how the shaders use them" in text or "hard-coded" in name,
              f"{name}: the report lists what was inferred")
    # Each failing folder is told one cause in every state that names one: the one it has.
    for name, named in causes.items():
        check(len(named) <= 1, f"{name}: every state names the same cause, the one it has: {named}")
    check(f"{sum(v == 'PASS' for _, (v, _) in students.values())} of {len(students)} solutions pass" in out,
          "students: the summary line")
    if "s-gate-on-v" in students:
        check("pixels where N.L < 0 your frame has a highlight" in reports.get("s-gate-on-v", ""),
              "s-gate-on-v: the proof says what was seen")
    check("1/(1 + 0.2 d + 0.1 d^2) (yours)" in verdicts.get("s-own-constants", ("", ""))[1],
          "the student's own attenuation constants are found from the frame and reported")
    check("spot factor added" in verdicts.get("s-spot-added", ("", ""))[1]
          and "pixels where your frame is off, it is what this mistake gives" in reports.get("s-spot-added", ""),
          "a mistake proven by its reference says what was seen")

    # Repositories as students hand them in: the framework's tree around the shaders, a bonus beside them.
    correct = lab_solutions.student()
    for layout in ("src/lab_m1/lab8/shaders", "Source/Laboratoare/Laborator8/Shaders"):
        repo = work / "repos" / layout.split("/")[0]
        shaders = repo / layout
        shaders.mkdir(parents=True)
        (repo / "README.md").write_text("a student's framework\n")
        (shaders / "VertexShader.glsl").write_text(lab_solutions.STUDENT_VERTEX)
        (shaders / "FragmentShader.glsl").write_text(correct)
        (shaders / "FragmentShaderBonus.glsl").write_text(lab_solutions.student(mistake="lighting-discarded"))
        status, out, err = grade(repo)
        check(f"grading {layout}/{{VertexShader.glsl, FragmentShader.glsl, FragmentShaderBonus.glsl}}" in err,
              f"{layout}: the files graded are named: {err.strip()[:300]}")
        lines = [l for l in out.splitlines() if l.startswith(("PASS  ", "FAIL  "))]
        check(status == 1 and any(l.startswith(f"PASS  {repo}: ") for l in lines)
              and any(l.startswith(f"FAIL  {repo} (bonus): ") and "lighting discarded" in l for l in lines),
              f"{layout}: the lab pair passes and the bonus file is graded on its own: {lines}")


def main():
    work = Path(tempfile.mkdtemp(prefix="phonglab-grade-"))
    solutions = lab_solutions.write_all(SOURCE, work / "solutions")

    # phonglab's own solution, state by state, with its report.
    status, out, err = grade(SOURCE / "shaders" / "lab08", *sum((["--uniform", u] for u in lab_solutions.UNIFORMS), []),
                             "--out", work / "report")
    lines = out.splitlines()
    check(status == 0, f"the lab's own solution passes (exit {status}): {err.strip()[-300:]}")
    states = [l for l in lines if l.startswith(("PASS", "FAIL"))][:-1]
    for name in ["point light", "spot on", "spot rotated", "cut-off widened", "cut-off narrowed"]:
        check(any(l.startswith("PASS") and name in l for l in states), f"the state '{name}' is graded and passes")
    check(sum("(diagnostic)" in l for l in states) >= 2, "diagnostic states are graded too")
    check("matches Blinn, attenuation 1/(kc + kl d + kq d^2), ambient 0.25 object_color" in lines[-1],
          "the verdict names the interpretation: " + lines[-1])
    report = work / "report"
    check((report / "report.md").is_file(), "report.md is written")
    pngs = sorted(report.glob("*.png"))
    check(len(pngs) == 3 * len(states), f"three images per state ({len(pngs)} for {len(states)} states)")
    means = [png_mean(p) for p in pngs if p.name.endswith("-solution.png")]
    check(all(20 < m < 200 for m in means), f"the solution's frames are lit, not black or white: {means}")

    # Every solution folder in one call: interpretations pass, mistakes fail with their name.
    status, out, err = grade(*[folder for folder, _, _ in solutions.values()], "--out", work / "class")
    check(status == 1, f"a class with failing solutions exits 1 (exit {status})")
    check("validation" not in err, "no validation message: " + err.strip()[-300:])
    by_folder = {}
    for line in out.splitlines():
        m = re.match(r"(PASS|FAIL)  (\S+): (.*)", line)
        if m:
            by_folder[Path(m.group(2)).name] = (m.group(1), m.group(3))
    check(len(by_folder) == len(solutions), f"one line per folder ({len(by_folder)} of {len(solutions)})")
    for name in lab_solutions.INTERPRETATIONS:
        verdict = by_folder.get(name, ("missing", ""))
        expect = solutions[name][1]
        check(verdict[0] == "PASS" and expect in verdict[1], f"{name} passes as '{expect}': {verdict}")
    for name in lab_solutions.MISTAKES:
        verdict = by_folder.get(name, ("missing", ""))
        expect = solutions[name][1]
        check(verdict[0] == "FAIL" and verdict[1].endswith("likeliest cause: " + expect),
              f"{name} fails with '{expect}': {verdict}")
    # The bonus (the full RGB model): judged against it, passing, and each of its typical mistakes named.
    for name in lab_solutions.BONUS:
        verdict = by_folder.get(name, ("missing", ""))
        check(verdict[0] == "PASS" and verdict[1] == solutions[name][1], f"{name} passes as '{solutions[name][1]}': {verdict}")
    for name in lab_solutions.BONUS_MISTAKES:
        verdict = by_folder.get(name, ("missing", ""))
        expect = solutions[name][1]
        check(verdict[0] == "FAIL" and verdict[1].endswith("likeliest cause: " + expect),
              f"{name} fails with '{expect}': {verdict}")
    passing = len(lab_solutions.INTERPRETATIONS) + len(lab_solutions.BONUS)
    check(f"{passing} of {len(solutions)} solutions pass" in out, "the summary line")
    summary = (work / "class" / "summary.md")
    failing = len(lab_solutions.MISTAKES) + len(lab_solutions.BONUS_MISTAKES)
    check(summary.is_file() and summary.read_text().count("| FAIL |") == failing, "summary.md has a row per folder")

    # Each failed state's worst pixel explained in the report, with the term the mistake changes.
    reports = {p.parent.name.split("-", 1)[1]: p.read_text() for p in (work / "class").glob("*/report.md")}
    for name in lab_solutions.MISTAKES:
        text = reports.get(name, "")
        failed_states = text.count(": FAIL\n")
        check(failed_states > 0 and text.count("Worst pixel ") == failed_states and "| specular |" in text,
              f"{name}: each of its {failed_states} failed states has its worst pixel explained")
    for name in lab_solutions.INTERPRETATIONS:
        check("Worst pixel" not in reports.get(name, "Worst pixel"), f"{name} passes: no worst pixel in its report")
    check("is the change of the specular term that no lum gate makes: 0 becomes" in reports.get("no-lum-gate", "")
          and "< 0)" in reports.get("no-lum-gate", ""),
          "no-lum-gate: its worst pixel's difference is the specular term added where N.L < 0")
    check("is the change of the diffuse term that linear falloff makes" in reports.get("linear-falloff", ""),
          "linear-falloff: its worst pixel's difference is the diffuse term the falloff changes")
    check("is the change of the ambient term that K_a replaced by K_d makes" in reports.get("bonus-ka-is-kd", "") and
          "bonus: point light: FAIL" in reports.get("bonus-ka-is-kd", "") and
          "point light: PASS" in reports.get("bonus-ka-is-kd", ""),
          "bonus-ka-is-kd: lab08's states pass (its Ka is its Kd); the bonus's states fail on the ambient term")
    check("is the change of the emissive term that emissive left out makes" in reports.get("bonus-emissive-left-out", ""),
          "bonus-emissive-left-out: its worst pixel's difference is the emissive term")

    students_and_layouts(work)

    # One failing solution, state by state: the cause in words on the failed states only.
    status, out, _ = grade(solutions["cone-inverted"][0])
    failed = [l for l in out.splitlines() if l.startswith("FAIL  ") and "(diagnostic)" not in l and ":" not in l[:8]]
    check(status == 1 and any("spot on" in l and "the cone test is inverted" in l for l in out.splitlines()),
          "a failed state says its likeliest cause")
    check(any(l.startswith("      worst pixel ") and "is the change of the light's diffuse and specular terms "
              "together that cone inverted makes" in l for l in out.splitlines()),
          "a failed state's worst pixel is named under it, with the term that accounts for it")
    check(any(l.startswith("PASS") and "point light " in l for l in out.splitlines()),
          "the states the mistake does not touch still pass")

    # Bad input: one line each, exit 1 for a solution that cannot be graded, 2 for bad usage.
    bad = work / "bad"
    (bad / "empty").mkdir(parents=True)
    status, out, err = grade(bad / "empty")
    check(status == 1 and "VertexShader.glsl: does not exist in its folder (a lab solution folder holds" in err,
          f"a folder without the shaders: {err.strip()}")
    status, out, err = grade(bad / "missing")
    check(status == 1 and "not a folder" in err, f"a folder that is not there: {err.strip()}")
    syntax = bad / "syntax"
    syntax.mkdir()
    lab = SOURCE / "shaders" / "lab08"
    (syntax / "VertexShader.glsl").write_text((lab / "VertexShader.glsl").read_text())
    fragment = (lab / "FragmentShader.glsl").read_text()
    (syntax / "FragmentShader.glsl").write_text(fragment.replace("float d = distance(", "float d = distanc("))
    status, out, err = grade(syntax)
    check(status == 1 and re.search(r"FragmentShader\.glsl:\d+: 'distanc'", err) is not None
          and "compilation terminated" not in err, f"a compile error is file:line: message: {err.strip()}")
    nan = bad / "nan"
    nan.mkdir()
    (nan / "VertexShader.glsl").write_text((lab / "VertexShader.glsl").read_text())
    (nan / "FragmentShader.glsl").write_text(fragment.replace("(ambient_light + light), 1.0)",
                                                              "(ambient_light + light) * sqrt(-1.0 - d), 1.0)"))
    status, out, err = grade(nan, *sum((["--uniform", u] for u in lab_solutions.UNIFORMS), []))
    check(status == 1 and "writes NaN or infinity" in out, "a shader that writes NaN fails, and says so")
    loop = bad / "loop"
    loop.mkdir()
    (loop / "VertexShader.glsl").write_text((lab / "VertexShader.glsl").read_text())
    (loop / "FragmentShader.glsl").write_text(fragment.replace(
        "    out_color = vec4(object_color * (ambient_light + light), 1.0);",
        "    float x = d;\n    for (int i = 0; i < 2000000000; ++i) { x = sin(x) + 0.5; }\n"
        "    out_color = vec4(object_color * (ambient_light + light) + x * 1e-30, 1.0);"))
    status, _, err = grade(loop, "--timeout", "2")
    check(status == 1 and "took over 2 s to draw" in err and err.count("\n") == 1,
          f"a shader that never finishes ends the run with one line: {err.strip()}")
    big = bad / "big"
    big.mkdir()
    (big / "VertexShader.glsl").write_text((lab / "VertexShader.glsl").read_text())
    (big / "FragmentShader.glsl").write_text(fragment.replace(
        "uniform vec3 object_color;", "uniform vec3 object_color;\nuniform vec4 big[200000];").replace(
        "(ambient_light + light), 1.0)", "(ambient_light + light), 1.0) + big[int(d)]"))
    status, out, err = grade(big)
    check(status == 1 and "the device's uniform buffers hold" in err, f"uniforms past the device's limit: {err.strip()[-200:]}")
    shout = bad / "shout"
    shout.mkdir()
    (shout / "VertexShader.glsl").write_text((lab / "VertexShader.glsl").read_text())
    (shout / "FragmentShader.glsl").write_text("#version 330\n#error " + "x" * 900_000 + "\n")
    status, out, err = grade(shout)
    check(status == 1 and "not graded" in out and len(err) < 10_000,
          f"a megabyte-long #error is one short line: exit {status}, {len(err)} bytes on stderr")
    macro = bad / "macro"
    macro.mkdir()
    (macro / "VertexShader.glsl").write_text((lab / "VertexShader.glsl").read_text())
    (macro / "FragmentShader.glsl").write_text(
        "#version 330\n#define X0 1.0\n" + "".join(f"#define X{i} (X{i - 1} + X{i - 1})\n" for i in range(1, 40)) +
        "out vec4 c;\nvoid main() { c = vec4(X39); }\n")
    status, out, err = grade(macro, lab, "--timeout", "3", *sum((["--uniform", u] for u in lab_solutions.UNIFORMS), []))
    lines = out.splitlines()
    check(status == 1 and "not graded" in lines[0] and "shader compiler" in lines[0] and lines[1].startswith("PASS"),
          f"a shader that swamps the compiler fails alone, the next folder is graded: {lines[:2]}")
    status, _, err = grade(lab, "--uniform", "spot_on=spotty")
    check(status == 2 and "unknown quantity 'spotty'" in err and err.count("\n") == 1,
          f"an unknown quantity is bad usage: {err.strip()}")
    status, _, err = grade()
    check(status == 2 and err.count("\n") == 1, f"no folder is bad usage: {err.strip()}")
    status, out, err = grade(lab)
    inferred = [l for l in err.splitlines() if ": inferred: " in l]
    check(status == 0 and len(inferred) == 1 and "`spot_on` = spot switch, 1 when on" in inferred[0]
          and "`cut_off` = cut-off in radians" in inferred[0] and "`light_attenuation` = the light's attenuation" in inferred[0],
          f"the lab's own solution passes with no mapping, its uniforms inferred once: {inferred}")
    opaque = bad / "opaque"
    opaque.mkdir()
    (opaque / "VertexShader.glsl").write_text((lab / "VertexShader.glsl").read_text())
    (opaque / "FragmentShader.glsl").write_text(fragment.replace("uniform vec3 object_color;",
                                                                 "uniform vec3 object_color;\nuniform vec2 mystery;").replace(
        "(ambient_light + light), 1.0)", "(ambient_light + light) + mystery.x, 1.0)"))
    status, out, err = grade(opaque)
    unfilled = [l for l in err.splitlines() if "uniforms left at 0" in l]
    check(len(unfilled) == 1 and "mystery (not inferred: a vec2" in unfilled[0],
          f"a uniform nothing can be inferred for is listed once, with what was tried: {unfilled}")
    status, out, err = grade(lab, "--scene", SOURCE / "scenes" / "triangle.gltf",
                             *sum((["--uniform", u] for u in lab_solutions.UNIFORMS), []))
    check(status == 0 and "default key light" in err and "the lab's white light" in out,
          f"a scene with a directional light only is graded under the default key light: {err.strip()} {out[-200:]}")

    print(f"{len(FAILURES)} failures")
    if not FAILURES:
        shutil.rmtree(work, ignore_errors=True)  # kept on failure, to look at
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
