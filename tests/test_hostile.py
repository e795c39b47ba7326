#!/usr/bin/env python3
"""Hostile input, as a user runs it: every file in tests/hostile/expected.txt must fail with exactly its one
line, exit status 1, no output file, in bounded memory; a legal 10,000-deep hierarchy must render right; files
outside the scene's folder are never read; concurrent writers never lose an output; a bad pipeline cache costs
a warning, never the command. docs/security.md lists the promises this checks.

usage: test_hostile.py PHONGLAB SOURCE_DIR [--no-gpu]
  --no-gpu: the sanitizer build: the load-only checks, through `phonglab reference` (no Vulkan driver)
"""
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

EXE = os.path.abspath(sys.argv[1])
SRC = Path(sys.argv[2]).resolve()
GPU = "--no-gpu" not in sys.argv[3:]
HOSTILE = SRC / "tests" / "hostile"
MAX_RSS_MIB = 200
SANITIZED = not GPU  # AddressSanitizer's shadow memory makes RSS meaningless there
results = {"passed": 0, "failed": 0}


def run(args, cwd, env=None, timeout=60):
    """Runs phonglab; returns (status, stdout, stderr, 0, seconds); run_measured has the peak RSS."""
    start = time.monotonic()
    proc = subprocess.Popen([EXE] + args, cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            stdin=subprocess.DEVNULL)
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, err = proc.communicate()
        return None, out.decode(), err.decode() + "\n(timed out)", 0, timeout
    seconds = time.monotonic() - start
    return proc.returncode, out.decode(), err.decode(), 0, seconds


def run_measured(args, cwd, env=None, timeout=60):
    """Like run, with the child's own peak RSS and CPU seconds, user and system (wait4's rusage). The timeout
    only stops a hang; no check compares wall seconds with a limit (docs/testing.md, "Time in the tests")."""
    start = time.monotonic()
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:
        os.chdir(cwd)
        os.dup2(w, 2)
        devnull = os.open(os.devnull, os.O_RDWR)
        os.dup2(devnull, 0)
        os.dup2(devnull, 1)
        os.execve(EXE, [EXE] + args, env or os.environ)
    os.close(w)
    err = b""
    deadline = start + timeout
    with os.fdopen(r, "rb") as f:
        err = f.read()
    while True:
        done, status, usage = os.wait4(pid, os.WNOHANG)
        if done:
            break
        if time.monotonic() > deadline:
            os.kill(pid, 9)
            os.wait4(pid, 0)
            return None, err.decode() + "(timed out)", 0, timeout, timeout
        time.sleep(0.01)
    return (os.waitstatus_to_exitcode(status), err.decode(), usage.ru_maxrss / 1024.0, time.monotonic() - start,
            usage.ru_utime + usage.ru_stime)


def check(name, ok, detail=""):
    if ok:
        results["passed"] += 1
        print("PASS " + name)
    else:
        results["failed"] += 1
        print("FAIL " + name + ("\n     " + detail.replace("\n", "\n     ") if detail else ""))


def frame_command(scene, out_dir):
    if GPU:
        return ["render", scene, "--size", "64x48", "--out", str(out_dir / "o.png"), "--float", str(out_dir / "o.pfm")]
    return ["reference", scene, "--size", "16x12", "--float", str(out_dir / "o.pfm")]


def expect_error(name, args, cwd, want, out_dir, env=None):
    """Exit 1, exactly one line `phonglab: want`, nothing left in out_dir, bounded memory."""
    status, err, rss, seconds, _ = run_measured(args, cwd, env)
    left = sorted(p.name for p in out_dir.iterdir()) if out_dir.exists() else []
    problems = []
    if status != 1:
        problems.append("exit status %s, not 1" % status)
    if err != "phonglab: " + want + "\n":
        problems.append("stderr %r\n want %r" % (err, "phonglab: " + want + "\n"))
    if left:
        problems.append("left behind: " + ", ".join(left))
    if not SANITIZED and rss > MAX_RSS_MIB:
        problems.append("peak RSS %.0f MiB over %d MiB" % (rss, MAX_RSS_MIB))
    check("%s (%.2f s, %.0f MiB)" % (name, seconds, rss), not problems, "\n".join(problems))


def hostile_files(tmp):
    out_dir = tmp / "out"
    for line in (HOSTILE / "expected.txt").read_text().splitlines():
        if line.startswith("#") or not line.strip():
            continue
        name, want = line.split("\t", 1)
        out_dir.mkdir(exist_ok=True)
        expect_error(name, frame_command(name, out_dir), HOSTILE, want, out_dir)
        shutil.rmtree(out_dir)


def deep_hierarchy(tmp):
    name = "deep_chain_10000.gltf"
    ref = tmp / "deep_ref.pfm"
    status, _, err, _, seconds = run(["reference", name, "--size", "80x60", "--float", str(ref)], HOSTILE)
    check("a legal 10,000-deep hierarchy loads (%.2f s)" % seconds, status == 0, err)
    if not GPU or status != 0:
        return
    gpu = tmp / "deep_gpu.pfm"
    status, _, err, _, _ = run(["render", name, "--size", "80x60", "--float", str(gpu), "--validation"], HOSTILE)
    check("it renders with validation on", status == 0, err)
    status, out, err, _, _ = run(["diff", str(gpu), str(ref), "--max-diff", "0.002", "--max-pixels", "8"], tmp)
    check("and the GPU frame matches the reference", status == 0, out + err)


def legal_obj(tmp):
    for name, lines in (("obj_vw_huge.obj", "lines"), ("obj_vw_after_cr.obj", "lines ended by carriage returns")):
        status, _, err, _, _ = run(["reference", name, "--size", "16x12", "--float", str(tmp / "vw.pfm")], HOSTILE)
        want = f"phonglab: warning: {name}: vw (skin weight) lines are ignored"
        check(f"an OBJ with a huge vw line loads, its weights ignored with a warning ({lines})",
              status == 0 and want in err, err)


def legal_textures(tmp):
    for name in ["texture_png_empty_idat.gltf", "texture_png_empty_idat_junk_after_end.gltf"]:
        status, _, err, _, _ = run(frame_command(name, tmp) + (["--validation"] if GPU else []), HOSTILE)
        check("a PNG with an empty IDAT chunk is drawn: " + name, status == 0 and "images[0]" not in err, err)


def obj_made_here(tmp):
    """OBJ files too large to commit: a face of 160,000 corners, floods of tags, faces and vertices."""
    tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n"
    out_dir = tmp / "out"
    out_dir.mkdir()
    polygon = tmp / "polygon.obj"
    polygon.write_text(tri + "f " + " ".join(str(1 + i % 3) for i in range(160000)) + "\n")
    expect_error("a face of 160,000 corners is refused at once", frame_command(str(polygon), out_dir), tmp,
                 str(polygon) + ": line 4: a face of 160000 corners is over phonglab's limit of 4096", out_dir)
    tags = tmp / "tags.obj"
    tags.write_text(tri + "f 1 2 3\n" + "t crease 8192/8192/8192\n" * 20000)
    status, err, rss, seconds, _ = run_measured(frame_command(str(tags), tmp), tmp)
    check("20,000 tag lines of 8192 values each are dropped with a warning (%.2f s, %.0f MiB)" % (seconds, rss),
          status == 0 and ("phonglab: warning: %s: t (tag) lines are ignored" % tags) in err and
          (SANITIZED or rss < MAX_RSS_MIB), err)
    points = tmp / "points.obj"
    points.write_text(tri + "f 1 2 3\n" + "p 1 2 3\nl 1 2 3\n" * 100000)
    status, err, rss, seconds, _ = run_measured(frame_command(str(points), tmp), tmp)
    check("200,000 point and line statements are skipped before tinyobjloader keeps them (%.2f s, %.0f MiB)" %
          (seconds, rss), status == 0 and "lines and points are not drawn" in err and (SANITIZED or rss < MAX_RSS_MIB),
          err)
    if SANITIZED:
        return  # the floods below are about memory, which AddressSanitizer's shadow hides
    faces = tmp / "faces.obj"
    corners = " ".join(str(1 + i % 3) for i in range(4096))
    faces.write_text(tri + ("f " + corners + "\n") * 2050)
    expect_error("a flood of faces is refused before tinyobjloader keeps them", frame_command(str(faces), out_dir), tmp,
                 str(faces) + ": line 2053: brings the scene past 8388608 triangles, phonglab's limit", out_dir)
    vertices = tmp / "vertices.obj"
    with open(vertices, "w") as f:
        for _ in range(25):
            f.write("v 0\n" * 1006633)
    size_mib = vertices.stat().st_size / 2**20
    status, err, rss, seconds, _ = run_measured(frame_command(str(vertices), out_dir), tmp)
    want = ("phonglab: %s: line 25165825: more than 25165824 v lines, phonglab's limit (three per triangle of its "
            "8388608)\n" % vertices)
    check("a flood of %.0f MiB of vertices is refused in %.1f s and %.0f MiB" % (size_mib, seconds, rss),
          status == 1 and err == want and rss < 3 * size_mib, "status %s, stderr %r" % (status, err))
    vertices.unlink()


def shared_obj_textures(tmp):
    """OBJ materials that share one image share one texture slot, as glTF's do: 40 materials on one atlas are all
    drawn textured (8 were left untextured past the 32 slots), and 10,000 of them, each naming a missing bump
    map too, print one warning per cause (there were 19,938 lines)."""
    import struct
    import zlib

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xffffffff)
    red = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 2, 2, 8, 6, 0, 0, 0)) +
           chunk(b"IDAT", zlib.compress(b"\x00" + b"\xff\x20\x20\xff" * 2 + b"\x00" + b"\xff\x20\x20\xff" * 2)) +
           chunk(b"IEND", b""))
    (tmp / "atlas.png").write_bytes(red)

    def scene(name, materials, extra=""):
        (tmp / (name + ".mtl")).write_text("".join("newmtl m%d\nKd 1 1 1\nmap_Kd atlas.png\n%s" % (i, extra)
                                                   for i in range(materials)))
        lines = ["mtllib %s.mtl" % name, "vt 0 0", "vt 1 0", "vt 0 1"]
        for i in range(40):
            x = (i % 8) * 0.25 - 1, (i // 8) * 0.4 - 1
            lines += ["v %g %g 0" % x, "v %g %g 0" % (x[0] + 0.2, x[1]), "v %g %g 0" % (x[0], x[1] + 0.3),
                      "usemtl m%d" % (i % materials), "f %d/1 %d/2 %d/3" % (3 * i + 1, 3 * i + 2, 3 * i + 3)]
        (tmp / (name + ".obj")).write_text("\n".join(lines) + "\n")
        return str(tmp / (name + ".obj"))
    frames = []
    for name, materials in (("one", 1), ("forty", 40)):
        out = tmp / (name + ".pfm")
        status, _, err, _, _ = run(["reference", scene(name, materials), "--size", "64x48", "--float", str(out)], tmp)
        frames.append(out.read_bytes() if status == 0 else b"")
    check("40 OBJ materials on one atlas are all drawn textured, as one material is", frames[0] and
          frames[0] == frames[1], "the frames differ" if frames[0] else "the render failed")
    many = scene("many", 10000, "map_Bump missing.png\n")
    status, err, rss, seconds, _ = run_measured(["reference", many, "--size", "16x12", "--float", str(tmp / "m.pfm")],
                                             tmp)
    lines = err.splitlines()
    check("10,000 materials on one atlas, each with a missing bump map: one warning per cause (%d lines)" % len(lines),
          status == 0 and len(lines) <= 3 and sum("missing.png" in line for line in lines) == 1, err[:2000])


def png_of(path, side, depth, variant=0):
    """A black RGBA PNG of side x side pixels of `depth` bits a channel (the first byte of the first row
    `variant`, so that two files differ), written a row at a time: an 8192x8192 one is about 260 KB.
    Deflating its 256 MiB of rows takes Python a second or more, so each file is made once per machine, in
    the temp dir, and copied from there (the ci and the ASan suites ask for the same ones)."""
    import struct
    import zlib

    cache = Path(tempfile.gettempdir()) / ("phonglab-test-png-%d" % os.getuid()) / ("%d-%d-%d.png" % (side, depth, variant))
    if cache.parent.is_dir() and cache.parent.stat().st_uid != os.getuid():
        cache = Path(tempfile.mkdtemp()) / cache.name  # someone else's folder: made here, not read from there
    if not cache.is_file():
        def chunk(kind, data):
            return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xffffffff)
        z = zlib.compressobj(9)
        row = b"\x00" * (1 + 4 * side * depth // 8)
        data = z.compress(b"\x00" + bytes([variant]) + row[2:]) + b"".join(z.compress(row) for _ in range(side - 1))
        data += z.flush()
        cache.parent.mkdir(mode=0o700, parents=True, exist_ok=True)
        partial = cache.with_suffix(".%d.partial" % os.getpid())
        partial.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", side, side, depth, 6, 0, 0, 0)) +
                            chunk(b"IDAT", data) + chunk(b"IEND", b""))
        os.replace(partial, cache)
    shutil.copyfile(cache, path)


def texture_budget(tmp):
    """The budget counts what decoding really holds: a 16-bit PNG at three texels a pixel (its 16-bit decode
    beside the 8-bit result), and a derived texture's sources beside its own level 0 (OBJ map_d with map_Kd).
    Both are refused from their headers, before any decode; the same at a quarter of the size are drawn."""
    out_dir = tmp / "out"
    out_dir.mkdir()
    template = (HOSTILE / "texture_png_empty_idat.gltf").read_text()
    budget = "over phonglab's budget of 134217728 (512 MiB decoded)"
    for side, name in ((8192, "deep.png"), (4096, "deep_small.png")):
        png_of(tmp / name, side, 16)
        (tmp / (name + ".gltf")).write_text(_with_image(template, name))
    expect_error("a 16-bit 8192x8192 PNG is charged as three 8-bit ones: refused before it is decoded",
                 frame_command("deep.png.gltf", out_dir), tmp,
                 "deep.png.gltf: images[0]: the scene's textures would hold 201326592 texels, " + budget, out_dir)
    status, err, rss, seconds, _ = run_measured(frame_command("deep_small.png.gltf", tmp), tmp, timeout=120)
    check("a 16-bit 4096x4096 PNG is drawn (%.1f s, %.0f MiB)" % (seconds, rss),
          status == 0 and (SANITIZED or rss < 1536), "status %s, stderr %r" % (status, err))
    for side, stem in ((8192, "cutout"), (4096, "cutout_small")):
        png_of(tmp / (stem + "_kd.png"), side, 8)
        png_of(tmp / (stem + "_d.png"), side, 8, variant=1)
        (tmp / (stem + ".mtl")).write_text("newmtl m\nKd 1 1 1\nmap_Kd %s_kd.png\nmap_d %s_d.png\n" % (stem, stem))
        (tmp / (stem + ".obj")).write_text("mtllib %s.mtl\nusemtl m\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\n"
                                           "vt 0 1\nf 1/1 2/2 3/3\n" % stem)
    expect_error("OBJ map_Kd and map_d of 8192x8192: the two sources and the cut-out texture are charged, refused "
                 "before decoding", frame_command("cutout.obj", out_dir), tmp,
                 "cutout.obj: material 'm' map_d 'cutout_d.png': the scene's textures would hold 201326592 texels, "
                 + budget, out_dir)
    status, err, rss, seconds, _ = run_measured(frame_command("cutout_small.obj", tmp), tmp, timeout=120)
    check("the same at 4096x4096 is drawn (%.1f s, %.0f MiB)" % (seconds, rss),
          status == 0 and (SANITIZED or rss < 1536), "status %s, stderr %r" % (status, err))


def _with_image(template, uri):
    """The one-texture scene `template` (a glTF of tests/hostile/) with its image in the file `uri`."""
    import json
    doc = json.loads(template)
    doc["images"] = [{"uri": uri}]
    return json.dumps(doc)


def texture_bombs(tmp):
    """An 8192x8192 texture of 260 KB used once, as four maps, by four and by 32 image entries: each image is
    decoded once and the whole fits 1.5 GiB; three different ones are over the scene's texture budget."""
    import json
    template = json.loads((HOSTILE / "texture_png_empty_idat.gltf").read_text())
    for i in range(3):
        png_of(tmp / ("big%d.png" % i), 8192, 8, i)

    def scene(name, images, uses):
        doc = dict(template)
        doc["images"] = [{"uri": uri} for uri in images]
        doc["textures"] = [{"source": i} for i in range(len(images))]
        slots = [("baseColorTexture", 0), ("emissiveTexture", 1), ("occlusionTexture", 2), ("normalTexture", 3)]
        material = {"pbrMetallicRoughness": {}}
        for slot, k in slots[:uses]:
            info = {"index": k % len(images)}
            (material["pbrMetallicRoughness"] if slot == "baseColorTexture" else material)[slot] = info
        doc["materials"] = [material] + [{"pbrMetallicRoughness": {"baseColorTexture": {"index": i}}}
                                         for i in range(1, len(images))]
        prim = doc["meshes"][0]["primitives"][0]
        doc["meshes"] = [{"primitives": [dict(prim, material=i) for i in range(max(1, len(images)))]}]
        (tmp / name).write_text(json.dumps(doc))
        return name

    # (what, scene, the case whose work it must stay within 1.5 times of)
    cases = [("used once", scene("once.gltf", ["big0.png"], 1), None),
             ("as base color, emissive, occlusion and normal map", scene("four_maps.gltf", ["big0.png"], 4), None),
             ("by four image entries", scene("four_entries.gltf", ["big0.png"] * 4, 4),
              "as base color, emissive, occlusion and normal map"),
             ("by 32 image entries", scene("entries32.gltf", ["big0.png"] * 32, 1), "used once")]
    # Each distinct image is decoded once (engine/scene/scene_textures.cpp): the work, counted as the process's
    # CPU seconds, of the image named by 4 and by 32 entries stays within 1.5 times that of the same maps from one
    # entry (measured: 0.9-1.0 times), where a decode per entry adds a decode's work per entry (32 of them: many
    # times over). CPU time, not wall time: the machine's load does not stretch it.
    cpu_of = {}
    for what, name, like in cases:
        status, err, rss, seconds, cpu = run_measured(frame_command(name, tmp), tmp, timeout=120)
        cpu_of[what] = cpu
        ratio = cpu / cpu_of[like] if like else 1.0
        check("an 8192x8192 texture %s: drawn in %.1f s (%.1f CPU s%s) and %.0f MiB" %
              (what, seconds, cpu, ", %.2fx one entry's" % ratio if like else "", rss),
              status == 0 and rss < 1536 and ratio < 1.5, "status %s, stderr %r" % (status, err))
    out_dir = tmp / "out"
    out_dir.mkdir()
    name = scene("three.gltf", ["big0.png", "big1.png", "big2.png"], 1)
    status, err, rss, seconds, _ = run_measured(frame_command(name, out_dir), tmp)
    want = ("phonglab: three.gltf: images[2]: the scene's textures would hold 201326592 texels, over phonglab's "
            "budget of 134217728 (512 MiB decoded)\n")
    check("three different ones are over the scene's budget, refused before the third is decoded (%.1f s)" % seconds,
          status == 1 and err == want and rss < MAX_RSS_MIB, "status %s, stderr %r" % (status, err))


def escapes_made_here(tmp):
    """The cases whose files depend on where the test runs: absolute paths, links, the current folder."""
    outside = tmp / "outside"
    scenes = tmp / "scenes"
    outside.mkdir()
    scenes.mkdir()
    secret = outside / "secret.bin"
    secret.write_bytes((HOSTILE / "secret.bin").read_bytes())
    template = (HOSTILE / "escape" / "absolute.gltf").read_text()
    out_dir = tmp / "out"

    def scene(name, uri):
        (scenes / name).write_text(template.replace('"/etc/hostname"', '"' + uri + '"'))
        return name

    cases = [
        (scene("abs.gltf", str(secret)), "buffers[0].uri: '%s' is an absolute path" % secret, []),
        (scene("link.gltf", "link.bin"), "buffers[0].uri: 'link.bin' is a link that leaves the scene's folder", []),
        (scene("cwd.gltf", "secret.bin"), "buffers[0].uri: 'secret.bin' does not exist in the scene's folder", []),
    ]
    (scenes / "link.bin").symlink_to(secret)
    for name, want, extra in cases:
        out_dir.mkdir(exist_ok=True)
        # run from outside/, where a secret.bin lies: tinygltf's old fallback to the current folder found it
        expect_error(name, frame_command(str(scenes / name), out_dir) + extra, outside, str(scenes / name) + ": " + want,
                     out_dir)
        shutil.rmtree(out_dir)

    # --asset-root widens the root: a scene in scenes/ may then read ../outside/secret.bin, and no further.
    scene("shared.gltf", "../outside/secret.bin")
    status, _, err, _, _ = run(["reference", str(scenes / "shared.gltf"), "--size", "16x12", "--float",
                                str(tmp / "shared.pfm"), "--asset-root", str(tmp)], tmp)
    check("--asset-root lets a scene read a shared folder beside it", status == 0, err)
    out_dir.mkdir(exist_ok=True)
    expect_error("without --asset-root it may not", frame_command(str(scenes / "shared.gltf"), out_dir), tmp,
                 str(scenes / "shared.gltf") + ": buffers[0].uri: '../outside/secret.bin' leaves the scene's folder",
                 out_dir)
    expect_error("a folder as SCENE", frame_command(str(scenes), out_dir), tmp,
                 str(scenes) + ": is a folder, not a scene file", out_dir)
    (tmp / "part.stl").write_text("solid x\nendsolid x\n")
    expect_error("another format", frame_command(str(tmp / "part.stl"), out_dir), tmp,
                 str(tmp / "part.stl") + ": '.stl' files are not read; phonglab reads .gltf, .glb and .obj scenes",
                 out_dir)
    shutil.rmtree(out_dir)


def hostile_images(tmp):
    good = tmp / "good.pfm"
    good.write_bytes(b"PF\n1 1\n-1.0\n" + b"\0" * 12)
    out_dir = tmp / "none"
    out_dir.mkdir()
    for name, data, want in [
        ("claims_16000.pfm", b"PF\n16000 16000\n-1.0\n",
         "PFM data is truncated (16000x16000 needs 3072000000 bytes, the file has 0)"),
        ("claims_20000.pfm", b"PF\n20000 20000\n-1.0\n", "PFM size 20000x20000 is over 268435456 pixels"),
        ("claims_65536.pfm", b"PF\n65536 65536\n-1.0\n", "PFM size 65536x65536 is over 268435456 pixels"),
        ("no_header.pfm", b"PF\n", "malformed PFM header"),
        ("huge.png", bytes.fromhex("89504e470d0a1a0a0000000d49484452") + (20000).to_bytes(4, "big") * 2 +
         bytes.fromhex("0802000000"), "PNG size 20000x20000 is not in 1..268435456 pixels"),
        # Found by tools/scripts/dev/fuzz.sh image: a small file whose header claims more pixels than it can hold compressed
        ("claims_16000.png", bytes.fromhex("89504e470d0a1a0a0000000d49484452") + (16000).to_bytes(4, "big") * 2 +
         bytes.fromhex("0802000000") + b"\0" * 64,
         "PNG size 16000x16000 needs 768016000 bytes of pixels, more than its 93 bytes can hold compressed"),
        ("truncated.png", bytes.fromhex("89504e470d0a1a0a0000000d49484452") + (64).to_bytes(4, "big") * 2 +
         bytes.fromhex("0802000000"), "not a readable PNG (a PNG chunk runs past the end of the file)"),
    ]:
        (tmp / name).write_bytes(data)
        expect_error("diff " + name, ["diff", str(tmp / name), str(good)], tmp, str(tmp / name) + ": " + want, out_dir)
    fifo = tmp / "fifo.pfm"
    os.mkfifo(fifo)
    expect_error("diff of a FIFO does not hang", ["diff", str(fifo), str(good)], tmp,
                 str(fifo) + ": is not a regular file", out_dir)


def concurrent_writers(tmp):
    """Eight renders into one --out and --float, with four that fail on their --float at the same time."""
    shared = tmp / "shared"
    shared.mkdir()
    lab = str(SRC / "scenes" / "lab08.gltf")
    procs = []
    for i in range(12):
        pfm = str(shared / "out.pfm") if i < 8 else str(tmp / "missing-folder" / "out.pfm")
        args = ["render", lab, "--size", "64x48", "--out", str(shared / "out.png"), "--float", pfm]
        procs.append(subprocess.Popen([EXE] + args, stdout=subprocess.PIPE, stderr=subprocess.PIPE))
    statuses = [p.wait(timeout=120) for p in procs]
    errors = b"".join(p.stderr.read() for p in procs).decode()
    check("eight concurrent writers all succeed", statuses[:8] == [0] * 8, errors)
    check("the four that cannot write fail", statuses[8:] == [1] * 4, errors)
    left = sorted(p.name for p in shared.iterdir())
    check("and the outputs are there, whole, with no temporaries", left == ["out.pfm", "out.png"], str(left))
    status, out, err, _, _ = run(["diff", str(shared / "out.pfm"), str(shared / "out.png"), "--max-diff", "0.003"], tmp)
    check("both outputs hold the same complete frame", status == 0, out + err)


def pipeline_cache(tmp):
    cache_home = tmp / "cache"
    cache = cache_home / "phonglab" / "pipelines.bin"
    env = dict(os.environ, XDG_CACHE_HOME=str(cache_home))
    lab = str(SRC / "scenes" / "lab08.gltf")
    plain = tmp / "plain.png"
    run(["render", lab, "--size", "32x24", "--out", str(plain)], tmp, dict(os.environ, XDG_CACHE_HOME=str(tmp / "none")))
    for name, make, warning in [
        ("a FIFO", lambda: os.mkfifo(cache), "is not a regular file; the pipeline cache is ignored"),
        ("/dev/zero", lambda: cache.symlink_to("/dev/zero"), "is not a regular file; the pipeline cache is ignored"),
        ("garbage", lambda: cache.write_bytes(b"not a cache" * 10),
         "not a Vulkan pipeline cache; it is ignored and will be rewritten"),
        ("a 100 MiB file", lambda: os.truncate(open(cache, "wb").name, 100 << 20),
         "is 100 MiB, over the limit of 64 MiB; the pipeline cache is ignored"),
    ]:
        shutil.rmtree(cache_home, ignore_errors=True)
        cache.parent.mkdir(parents=True)
        make()
        status, _, err, _, seconds = run(["render", lab, "--size", "32x24", "--out", str(tmp / "c.png")], tmp, env,
                                         timeout=60)
        want = "phonglab: warning: %s: %s\n" % (cache, warning)
        same = (tmp / "c.png").is_file() and (tmp / "c.png").read_bytes() == plain.read_bytes()
        check("pipeline cache that is %s: a warning, then the frame, as without a cache (%.1f s)" % (name, seconds),
              status == 0 and err == want and same, "status %s, stderr %r, want %r, same frame %s" %
              (status, err, want, same))
    # The specialized SPIR-V kept beside it (docs/specialization.md): damaged files are rebuilt, one warning each.
    spirv = cache_home / "phonglab" / "spirv"

    def forged(b):
        """A word of the module made an instruction longer than the module, the checksum recomputed (FNV-1a of
        the key and the words): it passed every check but validation, and crashed lavapipe."""
        words = bytearray(b[32:])
        words[len(words) // 8 * 4:len(words) // 8 * 4 + 4] = (0xffff0001).to_bytes(4, "little")
        h = 0xcbf29ce484222325
        for byte in b[8:16] + bytes(words):
            h = ((h ^ byte) * 0x100000001b3) & 0xffffffffffffffff
        return b[:16] + h.to_bytes(8, "little") + b[24:32] + bytes(words)
    for name, damage, warning in [
        ("truncated", lambda b: b[:-8], "its length does not match its header"),
        ("with a flipped bit", lambda b: b[:-8] + bytes([b[-8] ^ 1]) + b[-7:], "its words are damaged"),
        ("not valid SPIR-V, its checksum recomputed", forged, "is not valid SPIR-V ("),
    ]:
        shutil.rmtree(cache_home, ignore_errors=True)
        run(["render", lab, "--size", "32x24", "--out", str(tmp / "c.png")], tmp, env)
        files = sorted(spirv.glob("*.spv"))
        kept = {f: f.read_bytes() for f in files}
        for f in files:
            f.write_bytes(damage(kept[f]))
        (tmp / "c.png").unlink()
        status, _, err, _, _ = run(["render", lab, "--size", "32x24", "--out", str(tmp / "c.png")], tmp, env)
        want = sorted("phonglab: warning: %s: %s" % (f, warning) for f in files)
        got = sorted(err.splitlines())
        warned = len(got) == 2 and all(g.startswith(w) and g.endswith("; it is rebuilt") for g, w in zip(got, want))
        same = (tmp / "c.png").is_file() and (tmp / "c.png").read_bytes() == plain.read_bytes()
        repaired = all(f.read_bytes() == kept[f] for f in files)
        check("specialized SPIR-V %s: a warning per file, the frame as without a cache, the files rewritten" % name,
              status == 0 and len(files) == 2 and warned and same and repaired,
              "status %s, %d files, stderr %r, want %r, same frame %s, repaired %s" %
              (status, len(files), err, want, same, repaired))
        (tmp / "c.png").unlink(missing_ok=True)


def numbers_past_range(tmp):
    """Command-line numbers past any integer: sscanf's %u and %llu wrapped them (--pixel ' -18446744073709551615,0'
    read as 1,0, --size 4294967297x48 as 1x48). Each is bad usage: exit 2, one line, nothing written."""
    lab = str(SRC / "scenes" / "lab08.gltf")
    out = tmp / "o.pfm"
    for args in [["explain", lab, "--pixel", " -18446744073709551615,0"],
                 ["explain", lab, "--pixel", "18446744073709551617,0"],
                 ["explain", lab, "--pixel", "4294967296,0"],
                 ["explain", lab, "--pixel", "+1,0"],
                 ["reference", lab, "--size", "4294967297x48", "--float", str(out)],
                 ["reference", lab, "--size", "-4294967295x48", "--float", str(out)],
                 ["reference", lab, "--size", "64x 48", "--float", str(out)],
                 ["reference", lab, "--size", "64x48", "--threads", "99999999999999999999", "--float", str(out)],
                 ["reference", lab, "--threads", "4294967297", "--size", "64x48", "--float", str(out)],
                 ["reference", lab, "--camera", "4294967296", "--size", "64x48", "--float", str(out)]]:
        status, stdout, err, _, _ = run(args, tmp)
        check("%s %s %r is bad usage, exit 2 in one line" % (args[0], args[2], args[3]),
              status == 2 and err.startswith("phonglab: ") and err.count("\n") == 1 and not out.exists(),
              "status %s, stderr %r" % (status, err))


def raw_controls(text):
    """The control characters of `text` a terminal acts on: C0 but newline, DEL, C1, bidirectional and invisible."""
    return [c for c in text if (ord(c) < 0x20 and c != "\n") or 0x7f <= ord(c) <= 0x9f or c == "\ufffd" or
            0x200b <= ord(c) <= 0x200f or 0x202a <= ord(c) <= 0x202e or 0x2060 <= ord(c) <= 0x2069]


def names_on_stdout(tmp):
    """Names and paths from the scene reach stdout escaped as stderr's are (explain's text and JSON, info's
    lights, render --out-dir's paths); a NUL never cuts a report short; invalid UTF-8 never ends explain --json."""
    import base64
    import json
    import struct
    evil = "m\x1b]0;owned\x07\x1b[2J\r\x7f\x9b31m\u202eabc\u200b\x00tail"
    triangle = struct.pack("<9f", -1, -1, 0, 1, -1, 0, 0, 1, 0)

    def scene(material, light):
        return {"asset": {"version": "2.0"}, "extensionsUsed": ["KHR_lights_punctual"], "scene": 0,
                "scenes": [{"nodes": [0, 1]}], "nodes": [{"mesh": 0}, {"extensions": {"KHR_lights_punctual":
                                                                                   {"light": 0}},
                                                                    "translation": [0, 0, 3]}],
                "extensions": {"KHR_lights_punctual": {"lights": [{"type": "point", "name": light,
                                                                   "intensity": 10}]}},
                "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "material": 0}]}],
                "materials": [{"name": material}],
                "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                               "min": [-1, -1, 0], "max": [1, 1, 0]}],
                "bufferViews": [{"buffer": 0, "byteLength": 36}],
                "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64," +
                             base64.b64encode(triangle).decode()}]}
    (tmp / "plain.gltf").write_text(json.dumps(scene("plain", "lamp")))
    (tmp / "evil.gltf").write_text(json.dumps(scene(evil, evil)))
    pixel = ["--size", "64x48", "--pixel", "32,30"]
    status, plain, err, _, _ = run(["explain", "plain.gltf"] + pixel, tmp)
    status, out, err, _, _ = run(["explain", "evil.gltf"] + pixel, tmp)
    check("explain's text escapes a material's controls, and a NUL cuts nothing (%d lines of %d)" %
          (out.count("\n"), plain.count("\n")),
          status == 0 and not raw_controls(out) and out.count("\n") == plain.count("\n") and "tail" in out,
          "status %s, stdout %r, stderr %r" % (status, out, err))
    status, out, err, _, _ = run(["explain", "evil.gltf", "--json"] + pixel, tmp)

    def strings(v):
        if isinstance(v, dict):
            return [x for value in v.values() for x in strings(value)]
        if isinstance(v, list):
            return [x for value in v for x in strings(value)]
        return [v] if isinstance(v, str) else []
    ascii_only = all(ord(c) < 0x7f and (c >= " " or c == "\n") for c in out)
    check("explain --json is ASCII with the name's controls escaped, and the name whole",
          status == 0 and ascii_only and evil in strings(json.loads(out)),
          "status %s, stdout %r, stderr %r" % (status, out, err))
    # Latin-1 names (an OBJ's material and file name), not UTF-8: replaced in JSON, escaped in text.
    latin = tmp / "caf\xe9.obj".encode("latin-1").decode("utf-8", "surrogateescape")
    (tmp / "l.mtl").write_bytes(b"newmtl caf\xe9\nKd 0.8 0.8 0.8\n")
    with open(os.fsencode(latin), "wb") as f:
        f.write(b"mtllib l.mtl\nusemtl caf\xe9\nv -1 -1 0\nv 1 -1 0\nv 0 1 0\nf 1 2 3\n")
    for mode in [[], ["--json"]]:
        proc = subprocess.run([EXE, "explain", os.fsencode(latin)] + pixel + mode, cwd=tmp, capture_output=True,
                              timeout=60)
        text = proc.stdout.decode("utf-8", "replace")
        valid = True
        if mode:
            try:
                json.loads(proc.stdout)
            except ValueError:
                valid = False
        check("explain %s on a Latin-1 material and file name: exit 0, %s" %
              (" ".join(mode) or "(text)", "valid JSON" if mode else "the bytes escaped"),
              proc.returncode == 0 and valid and not raw_controls(text), "status %s, stdout %r, stderr %r" %
              (proc.returncode, proc.stdout, proc.stderr))
    status, out, err, _, _ = run(["info", "evil.gltf"], tmp)
    check("info escapes a light's name", status == 0 and not raw_controls(out) and "\\x1b" in out,
          "status %s, stdout %r, stderr %r" % (status, out, err))
    named = tmp / "named"
    named.mkdir()
    odd = named / "a\x1b[2Jb\u202e.gltf"
    odd.write_text((tmp / "plain.gltf").read_text())
    outdir = tmp / "outdir"
    outdir.mkdir()
    status, out, err, _, _ = run(["render", str(odd), "--size", "32x24", "--out-dir", str(outdir)], tmp)
    check("render --out-dir prints the PNG's path escaped", status == 0 and out and not raw_controls(out),
          "status %s, stdout %r, stderr %r" % (status, out, err))


def out_dir_inputs(tmp):
    """render --out-dir into the scenes' own folder: no output replaces a file a scene of the run reads (the
    first scene's PNG overwrote the second's texture before it loaded), and no scene reads an output of the run."""
    import json
    sys.path.insert(0, str(HOSTILE))
    import make_hostile
    scenes = tmp / "scenes"
    scenes.mkdir()
    texture = make_hostile.png(2, 2)
    (scenes / "wood.png").write_bytes(texture)
    (scenes / "wood.gltf").write_text(json.dumps(make_hostile.triangle()))
    (scenes / "crate.gltf").write_text(json.dumps(make_hostile.textured("wood.png")))
    alone = tmp / "alone"
    run(["render", str(scenes / "crate.gltf"), "--size", "32x24", "--out-dir", str(alone), "--no-default-lights"], tmp)
    status, out, err, _, _ = run(["render", str(scenes / "wood.gltf"), str(scenes / "crate.gltf"), "--size", "32x24",
                                  "--out-dir", str(scenes), "--no-default-lights"], tmp)
    want = ("phonglab: %s: is a file a scene of this run reads; --out-dir would overwrite it, choose another "
            "folder\n" % (scenes / "wood.png"))
    same = (scenes / "crate.png").is_file() and (scenes / "crate.png").read_bytes() == (alone / "crate.png").read_bytes()
    check("--out-dir into the scenes' folder: the output that is a later scene's texture is refused, the texture "
          "kept, the later scene drawn with it", status == 1 and err == want and
          (scenes / "wood.png").read_bytes() == texture and same,
          "status %s, stderr %r, want %r, crate as alone %s" % (status, err, want, same))
    # A texture that is missing until the run writes it: the scene that then reads it fails, by name.
    (scenes / "wood.png").unlink()
    (scenes / "crate.png").unlink()
    status, out, err, _, _ = run(["render", str(scenes / "wood.gltf"), str(scenes / "crate.gltf"), "--size", "32x24",
                                  "--out-dir", str(scenes), "--no-default-lights"], tmp)
    want = ("phonglab: %s: reads %s, which this run wrote for an earlier scene; render it in another run or choose "
            "another --out-dir\n" % (scenes / "crate.gltf", scenes / "wood.png"))
    check("a scene that would read an output of the same run fails by name", status == 1 and err == want and
          not (scenes / "crate.png").exists(), "status %s, stderr %r, want %r" % (status, err, want))


def bench_reports(tmp):
    """bench --replot reads report.json as untrusted input (no FIFO, bounded, its members checked), and bench's
    report.md shows scene names as text, never as HTML, links or table cells."""
    import json
    report = tmp / "report"
    report.mkdir()
    fifo = report / "report.json"
    os.mkfifo(fifo)
    status, err, rss, seconds, _ = run_measured(["bench", "--replot", str(report)], tmp, timeout=30)
    check("bench --replot of a FIFO: one line, no hang", status == 1 and
          err == "phonglab: %s: is not a regular file\n" % fifo, "status %s, stderr %r" % (status, err))
    fifo.unlink()
    with open(fifo, "wb") as f:
        f.truncate(100 << 20)
    status, err, rss, seconds, _ = run_measured(["bench", "--replot", str(report)], tmp, timeout=30)
    check("bench --replot of 100 MiB: refused by its size in %.0f MiB" % rss, status == 1 and
          err == "phonglab: %s: is 100 MiB, over the limit of 16 MiB\n" % fifo and rss < MAX_RSS_MIB,
          "status %s, stderr %r" % (status, err))
    for doc, element, problem in [([], "the top level", "is not an object"),
                                  ({"cases": {}}, "cases", "is not an array"),
                                  ({"cases": [], "device": {"name": 3}}, "device.name", "is not a string"),
                                  ({"cases": [{"scene": 1}], "device": {"name": "x"}}, "cases[0].scene",
                                   "is not a string"),
                                  ({"cases": [{"scene": "s", "axis": "a", "variant": "v", "gpu_ms": {"median": "1"}}],
                                    "device": {"name": "x"}}, "cases[0].gpu_ms.median", "is not a number")]:
        fifo.write_text(json.dumps(doc))
        status, _, err, _, _ = run(["bench", "--replot", str(report)], tmp)
        want = "phonglab: %s: %s: %s; not a bench report\n" % (fifo, element, problem)
        check("bench --replot of a report whose %s %s: one line naming it" % (element, problem),
              status == 1 and err == want and not (report / "pareto.svg").exists(),
              "status %s, stderr %r, want %r" % (status, err, want))
    scenes = tmp / "scenes"
    scenes.mkdir()
    odd = scenes / "<img src=x onerror=alert(1)>|[a](b)`x`.gltf"
    shutil.copy(SRC / "scenes" / "interpolation.gltf", odd)
    out = tmp / "bench"
    status, stdout, err, _, _ = run(["bench", str(odd), "--quick", "--out", str(out)], tmp, timeout=300)
    md = (out / "report.md").read_text() if (out / "report.md").is_file() else ""
    rows = [line for line in md.splitlines() if line.startswith("| ") and "onerror" in line]
    cells = {line.count("|") - line.count("\\|") for line in rows}
    check("bench's report.md shows a scene named as HTML, a link and a cell as text",
          status == 0 and rows and "<img" not in md and "](b)" not in md and cells == {13} and
          sorted(p.name for p in out.iterdir()) == ["pareto.svg", "report.json", "report.md"],
          "status %s, stderr %r, rows %r" % (status, err[-500:], rows))


def device_limits(tmp):
    out_dir = tmp / "big"
    out_dir.mkdir()
    lab = str(SRC / "scenes" / "lab08.gltf")
    status, err, _, _, _ = run_measured(["render", lab, "--size", "16384x16384", "--out", str(out_dir / "x.png"),
                                      "--validation"], tmp)
    lines = err.splitlines()
    check("--size 16384x16384: one line naming the size, nothing leaked, nothing written",
          status == 1 and len(lines) == 1 and lines[0].startswith("phonglab: --size 16384x16384: ") and
          not list(out_dir.iterdir()), "status %s, stderr %r" % (status, err))


def main():
    with tempfile.TemporaryDirectory(prefix="phonglab-hostile-") as t:
        tmp = Path(t)
        for part in [hostile_files, deep_hierarchy, legal_obj, legal_textures, obj_made_here, escapes_made_here,
                     hostile_images, numbers_past_range, shared_obj_textures, texture_budget] + ([concurrent_writers, pipeline_cache, device_limits, texture_bombs, names_on_stdout,
                                                            out_dir_inputs, bench_reports] if GPU else []):
            sub = tmp / part.__name__
            sub.mkdir()
            part(sub)
    print("%d passed, %d failed" % (results["passed"], results["failed"]))
    return 1 if results["failed"] else 0


if __name__ == "__main__":
    sys.exit(main())
