#!/usr/bin/env python3
"""Textured OBJ/MTL as users write them (docs/scenes.md, "OBJ and MTL"), made here: map_Kd (with -o, -s and
-clamp), map_Ka, map_Ke, map_Ks, map_d, norm, bump (heights, -bm, and a normal map written as bump), d, a path
written with a backslash and one in another letter case. Each frame must match
`phonglab reference` (the double-precision oracle, which shares the loader: the texels are checked against
values computed here), show the texture where it should be, and warn only for what is not drawn.

    tests/test_obj_textures.py PHONGLAB_EXE
"""
import json
import subprocess
import sys
import tempfile
import zlib
import struct
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from checks import FAILURES, check  # noqa: E402

EXE = str(Path(sys.argv[1]).resolve())


def png(width, height, pixel):
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xffffffff)
    rows = b"".join(b"\x00" + b"".join(bytes(pixel(x, y)) for x in range(width)) for y in range(height))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 6, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b""))


def run(args, cwd):
    proc = subprocess.run([EXE] + [str(a) for a in args], cwd=cwd, capture_output=True, text=True, timeout=300)
    return proc.returncode, proc.stdout, proc.stderr


def read_pfm(path):
    data = Path(path).read_bytes()
    header = data.split(b"\n", 3)
    w, h = map(int, header[1].split())
    floats = struct.unpack("<%df" % (w * h * 3), header[3][: w * h * 12])
    return w, h, lambda x, y: floats[((h - 1 - y) * w + x) * 3:((h - 1 - y) * w + x) * 3 + 3]


# A unit quad facing the camera, v up as OBJ writes it; the camera framing it from +Z.
QUAD = "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\n"


def main():
    with tempfile.TemporaryDirectory(prefix="phonglab-obj-textures-") as t:
        work = Path(t)
        # Left half red, right half blue; the top row (v = 1 in OBJ, row 0 of the image) green.
        (work / "halves.png").write_bytes(png(8, 8, lambda x, y: (0, 255, 0, 255) if y == 0 else
                                              (255, 0, 0, 255) if x < 4 else (0, 0, 255, 255)))
        (work / "Glow.PNG").write_bytes(png(4, 4, lambda x, y: (255, 255, 255, 255)))
        (work / "flat_normal.png").write_bytes(png(4, 4, lambda x, y: (128, 128, 255, 255)))
        (work / "green.png").write_bytes(png(4, 4, lambda x, y: (0, 255, 0, 255)))
        # An opaque greyscale cut-out (map_d's value is its grey): the left half gone, the right half kept. Half
        # the size of halves.png, so that it is resampled onto it.
        (work / "holes.png").write_bytes(png(4, 4, lambda x, y: (0, 0, 0, 255) if x < 2 else (255, 255, 255, 255)))
        # Heights rising to the right, and rising up the image; a normal map tilted right, written as bump.
        (work / "ramp_right.png").write_bytes(png(8, 8, lambda x, y: (x * 36,) * 3 + (255,)))
        (work / "ramp_up.png").write_bytes(png(8, 8, lambda x, y: ((7 - y) * 36,) * 3 + (255,)))
        (work / "tilted_normal.png").write_bytes(png(4, 4, lambda x, y: (200, 128, 240, 255)))
        # Degenerate tangent frames, where float and double once fell on different sides (docs/scenes.md,
        # "Textures"): texels pointing out of and into the surface, filtered into each other through zero, and
        # texels below the surface.
        (work / "opposite_normal.png").write_bytes(png(4, 4, lambda x, y: (128, 128, 255, 255) if (x + y) % 2 else
                                                       (128, 128, 0, 255)))
        (work / "below_normal.png").write_bytes(png(4, 4, lambda x, y: (128, 128, 0, 255) if (x + y) % 2 else
                                                    (140, 120, 10, 255)))
        lit = "newmtl m\nKa 0.1 0.1 0.1\nKd 0.8 0.8 0.8\nKs 0.5 0.5 0.5\nNs 20\n"
        floor = "newmtl floor\nKa 0 0 0\nKd 0 1 0\nKs 0 0 0\n"
        cases = [
            ("map_Kd", "newmtl m\nKa 0 0 0\nKd 1 1 1\nKs 0 0 0\nmap_Kd halves.png\n", []),
            ("map_Kd with a backslash", "newmtl m\nKa 0 0 0\nKd 1 1 1\nKs 0 0 0\nmap_Kd .\\halves.png\n", []),
            ("map_Kd -s 2 2 -clamp on", "newmtl m\nKa 0 0 0\nKd 1 1 1\nKs 0 0 0\nmap_Kd -s 2 2 1 -clamp on halves.png\n", []),
            ("map_Kd -o 0.5 0", "newmtl m\nKa 0 0 0\nKd 1 1 1\nKs 0 0 0\nmap_Kd -o 0.5 0 0 halves.png\n", []),
            ("map_Ke in another letter case", "newmtl m\nKa 0 0 0\nKd 0 0 0\nKs 0 0 0\nKe 0.5 0.25 0\nmap_Ke glow.png\n",
             ["is found as 'Glow.PNG'"]),
            ("norm", "newmtl m\nKa 0.1 0.1 0.1\nKd 0.8 0.8 0.8\nKs 0.5 0.5 0.5\nNs 20\nmap_Kd halves.png\nnorm flat_normal.png\n", []),
            ("d 0.5 over a floor", "newmtl m\nKa 0 0 0\nKd 1 1 1\nKs 0 0 0\nd 0.5\nmap_Kd halves.png\n", []),
            # A broad highlight (Ns 1) everywhere on the quad, colored by the map: red on the left, blue on the right.
            ("map_Ks", "newmtl m\nKa 0 0 0\nKd 0.2 0.2 0.2\nKs 1 1 1\nNs 1\nmap_Ks halves.png\n", []),
            ("Ks without a map", "newmtl m\nKa 0 0 0\nKd 0.2 0.2 0.2\nKs 1 1 1\nNs 1\n", []),
            # The ambient term alone (Kd and Ks 0): map_Kd multiplies Ka, and a map_Ka of another image replaces it.
            ("map_Kd in the ambient", "newmtl m\nKa 1 1 1\nKd 0 0 0\nKs 0 0 0\nmap_Kd halves.png\n", []),
            ("map_Ka the same as map_Kd", "newmtl m\nKa 1 1 1\nKd 0 0 0\nKs 0 0 0\nmap_Kd halves.png\n"
             "map_Ka halves.png\n", []),
            # map_Kd found once whatever else reads it (map_Ka is compared with it): its warning said once.
            ("map_Ka beside a map_Kd in another letter case", "newmtl m\nKa 1 1 1\nKd 0.5 0.5 0.5\nKs 0 0 0\n"
             "map_Kd Halves.png\nmap_Ka green.png\n", ["is found as 'halves.png'"]),
            ("map_Ka of its own", "newmtl m\nKa 1 1 1\nKd 0.5 0.5 0.5\nKs 0 0 0\nmap_Kd halves.png\nmap_Ka green.png\n", []),
            ("map_d over a floor", "newmtl m\nKa 0 0 0\nKd 1 1 1\nKs 0 0 0\nmap_Kd halves.png\nmap_d holes.png\n" + floor, []),
            ("map_d alone over a floor", "newmtl m\nKa 0 0 0\nKd 1 0 0\nKs 0 0 0\nmap_d holes.png\n" + floor, []),
            ("bump rising right", lit + "bump ramp_right.png\n", []),
            ("bump -bm 4 rising right", lit + "bump -bm 4 ramp_right.png\n", []),
            ("map_Bump rising up", lit + "map_Bump ramp_up.png\n", []),
            ("bump that is a normal map", lit + "map_Bump tilted_normal.png\n", ["drawn as a normal map"]),
            ("bump -bm 0 rising right", lit + "bump -bm 0 ramp_right.png\n", []),
            ("norm on coordinates along one line", lit + "norm tilted_normal.png\n", []),
            ("norm of opposite texels", lit + "norm opposite_normal.png\n", []),
            ("norm of texels below the surface", lit + "norm below_normal.png\n", []),
        ]
        frames, normals = {}, {}
        for name, mtl, warnings in cases:
            folder = work / name.replace(" ", "_").replace("\\", "")
            folder.mkdir()
            for f in [p for p in work.iterdir() if p.is_file()]:
                (folder / f.name).write_bytes(f.read_bytes())
            extra, faces = "", "usemtl m\nf 1/1/1 2/2/1 3/3/1 4/4/1\n"
            if name.startswith("d 0.5"):  # a green floor behind the blended quad
                mtl += floor
            if "over a floor" in name:
                extra = "v -3 -3 -1\nv 3 -3 -1\nv 3 3 -1\nv -3 3 -1\n"
                faces = "usemtl floor\nf 5//1 6//1 7//1 8//1\n" + faces
            (folder / "quad.mtl").write_text(mtl)
            obj = folder / "quad.obj"
            # A singular layout: every corner's coordinates on one slanted line, so that dP/du has no direction.
            quad = QUAD.replace("vt 1 0\nvt 1 1\nvt 0 1", "vt 0.7 0.3\nvt 1.4 0.6\nvt 0.7 0.3") if "one line" in name else QUAD
            obj.write_text("mtllib quad.mtl\n" + quad + extra + faces)
            gpu, ref = folder / "gpu.pfm", folder / "ref.pfm"
            common = ["--size", "96x96", "--no-default-lights"] if "Ke" in name else ["--size", "96x96"]
            status, _, err = run(["render", obj, "--float", gpu, "--validation"] + common, folder)
            unexpected = [l for l in err.splitlines() if "warning" in l and "default key and fill" not in l
                          and not any(w in l for w in warnings)]
            check(status == 0 and not unexpected and all(err.count(w) == 1 for w in warnings),
                  f"{name}: renders, warning only for what it must, once: {err.strip()}")
            status2, _, err2 = run(["reference", obj, "--float", ref] + common, folder)
            status3, out3, err3 = run(["diff", gpu, ref, "--max-diff", "0.01", "--max-pixels", "40"], folder)
            check(status == 0 and status2 == 0 and status3 == 0, f"{name}: matches the reference: {out3.strip()} {err3.strip()}")
            if status == 0:
                frames[name] = read_pfm(gpu)
            if "bump" in name.lower() or name.startswith("norm "):  # the mapped normal at the quad's center, as explain reports it
                status4, out4, _ = run(["explain", obj, "--pixel", "48,55", "--json"] + common, folder)
                normals[name] = json.loads(out4)["normal"] if status4 == 0 else [0, 0, 0]

        def at(name, x, y):
            return frames[name][2](x, y) if name in frames else (0, 0, 0)

        # The quad fills the frame's middle; the framing camera looks down -Z with +Y up.
        red, blue = at("map_Kd", 35, 55), at("map_Kd", 60, 55)
        check(red[0] > 3 * red[2] and blue[2] > 3 * blue[0], f"map_Kd: red on the left, blue on the right: {red} {blue}")
        # The framing camera looks at the quad from above its front: its top edge is near row 12.
        top = at("map_Kd", 48, 13)
        check(top[1] > 3 * max(top[0], top[2]), f"map_Kd: OBJ's v runs up: the image's top row is at the quad's top: {top}")
        check(at("map_Kd with a backslash", 35, 55) == red, "a path written .\\name.png reads the same file")
        scaled = at("map_Kd -s 2 2 -clamp on", 60, 55)
        check(scaled[2] > 3 * scaled[0], f"-s 2 2 -clamp on: the right side clamps to the image's right edge: {scaled}")
        offset = at("map_Kd -o 0.5 0", 35, 55)
        check(offset[2] > 3 * offset[0], f"-o 0.5 0: the left side shows the image's right half: {offset}")
        glow = at("map_Ke in another letter case", 48, 55)
        check(abs(glow[0] - 0.5) < 0.02 and abs(glow[1] - 0.25) < 0.02 and glow[2] < 0.02,
              f"map_Ke times Ke is the emission, unlit: {glow}")
        for x, kept, taken in ((35, 0, 2), (60, 2, 0)):
            mapped, plain = at("map_Ks", x, 55), at("Ks without a map", x, 55)
            check(abs(mapped[kept] - plain[kept]) < 2e-3 and plain[taken] - mapped[taken] > 0.02,
                  f"map_Ks multiplies Ks: at x {x} the specular keeps channel {kept} and loses {taken}: "
                  f"{mapped} against {plain} without the map")
        blended = at("d 0.5 over a floor", 35, 55)
        check(blended[0] > 0.05 and blended[1] > 0.05, f"d 0.5: the red quad is blended over the green floor: {blended}")
        check(at("map_Ka the same as map_Kd", 35, 55) == at("map_Kd in the ambient", 35, 55),
              "map_Ka naming map_Kd's image draws as map_Kd alone")
        for x in (35, 60):
            own = at("map_Ka of its own", x, 55)
            check(own[1] > 0.02 and own[1] > own[2] and own[1] > own[0] - 0.3,
                  f"map_Ka of its own: its green is the ambient term's at x {x}: {own}")
        # Framed with the floor, the quad spans columns 36 to 55 of row 52.
        cut, kept = at("map_d over a floor", 40, 52), at("map_d over a floor", 50, 52)
        check(cut[1] > 3 * max(cut[0], cut[2]) and kept[2] > 3 * max(kept[0], kept[1]),
              f"map_d: the floor shows where its alpha is 0, map_Kd's blue where it is 1: {cut} {kept}")
        cut, kept = at("map_d alone over a floor", 40, 52), at("map_d alone over a floor", 50, 52)
        check(cut[1] > 3 * cut[0] and kept[0] > 3 * kept[1],
              f"map_d without map_Kd: the floor, then Kd's red: {cut} {kept}")
        right, steep, up = (normals.get(n, [0, 0, 0]) for n in
                            ("bump rising right", "bump -bm 4 rising right", "map_Bump rising up"))
        # 8 texels rising 36/255 each over one unit: dH/du = 36/255 * 8, the relief 1/64 of a unit at -bm 1.
        # A normal map's bytes step by 2/255 (and 0 is stored as 128, 1/255 off): that much either way.
        slope, step = 36 / 255 * 8 / 64, 1.5 / 255
        check(abs(right[0] + slope) < step and abs(right[1]) < step,
              f"bump: heights rising right tilt the normal left by their slope {slope:.4f}: {right}")
        check(abs(steep[0] / max(steep[2], 1e-9) + 4 * slope) < step, f"bump -bm 4: four times the slope: {steep}")
        check(abs(up[1] + slope) < step and abs(up[0]) < step,
              f"map_Bump: heights rising up the image tilt the normal down: {up}")
        tilted = normals.get("bump that is a normal map", [0, 0, 0])
        check(tilted[0] > 0.3, f"a normal map written as map_Bump is read as one (tilted right): {tilted}")
        # Degenerate frames keep the surface's normal; texels into the surface are mirrored out of it.
        for name in ("bump -bm 0 rising right", "norm on coordinates along one line", "norm of opposite texels",
                     "norm of texels below the surface"):
            n = normals.get(name, [0, 0, 0])
            check(n[2] > 0.95, f"{name}: the normal stays out of the surface, near (0, 0, 1): {n}")
        flat = normals.get("bump -bm 0 rising right", [0, 0, 0])
        check(abs(flat[0]) < step and abs(flat[1]) < step, f"bump -bm 0: no relief, but for the byte's 1/255: {flat}")
    print(f"{len(FAILURES)} failures")
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
