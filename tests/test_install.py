#!/usr/bin/env python3
"""An installed phonglab runs from anywhere: `cmake --install` into a temporary prefix, then `render`, `grade`
and `view --frames` from a folder outside the source tree, with the files the installed program reads taken
from PREFIX/share/phonglab and from nowhere else (tools/phonglab/support/data_paths.h): once the installed lab scene is gone,
`grade` names the installed path and fails, so the source tree is not consulted; with PREFIX/share/phonglab
missing, a file or unreadable, one line names it.

    tests/test_install.py BUILD_DIR
"""
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from checks import FAILURES, check, read_png  # noqa: E402

BUILD = Path(sys.argv[1]).resolve()


def run(args, cwd, env=None, timeout=300):
    proc = subprocess.run([str(a) for a in args], cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=timeout, stdin=subprocess.DEVNULL)
    return proc.returncode, proc.stdout, proc.stderr


def main():
    with tempfile.TemporaryDirectory(prefix="phonglab-install-") as t:
        prefix, elsewhere = Path(t) / "prefix", Path(t) / "elsewhere"
        elsewhere.mkdir()
        status, out, err = run(["cmake", "--install", BUILD, "--prefix", prefix], elsewhere)
        check(status == 0, f"cmake --install into a temporary prefix: {err.strip()[-300:]}")
        exe = prefix / "bin" / "phonglab"
        share = prefix / "share" / "phonglab"
        check(exe.is_file() and (prefix / "bin" / "phonglab-raw").is_file(), "both programs are installed")
        check((share / "scenes" / "lab08.gltf").is_file() and (share / "shaders" / "lab08" / "FragmentShader.glsl").is_file()
              and (share / "shaders" / "scene.frag").is_file(), "with the lab's scene, the shaders and the lab solution")

        png = elsewhere / "lab08.png"
        status, out, err = run([exe, "render", share / "scenes" / "lab08.gltf", "--size", "160x120", "--out", png,
                                "--validation"], elsewhere)
        lit = False
        if status == 0 and png.is_file():
            _, _, rows = read_png(png)
            lit = max(max(p) for row in rows for p in row) > 100
        check(status == 0 and lit, f"the installed phonglab renders the lab's scene, lit: {err.strip()[-300:]}")

        # grade with no --scene grades against the installed lab scene.
        status, out, err = run([exe, "grade", share / "shaders" / "lab08", "--uniform", "spot_on=spot",
                                "--uniform", "cut_off=cutoff_rad", "--uniform", "light_attenuation=attenuation",
                                "--validation"], elsewhere)
        check(status == 0 and "PASS" in out, f"the installed phonglab grades its own lab solution: {err.strip()[-300:]}")

        xvfb = shutil.which("Xvfb")
        if xvfb:
            server = subprocess.Popen([xvfb, "-displayfd", "1", "-screen", "0", "1024x768x24", "-nolisten", "tcp"],
                                      stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
            display = ":" + server.stdout.readline().strip()
            try:
                env = dict(os.environ, DISPLAY=display)
                status, out, err = run([exe, "view", "--frames", "3", "--no-vsync"], elsewhere, env, timeout=120)
                check(status == 0 and "validation" not in err,
                      f"the installed viewer opens the lab's scene and its shaders: {err.strip()[-300:]}")
            finally:
                server.terminate()
                server.wait()
        else:
            check(False, "Xvfb is missing: tools/setup.sh installs it")

        (share / "scenes" / "lab08.gltf").unlink()
        status, out, err = run([exe, "grade", share / "shaders" / "lab08"], elsewhere)
        check(status == 1 and str(share / "scenes" / "lab08.gltf") in err,
              f"with its scene removed, the installed phonglab does not fall back to the source tree: {err.strip()}")

        # With PREFIX/share/phonglab missing, a file or unreadable: one line naming it, never the source tree.
        solution = elsewhere / "lab08"
        shutil.copytree(share / "shaders" / "lab08", solution)
        shutil.rmtree(share)
        cases = [("does not exist", lambda: None), ("is not a folder", lambda: share.write_text("x"))]
        if os.geteuid() != 0:  # root reads a folder of mode 0 all the same
            cases.append(("cannot be read", lambda: (share.unlink(), share.mkdir(), share.chmod(0))))
        for what, make in cases:
            make()
            status, out, err = run([exe, "grade", solution], elsewhere)
            want = (f"phonglab: {share}: {what}; an installed phonglab reads its own files from there only "
                    "(install it again)\n")
            check(status == 1 and err == want,
                  f"PREFIX/share/phonglab that {what}: one line, no fallback: {status} {err.strip()}")
        if share.is_dir():
            share.chmod(0o755)
    print(f"{len(FAILURES)} failures")
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
