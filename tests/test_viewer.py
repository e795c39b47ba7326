#!/usr/bin/env python3
"""Window tests for `phonglab view`: a real window under Xvfb, real key events from xdotool, screenshots (F12)
checked as pictures, and the validation layer on throughout (any message fails).

    tests/test_viewer.py PHONGLAB_EXE SOURCE_DIR
"""
import json
import os
import re
import select
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from checks import FAILURES, check, read_png  # noqa: E402

EXE, SOURCE = sys.argv[1], Path(sys.argv[2])


# The lab's floor is 32 in red under the ambient term alone and up to 96 right under the spot.
SPOT_LIT = 60


def merged_draws(display, work):
    """The --frames summary names the draw calls a scene pass records: a hall of 200 columns over 15 materials,
    one `usemtl` run each, is drawn in 15 calls, and in 200 with --separate-draws."""
    sys.path.insert(0, str(SOURCE / "tools" / "scripts" / "bench"))
    import many_materials  # noqa: E402
    hall, _ = many_materials.write(work / "hall", columns=200, segments=6)
    for option, calls in (([], 15), (["--separate-draws"], 200)):
        run = subprocess.run([EXE, "view", str(hall), "--size", "160x120", "--frames", "2", "--validation",
                              "--no-vsync", *option], env=dict(os.environ, DISPLAY=display), capture_output=True,
                             text=True, timeout=120)
        m = re.search(r"(\d+) draw calls a scene pass for the file's (\d+) draws", run.stderr)
        check(run.returncode == 0 and m is not None and (int(m.group(1)), int(m.group(2))) == (calls, 200),
              f"view {' '.join(option) or '(merged)'}: {calls} draw calls for 200 material runs "
              f"({m.group(0) if m else run.stderr.strip()[-300:]})")


def present_floor(display):
    """`view --present-floor`, the floor the viewer's frame is measured against: the scene pass presented alone,
    validation-clean, with its summary; without --frames it is refused."""
    env = dict(os.environ, DISPLAY=display)
    run = subprocess.run([EXE, "view", str(SOURCE / "scenes/lab08.gltf"), "--size", "160x120", "--frames", "3",
                          "--validation", "--no-vsync", "--present-floor"], env=env, capture_output=True, text=True,
                         timeout=120)
    check(run.returncode == 0 and "(present floor: the scene pass alone): 3 frames" in run.stderr,
          "view --present-floor draws and presents its frames " + (run.stderr.strip()[-200:] if run.returncode else ""))
    check("GPU" not in run.stderr and "frame " in run.stderr,
          "the floor's summary gives CPU and frame times, and no GPU figures it never measured: " +
          run.stderr.strip()[-300:])
    run = subprocess.run([EXE, "view", "--present-floor"], env=env, capture_output=True, text=True, timeout=60)
    check(run.returncode == 2 and "--present-floor needs --frames" in run.stderr,
          f"view --present-floor without --frames is refused (exit {run.returncode}: {run.stderr.strip()})")


def bright(img, threshold=120):
    """Pixels brighter than threshold in red."""
    _, _, rows = img
    return [(x, y) for y, row in enumerate(rows) for x, p in enumerate(row) if p[0] > threshold]


def mean(img, box):
    _, _, rows = img
    x0, y0, x1, y1 = box
    values = [rows[y][x][0] for y in range(y0, y1) for x in range(x0, x1)]
    return sum(values) / len(values)


class Viewer:
    def __init__(self, display, workdir, shaders, extra=(), scene=SOURCE / "scenes/lab08.gltf", shots=None):
        env = dict(os.environ, DISPLAY=display)
        self.env = env
        self.proc = subprocess.Popen([EXE, "view", str(scene), "--size", "320x240",
                                      "--validation", "--screenshot-dir", str(shots or workdir), "--shaders",
                                      str(shaders), *extra],
                                     stdout=subprocess.PIPE, stderr=open(workdir / "stderr.txt", "w"), text=True,
                                     env=env)
        self.stderr = workdir / "stderr.txt"
        out = self.xdo("search", "--sync", "--onlyvisible", "--name", "phonglab - " + Path(scene).name)
        self.window = out.split()[0]
        self.xdo("windowfocus", "--sync", self.window)

    def xdo(self, *args):
        return subprocess.run(["xdotool", *args], env=self.env, capture_output=True, text=True, timeout=30).stdout

    def keys(self, *names):
        self.xdo("key", "--delay", "30", *names)

    def hold(self, key, seconds):
        self.xdo("keydown", key)
        time.sleep(seconds)
        self.xdo("keyup", key)

    def shot(self):
        self.keys("F12")
        line = self.proc.stdout.readline().strip()
        return read_png(line)


def spot_keys(v, start, prefix, lit_level=SPOT_LIT):
    """F, the arrows and the cut-off keys on the lab's spot, from the point light's frame `start`; ends on the
    point light again. `lit_level`: the red above which the floor is lit by the spot."""
    outside = (10, 150, 60, 200)  # floor far outside the cone, lower left
    v.keys("f")
    spot = v.shot()
    check(mean(spot, outside) < mean(start, outside) - 5, prefix + "F: the lab's spot; the floor outside the cone darkens")
    lit = bright(spot, lit_level)
    check(len(lit) > 200, prefix + f"the lab's spot lights the floor ({len(lit)} lit pixels)")
    v.keys("f")
    check(v.shot()[2] == start[2], prefix + "F again: back to the point light, the frame it started with")
    v.keys("f")  # the spot again, for the arrows and the cut-off keys

    cy0 = sum(y for _, y in lit) / len(lit)
    v.hold("Up", 0.25)  # about 15 degrees at 60 degrees per second
    moved = v.shot()
    lit_moved = bright(moved, lit_level - 10)
    cy1 = sum(y for _, y in lit_moved) / max(1, len(lit_moved))
    check(len(lit_moved) > 50 and cy1 < cy0 - 3, prefix + f"Up arrow tilts the spot away: centroid y {cy0:.1f} -> {cy1:.1f}")
    v.hold("Down", 0.8)  # back to straight down (the pitch is clamped there)

    base = len(bright(v.shot(), lit_level))
    v.keys(*["equal"] * 10)
    wide = len(bright(v.shot(), lit_level))
    v.keys(*["minus"] * 20)
    narrow = len(bright(v.shot(), lit_level))
    check(wide > base * 1.2 and narrow < base * 0.8, prefix + f"= / - widen and narrow the spot: {base} -> {wide} -> {narrow}")
    v.keys(*["equal"] * 10)
    v.keys("f")  # the point light for the rest


def hot_reload(v, source, before, old, new, prefix):
    """F5 with `source` broken: stderr says file:line: message and the frame `before` stays. Then F5 with `old`
    replaced by `new` in the good text: the reload is reported. Returns that frame; `source` is left edited."""
    good = source.read_text()
    source.write_text(good + "\nthis is not GLSL\n")
    v.keys("F5")
    broken = v.shot()
    time.sleep(0.2)
    check(re.search(re.escape(str(source)) + r":\d+: ", v.stderr.read_text()) is not None,
          prefix + "F5 with a broken shader reports file:line: message on stderr")
    check(broken[2] == before[2], prefix + "F5 with a broken shader keeps drawing with the previous pipelines")
    lines = v.stderr.read_text().splitlines()
    check(lines and all(line.startswith("phonglab: ") for line in lines),
          prefix + "every line the failed reload printed is a phonglab: line: %r" %
          [line for line in lines if not line.startswith("phonglab: ")][:3])
    assert old in good
    source.write_text(good.replace(old, new))
    v.keys("F5")
    reloaded = v.shot()
    check("shaders reloaded" in v.stderr.read_text(), prefix + "F5 after fixing the file recovers")
    return reloaded


def pinned(v):
    """The breakdown the viewer prints when a pixel is pinned: the overlay's, as phonglab explain --json."""
    ready, _, _ = select.select([v.proc.stdout], [], [], 20)
    line = v.proc.stdout.readline().strip() if ready else ""
    check(line.startswith("pinned {"), f"pinning prints the pixel's breakdown: {line[:80]!r}")
    return json.loads(line[len("pinned "):]) if line.startswith("pinned {") else {}


def explained(x, y, *options):
    out = subprocess.run([EXE, "explain", str(SOURCE / "scenes/lab08.gltf"), "--pixel", f"{x},{y}", "--size",
                          "320x240", "--json", *options], check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def same_terms(a, b):
    """The overlay's terms against explain's: the same trace, so the same numbers."""
    keys = ("pixel", "reference", "ambient", "emissive", "position", "normal")
    light_keys = ("type", "n_dot_l", "lum", "n_dot_h", "attenuation", "spot", "diffuse", "specular")
    return (all(a.get(k) == b.get(k) for k in keys) and len(a.get("lights", [])) == len(b.get("lights", [])) and
            all(la.get(k) == lb.get(k) for la, lb in zip(a["lights"], b["lights"]) for k in light_keys))


def pinned_pixel(v):
    """A click on the floor pins its pixel, and the overlay's numbers are phonglab explain's; F turns the light
    into the spot and P on the same pixel shows the cone cutting it off; X lets it go."""
    v.xdo("mousemove", "--window", v.window, "160", "200")  # the compact panel takes no clicks
    time.sleep(0.1)
    v.xdo("click", "1")
    point = pinned(v)
    check(same_terms(point, explained(160, 200)) and point["lights"][0]["type"] == "point" and
          min(point["lights"][0]["diffuse"]) > 0,
          f"a click pins the pixel under the mouse: its breakdown is explain's ({point.get('reference')})")
    # What the window shows there is render --float's value as 8 bits: the window's frame is render's.
    as_shown = [round(min(max(c, 0), 1) * 255) / 255 for c in explained(160, 200)["gpu"]]
    check(point.get("gpu_is_window") and point.get("gpu") is not None and
          all(abs(a - b) < 1e-9 for a, b in zip(point["gpu"], as_shown)),
          f"the pinned pixel's gpu is what the window shows: {point.get('gpu')} against {as_shown}")
    v.keys("f", "p")
    spot = pinned(v)
    check(same_terms(spot, explained(160, 200, "--toggle-spot")) and spot["lights"][0]["type"] == "spot" and
          spot["reference"] != point["reference"],
          f"F, then P: the spot's terms at the same pixel, as explain --toggle-spot ({spot.get('lights')})")
    v.keys("f", "x")


def lab_shaders(display, work):
    """A lab solution folder in the viewer (docs/lab-shaders.md): it draws what `phonglab grade` grades, the
    lab's keys drive its uniforms, F5 reloads it and keeps the last good pipeline."""
    lab = work / "lab"
    shutil.copytree(SOURCE / "shaders" / "lab08", lab)
    (lab / "phonglab-uniforms.txt").write_text("spot_on=spot\ncut_off=cutoff_rad\nlight_attenuation=attenuation\n")
    v = Viewer(display, work, work / "shaders", ["--lab-shaders", str(lab)])
    start = v.shot()
    highlight = bright(start, 200)
    check(len(highlight) > 3 and all(100 < x < 220 and 40 < y < 140 for x, y in highlight),
          f"lab shaders: the sphere's highlight ({len(highlight)} pixels)")
    subprocess.run([EXE, "grade", str(lab), "--out", str(work / "graded")], check=True, capture_output=True)
    graded = read_png(work / "graded" / "01-point-light-solution.png")
    worst = max(abs(a - b) for ra, rb in zip(graded[2], start[2]) for pa, pb in zip(ra, rb) for a, b in zip(pa, pb))
    check(worst <= 1, f"lab shaders: the window shows the frame `phonglab grade` grades (largest difference {worst})")
    # The lab's floor is white at kd 0.5: 64 in red under the ambient alone (phonglab's own: 32).
    spot_keys(v, start, "lab shaders: ", lit_level=100)

    # A pinned pixel on the lit floor: the lab's terms, which add up to its reference, and the student's value
    # beside it, within an 8-bit step for this correct solution. F turns the spot on: the same pixel, its terms now
    # the cone's (lab08's spot leaves this floor pixel to the ambient).
    v.xdo("mousemove", "--window", v.window, "160", "200")
    time.sleep(0.1)
    v.xdo("click", "1")
    lab_point = pinned(v)
    parts = [sum(lab_point.get(k, [0, 0, 0])[c] for k in ("emissive", "ambient", "diffuse", "specular")) for c in range(3)]
    check(lab_point.get("lab") and lab_point.get("hit") and
          all(abs(a - b) < 1e-9 for a, b in zip(parts, lab_point.get("reference", []))) and
          max(abs(d) for d in lab_point.get("difference", [1])) <= 1.5 / 255 and min(lab_point["diffuse"]) > 0,
          f"lab shaders: a pinned pixel shows the lab's terms and the student's value: {lab_point}")
    v.keys("f", "p")
    lab_spot = pinned(v)
    check(lab_spot.get("reference") != lab_point.get("reference") and
          max(abs(d) for d in lab_spot.get("difference", [1])) <= 1.5 / 255,
          f"lab shaders: F, then P: the terms follow the light: {lab_spot.get('reference')} {lab_spot.get('gpu')}")
    v.keys("f", "x")

    brighter = hot_reload(v, lab / "FragmentShader.glsl", start, "float ambient_light = 0.25;",
                          "float ambient_light = 0.5;", "lab shaders: ")
    check(mean(brighter, (10, 150, 60, 200)) > mean(start, (10, 150, 60, 200)) + 5,
          "lab shaders: the reloaded shader is the one drawing (twice the ambient)")
    v.keys("Escape")
    code = v.proc.wait(timeout=30)
    err = v.stderr.read_text()
    check(code == 0 and "validation:" not in err, f"lab shaders: Esc quits with status 0, no validation message ({code})")


def hostile_viewer(display, work):
    """What the viewer meets from outside (docs/security.md): a --lab-shaders folder that is not there is one
    line; F12 into a --screenshot-dir that is gone is a warning and the viewer goes on; a pixel pinned on a
    surface whose material name is Latin-1, not UTF-8, prints valid JSON and the viewer goes on."""
    env = dict(os.environ, DISPLAY=display)
    missing = work / "no-such-lab"
    proc = subprocess.run([EXE, "view", "--lab-shaders", str(missing), "--frames", "1"], env=env,
                          capture_output=True, text=True, timeout=60)
    check(proc.returncode == 1 and proc.stderr == f"phonglab: {missing}: --lab-shaders names no folder\n",
          f"--lab-shaders on a missing folder: exit 1, one line ({proc.returncode}, {proc.stderr!r})")
    scene_dir = work / "latin1"
    scene_dir.mkdir()
    (scene_dir / "l.mtl").write_bytes(b"newmtl caf\xe9\nKd 0.8 0.8 0.8\n")
    (scene_dir / "latin1.obj").write_bytes(b"mtllib l.mtl\nusemtl caf\xe9\nv -1 -1 0\nv 1 -1 0\nv 0 1 0\nf 1 2 3\n")
    gone = work / "shots-gone"
    gone.mkdir()
    v = Viewer(display, scene_dir, work / "shaders", scene=scene_dir / "latin1.obj", shots=gone)
    gone.rmdir()
    v.keys("F12")
    time.sleep(1.0)
    err = v.stderr.read_text()
    check(v.proc.poll() is None and f"phonglab: warning: {gone}/phonglab-0000.png" in err and
          "F12's screenshot is not written" in err,
          f"F12 into a --screenshot-dir that is gone: a warning, and the viewer goes on ({err.strip()[-300:]!r})")
    v.xdo("mousemove", "--window", v.window, "160", "130")
    time.sleep(0.1)
    v.xdo("click", "1")
    point = pinned(v)
    check(v.proc.poll() is None and point.get("hit"),
          f"a pixel pinned on a Latin-1 material name: valid JSON, the viewer goes on ({str(point)[:120]})")
    v.keys("Escape")
    code = v.proc.wait(timeout=30)
    check(code == 0, f"and Esc quits it with status 0 ({code})")


def main():
    work = Path(tempfile.mkdtemp(prefix="phonglab-viewer-"))
    shaders = work / "shaders"
    shutil.copytree(SOURCE / "shaders", shaders)
    xvfb = subprocess.Popen(["Xvfb", "-displayfd", "1", "-screen", "0", "1024x768x24", "-nolisten", "tcp"],
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    display = ":" + xvfb.stdout.readline().strip()
    try:
        # The window draws the scene straight into its swapchain image (BGRA on X11): a colored scene shows
        # whether the channels stay in order.
        colored = {}
        for name, command in (("window", ["view", "--frames", "3", "--validation", "--screenshot"]),
                              ("headless", ["render", "--out"])):
            colored[name] = work / f"materials-{name}.png"
            subprocess.run([EXE, command[0], str(SOURCE / "scenes/materials.gltf"), "--size", "320x240",
                            *command[1:], str(colored[name])], env=dict(os.environ, DISPLAY=display), check=True, capture_output=True)
        window, headless_rgb = read_png(colored["window"]), read_png(colored["headless"])
        worst = max(abs(a - b) for ra, rb in zip(window[2], headless_rgb[2]) for pa, pb in zip(ra, rb)
                    for a, b in zip(pa, pb))
        red = window[2][120][5]
        check(worst <= 1 and red[0] > 2 * red[2],
              f"a colored scene: the window's frame is `phonglab render`'s, channels in order (largest difference {worst}, red sphere {red})")
        merged_draws(display, work)
        present_floor(display)
        v = Viewer(display, work, shaders)
        start = v.shot()
        check(start[0] == 320 and start[1] == 240, "the window renders at its framebuffer size (320x240)")
        highlight = bright(start, 200)
        check(len(highlight) > 3 and all(100 < x < 220 and 40 < y < 140 for x, y in highlight),
              f"the lab starts with its point light: the sphere's highlight ({len(highlight)} pixels)")
        headless = work / "headless.png"
        subprocess.run([EXE, "render", str(SOURCE / "scenes/lab08.gltf"), "--size", "320x240", "--out",
                        str(headless)], check=True, capture_output=True)
        check(read_png(headless)[2] == start[2], "the window's frame equals `phonglab render` at the same size")

        pinned_pixel(v)

        outside = (10, 150, 60, 200)  # floor far outside the cone, lower left
        spot_keys(v, start, "")

        smooth = v.shot()
        v.keys("1")
        flat = v.shot()
        v.keys("3")
        noperspective = v.shot()
        v.keys("2")
        check(flat[2] != smooth[2], "1: flat differs from smooth")
        check(noperspective[2] != smooth[2], "3: noperspective differs from smooth")
        check(v.shot()[2] == smooth[2], "2: back to smooth")
        v.keys("c")
        sheet = v.shot()
        check(sheet[0] == 3 * (320 // 3) and sheet[1] == 240, f"C: three panels side by side ({sheet[0]}x{sheet[1]})")
        third = sheet[0] // 3
        panels = [[row[i * third:(i + 1) * third] for row in sheet[2]] for i in range(3)]
        check(panels[0] != panels[1] and panels[1] != panels[2], "C: the three panels differ")
        v.keys("c")

        lighting = shaders / "lighting.glsl"
        good = lighting.read_text()
        dimmer = hot_reload(v, lighting, smooth, "    lit = vec3(diffuse);", "    lit = vec3(diffuse) * 0.5;", "")
        check(dimmer[2] != smooth[2], "the reloaded shader is the one drawing")
        lighting.write_text(good)
        v.keys("F5")

        base = v.shot()
        v.keys("bracketright")
        brighter = v.shot()
        ratio = mean(brighter, outside) / mean(base, outside)
        check(1.3 < ratio < 1.5, f"]: half a stop brighter (x{ratio:.3f} on the floor, 1.414 expected)")
        v.keys("bracketleft")
        check(v.shot()[2] == base[2], "[: back to 0 EV, the frame it had")

        v.keys("Home")
        framed = v.shot()
        check(framed[2] != base[2], "Home: the framing camera, another view")
        v.keys("End")
        check(v.shot()[2] == base[2], "End: the file's camera again, exactly")
        v.keys("h")  # no overlay under the mouse
        v.xdo("mousemove", "--window", v.window, "160", "120")
        v.xdo("mousedown", "1")
        for step in range(1, 6):
            v.xdo("mousemove", "--window", v.window, str(160 + 10 * step), "120")
            time.sleep(0.05)
        v.xdo("mouseup", "1")
        orbited = v.shot()
        check(orbited[2] != base[2] and len(bright(orbited, 200)) > 0,
              f"left drag: orbits the scene (another view, {len(bright(orbited, 200))} highlight pixels)")
        v.keys("End")
        v.xdo("mousemove", "--window", v.window, "160", "120")
        v.xdo("click", "--repeat", "3", "4")
        zoomed = v.shot()
        check(len(bright(zoomed, 200)) > len(highlight), "wheel: zooms in (the highlight grows)")
        v.keys("End", "h")
        check(v.shot()[2] == base[2], "End after orbit and zoom: the file's camera")

        for w, h in ((400, 300), (200, 150), (320, 240)):
            v.xdo("windowsize", "--sync", v.window, str(w), str(h))
            time.sleep(0.3)
            img = v.shot()
            check(img[0] == w and img[1] == h and len(bright(img)) > 0, f"resized to {w}x{h}: renders at {img[0]}x{img[1]}")
        v.xdo("windowunmap", "--sync", v.window)
        time.sleep(0.3)
        v.xdo("windowmap", "--sync", v.window)
        v.xdo("windowfocus", "--sync", v.window)
        time.sleep(0.3)
        check(len(bright(v.shot())) > 0, "hidden and shown again: keeps rendering")

        v.keys("Escape")
        code = v.proc.wait(timeout=30)
        err = v.stderr.read_text()
        check(code == 0, f"Esc quits with status 0 (got {code})")
        check("validation:" not in err, "the validation layer reported nothing")
        if "validation:" in err:
            print(err[:2000])

        # The last check on every frame: lavapipe's own noperspective qualifier makes NaN on the lab's
        # clipped floor, and the viewer says so (the default path has none, and says nothing).
        env = dict(os.environ, DISPLAY=display)
        common = [EXE, "view", str(SOURCE / "scenes/lab08.gltf"), "--size", "320x240", "--frames", "4",
                  "--interp", "noperspective", "--lighting", "vertex"]
        info = subprocess.run([EXE, "info"], capture_output=True, text=True).stdout
        if "carried by smooth" in info:
            bad = subprocess.run(common + ["--noperspective-path", "qualifier"], env=env, capture_output=True,
                                 text=True, timeout=60)
            check(bad.returncode == 0 and "had a NaN or infinite color" in bad.stderr,
                  "a frame with NaN: the viewer warns on stderr")
            good = subprocess.run(common, env=env, capture_output=True, text=True, timeout=60)
            check(good.returncode == 0 and "NaN" not in good.stderr, "the default path: no warning")
        lab_shaders(display, work)
        hostile_viewer(display, work)
    finally:
        xvfb.terminate()
    print(f"viewer window tests: {len(FAILURES)} failed")
    sys.exit(1 if FAILURES else 0)


if __name__ == "__main__":
    main()
