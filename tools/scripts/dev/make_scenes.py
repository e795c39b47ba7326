#!/usr/bin/env python3
"""Generates phonglab's glTF scenes into scenes/. Deterministic: running it again reproduces the committed files.

    python3 tools/scripts/dev/make_scenes.py            # writes scenes/*.gltf
    python3 tools/scripts/dev/make_scenes.py --check    # exits 1 if a committed scene differs from what it would write
"""
import base64
import json
import math
import struct
import sys
import zlib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]


def png(width, height, rgba):
    """A PNG file's bytes, written here so that scenes stay reproducible byte for byte without a library."""
    raw = b"".join(b"\x00" + bytes(rgba[y * width * 4:(y + 1) * width * 4]) for y in range(height))
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xffffffff)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 6, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


class Gltf:
    """A tiny glTF writer: one embedded buffer, float32 attributes, uint32 indices."""

    def __init__(self):
        self.doc = {"asset": {"version": "2.0", "generator": "phonglab tools/scripts/dev/make_scenes.py"},
                    "scene": 0, "scenes": [{"nodes": []}], "nodes": [], "meshes": [], "materials": [],
                    "accessors": [], "bufferViews": [], "buffers": []}
        self.data = bytearray()
        self.lights = []
        self.used = set()

    def _view(self, payload, target):
        while len(self.data) % 4:
            self.data.append(0)
        self.doc["bufferViews"].append({"buffer": 0, "byteOffset": len(self.data), "byteLength": len(payload),
                                        "target": target})
        self.data += payload
        return len(self.doc["bufferViews"]) - 1

    def _accessor(self, values, kind):
        if kind == "SCALAR":
            payload = struct.pack("<%dI" % len(values), *values)
            view = self._view(payload, 34963)
            acc = {"bufferView": view, "componentType": 5125, "count": len(values), "type": "SCALAR"}
        else:
            flat = [c for v in values for c in v]
            payload = struct.pack("<%df" % len(flat), *flat)
            view = self._view(payload, 34962)
            acc = {"bufferView": view, "componentType": 5126, "count": len(values), "type": kind}
            if kind == "VEC3":
                f32 = [struct.unpack("<f", struct.pack("<f", c))[0] for c in flat]
                acc["min"] = [min(f32[i::3]) for i in range(3)]
                acc["max"] = [max(f32[i::3]) for i in range(3)]
        self.doc["accessors"].append(acc)
        return len(self.doc["accessors"]) - 1

    def mesh(self, positions, indices, material, normals=None, colors=None, name=None, uvs=None, tangents=None):
        attributes = {"POSITION": self._accessor(positions, "VEC3")}
        if normals is not None:
            attributes["NORMAL"] = self._accessor(normals, "VEC3")
        if colors is not None:
            attributes["COLOR_0"] = self._accessor(colors, "VEC3")
        if uvs is not None:
            attributes["TEXCOORD_0"] = self._accessor(uvs, "VEC2")
        if tangents is not None:
            attributes["TANGENT"] = self._accessor(tangents, "VEC4")
        prim = {"attributes": attributes, "indices": self._accessor(indices, "SCALAR"), "material": material}
        self.doc["meshes"].append({"primitives": [prim], **({"name": name} if name else {})})
        return len(self.doc["meshes"]) - 1

    def texture(self, width, height, rgba, mag=9729, min_=9987, wrap=10497):
        """An embedded PNG (8-bit RGBA rows, top row first) with its sampler; returns the texture index."""
        self.doc.setdefault("images", []).append({"uri": "data:image/png;base64," +
                                                  base64.b64encode(png(width, height, rgba)).decode()})
        self.doc.setdefault("samplers", []).append({"magFilter": mag, "minFilter": min_, "wrapS": wrap, "wrapT": wrap})
        self.doc.setdefault("textures", []).append({"source": len(self.doc["images"]) - 1,
                                                    "sampler": len(self.doc["samplers"]) - 1})
        return len(self.doc["textures"]) - 1

    def material(self, name, kd=None, phong=None, unlit=False, double_sided=False, texture=None, alpha=None,
                 alpha_mode=None, emissive_texture=None, occlusion=None, normal=None):
        m = {"name": name}
        if kd is not None or texture is not None:
            m["pbrMetallicRoughness"] = {"baseColorFactor": list(kd or (1, 1, 1)) + [1.0 if alpha is None else alpha],
                                         "metallicFactor": 0.0}
        if texture is not None:
            m["pbrMetallicRoughness"]["baseColorTexture"] = {"index": texture}
        if emissive_texture is not None:
            m["emissiveTexture"] = {"index": emissive_texture}
            m["emissiveFactor"] = [1.0, 1.0, 1.0]
        if alpha_mode:
            m["alphaMode"] = alpha_mode
        if occlusion is not None:
            m["occlusionTexture"] = {"index": occlusion[0], "strength": occlusion[1]}
        if normal is not None:
            m["normalTexture"] = {"index": normal[0], "scale": normal[1]}
        if phong:
            m["extras"] = {"phong": phong}
        if unlit:
            m["extensions"] = {"KHR_materials_unlit": {}}
            self.used.add("KHR_materials_unlit")
        if double_sided:
            m["doubleSided"] = True
        self.doc["materials"].append(m)
        return len(self.doc["materials"]) - 1

    def node(self, name, mesh=None, translation=None, rotation=None, scale=None, matrix=None, extras=None,
             light=None, camera=None, parent=None):
        n = {"name": name}
        if mesh is not None:
            n["mesh"] = mesh
        for key, value in (("translation", translation), ("rotation", rotation), ("scale", scale),
                           ("matrix", matrix)):
            if value is not None:
                n[key] = list(value)
        if extras:
            n["extras"] = extras
        if light is not None:
            n["extensions"] = {"KHR_lights_punctual": {"light": light}}
        if camera is not None:
            n["camera"] = camera
        self.doc["nodes"].append(n)
        index = len(self.doc["nodes"]) - 1
        if parent is None:
            self.doc["scenes"][0]["nodes"].append(index)
        else:
            self.doc["nodes"][parent].setdefault("children", []).append(index)
        return index

    def light(self, name, kind, color, intensity, attenuation=None, range_=None, outer=None, inner=None):
        l = {"name": name, "type": kind, "color": list(color), "intensity": intensity}
        phong = {}
        if kind == "spot":
            l["spot"] = {"innerConeAngle": inner or 0.0, "outerConeAngle": outer}
        elif outer is not None:  # a point light with the cone the viewer's F key gives it
            phong["spot"] = {"innerConeAngle": inner or 0.0, "outerConeAngle": outer}
        if range_ is not None:
            l["range"] = range_
        if attenuation is not None:
            phong["attenuation"] = list(attenuation)
        if phong:
            l["extras"] = {"phong": phong}
        self.lights.append(l)
        self.used.add("KHR_lights_punctual")
        return len(self.lights) - 1

    def camera(self, yfov_deg=None, znear=0.01, zfar=200.0, ortho=None):
        self.doc.setdefault("cameras", [])
        if ortho:
            self.doc["cameras"].append({"type": "orthographic", "orthographic": {
                "xmag": ortho[0], "ymag": ortho[1], "znear": znear, "zfar": zfar}})
        else:
            cam = {"yfov": math.radians(yfov_deg), "znear": znear}
            if zfar is not None:
                cam["zfar"] = zfar
            self.doc["cameras"].append({"type": "perspective", "perspective": cam})
        return len(self.doc["cameras"]) - 1

    def ambient(self, rgb):
        self.doc["scenes"][0]["extras"] = {"phong": {"ambient": list(rgb)}}

    def text(self):
        doc = dict(self.doc)
        if self.lights:
            doc["extensions"] = {"KHR_lights_punctual": {"lights": self.lights}}
        if self.used:
            doc["extensionsUsed"] = sorted(self.used)
        doc["buffers"] = [{"byteLength": len(self.data),
                           "uri": "data:application/octet-stream;base64," + base64.b64encode(self.data).decode()}]
        for key in ("materials", "accessors", "bufferViews", "meshes"):
            if not doc[key]:
                del doc[key]
        return json.dumps(doc, indent=1) + "\n"


# ---- shapes -----------------------------------------------------------------------------------------------------

def uv_sphere(rings, segments, radius=1.0):
    """Latitude-longitude sphere, counter-clockwise from outside, smooth normals."""
    pos, nrm, idx = [], [], []
    for r in range(rings + 1):
        theta = math.pi * r / rings
        for s in range(segments + 1):
            phi = 2 * math.pi * s / segments
            n = (math.sin(theta) * math.cos(phi), math.cos(theta), -math.sin(theta) * math.sin(phi))
            nrm.append(n)
            pos.append(tuple(radius * c for c in n))
    row = segments + 1
    for r in range(rings):
        for s in range(segments):
            a, b = r * row + s, (r + 1) * row + s
            if r != 0:
                idx += [a, b, a + 1]
            if r != rings - 1:
                idx += [a + 1, b, b + 1]
    return pos, nrm, idx


def box(half=0.5):
    """A cube with one normal per face (24 vertices), counter-clockwise from outside."""
    pos, nrm, idx = [], [], []
    for axis in range(3):
        for sign in (1, -1):
            n = [0.0, 0.0, 0.0]
            n[axis] = float(sign)
            u = [0.0, 0.0, 0.0]
            v = [0.0, 0.0, 0.0]
            u[(axis + 1) % 3] = 1.0
            v[(axis + 2) % 3] = 1.0
            if sign < 0:
                u, v = v, u
            base = len(pos)
            for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                pos.append(tuple(half * (n[i] + a * u[i] + b * v[i]) for i in range(3)))
                nrm.append(tuple(n))
            idx += [base, base + 1, base + 2, base, base + 2, base + 3]
    return pos, nrm, idx


def grid(x0, x1, z0, z1, nx, nz, y=0.0, color=None):
    """A tessellated floor facing +Y; color(x, z) gives an optional vertex color."""
    pos, nrm, col, idx = [], [], [], []
    for j in range(nz + 1):
        for i in range(nx + 1):
            x = x0 + (x1 - x0) * i / nx
            z = z0 + (z1 - z0) * j / nz
            pos.append((x, y, z))
            nrm.append((0.0, 1.0, 0.0))
            if color:
                col.append(color(i / nx, j / nz))
    row = nx + 1
    for j in range(nz):
        for i in range(nx):
            a, b = j * row + i, (j + 1) * row + i
            idx += [a, b, a + 1, a + 1, b, b + 1]
    return pos, nrm, (col if color else None), idx


def quat_axis_angle(axis, degrees):
    length = math.sqrt(sum(c * c for c in axis))
    s = math.sin(math.radians(degrees) / 2)
    return [axis[0] / length * s, axis[1] / length * s, axis[2] / length * s, math.cos(math.radians(degrees) / 2)]


def look_rotation(forward):
    """Quaternion turning local -Z to `forward` with +Y kept as up as far as possible."""
    length = math.sqrt(sum(c * c for c in forward))
    f = [c / length for c in forward]
    back = [-c for c in f]
    up = [0.0, 1.0, 0.0] if abs(f[1]) < 0.999 else [0.0, 0.0, -1.0]
    right = [up[1] * back[2] - up[2] * back[1], up[2] * back[0] - up[0] * back[2], up[0] * back[1] - up[1] * back[0]]
    rl = math.sqrt(sum(c * c for c in right))
    right = [c / rl for c in right]
    up = [back[1] * right[2] - back[2] * right[1], back[2] * right[0] - back[0] * right[2],
          back[0] * right[1] - back[1] * right[0]]
    m = [right, up, back]  # columns
    trace = m[0][0] + m[1][1] + m[2][2]
    if trace > 0:
        s = math.sqrt(trace + 1.0) * 2
        return [(m[1][2] - m[2][1]) / s, (m[2][0] - m[0][2]) / s, (m[0][1] - m[1][0]) / s, 0.25 * s]
    if m[0][0] > m[1][1] and m[0][0] > m[2][2]:
        s = math.sqrt(1.0 + m[0][0] - m[1][1] - m[2][2]) * 2
        return [0.25 * s, (m[1][0] + m[0][1]) / s, (m[2][0] + m[0][2]) / s, (m[1][2] - m[2][1]) / s]
    if m[1][1] > m[2][2]:
        s = math.sqrt(1.0 + m[1][1] - m[0][0] - m[2][2]) * 2
        return [(m[1][0] + m[0][1]) / s, 0.25 * s, (m[2][1] + m[1][2]) / s, (m[2][0] - m[0][2]) / s]
    s = math.sqrt(1.0 + m[2][2] - m[0][0] - m[1][1]) * 2
    return [(m[2][0] + m[0][2]) / s, (m[2][1] + m[1][2]) / s, 0.25 * s, (m[0][1] - m[1][0]) / s]


DOWN = quat_axis_angle((1, 0, 0), -90)  # a light's local -Z turned to world -Y


def camera_node(g, name, eye, target, yfov=50.0, znear=0.05, zfar=100.0):
    cam = g.camera(yfov, znear, zfar)
    fwd = [target[i] - eye[i] for i in range(3)]
    return g.node(name, camera=cam, translation=eye, rotation=look_rotation(fwd))


# ---- scenes -----------------------------------------------------------------------------------------------------

def lab08(offset=None):
    """The lab's scene: a sphere, two rotated boxes, a floor, the lab's light at (0, 1, 1) and the lab's camera. The
    light starts as the lab does, a point light, and carries the lab's spot (down, 30 degree cut-off) for F. Its
    attenuation 1 / (1 + d^2) keeps the sphere's front, 0.5 from the light, at 0.8 instead of inverse square's 4.
    With an offset, everything sits under one node translated that far."""
    g = Gltf()
    root = g.node("world offset", translation=offset) if offset else None
    gray = g.material("lab gray", kd=(0.5, 0.5, 0.5), phong={
        "ambient": [0.5, 0.5, 0.5], "diffuse": [0.5, 0.5, 0.5], "specular": [0.5, 0.5, 0.5], "shininess": 30})
    teal = g.material("lab teal", kd=(0.25, 0.75, 0.75), phong={
        "ambient": [0.25, 0.75, 0.75], "diffuse": [0.25, 0.75, 0.75], "specular": [0.5, 0.5, 0.5], "shininess": 30})
    p, n, i = uv_sphere(48, 96, 0.5)
    sphere = g.mesh(p, i, gray, normals=n, name="sphere 48x96")
    p, n, i = box()
    cube_gray = g.mesh(p, i, gray, normals=n, name="box")
    cube_teal = g.mesh(p, i, teal, normals=n, name="teal box")
    p, n, _, i = grid(-5, 5, -5, 2, 40, 28)
    floor = g.mesh(p, i, gray, normals=n, name="floor")
    g.node("sphere", sphere, translation=(0, 1, 0),
           extras={"phong": {"analytic": {"sphere": {"center": [0, 0, 0], "radius": 0.5}}}}, parent=root)
    g.node("box right", cube_gray, translation=(2, 0.5, 0), rotation=quat_axis_angle((1, 0, 0), 60),
           scale=(0.5, 0.5, 0.5), parent=root)
    g.node("box left", cube_teal, translation=(-2, 0.5, 0), rotation=quat_axis_angle((1, 1, 0), 60), parent=root)
    g.node("floor", floor, parent=root)
    lamp = g.light("lab light", "point", (1, 1, 1), 1.0, attenuation=(1, 0, 1), outer=math.radians(30))
    g.node("lab light", translation=(0, 1, 1), rotation=DOWN, light=lamp, parent=root)
    # The lab's camera, explicit: a file without a camera gets the framing camera instead.
    cam = g.camera(60.0, 0.01, 200.0)
    g.node("lab camera", camera=cam, translation=(0, 1.6, 2.5), rotation=quat_axis_angle((1, 0, 0), -15),
           parent=root)
    g.ambient((0.25, 0.25, 0.25))
    return g


def _quad(g, material, corner, right, up, uv0=(0, 0), uv1=(1, 1), tangent=None):
    """A quad from `corner` along `right` and `up`, texture coordinates uv0 at the corner (v down, as glTF)."""
    p = [corner, tuple(c + r for c, r in zip(corner, right)), tuple(c + r + u for c, r, u in zip(corner, right, up)),
         tuple(c + u for c, u in zip(corner, up))]
    n = [c for c in (right[1] * up[2] - right[2] * up[1], right[2] * up[0] - right[0] * up[2],
                     right[0] * up[1] - right[1] * up[0])]
    length = math.sqrt(sum(c * c for c in n))
    n = tuple(c / length for c in n)
    uv = [(uv0[0], uv1[1]), (uv1[0], uv1[1]), (uv1[0], uv0[1]), (uv0[0], uv0[1])]
    return g.mesh(p, [0, 1, 2, 0, 2, 3], material, normals=[n] * 4, uvs=uv,
                  tangents=None if tangent is None else [tangent] * 4)


def textured():
    """Textures, all magnified so that both renderers read level 0 alone: a repeated checker, a clamped 4x4
    tile under a linear filter, a nearest-filtered one, a masked grid with holes, a half-transparent blended
    pane in front of them, an emissive texture, an occlusion map and a normal map (ridges). Lit by a point and a
    directional light."""
    g = Gltf()
    def pattern(w, h, f):
        return [c for y in range(h) for x in range(w) for c in f(x, y)]
    checker = g.texture(8, 8, pattern(8, 8, lambda x, y: (230, 200, 60, 255) if (x + y) % 2 else (40, 90, 200, 255)))
    tile = pattern(4, 4, lambda x, y: (60 * x + 40, 60 * y + 40, 180 - 40 * x, 255))
    clamped = g.texture(4, 4, tile, wrap=33071)
    nearest = g.texture(4, 4, tile, mag=9728, min_=9984)
    grid = g.texture(8, 8, pattern(8, 8, lambda x, y: (250, 250, 250, 255 if x % 3 == 0 or y % 3 == 0 else 0)))
    glass = g.texture(2, 2, [200, 40, 40, 255, 40, 200, 40, 255, 40, 40, 200, 255, 200, 200, 40, 255])
    glow = g.texture(4, 4, pattern(4, 4, lambda x, y: (255, 120, 0, 255) if (x + y) % 3 == 0 else (0, 0, 0, 255)))
    phong = {"specular": [0.3, 0.3, 0.3], "shininess": 20}
    m_checker = g.material("checker", texture=checker, phong=dict(phong, diffuse=[1, 1, 1], ambient=[1, 1, 1]))
    m_clamped = g.material("clamped", texture=clamped, phong=dict(phong, diffuse=[1, 1, 1], ambient=[1, 1, 1]))
    m_nearest = g.material("nearest", texture=nearest, phong=dict(phong, diffuse=[1, 1, 1], ambient=[1, 1, 1]))
    m_mask = g.material("mask", texture=grid, alpha_mode="MASK", double_sided=True,
                        phong=dict(phong, diffuse=[0.9, 0.9, 0.9], ambient=[0.9, 0.9, 0.9]))
    m_glass = g.material("glass", texture=glass, alpha=0.5, alpha_mode="BLEND",
                         phong=dict(phong, diffuse=[1, 1, 1], ambient=[1, 1, 1]))
    m_glow = g.material("glow", kd=(0.3, 0.3, 0.3), emissive_texture=glow,
                        phong={"diffuse": [0.3, 0.3, 0.3], "ambient": [0.3, 0.3, 0.3], "specular": [0.2] * 3,
                               "shininess": 10, "emissive": [1, 1, 1]})
    # Ridges: normals tilted +-30 degrees about the tangent's axis in stripes, encoded as (n + 1) / 2.
    tilt = (-1, 0, 1, 0)
    bumps = g.texture(8, 8, pattern(8, 8, lambda x, y: (int(round((tilt[x % 4] * 0.5 + 1) * 127.5)), 128,
                                                         int(round((0.866 if tilt[x % 4] else 1.0) * 127.5 + 127.5)),
                                                         255)),
                      mag=9728, min_=9984)  # nearest: see docs/scenes.md on normal maps and filter weights
    shade = g.texture(4, 4, pattern(4, 4, lambda x, y: (60 * y + 60, 0, 0, 255)))
    m_bumps = g.material("ridges", normal=(bumps, 1.0), occlusion=(shade, 0.8),
                         phong={"diffuse": [0.8, 0.8, 0.8], "ambient": [0.8, 0.8, 0.8], "specular": [0.6] * 3,
                                "shininess": 30})
    # Its TANGENT turns the frame a quarter: the ridges' normals lean up and down, not left and right as in a
    # frame derived from the coordinates (docs/scenes.md).
    g.node("ridges", _quad(g, m_bumps, (1.9, 0.3, -1.1), (0.9, 0, 0), (0, 1.4, 0), tangent=(0, 1, 0, 1)))
    g.node("checker wall", _quad(g, m_checker, (-2, 0, -1), (2, 0, 0), (0, 2, 0), (0, 0), (2, 2)))
    g.node("clamped", _quad(g, m_clamped, (0.2, 0, -1), (1.6, 0, 0), (0, 1.6, 0), (-0.25, -0.25), (1.25, 1.25)))
    g.node("nearest", _quad(g, m_nearest, (0.2, 1.8, -1), (1.0, 0, 0), (0, 1.0, 0)))
    g.node("mask", _quad(g, m_mask, (-1.6, 0.2, -0.4), (1.2, 0, 0), (0, 1.2, 0)))
    g.node("glow", _quad(g, m_glow, (-1.9, 1.6, -0.9), (1.0, 0, 0), (0, 1.0, 0)))
    g.node("glass", _quad(g, m_glass, (-0.6, 0.5, 0.3), (1.4, 0, 0), (0, 1.0, 0)))
    g.node("key", translation=(1.5, 2.5, 2.0), light=g.light("key", "point", (1, 1, 1), 1.0, attenuation=(1, 0, 0.05)))
    g.node("fill", rotation=look_rotation((-0.3, -0.5, -1)), light=g.light("fill", "directional", (1, 1, 1), 0.3))
    camera_node(g, "camera", (-0.1, 1.5, 3.4), (-0.1, 1.35, -0.5), yfov=50)
    g.ambient((0.2, 0.2, 0.2))
    return g


def textured_floor():
    """A checkered floor receding to the horizon under a trilinear, repeating sampler: texels from magnified
    at the bottom of the frame to minified a hundredfold at the top, the texture-filtering benchmark's scene."""
    g = Gltf()
    size = 64
    checker = g.texture(size, size, [c for y in range(size) for x in range(size)
                                     for c in ((235, 235, 235, 255) if (x // 8 + y // 8) % 2 else (30, 30, 30, 255))])
    m = g.material("checker floor", texture=checker, phong={"diffuse": [1, 1, 1], "ambient": [1, 1, 1],
                                                            "specular": [0, 0, 0], "shininess": 1})
    g.node("floor", _quad(g, m, (-40, 0, 2), (80, 0, 0), (0, 0, -200), (0, 0), (20, 50)))
    g.node("sun", rotation=look_rotation((0, -1, 0)), light=g.light("sun", "directional", (1, 1, 1), 0.7))
    camera_node(g, "camera", (0, 1.0, 3), (0, 0.6, -10), yfov=50, znear=0.05, zfar=500)
    g.ambient((0.3, 0.3, 0.3))
    return g


def multilight():
    """Eight colored point and spot lights with distance attenuation over spheres and boxes."""
    g = Gltf()
    white = g.material("white", phong={"ambient": [0.3, 0.3, 0.3], "diffuse": [0.8, 0.8, 0.8],
                                       "specular": [0.6, 0.6, 0.6], "shininess": 40})
    warm = g.material("warm", phong={"ambient": [0.4, 0.3, 0.2], "diffuse": [0.9, 0.7, 0.5],
                                     "specular": [0.4, 0.4, 0.4], "shininess": 20})
    p, n, i = uv_sphere(24, 48, 0.45)
    sphere = g.mesh(p, i, white, normals=n)
    p, n, i = box()
    cube = g.mesh(p, i, warm, normals=n)
    p, n, _, i = grid(-6, 6, -6, 4, 48, 40)
    floor = g.mesh(p, i, white, normals=n)
    g.node("floor", floor)
    for k, x in enumerate((-3, -1, 1, 3)):
        g.node("sphere %d" % k, sphere, translation=(x, 0.45, -1.0 - (k % 2)))
        g.node("box %d" % k, cube, translation=(x + 1, 0.35, 1.0 - (k % 2)),
               rotation=quat_axis_angle((0, 1, 0), 20 * k), scale=(0.7, 0.7, 0.7))
    colors = [(1, 0.2, 0.2), (0.2, 1, 0.2), (0.3, 0.4, 1), (1, 1, 0.3), (1, 0.4, 1), (0.3, 1, 1), (1, 0.6, 0.2),
              (0.8, 0.8, 1)]
    for k, c in enumerate(colors):
        angle = 2 * math.pi * k / len(colors)
        pos = (3.2 * math.cos(angle), 1.2 + 0.3 * (k % 3), -1 + 2.6 * math.sin(angle))
        if k % 2 == 0:
            l = g.light("point %d" % k, "point", c, 2.0, attenuation=(1.0, 0.3, 0.6), range_=6.0)
            g.node("point light %d" % k, translation=pos, light=l)
        else:
            l = g.light("spot %d" % k, "spot", c, 3.0, attenuation=(0.5, 0.2, 0.3), outer=math.radians(35),
                        inner=math.radians(20))
            aim = [-pos[0] * 0.6, -pos[1], -1 - pos[2] * 0.6]
            g.node("spot light %d" % k, translation=pos, rotation=look_rotation(aim), light=l)
    camera_node(g, "camera", (0, 4.2, 6.5), (0, 0, -0.8), yfov=55)
    g.ambient((0.08, 0.08, 0.1))
    return g


def materials():
    """The lab's bonus: distinct RGB Ke, Ka, Kd, Ks per object under non-white light and ambient."""
    g = Gltf()
    specs = [
        ("reddish, white highlight", [0, 0, 0], [0.3, 0.05, 0.05], [0.8, 0.15, 0.1], [1.0, 1.0, 1.0], 60),
        ("green plastic", [0, 0, 0], [0.05, 0.3, 0.1], [0.1, 0.7, 0.2], [0.5, 0.6, 0.5], 25),
        ("blue metal", [0, 0, 0], [0.05, 0.05, 0.25], [0.15, 0.2, 0.6], [0.6, 0.7, 1.0], 120),
        ("glowing amber", [0.35, 0.2, 0.0], [0.2, 0.15, 0.0], [0.6, 0.4, 0.1], [0.3, 0.3, 0.2], 8),
        ("matte violet", [0, 0, 0], [0.2, 0.1, 0.25], [0.5, 0.25, 0.6], [0.0, 0.0, 0.0], 1),
    ]
    p, n, i = uv_sphere(32, 64, 0.5)
    for k, (name, ke, ka, kd, ks, shin) in enumerate(specs):
        m = g.material(name, phong={"emissive": ke, "ambient": ka, "diffuse": kd, "specular": ks, "shininess": shin})
        mesh = g.mesh(p, i, m, normals=n, name=name)
        g.node(name, mesh, translation=(-2.4 + 1.2 * k, 0.5, 0))
    floor_m = g.material("floor", phong={"ambient": [0.2, 0.2, 0.2], "diffuse": [0.45, 0.45, 0.4],
                                         "specular": [0.1, 0.1, 0.1], "shininess": 10})
    fp, fn, _, fi = grid(-5, 5, -4, 5, 20, 18)
    g.node("floor", g.mesh(fp, fi, floor_m, normals=fn))
    key = g.light("warm key", "point", (1.0, 0.9, 0.75), 6.0, attenuation=(0.2, 0.2, 0.4))
    g.node("key light", translation=(-1.5, 2.5, 2.0), light=key)
    fill = g.light("cool fill", "directional", (0.35, 0.45, 0.7), 0.6)
    g.node("fill light", rotation=look_rotation((0.6, -0.5, -0.4)), light=fill)
    camera_node(g, "camera", (0, 1.9, 4.8), (0, 0.4, 0), yfov=45)
    g.ambient((0.3, 0.3, 0.45))
    return g


def triangle():
    """The lab's first picture: a red-green-blue triangle, unlit, vertex colors smoothly interpolated."""
    g = Gltf()
    m = g.material("unlit vertex color", kd=(1, 1, 1), unlit=True)
    mesh = g.mesh([(-0.8, -0.7, 0), (0.8, -0.7, 0), (0, 0.8, 0)], [0, 1, 2], m,
                  colors=[(1, 0, 0), (0, 1, 0), (0, 0, 1)])
    g.node("triangle", mesh)
    camera_node(g, "camera", (0, 0, 2.2), (0, 0, 0), yfov=45)
    return g


def interpolation():
    """Where flat, smooth and noperspective differ: a vertex-colored floor at a grazing angle (two big
    triangles), the RGB triangle tilted away, and a coarse sphere."""
    g = Gltf()
    floor_m = g.material("vertex-colored floor", phong={"ambient": [0.6, 0.6, 0.6], "diffuse": [0.8, 0.8, 0.8],
                                                        "specular": [0.3, 0.3, 0.3], "shininess": 20})
    # The floor stays inside the view at 4:3, so no clipping touches the qualifiers' interpolation.
    fp, fn, fc, fi = grid(-1.6, 1.6, -14, 0.2, 1, 1, color=lambda u, v: [(1, 0.1, 0.1), (0.1, 1, 0.1),
                                                                  (0.1, 0.1, 1), (1, 1, 0.1)][int(u) + 2 * int(v)])
    g.node("floor", g.mesh(fp, fi, floor_m, normals=fn, colors=fc))
    unlit = g.material("unlit vertex color", kd=(1, 1, 1), unlit=True, double_sided=True)
    tri = g.mesh([(-1, 0, 0), (1, 0, 0), (0, 1.8, 0)], [0, 1, 2], unlit, colors=[(1, 0, 0), (0, 1, 0), (0, 0, 1)])
    g.node("rgb triangle", tri, translation=(-0.9, 0.05, -3.0), rotation=quat_axis_angle((0, 1, 0), 55))
    ball_m = g.material("coarse sphere", phong={"ambient": [0.2, 0.2, 0.25], "diffuse": [0.6, 0.6, 0.7],
                                                "specular": [0.9, 0.9, 0.9], "shininess": 40})
    p, n, i = uv_sphere(6, 10, 0.8)
    g.node("coarse sphere", g.mesh(p, i, ball_m, normals=n), translation=(0.9, 0.8, -2.6),
           extras={"phong": {"analytic": {"sphere": {"center": [0, 0, 0], "radius": 0.8}}}})
    l = g.light("key", "point", (1, 1, 1), 2.0, attenuation=(0.5, 0.1, 0.2))
    g.node("key light", translation=(0.5, 2.5, 0.5), light=l)
    camera_node(g, "camera", (0, 1.2, 2.5), (0, 0.4, -3), yfov=60, znear=0.05)
    g.ambient((0.2, 0.2, 0.2))
    return g


def lights256():
    """256 colored point and spot lights with finite ranges over a tiled floor: what per-draw light lists and
    specialization are measured on. Each floor tile is its own draw, so each sees only the lights near it."""
    g = Gltf()
    floor_m = g.material("floor", phong={"ambient": [0.2, 0.2, 0.2], "diffuse": [0.7, 0.7, 0.7],
                                         "specular": [0.4, 0.4, 0.4], "shininess": 30})
    ball_m = g.material("ball", phong={"ambient": [0.2, 0.2, 0.2], "diffuse": [0.8, 0.8, 0.8],
                                       "specular": [0.8, 0.8, 0.8], "shininess": 60})
    tp, tn, _, ti = grid(0, 2, 0, 2, 4, 4)
    tile = g.mesh(tp, ti, floor_m, normals=tn, name="floor tile")
    for j in range(8):
        for i in range(8):
            g.node("tile %d %d" % (i, j), tile, translation=(-8 + 2 * i, 0, -8 + 2 * j))
    p, n, i = uv_sphere(12, 24, 0.35)
    ball = g.mesh(p, i, ball_m, normals=n)
    for k in range(16):
        g.node("ball %d" % k, ball, translation=(-6 + 4 * (k % 4), 0.35, -6 + 4 * (k // 4)))
    for j in range(16):
        for i in range(16):
            k = j * 16 + i
            hue = k * 0.61803398875 % 1.0
            color = [max(0.0, min(1.0, abs(hue * 6 - 3) - 1)), max(0.0, min(1.0, 2 - abs(hue * 6 - 2))),
                     max(0.0, min(1.0, 2 - abs(hue * 6 - 4)))]
            pos = (-7.5 + i, 0.6 + 0.2 * (k % 3), -7.5 + j)
            if k % 4 == 0:
                l = g.light("spot %d" % k, "spot", color, 1.5, attenuation=(1.0, 0.5, 1.0), range_=1.6,
                            outer=math.radians(40))
                g.node("light %d" % k, translation=pos, rotation=DOWN, light=l)
            else:
                l = g.light("point %d" % k, "point", color, 0.8, attenuation=(1.0, 0.5, 1.0), range_=1.2)
                g.node("light %d" % k, translation=pos, light=l)
    camera_node(g, "camera", (0, 9, 11), (0, 0, 0), yfov=55)
    g.ambient((0.05, 0.05, 0.05))
    return g


# ---- scenes/hard/: one numerical hazard each -----------------------------------------------------------------

def _stage(g, name="surface", shininess=30, double_sided=False, size=2.0, cells=8, specular=0.5):
    """A lit gray floor facing +Y, and a camera looking down at it from the front."""
    m = g.material(name, phong={"ambient": [0.2, 0.2, 0.2], "diffuse": [0.6, 0.6, 0.6],
                                "specular": [specular] * 3, "shininess": shininess}, double_sided=double_sided)
    p, n, _, i = grid(-size, size, -size, size, cells, cells)
    g.node(name, g.mesh(p, i, m, normals=n))
    camera_node(g, "camera", (0, 2.2, 2.6), (0, 0, 0), yfov=50)
    g.ambient((0.1, 0.1, 0.1))
    return m


def hard_light_on_surface():
    """A point light exactly on the floor: d = 0 at the light, L = 0, N.L = 0; f_att capped by max(..., 1e-4)."""
    g = Gltf()
    _stage(g)
    g.node("light", translation=(0, 0, 0), light=g.light("on surface", "point", (1, 1, 1), 1.0))
    return g


def hard_lamp_in_floor():
    """A lamp standing on the floor: a point light in the floor's plane at one of its vertices, shininess 0. N.L
    is exactly 0 on the whole floor, so lum is 0 everywhere, but the interpolated float position carries ~1e-7
    of rounding; a gate at N.L > 0 turns that into specular streaks of Ks * f_att across the floor."""
    g = Gltf()
    _stage(g, shininess=0)
    g.node("lamp", translation=(0.5, 0, 0.5), light=g.light("lamp", "point", (1, 1, 1), 1.0))
    return g


def hard_spot_in_floor():
    """A spot lying in the floor's plane and shining along it (+X), shininess 0: as lamp_in_floor, with the cone
    deciding which of the rounding-noise pixels a gate at 0 would light."""
    g = Gltf()
    _stage(g, shininess=0)
    g.node("spot", translation=(-1.5, 0, 0), rotation=look_rotation((1, 0, 0)),
           light=g.light("along the floor", "spot", (1, 1, 1), 2.0, outer=math.radians(50)))
    return g


def hard_light_in_tilted_plane():
    """A plane tilted 35 degrees about (1, 0, 1) with a point light in its plane, off screen, shininess 2: every
    vertex is rounded to float off the plane differently, so N.L is noise of either sign around 0 everywhere."""
    g = Gltf()
    m = g.material("tilted", phong={"ambient": [0.2, 0.2, 0.2], "diffuse": [0.6, 0.6, 0.6],
                                    "specular": [0.5] * 3, "shininess": 2})
    p, n, _, i = grid(-2, 2, -2, 2, 8, 8)
    tilt = g.node("tilt", rotation=quat_axis_angle((1, 0, 1), 35))
    g.node("plane", g.mesh(p, i, m, normals=n), parent=tilt)
    g.node("light", translation=(3.7, 0, -4.1), parent=tilt,
           light=g.light("in the plane", "point", (1, 1, 1), 20.0, attenuation=(1, 0, 0.2)))
    camera_node(g, "camera", (0, 2.2, 2.6), (0, 0, 0), yfov=50)
    g.ambient((0.1, 0.1, 0.1))
    return g


def hard_light_1e4_above_surface():
    """A point light 1e-4 above the floor with inverse-square attenuation: 1e8 at the closest point."""
    g = Gltf()
    _stage(g)
    g.node("light", translation=(0.013, 1e-4, 0.021), light=g.light("just above", "point", (1, 1, 1), 1.0))
    return g


def hard_light_behind_surface():
    """The light below a single-sided floor seen from above: N.L < 0, so no diffuse and no specular may leak."""
    g = Gltf()
    _stage(g, shininess=0)  # with n = 0, pow would give 1 everywhere if lum did not guard it
    g.node("light", translation=(0, -0.5, 0), light=g.light("below", "point", (1, 1, 1), 2.0))
    return g


def hard_half_vector_zero():
    """The light exactly behind the surface point the camera looks at (L = -V): the half vector vanishes."""
    g = Gltf()
    _stage(g, double_sided=True)
    eye, target = (0, 2.2, 2.6), (0, 0, 0)
    g.node("light", translation=tuple(2 * t - e for t, e in zip(target, eye)),
           light=g.light("behind", "point", (1, 1, 1), 3.0))
    return g


def hard_shininess():
    """Shininess 0, 0.5 and 10000 side by side: 0^0, a wide lobe, and a needle of a highlight."""
    g = Gltf()
    p, n, i = uv_sphere(24, 48, 0.45)
    for k, shin in enumerate((0, 0.5, 10000)):
        m = g.material("n = %g" % shin, phong={"ambient": [0.1, 0.1, 0.1], "diffuse": [0.4, 0.2, 0.2],
                                               "specular": [1, 1, 1], "shininess": shin})
        g.node("sphere n=%g" % shin, g.mesh(p, i, m, normals=n), translation=(-1.1 + 1.1 * k, 0.5, 0))
    g.node("light", translation=(0.5, 2, 2), light=g.light("key", "point", (1, 1, 1), 4.0))
    camera_node(g, "camera", (0, 0.8, 3.2), (0, 0.5, 0), yfov=45)
    g.ambient((0.1, 0.1, 0.1))
    return g


def _spot_scene(outer_deg, inner_deg=0.0, scale=None):
    g = Gltf()
    _stage(g, cells=16)
    l = g.light("spot", "spot", (1, 1, 1), 2.0, outer=math.radians(outer_deg), inner=math.radians(inner_deg),
                attenuation=(1, 0, 0))
    g.node("spot", translation=(0, 1, 0), rotation=DOWN, scale=scale, light=l)
    return g


def hard_spot_cutoff_0_5deg():
    """A spot of 0.5 degrees: 1 - cos(cutoff) is 3.8e-5, so the falloff is a steep function of the angle."""
    return _spot_scene(0.5)


def hard_spot_cutoff_90deg():
    """A 90 degree spot: cos(cutoff) = 0, the cone is a half-space."""
    return _spot_scene(90)


def hard_spot_inner_equals_outer():
    """inner = outer: the denominator cos(inner) - cos(outer) is 0 and max(..., 1e-4) makes a hard edge."""
    return _spot_scene(25, 25)


def hard_spot_unnormalized_direction():
    """The spot's node scales by 3: the transformed -Z is 3 long and must be normalized."""
    return _spot_scene(30, 10, scale=(3, 3, 3))


def _scaled_sphere(scale):
    g = Gltf()
    m = g.material("sphere", phong={"ambient": [0.2, 0.2, 0.2], "diffuse": [0.6, 0.5, 0.4],
                                    "specular": [0.6, 0.6, 0.6], "shininess": 40})
    p, n, i = uv_sphere(32, 64, 0.5)
    g.node("scaled sphere", g.mesh(p, i, m, normals=n), translation=(0, 0.5, 0), scale=scale,
           rotation=quat_axis_angle((1, 1, 0), 30))
    g.node("light", translation=(1, 2, 2), light=g.light("key", "point", (1, 1, 1), 6.0))
    camera_node(g, "camera", (0, 1.5, 4.5), (0, 0.5, 0), yfov=50)
    g.ambient((0.1, 0.1, 0.1))
    return g


def hard_nonuniform_scale():
    """Scale (1, 0.1, 5): normals need the inverse transpose, not the matrix itself."""
    return _scaled_sphere((1, 0.1, 5))


def hard_mirrored_scale():
    """Scale (-1, 1, 1): a mirroring transform flips the winding, which must be flipped back."""
    return _scaled_sphere((-1, 1, 1))


def hard_degenerate_geometry():
    """Zero-area triangles, a zero-length vertex normal, and a triangle whose vertex normals cancel."""
    g = Gltf()
    m = g.material("surface", phong={"ambient": [0.2, 0.2, 0.2], "diffuse": [0.6, 0.6, 0.6],
                                     "specular": [0.5, 0.5, 0.5], "shininess": 20}, double_sided=True)
    pos = [(-1, 0, 0), (0, 0, 0), (1, 0, 0),          # colinear: zero area
           (0.5, 0.5, 0), (0.5, 0.5, 0), (0.5, 0.5, 0),  # one point: zero area
           (-1.5, -0.8, 0), (-0.2, -0.8, 0), (-0.85, 0.6, 0),  # a zero-length normal at one vertex
           (0.2, -0.8, 0), (1.5, -0.8, 0), (0.85, 0.6, 0)]     # opposing normals at two vertices
    nrm = [(0, 0, 1)] * 6 + [(0, 0, 1), (0, 0, 0), (0, 0, 1)] + [(1, 0, 0.001), (-1, 0, 0.001), (0, 0, 1)]
    g.node("degenerate", g.mesh(pos, list(range(12)), m, normals=nrm))
    g.node("light", translation=(0.3, 0.4, 1.5), light=g.light("key", "point", (1, 1, 1), 2.0))
    camera_node(g, "camera", (0, 0, 2.5), (0, 0, 0), yfov=60)
    g.ambient((0.1, 0.1, 0.1))
    return g


def hard_lab08_offset_1e5():
    """The lab scene, camera and light translated 1e5 units: float spacing there is about 8e-3."""
    return lab08((1e5, 1e5, -1e5))


def hard_lab08_offset_1e6():
    """The lab scene translated 1e6 units: float spacing there is 0.0625."""
    return lab08((1e6, -1e6, 1e6))


def hard_grazing_view():
    """A floor seen from 2 cm above: view angles within a degree of the surface."""
    g = Gltf()
    _stage(g, size=20, cells=40)
    g.doc["cameras"].clear()
    g.doc["nodes"] = [n for n in g.doc["nodes"] if "camera" not in n]
    g.doc["scenes"][0]["nodes"] = list(range(len(g.doc["nodes"])))
    camera_node(g, "camera", (0, 0.02, 8), (0, 0.0, -10), yfov=40, znear=0.01, zfar=100)
    g.node("light", translation=(0, 1.5, -3), light=g.light("key", "point", (1, 1, 1), 3.0))
    return g


def hard_back_faces():
    """A double-sided plane seen from behind, lit from behind: N is negated on the back face."""
    g = Gltf()
    m = g.material("double-sided", phong={"ambient": [0.2, 0.2, 0.2], "diffuse": [0.2, 0.6, 0.3],
                                          "specular": [0.8, 0.8, 0.8], "shininess": 25}, double_sided=True)
    p, n, _, i = grid(-1.5, 1.5, -1.5, 1.5, 6, 6)
    g.node("plane", g.mesh(p, i, m, normals=n), rotation=quat_axis_angle((1, 0, 0), 90))  # faces -Z
    g.node("light", translation=(0.4, 0.6, 2), light=g.light("key", "point", (1, 1, 1), 3.0))
    camera_node(g, "camera", (0.5, 0.3, 3), (0, 0, 0), yfov=50)
    g.ambient((0.1, 0.1, 0.1))
    return g


def hard_256_lights_summed():
    """256 lights around one point, each 1/256 as bright: a long sum of small terms."""
    g = Gltf()
    _stage(g)
    for k in range(256):
        a = 2 * math.pi * k * 0.61803398875
        r = 0.3 + 0.7 * (k / 255)
        l = g.light("light %d" % k, "point", (1, 0.9, 0.8), 4.0 / 256)
        g.node("light %d" % k, translation=(r * math.cos(a), 0.8 + 0.2 * math.sin(3 * a), r * math.sin(a)), light=l)
    return g


def hard_intensity_1e_8():
    """A light of intensity 1e-8: every lit term is near float's smallest normal numbers."""
    g = Gltf()
    _stage(g)
    g.doc["scenes"][0].pop("extras")
    g.ambient((0, 0, 0))
    g.node("light", translation=(0, 1, 0), light=g.light("faint", "point", (1, 1, 1), 1e-8))
    return g


def hard_intensity_1e6():
    """A light of intensity 1e6: outputs far above 1, unclamped in the PFM."""
    g = Gltf()
    _stage(g)
    g.node("light", translation=(0, 1, 0), light=g.light("blinding", "point", (1, 1, 1), 1e6))
    return g


def hard_near_1e_4_far_1e6():
    """near 1e-4, far 1e6: depth precision over ten decades (reverse-Z float depth)."""
    g = Gltf()
    m = g.material("surface", phong={"ambient": [0.3, 0.3, 0.3], "diffuse": [0.6, 0.6, 0.6],
                                     "specular": [0.3, 0.3, 0.3], "shininess": 20})
    p, n, i = uv_sphere(16, 32, 1.0)
    sphere = g.mesh(p, i, m, normals=n)
    for k, (dist, radius) in enumerate(((0.01, 0.002), (1.0, 0.2), (100.0, 20.0), (1e5, 2e4))):
        g.node("sphere %d" % k, sphere, translation=(-0.5 * dist + 0.33 * dist * k, 0, -dist),
               scale=(radius, radius, radius))
    g.node("light", rotation=look_rotation((0.3, -0.5, -1)), light=g.light("sun", "directional", (1, 1, 1), 1.0))
    cam = g.camera(60.0, 1e-4, 1e6)
    g.node("camera", camera=cam)
    g.ambient((0.1, 0.1, 0.1))
    return g


def hard_subpixel_triangles():
    """A 64x128 sphere so far away that its triangles are smaller than a pixel, beside a near one."""
    g = Gltf()
    m = g.material("sphere", phong={"ambient": [0.2, 0.2, 0.2], "diffuse": [0.7, 0.6, 0.5],
                                    "specular": [0.5, 0.5, 0.5], "shininess": 30})
    p, n, i = uv_sphere(64, 128, 1.0)
    s = g.mesh(p, i, m, normals=n)
    g.node("far sphere", s, translation=(0.6, 0, -40), scale=(0.5, 0.5, 0.5))
    g.node("near sphere", s, translation=(-0.5, 0, -4), scale=(0.5, 0.5, 0.5))
    g.node("light", translation=(2, 3, 2), light=g.light("key", "point", (1, 1, 1), 30.0, attenuation=(1, 0, 0.01)))
    cam = g.camera(30.0, 0.1, 100.0)
    g.node("camera", camera=cam)
    g.ambient((0.1, 0.1, 0.1))
    return g


HARD = {name[len("hard_"):]: fn for name, fn in sorted(globals().items()) if name.startswith("hard_")}


SCENES = {"lab08": lab08, "multilight": multilight, "materials": materials, "triangle": triangle,
          "interpolation": interpolation, "lights256": lights256, "textured": textured,
          "textured_floor": textured_floor}


def main():
    check = "--check" in sys.argv[1:]
    out = ROOT / "scenes"
    out.mkdir(exist_ok=True)
    stale = []
    (out / "hard").mkdir(exist_ok=True)
    jobs = [(out / (n + ".gltf"), f) for n, f in SCENES.items()] + [(out / "hard" / (n + ".gltf"), f)
                                                                    for n, f in HARD.items()]
    for path, make in jobs:
        text = make().text()
        if check:
            if not path.exists() or path.read_text() != text:
                stale.append(str(path))
        else:
            path.write_text(text)
            print(path.relative_to(ROOT))
    if stale:
        print("out of date (run tools/scripts/dev/make_scenes.py):", " ".join(stale), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
