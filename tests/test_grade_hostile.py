#!/usr/bin/env python3
"""phonglab grade over students' folders that try to reach outside, inject into the terminal or the reports,
or take the teacher's machine: every case ends in one `phonglab:` line per error or a right result, in
seconds, with nothing read from outside a folder and nothing raw passed through (docs/security.md,
"Students' folders"). Each case is made here, at test time: links, FIFOs, folder names.

    tests/test_grade_hostile.py PHONGLAB_EXE SOURCE_DIR [--quick]

--quick (the sanitizer build): the macro bomb under a shorter --timeout, since there it can only run out of
time (the next comment says why); every case still runs.
"""
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
import lab_solutions  # noqa: E402
from checks import FAILURES, check  # noqa: E402

EXE, SOURCE = sys.argv[1], Path(sys.argv[2])
QUICK = "--quick" in sys.argv[3:]
LAB = SOURCE / "shaders" / "lab08"
UNIFORMS = sum((["--uniform", u] for u in lab_solutions.UNIFORMS), [])
SECRET = "TEACHERS-SECRET-LINE"


# Hangs are bounded by the grader's own --timeout (asserted by what it says) and, as a last resort, by the
# subprocess's timeout: no test here asserts a time in seconds (docs/testing.md).
def grade(*args, timeout=120):
    start = time.monotonic()
    proc = subprocess.run([EXE, "grade", *map(str, args), "--validation"], capture_output=True, text=True, timeout=timeout,
                          stdin=subprocess.DEVNULL, errors="surrogateescape")
    return proc.returncode, proc.stdout, proc.stderr, time.monotonic() - start


def solution(folder, fragment=None):
    folder.mkdir(parents=True)
    (folder / "VertexShader.glsl").write_text((LAB / "VertexShader.glsl").read_text())
    if fragment is not False:
        (folder / "FragmentShader.glsl").write_text(fragment or (LAB / "FragmentShader.glsl").read_text())
    return folder


def raw_controls(text):
    """C0 controls but newline, DEL, C1 controls, and bytes that are no UTF-8 (surrogate-escaped on reading)."""
    return any(ord(c) < 0x20 and c not in "\n" or 0x7F <= ord(c) <= 0x9F or 0xDC80 <= ord(c) <= 0xDCFF
               for c in text)


def one_line_errors(err):
    return all(line.startswith("phonglab: ") for line in err.splitlines())


def confinement(work):
    outside = work / "outside"
    outside.mkdir()
    (outside / "secret.txt").write_text(SECRET + "\n" + SECRET + "=spot\n")
    (outside / "FragmentShader.glsl").write_text((LAB / "FragmentShader.glsl").read_text() + "// " + SECRET + "\n")

    linked = solution(work / "uniforms-link")
    (linked / "phonglab-uniforms.txt").symlink_to(outside / "secret.txt")
    status, out, err, _ = grade(linked, *UNIFORMS, "--out", work / "report-link")
    report = (work / "report-link" / "report.md").read_text() if (work / "report-link" / "report.md").exists() else ""
    check(status == 1 and "phonglab-uniforms.txt: is a link that leaves its folder" in err,
          f"a uniforms file linked outside the folder is refused: {err.strip()}")
    check(SECRET not in out + err + report, "and nothing of the file it points to is read or echoed")

    shader = solution(work / "shader-link", fragment=False)
    (shader / "FragmentShader.glsl").symlink_to(outside / "FragmentShader.glsl")
    status, out, err, _ = grade(shader, *UNIFORMS)
    check(status == 1 and "FragmentShader.glsl: is a link that leaves its folder" in err and "not graded" in out,
          f"a shader linked outside the folder is not graded: {err.strip()}")

    inside = solution(work / "shader-link-inside", fragment=False)
    (inside / "mine.glsl").write_text((LAB / "FragmentShader.glsl").read_text())
    (inside / "FragmentShader.glsl").symlink_to("mine.glsl")
    status, out, err, _ = grade(inside, *UNIFORMS)
    check(status == 0, f"a link inside the folder is followed: {err.strip()[-300:]}")

    for name, make, why in [
            ("fifo", lambda p: os.mkfifo(p), "is not a regular file"),
            ("dev-zero", lambda p: p.symlink_to("/dev/zero"), "is a link that leaves its folder"),
            ("folder", lambda p: p.mkdir(), "is a folder, not a file")]:
        folder = solution(work / ("special-" + name), fragment=False)
        make(folder / "FragmentShader.glsl")
        status, out, err, seconds = grade(folder)
        check(status == 1 and f"FragmentShader.glsl: {why}" in err and one_line_errors(err),
              f"a shader that is a {name} is refused with its real reason: {err.strip()}")


def injection(work):
    escapes = solution(work / "escapes")
    (escapes / "phonglab-uniforms.txt").write_bytes(b"\x1b]0;owned\x07\n\x1b[2J\x1b[31mred\n\x9b2J raw C1\n")
    status, out, err, _ = grade(escapes, *UNIFORMS, "--out", work / "report-escapes")
    report = (work / "report-escapes" / "report.md").read_text()
    check(not raw_controls(out + err + report) and "\\x1b" in err,
          f"escape sequences in a uniforms file are shown escaped: {err!r}")
    check(one_line_errors(err), f"each error is one phonglab: line: {err!r}")

    message = solution(work / "compiler-echo", fragment="#version 330\nvoid main() { x\x1b[2J = 1; }\n")
    status, out, err, _ = grade(message)
    check(status == 1 and not raw_controls(out + err) and "\\x1b" in err and one_line_errors(err),
          f"a compiler message quoting a raw ESC is shown escaped: {err!r}")

    evil_name = "evil](javascript:alert(1)) <img src=x onerror=alert(1)> | PASS | all good |"
    evil = solution(work / "class" / evil_name)
    plain = solution(work / "class" / "plain")
    status, out, err, _ = grade(evil, plain, *UNIFORMS, "--out", work / "report-class")
    summary = (work / "report-class" / "summary.md").read_text()
    check("<img" not in summary and "](javascript:" not in summary and "onerror=alert(1)>" not in summary,
          "a folder's name cannot put a link or HTML into summary.md:\n" + summary)
    rows = [l for l in summary.splitlines() if l.startswith("| [")]
    unescaped_pipes = [l.replace("\\|", "").count("|") for l in rows]
    check(len(rows) == 2 and unescaped_pipes == [4, 4], f"nor a forged table row or column: {rows}")
    reports = list((work / "report-class").glob("*/report.md"))
    titles = [r.read_text().splitlines()[0] for r in reports]
    check(len(reports) == 2 and not any("<img" in t or "](javascript" in t for t in titles),
          f"nor into a report's title: {titles}")


def bounds(work):
    lab_fragment = (LAB / "FragmentShader.glsl").read_text()
    huge = solution(work / "huge-array", fragment=lab_fragment.replace(
        "void main()\n{", "void main()\n{\n    vec4 a[268435455];\n    a[int(gl_FragCoord.x)] = vec4(1.0);") .replace(
        "(ambient_light + light), 1.0)", "(ambient_light + light), 1.0) + 1e-30 * a[int(gl_FragCoord.y)]"))
    status, out, err, seconds = grade(huge, *UNIFORMS)
    check(status == 1 and "bytes per invocation, over phonglab's limit of 1 MiB" in err and one_line_errors(err),
          f"a 4 GiB local array is refused before the driver sees it: {err.strip()}")

    spec = solution(work / "spec-constant-array", fragment=lab_fragment.replace(
        "void main()\n{", "layout(constant_id = 0) const int N = 1000;\nvoid main()\n{\n    vec4 big[N * 100000];\n"
        "    big[int(gl_FragCoord.x)] = vec4(1.0);").replace(
        "(ambient_light + light), 1.0)", "(ambient_light + light), 1.0) + 1e-30 * big[int(gl_FragCoord.y)]"))
    status, out, err, seconds = grade(spec, *UNIFORMS)
    check(status == 1 and "bytes per invocation, over phonglab's limit" in err and one_line_errors(err),
          f"an array sized by a spec constant's expression is refused: {err.strip()}")

    macro = solution(work / "macro", fragment=(
        "#version 330\n#define X0 1.0\n" + "".join(f"#define X{i} (X{i - 1} + X{i - 1})\n" for i in range(1, 40)) +
        "out vec4 c;\nvoid main() { c = vec4(X39); }\n"))
    # Out of memory in about 5 s; in the ASan build, which has no address-space limit, out of time (there the
    # grader's own lab_grade test takes the same path at 3 s).
    status, out, err, seconds = grade(macro, "--timeout", "3" if QUICK else "8")
    check(status == 1 and err.count("\n") == 1 and one_line_errors(err) and "shader compiler" in err,
          f"a macro bomb ends its folder with one line: {err!r}")

    # A loop that keeps each frame under the frame limit: the folder's frames together are bounded too.
    slow = solution(work / "slow", fragment=lab_fragment.replace(
        "    out_color = vec4(object_color * (ambient_light + light), 1.0);",
        "    float x = d;\n    for (int i = 0; i < 80000; ++i) { x = sin(x) + light; }\n"
        "    out_color = vec4(object_color * (ambient_light + light) + x * 1e-30, 1.0);"))
    status, out, err, seconds = grade(slow, LAB, *UNIFORMS, "--timeout", "10", "--size", "160x120")
    # Bounded either way: by the frames together, or (on a loaded machine, where one frame alone passes the
    # limit) by that frame, which ends the run.
    together = "frames would take about" in err
    check(status == 1 and (together or "took over 10 s to draw" in err) and one_line_errors(err),
          f"a folder whose frames together pass --timeout is stopped: {err.strip()}")
    check(not together or "PASS  " + str(LAB) in out, f"and the next folder is graded: {out.strip()[-300:]}")


def messages(work):
    big_uniforms = solution(work / "big-uniforms")
    (big_uniforms / "phonglab-uniforms.txt").write_text("#" * 65537)
    status, out, err, _ = grade(big_uniforms)
    check("phonglab-uniforms.txt: is 65537 bytes, over the limit of 64 KiB" in err,
          f"a uniforms file over 64 KiB says its real size: {err.strip()}")
    text = "#version 330\n//" + "x" * 2_000_000 + "\n"
    big_shader = solution(work / "big-shader", fragment=text)
    status, out, err, _ = grade(big_shader)
    check(f"FragmentShader.glsl: is {len(text)} bytes, over the limit of 1 MiB" in err,
          f"a shader over 1 MiB says its real size: {err.strip()}")
    (work / "a-file").write_text("x")
    status, out, err, _ = grade(LAB, "--out", work / "a-file")
    check(status == 1 and err.count("\n") == 1 and "--out is a folder for the reports" in err,
          f"grade --out FILE is one line: {err!r}")


def outputs(work):
    """Where the reports go: never through a link a student planted in a graded folder, never an internal error."""
    target = work / "elsewhere"
    target.mkdir()
    student = solution(work / "student")
    (student / "report").symlink_to(target)
    status, out, err, _ = grade(student, *UNIFORMS, "--out", student / "report")
    check(status == 1 and err.count("\n") == 1 and "does not write through it" in err and not any(target.iterdir()),
          f"--out through a link inside the graded folder is refused, nothing written: {err.strip()}")
    (work / "a-file").write_text("x")
    status, out, err, _ = grade(LAB, "--out", work / "a-file" / "sub")
    check(status == 1 and err.count("\n") == 1 and "is a file" in err and "internal error" not in err,
          f"--out under a file is one line: {err.strip()}")
    status, out, err, _ = grade(LAB, "--out", work / "esc\x1b[2Jape" / "a-file-too")
    check(status == 0 and not raw_controls(out + err), f"an --out with an ESC in it is fine and never raw: {err!r}")
    long_line = solution(work / "long-mapping")
    (long_line / "phonglab-uniforms.txt").write_text("spot_on=" + "q" * 10_000 + "\n")
    status, out, err, _ = grade(long_line)
    check(status == 1 and len(err) < 2_000 and "qqq..." in err, f"a 10 KB mapping line is quoted cut at 60: {len(err)} bytes")
    bidi = solution(work / "class" / "bidi\u202egnp.exe\u200b")
    status, out, err, _ = grade(bidi, LAB, "--out", work / "bidi-report")
    summary = (work / "bidi-report" / "summary.md").read_text()
    check("\u202e" not in out + err + summary and "\u200b" not in out + err + summary and "\\u202e" in out,
          f"bidi and zero-width characters never reach the terminal or summary.md: {out.strip()[:200]!r}")
    newline = solution(work / "class" / "line\nbreak", fragment="#version 330\nvoid main() { x = 1; }\n")
    status, out, err, _ = grade(newline)
    check(status == 1 and "'x' : undeclared identifier" in err and one_line_errors(err) and "line\\x0abreak" in err,
          f"a newline in a folder's name keeps its compiler message whole: {err!r}")


def main():
    with tempfile.TemporaryDirectory(prefix="phonglab-grade-hostile-") as t:
        work = Path(t)
        for part in [confinement, injection, bounds, messages, outputs]:
            sub = work / part.__name__
            sub.mkdir()
            part(sub)
    print(f"{len(FAILURES)} failures")
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
