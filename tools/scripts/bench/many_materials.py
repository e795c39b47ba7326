#!/usr/bin/env python3
"""A scene shaped like the architectural OBJ files users bring (docs/bench.md, "Material switches"): a hall of
columns, about 75,000 triangles in about 1,000 runs of `usemtl` over 15 materials, and the same triangles under
one material. Deterministic; the benchmark and the merged-draw test write it where they need it.

    tools/scripts/bench/many_materials.py DIR [--columns 1044] [--segments 18]   # writes DIR/hall.obj, hall.mtl, hall_one.obj
"""
import argparse
import math
from pathlib import Path

MATERIALS = 15


def mtl():
    """15 materials, each its own Kd, Ks and Ns, so that a draw shaded with a neighbour's material shows."""
    lines = []
    for m in range(MATERIALS):
        hue = 2 * math.pi * m / MATERIALS
        kd = [0.45 + 0.4 * math.cos(hue + k * 2 * math.pi / 3) for k in range(3)]
        lines += [f"newmtl m{m}", "Ka 0.1 0.1 0.1", "Kd %.4f %.4f %.4f" % tuple(kd),
                  "Ks %.3f %.3f %.3f" % ((0.1 + 0.05 * (m % 5),) * 3), f"Ns {8 + 12 * (m % 7)}", ""]
    return "\n".join(lines)


def hall(columns, segments, one_material):
    """Columns on a grid, each a capped cylinder of 4 * segments triangles, the material changing at each."""
    out = [] if one_material else ["mtllib hall.mtl"]
    across = max(1, int(math.sqrt(columns * 1.25)))
    v = vn = 0
    previous = -1
    for c in range(columns):
        x, z = (c % across) * 1.0, (c // across) * 1.0
        height = 1.0 + 3.0 * ((c * 7919) % 101) / 100
        material = (c * 11 + c // 3) % MATERIALS
        if material == previous:
            material = (material + 1) % MATERIALS
        previous = material
        if not one_material:
            out.append(f"usemtl m{material}")
        ring = [(math.cos(2 * math.pi * s / segments), math.sin(2 * math.pi * s / segments)) for s in range(segments)]
        for cx, cz in ring:  # side vertices: bottom then top, each with its outward normal
            out += [f"v {x + 0.3 * cx:.5f} 0 {z + 0.3 * cz:.5f}", f"v {x + 0.3 * cx:.5f} {height:.5f} {z + 0.3 * cz:.5f}",
                    f"vn {cx:.5f} 0 {cz:.5f}"]
        out += [f"v {x:.5f} 0 {z:.5f}", f"v {x:.5f} {height:.5f} {z:.5f}", "vn 0 -1 0", "vn 0 1 0"]
        for s in range(segments):
            t = (s + 1) % segments
            b0, t0, b1, t1 = v + 2 * s + 1, v + 2 * s + 2, v + 2 * t + 1, v + 2 * t + 2
            n0, n1 = vn + s + 1, vn + t + 1
            out += [f"f {b0}//{n0} {t0}//{n0} {b1}//{n1}", f"f {b1}//{n1} {t0}//{n0} {t1}//{n1}"]
            bottom, top = v + 2 * segments + 1, v + 2 * segments + 2
            down, up = vn + segments + 1, vn + segments + 2
            out += [f"f {bottom}//{down} {b0}//{down} {b1}//{down}", f"f {top}//{up} {t1}//{up} {t0}//{up}"]
        v += 2 * segments + 2
        vn += segments + 2
    return "\n".join(out) + "\n"


def write(directory, columns=1044, segments=18):
    """Writes hall.obj (with its materials), hall.mtl and hall_one.obj (one material); returns the two paths."""
    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    (d / "hall.mtl").write_text(mtl())
    (d / "hall.obj").write_text(hall(columns, segments, False))
    (d / "hall_one.obj").write_text(hall(columns, segments, True))
    return d / "hall.obj", d / "hall_one.obj"


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--columns", type=int, default=1044)
    ap.add_argument("--segments", type=int, default=18)
    a = ap.parse_args()
    for p in write(a.dir, a.columns, a.segments):
        print(p)
