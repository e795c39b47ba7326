#!/usr/bin/env python3
"""A scene shaped like the architectural OBJ files users bring (docs/bench.md, "Material switches"): a hall of
columns, about 75,000 triangles in about 1,000 runs of `usemtl` over 15 materials, and the same triangles under
one material. With --panes, the hall is glazed as a cathedral is: translucent windows in its walls and lamps
over its columns, in three blended glass materials whose runs alternate with the columns' in the file.
Deterministic; the benchmark and the viewer's test write it where they need it.

    tools/scripts/bench/many_materials.py DIR [--columns 1044] [--segments 18] [--panes]   # writes DIR/hall.obj, hall.mtl, hall_one.obj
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
    for g, kd in enumerate(GLASS):
        lines += [f"newmtl glass{g}", "Kd %.2f %.2f %.2f" % kd, "Ks 0.5 0.5 0.5", "Ns 60", f"d {0.3 + 0.15 * g:.2f}", ""]
    return "\n".join(lines)


GLASS = [(0.2, 0.4, 0.9), (0.9, 0.3, 0.2), (0.9, 0.8, 0.3)]


def pane(corner, u, w):
    """A translucent quad at corner spanning the vectors u and w, both faces (its two windings), as OBJ lines
    whose indices are relative (negative), so that it can be written anywhere in the file."""
    p = [corner, [corner[k] + u[k] for k in range(3)], [corner[k] + u[k] + w[k] for k in range(3)],
         [corner[k] + w[k] for k in range(3)]]
    n = [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]]
    length = math.sqrt(sum(c * c for c in n))
    n = [c / length for c in n]
    out = ["v %.5f %.5f %.5f" % tuple(q) for q in p]
    out += ["vn %.5f %.5f %.5f" % tuple(n), "vn %.5f %.5f %.5f" % tuple(-c for c in n)]
    out += ["f -4//-2 -3//-2 -2//-2", "f -4//-2 -2//-2 -1//-2", "f -4//-1 -2//-1 -3//-1", "f -4//-1 -1//-1 -2//-1"]
    return out


def panes(across, rows):
    """The glazing: a window every unit along the four walls, and a lamp over every sixth column, each in the
    next of the three glass materials; returned as (column after which it is written, lines)."""
    out = []
    for i in range(across):  # the front and back walls
        for z in (-0.8, rows - 0.2):
            out.append([(i, 1.6, z), (0.7, 0, 0), (0, 1.4, 0)])
    for i in range(rows):  # the side walls
        for x in (-0.8, across - 0.2):
            out.append([(x, 1.6, i), (0, 0, 0.7), (0, 1.4, 0)])
    for c in range(0, across * rows, 6):  # lamps, hanging over the columns
        out.append([((c % across) - 0.25, 4.3, (c // across) - 0.25), (0.5, 0, 0), (0, 0, 0.5)])
    return out


def hall(columns, segments, one_material, glazed=False):
    """Columns on a grid, each a capped cylinder of 4 * segments triangles, the material changing at each;
    glazed, a pane after every few columns in the file (panes())."""
    out = [] if one_material else ["mtllib hall.mtl"]
    across = max(1, int(math.sqrt(columns * 1.25)))
    glazing = panes(across, (columns + across - 1) // across) if glazed else []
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
        for g in range(c * len(glazing) // columns, (c + 1) * len(glazing) // columns):
            if not one_material:
                out.append(f"usemtl glass{g % len(GLASS)}")
            out += pane(*glazing[g])
            v += 4
            vn += 2
    return "\n".join(out) + "\n"


def write(directory, columns=1044, segments=18, glazed=False):
    """Writes hall.obj (with its materials), hall.mtl and hall_one.obj (one material); returns the two paths."""
    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    (d / "hall.mtl").write_text(mtl())
    (d / "hall.obj").write_text(hall(columns, segments, False, glazed))
    (d / "hall_one.obj").write_text(hall(columns, segments, True, glazed))
    return d / "hall.obj", d / "hall_one.obj"


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--columns", type=int, default=1044)
    ap.add_argument("--segments", type=int, default=18)
    ap.add_argument("--panes", action="store_true", help="glaze the hall with blended windows and lamps")
    a = ap.parse_args()
    for p in write(a.dir, a.columns, a.segments, a.panes):
        print(p)
