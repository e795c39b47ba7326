#!/usr/bin/env python3
"""Writes the hostile scene files of tests/hostile/ and expected.txt, the one-line error each must give.

Each file breaks one promise of docs/security.md, a few lines of JSON each (the deep ones are generated).
`--check` fails when the committed files differ from what this script writes, as tools/scripts/dev/make_scenes.py does.
Run from anywhere: python3 tests/hostile/make_hostile.py [--check]
"""
import base64
import json
import struct
import zlib
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent

TRIANGLE = struct.pack("<9f", -1, -1, 0, 1, -1, 0, 0, 1, 0)  # 36 bytes
DATA = "data:application/octet-stream;base64," + base64.b64encode(TRIANGLE).decode()


def triangle(**changes):
    """A valid one-triangle scene (no camera, no light), with top-level members replaced."""
    doc = {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
        "bufferViews": [{"buffer": 0, "byteLength": 36}],
        "buffers": [{"byteLength": 36, "uri": DATA}],
    }
    doc.update(changes)
    return doc


def sparse(count, sparse_count=1):
    """POSITION as zeros plus sparse values; index and value views over the one buffer."""
    buffer = struct.pack("<I", 0) + TRIANGLE[:12]  # one uint32 index, one VEC3 value
    return triangle(
        accessors=[{"componentType": 5126, "count": count, "type": "VEC3",
                    "sparse": {"count": sparse_count,
                               "indices": {"bufferView": 0, "componentType": 5125},
                               "values": {"bufferView": 1}}}],
        bufferViews=[{"buffer": 0, "byteLength": 4}, {"buffer": 0, "byteOffset": 4, "byteLength": 12}],
        buffers=[{"byteLength": 16,
                  "uri": "data:application/octet-stream;base64," + base64.b64encode(buffer).decode()}])


ACC = "meshes[0].primitives[0].attributes.POSITION (accessors[0])"

# (file, document or text, expected error after "phonglab: ")
CASES = []


def case(name, doc, error):
    CASES.append((name, doc, error.replace("{f}", name)))


# 1. Sizes that wrap or exceed the bytes present.
case("sparse_count_wraps.gltf", sparse(6148914691236517206),
     "{f}: " + ACC + ": count 6148914691236517206 overflows")
case("sparse_count_over_count.gltf", sparse(3, sparse_count=4),
     "{f}: " + ACC + " sparse.count: 4 is not in [1, count]")
case("sparse_values_past_view.gltf", sparse(3, sparse_count=2),
     "{f}: " + ACC + " sparse indices: 2 elements of 4 bytes are out of bounds of bufferViews[0]")
case("accessor_offset_wraps.gltf",
     triangle(accessors=[{"bufferView": 0, "byteOffset": 18446744073709551604, "componentType": 5126,
                          "count": 3, "type": "VEC3"}]),
     "{f}: " + ACC + ": 3 elements of 12 bytes are out of bounds of bufferViews[0]")
case("view_offset_wraps.gltf",
     triangle(bufferViews=[{"buffer": 0, "byteOffset": 18446744073709551608, "byteLength": 36}]),
     "{f}: bufferViews[0]: is out of bounds of its buffer")
case("view_stride_huge.gltf",
     triangle(bufferViews=[{"buffer": 0, "byteLength": 36, "byteStride": 4611686018427387904}]),
     "{f}: Invalid `byteStride' value. `byteStride' must be the multiple of 4 : 4611686018427387904")
case("view_stride_over_252.gltf", triangle(bufferViews=[{"buffer": 0, "byteLength": 36, "byteStride": 256}]),
     "{f}: Invalid `byteStride' value. `byteStride' must be the multiple of 4 : 256")
case("count_2_28.gltf",
     triangle(accessors=[{"bufferView": 0, "componentType": 5126, "count": 1 << 28, "type": "VEC3"}]),
     "{f}: " + ACC + ": 268435456 elements of 12 bytes are out of bounds of bufferViews[0]")
case("count_2_31_no_view.gltf",
     triangle(accessors=[{"componentType": 5126, "count": 1 << 31, "type": "VEC3"}]),
     "{f}: " + ACC + ": count 2147483648 without a bufferView exceeds the 36 bytes of the file's buffers")
case("indices_count_wraps.gltf",
     triangle(meshes=[{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
              accessors=[{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"},
                         {"bufferView": 0, "componentType": 5125, "count": 18446744073709551615,
                          "type": "SCALAR"}]),
     "{f}: meshes[0].primitives[0]: brings the scene past 8388608 triangles, phonglab's limit")
case("glb_length_past_end.glb",
     b"glTF" + struct.pack("<III", 2, 1 << 30, 1 << 29) + b"JSON" + b"{}  ",
     "{f}: GLB header: declares 1073741824 bytes, the file has 24")
case("glb_chunk_past_end.glb",
     b"glTF" + struct.pack("<III", 2, 24, 4000) + b"JSON" + b"{}  ",
     "{f}: GLB chunk 0: declares 4000 bytes, past the end of the file")

# 2. Files outside the scene's folder (escape/ is the scene's folder; secret.bin lies beside it).
for name, uri, why in [
        ("escape/dotdot.gltf", "../secret.bin", "leaves the scene's folder"),
        ("escape/percent_dotdot.gltf", "..%2Fsecret.bin", "leaves the scene's folder"),
        ("escape/deep_dotdot.gltf", "sub/../../secret.bin", "leaves the scene's folder"),
        ("escape/file_scheme.gltf", "file:///etc/hostname", "is a URI with a scheme ('file:'), not a relative path"),
        ("escape/absolute.gltf", "/etc/hostname", "is an absolute path"),
        ("escape/percent_absolute.gltf", "%2Fetc%2Fhostname", "is an absolute path"),
        ("escape/only_in_cwd.gltf", "only_in_cwd.bin", "does not exist in the scene's folder"),
        ("escape/folder.gltf", ".", "is a folder, not a file"),
        ("escape/bad_escape.gltf", "a%zz.bin", "has a malformed percent escape"),
]:
    case(name, triangle(buffers=[{"byteLength": 36, "uri": uri}]),
         "{f}: buffers[0].uri: '" + uri + "' " + why)
case("escape/image_dotdot.gltf", triangle(images=[{"uri": "../secret.png"}]),
     "{f}: images[0].uri: '../secret.png' leaves the scene's folder")

# 2b. Images: sizes checked from the header before decoding, and references checked.
UVS = struct.pack("<6f", 0, 0, 1, 0, 0, 1)
TRIANGLE_UV = "data:application/octet-stream;base64," + base64.b64encode(TRIANGLE + UVS).decode()


def textured(image_uri, texture=0, source=0):
    """The triangle with texture coordinates and a base color texture whose image is image_uri."""
    return triangle(
        meshes=[{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "material": 0}]}],
        accessors=[{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"},
                   {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"}],
        bufferViews=[{"buffer": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 24}],
        buffers=[{"byteLength": 60, "uri": TRIANGLE_UV}],
        materials=[{"pbrMetallicRoughness": {"baseColorTexture": {"index": texture}}}],
        textures=[{"source": source}],
        images=[{"uri": image_uri}])


def data_uri(mime, payload):
    return "data:%s;base64,%s" % (mime, base64.b64encode(payload).decode())


def png_header(width, height):
    """A PNG signature and IHDR claiming width x height, then an empty IDAT and IEND."""
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xffffffff)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 6, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(b"\x00" * 64)) + chunk(b"IEND", b""))


# A baseline JPEG cut off after its frame header: the size reads, the pixels do not.
TRUNCATED_JPEG = (b"\xff\xd8" + b"\xff\xc0" + struct.pack(">HBHHB", 11, 8, 16, 16, 1) + b"\x01\x11\x00")
# A JPEG whose Huffman table counts 16 x 255 codes: stb_image 2.27 writes past its 256 (the fuzzer's find).
OVERFULL_DHT = (b"\xff\xd8" + b"\xff\xc4" + struct.pack(">H", 2 + 17) + b"\x00" + b"\xff" * 16 +
                b"\xff\xc0" + struct.pack(">HBHHB", 11, 8, 16, 16, 1) + b"\x01\x11\x00" + b"\xff\xd9")
case("texture_jpeg_huffman_overflow.gltf", textured(data_uri("image/jpeg", OVERFULL_DHT)),
     "{f}: images[0]: not a readable image (a JPEG Huffman table with more than 256 codes)")
LIMITS = " is outside phonglab's limits (1 to 16384 a side, at most 67108864 pixels)"
case("texture_png_100000.gltf", textured(data_uri("image/png", png_header(100000, 100000))),
     "{f}: images[0]: image size 100000x100000" + LIMITS)


def png(width, height, empty_data=False):
    """A whole PNG of width x height black RGBA pixels; optionally an empty IDAT chunk before the data."""
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xffffffff)
    rows = (b"\x00" + b"\x00" * (4 * width)) * height
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 6, 0, 0, 0)) +
            (chunk(b"IDAT", b"") if empty_data else b"") + chunk(b"IDAT", zlib.compress(rows, 9)) +
            chunk(b"IEND", b""))


# Third round: a 1-pixel-high texture wider than any device's image (lavapipe crashed on it), and the other way.
case("texture_png_65536x1.gltf", textured(data_uri("image/png", png(65536, 1))),
     "{f}: images[0]: image size 65536x1" + LIMITS)
case("texture_png_1x65536.gltf", textured(data_uri("image/png", png(1, 65536))),
     "{f}: images[0]: image size 1x65536" + LIMITS)
case("texture_png_more_than_its_bytes.gltf", textured(data_uri("image/png", png_header(8000, 8000))),
     "{f}: images[0]: PNG size 8000x8000 is more than its 69 bytes can hold compressed")
# A DHT segment with one byte left after its table: stb_image 2.27 reads the next table's counts from the
# following segment, unchecked (UBSan: index 257 out of bounds).
ONE_TABLE = b"\x00" + b"\x01" + b"\x00" * 15 + b"\x05"
DHT_CUT_SHORT = (b"\xff\xd8" + b"\xff\xc4" + struct.pack(">H", 2 + len(ONE_TABLE) + 1) + ONE_TABLE + b"\x11" +
                 b"\xff\xdb" + struct.pack(">H", 67) + b"\x00" + b"\xff" * 64 + b"\xff\xd9")
case("texture_jpeg_dht_cut_short.gltf", textured(data_uri("image/jpeg", DHT_CUT_SHORT)),
     "{f}: images[0]: not a readable image (a JPEG Huffman table is cut off by the end of its segment)")
# A DHT segment that claims more bytes than the file has: its counts were never checked.
DHT_PAST_END = b"\xff\xd8" + b"\xff\xc4" + struct.pack(">H", 0xffff) + b"\x00" + b"\xff" * 16
case("texture_jpeg_segment_past_end.gltf", textured(data_uri("image/jpeg", DHT_PAST_END)),
     "{f}: images[0]: not a readable image (a JPEG segment runs past the end of the file)")
# A texCoord of 1e300 was quoted as TEXCOORD_-2147483648 (an undefined float-to-int conversion).
TRANSFORM_1E300 = textured(data_uri("image/png", png(2, 2)))
TRANSFORM_1E300["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {
    "index": 0, "extensions": {"KHR_texture_transform": {"texCoord": 1e300}}}}}]
case("texture_transform_texcoord_1e300.gltf", TRANSFORM_1E300,
     "{f}: materials[0].pbrMetallicRoughness.baseColorTexture.extensions.KHR_texture_transform.texCoord: "
     "TEXCOORD_1e+300 is not 0 or 1")
# Texture coordinates and transforms past any integer (floor(u * width) overflowed a long long, and the GPU and
# the reference differed): refused at load, the element named, past phonglab's range of +-65536.
def transformed(transform, uvs=(0, 0, 1, 0, 0, 1)):
    """The textured triangle with a KHR_texture_transform on its base color and the coordinates `uvs`."""
    doc = textured(data_uri("image/png", png(2, 2)))
    doc["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {
        "index": 0, "extensions": {"KHR_texture_transform": transform}}}}]
    doc["buffers"] = [{"byteLength": 60,
                       "uri": data_uri("application/octet-stream", TRIANGLE + struct.pack("<6f", *uvs))}]
    return doc


RANGE = "is outside [-65536, 65536], phonglab's range for texture coordinates"
TRANSFORM = "{f}: materials[0].pbrMetallicRoughness.baseColorTexture.extensions.KHR_texture_transform."
case("texture_transform_offset_1e300.gltf", transformed({"offset": [1e300, 0]}),
     TRANSFORM + "offset[0]: 1e+300 " + RANGE)
case("texture_transform_scale_1e19.gltf", transformed({"scale": [1, 1e19]}), TRANSFORM + "scale[1]: 1e+19 " + RANGE)
case("texcoord_1e19.gltf", transformed({}, (0, 0, 1e19, 0, 0, 1)),  # 1e19 as a float is 9.9999999805064479e+18
     "{f}: meshes[0].primitives[0].attributes.TEXCOORD_0[1]: 9.9999999805064479e+18 " + RANGE)
case("texcoord_transformed_past_range.gltf", transformed({"scale": [65536, 1]}, (0, 0, 2, 0, 0, 1)),
     "{f}: meshes[0].primitives[0].attributes.TEXCOORD_0[1]: after KHR_texture_transform, 131072 " + RANGE)
# Integers past INT_MAX, which tinygltf keeps as int: texCoord 4294967297 read as 1, an index of 4294967296 as 0,
# a scale of 2^32 as 0, 4294967295 as -1. Refused as written, the element named.
INT32 = " is not in the range of a 32-bit integer (-2147483648 to 2147483647)"
WRAPPED_TEXCOORD = textured(data_uri("image/png", png(2, 2)))
WRAPPED_TEXCOORD["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0,
                                                                                "texCoord": 4294967297}}}]
case("int_texcoord_4294967297.gltf", WRAPPED_TEXCOORD,
     "{f}: materials[0].pbrMetallicRoughness.baseColorTexture.texCoord: 4294967297" + INT32)
case("int_texture_index_4294967296.gltf", textured(data_uri("image/png", png(2, 2)), texture=4294967296),
     "{f}: materials[0].pbrMetallicRoughness.baseColorTexture.index: 4294967296" + INT32)
case("int_transform_scale_2_32.gltf", transformed({"scale": [4294967296, 1]}),
     "{f}: materials[0].pbrMetallicRoughness.baseColorTexture.extensions.KHR_texture_transform.scale[0]: "
     "4294967296" + INT32)
case("int_mesh_4294967295.gltf", triangle(nodes=[{"mesh": 4294967295}]), "{f}: nodes[0].mesh: 4294967295" + INT32)
case("int_negative_past_int_min.gltf", triangle(scene=-2147483649), "{f}: scene: -2147483649" + INT32)
# A baseline scan whose component names Huffman tables 1, where only tables 0 are defined: stb_image 2.27
# decodes it with uninitialised tables and reads past their values.
SOF = b"\xff\xc0" + struct.pack(">HBHHB", 11, 8, 8, 8, 1) + b"\x01\x11\x00"
DHT_DC0_AC0 = (b"\xff\xc4" + struct.pack(">H", 2 + 2 * len(ONE_TABLE)) + ONE_TABLE + b"\x10" + ONE_TABLE[1:])
SOS_TABLES_1 = b"\xff\xda" + struct.pack(">HB", 8, 1) + b"\x01\x11" + b"\x00\x3f\x00"
UNDEFINED_TABLE = b"\xff\xd8" + SOF + DHT_DC0_AC0 + SOS_TABLES_1 + b"\x00" * 16 + b"\xff\xd9"
case("texture_jpeg_undefined_table.gltf", textured(data_uri("image/jpeg", UNDEFINED_TABLE)),
     "{f}: images[0]: not a readable image (a JPEG scan uses a Huffman table that is not defined)")
case("texture_jpeg_truncated.gltf", textured(data_uri("image/jpeg", TRUNCATED_JPEG)),
     "{f}: images[0]: not a readable image (expected marker)")
case("texture_not_an_image.gltf", textured(data_uri("image/gif", b"GIF89a" + b"\x00" * 32)),
     "{f}: images[0]: not a PNG or JPEG image phonglab can read")
case("texture_index_out_of_range.gltf", textured(data_uri("image/png", png_header(2, 2)), texture=5),
     "{f}: materials[0].pbrMetallicRoughness.baseColorTexture.index: texture does not exist")
case("texture_source_out_of_range.gltf", textured(data_uri("image/png", png_header(2, 2)), source=3),
     "{f}: textures[0].source: image does not exist")

# 3. Nesting that would overflow a stack.
deep_extras = "[" * 100000 + "]" * 100000
case("json_deep_extras.gltf",
     json.dumps(triangle(), indent=1)[:-2] + ',\n "extras": ' + deep_extras + "\n}\n",
     "{f}: JSON: nests arrays and objects deeper than 64 levels")

# 4. Not a tree.
doubled = [{"children": [i + 1, i + 1]} for i in range(63)] + [{"mesh": 0}]
case("children_doubled.gltf", triangle(nodes=doubled),
     "{f}: nodes[1]: is listed twice among the children of nodes[0]")
case("diamond.gltf",
     triangle(nodes=[{"children": [1, 2]}, {"children": [3]}, {"children": [3]}, {"mesh": 0}]),
     "{f}: nodes[3]: is the child of more than one parent (nodes[1] and nodes[2]); glTF requires a tree")
case("cycle.gltf", triangle(nodes=[{"children": [1]}, {"children": [0], "mesh": 0}]),
     "{f}: nodes[0]: is its own ancestor (a cycle)")
case("root_with_parent.gltf",
     triangle(scenes=[{"nodes": [0, 1]}], nodes=[{"children": [1]}, {"mesh": 0}]),
     "{f}: nodes[1]: is a root of the scene but the child of nodes[0]")
case("child_missing.gltf", triangle(nodes=[{"children": [7], "mesh": 0}]),
     "{f}: nodes[0].children: node 7 does not exist")

# 5. Not a scene at all.
case("not_json.gltf", "# a comment\n", "{f}: JSON: is not valid JSON (syntax error at byte 1)")
case("top_level_array.gltf", "[]\n", "{f}: JSON: the top level is not an object")
# Found by tools/scripts/dev/fuzz.sh scene: nlohmann's parser throws out_of_range (not parse_error) for this.
case("json_number_overflow.gltf", '{"asset": {"version": "2.0"}, "scenes": [{"extras": 1e3088}]}\n',
     "{f}: JSON: holds a number outside the range of a double")


# 6. OBJ: indices out of range, numbers that are not finite, a .mtl outside the folder.
TRI_OBJ = "v 0 0 0\nv 1 0 0\nv 0 1 0\n"
case("obj_index_out_of_range.obj", TRI_OBJ + "f 1 2 4\n",
     "{f}: group '' face 1: vertex index 4 is out of range 1..3")
case("obj_negative_index.obj", TRI_OBJ + "f -1 -2 -7\n",
     "{f}: group '' face 1: vertex index -3 is out of range 1..3")
case("obj_normal_out_of_range.obj", TRI_OBJ + "vn 0 0 1\nf 1//1 2//1 3//2\n",
     "{f}: group '' face 1: normal index 2 is out of range 1..1")
case("obj_infinite.obj", "v 1e999 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "{f}: v 1: is not finite")
case("escape/obj_mtl_dotdot.obj", "mtllib ../secret.mtl\n" + TRI_OBJ + "f 1 2 3\n",
     "{f}: mtllib '../secret.mtl' leaves the scene's folder")
case("escape/obj_mtl_absolute.obj", "mtllib /etc/hostname\n" + TRI_OBJ + "f 1 2 3\n",
     "{f}: mtllib '/etc/hostname' is an absolute path")
case("obj_negative_kd.obj", "mtllib negative_kd.mtl\nusemtl m\n" + TRI_OBJ + "f 1 2 3\n",
     "{f}: material 'm' Kd: component 1 is negative or not finite")
# Indices past INT_MAX, which tinyobjloader reads with atoi: quoted as written, not wrapped.
case("obj_index_past_int_max.obj", TRI_OBJ + "f 1 2 99999999999\n",
     "{f}: line 4: vertex index 99999999999 is out of range 1..3")
case("obj_normal_index_past_int_max.obj", TRI_OBJ + "vn 0 0 1\nf 1//1 2//1 3//-99999999999\n",
     "{f}: line 5: normal index -99999999999 is out of range 1..1")
# atoi skips a vertical tab that the scan's split does not: an index must start as a number.
case("obj_index_after_vertical_tab.obj", TRI_OBJ + "f \v4294967297 2 3\n",
     "{f}: line 4: vertex index '\\x0b4294967297' is not a number")
# vt past any integer, and map_Kd options that make the coordinates so; texture options tinyobjloader read
# as their defaults when they are not numbers.
case("obj_vt_1e18.obj", TRI_OBJ + "vt 0 0\nvt 1e18 0\nvt 0 1\nf 1/1 2/2 3/3\n",
     "{f}: vt 2: 9.9999998430674944e+17 is outside [-65536, 65536], phonglab's range for texture coordinates")  # 1e18 as a float
OPTION_CASES = [("obj_map_kd_offset_1e19", "map_Kd -o 1e19 0 0 white.png", "material 'm' map_Kd: a -o or -s "
                 "option of 9.9999999805064479e+18 is outside [-65536, 65536], phonglab's range for texture coordinates"),
                ("obj_map_kd_scale_past_range", "map_Kd -s 40000 1 1 white.png", "vt 2: after map_Kd's -o and -s, "
                 "-80000 is outside [-65536, 65536], phonglab's range for texture coordinates"),
                ("obj_bump_bm_nan", "bump -bm nan white.png",
                 "mtllib 'obj_bump_bm_nan.mtl': line 2: bump -bm 'nan' is not a finite number"),
                ("obj_bump_bm_inf", "bump -bm inf white.png",
                 "mtllib 'obj_bump_bm_inf.mtl': line 2: bump -bm 'inf' is not a finite number"),
                ("obj_bump_bm_abc", "bump -bm abc white.png",
                 "mtllib 'obj_bump_bm_abc.mtl': line 2: bump -bm 'abc' is not a finite number"),
                ("obj_map_kd_offset_nan", "map_Kd -o nan 0 0 white.png",
                 "mtllib 'obj_map_kd_offset_nan.mtl': line 2: map_Kd -o 'nan' is not a finite number"),
                ("obj_map_kd_scale_nan", "map_Kd -s 1 nan 1 white.png",
                 "mtllib 'obj_map_kd_scale_nan.mtl': line 2: map_Kd -s 'nan' is not a finite number")]
for stem, line, error in OPTION_CASES:
    case(stem + ".obj", "mtllib %s.mtl\nusemtl m\n" % stem + TRI_OBJ +
         "vt 0 0\nvt -2 0\nvt 0 1\nf 1/1 2/2 3/3\n", "{f}: " + error)
EXTRA_FILES = {"negative_kd.mtl": b"newmtl m\nKd 0.5 -1 0.5\n", "secret.mtl": b"newmtl m\nKd 1 0 0\n",
               "white.png": png(2, 2)}
EXTRA_FILES.update({stem + ".mtl": ("newmtl m\n" + line + "\n").encode() for stem, line, _ in OPTION_CASES})


def deep_chain(depth):
    """A legal hierarchy `depth` nodes deep; every 100th node moves its child by 100/depth along x, so the
    triangle at the end sits at x = 1, in front of a camera at (1, 0, 4)."""
    nodes = [{"children": [i + 1]} for i in range(depth - 1)]
    for i in range(0, depth - 1, 100):
        nodes[i]["translation"] = [100.0 / depth, 0, 0]
    nodes.append({"mesh": 0})
    nodes.append({"camera": 0, "translation": [1, 0, 4]})
    doc = triangle(nodes=nodes, scenes=[{"nodes": [0, depth]}],
                   cameras=[{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1, "zfar": 100}}])
    return doc


# Found by tools/scripts/dev/fuzz.sh obj: tinyobjloader casts a `vw` weight's joint id to int unchecked (UB for 2.4e24);
# and again behind a carriage return, which tinyobjloader also ends a line at.
LEGAL = [("deep_chain_10000.gltf", deep_chain(10000)),
         ("obj_vw_huge.obj", TRI_OBJ + "vw 1 2.4e24 1\nf 1 2 3\n"),
         ("obj_vw_after_cr.obj", TRI_OBJ.replace("\n", "\r") + "vw 1e980\rf 1 2 3\r\n"),
         # an empty IDAT chunk is legal PNG (stb_image handed memcpy a null pointer for it: UBSan)
         ("texture_png_empty_idat.gltf", textured(data_uri("image/png", png(2, 2, empty_data=True)))),
         # the same with junk after IEND that claims a 2 GiB chunk: the copy without empty IDATs stops at IEND
         ("texture_png_empty_idat_junk_after_end.gltf",
          textured(data_uri("image/png", png(2, 2, empty_data=True) + b"\x7f\xff\xff\xff" + b"junk" * 2)))]


def render(doc):
    if isinstance(doc, bytes):
        return doc
    if isinstance(doc, str):
        return doc.encode()
    return (json.dumps(doc, separators=(",", ":")) + "\n").encode()


def expected_text():
    lines = ["# hostile file<TAB>the one line phonglab must print after 'phonglab: ' (tests/test_hostile.py)"]
    for name, _, error in CASES:
        lines.append(name + "\t" + error)
    return "\n".join(lines) + "\n"


def outputs():
    files = {name: render(doc) for name, doc, _ in CASES}
    files.update({name: render(doc) for name, doc in LEGAL})
    files.update(EXTRA_FILES)
    files["secret.bin"] = TRIANGLE
    files["only_in_cwd.bin"] = TRIANGLE
    files["escape/sub/.keep"] = b""
    files["expected.txt"] = expected_text().encode()
    return files


def main():
    check = "--check" in sys.argv[1:]
    stale = []
    for name, data in outputs().items():
        path = HERE / name
        if check:
            if not path.exists() or path.read_bytes() != data:
                stale.append(name)
        else:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(data)
    if stale:
        print("tests/hostile is stale; run python3 tests/hostile/make_hostile.py: " + ", ".join(stale))
        return 1
    print(("checked " if check else "wrote ") + str(len(outputs())) + " files")
    return 0


if __name__ == "__main__":
    sys.exit(main())
