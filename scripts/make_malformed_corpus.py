#!/usr/bin/env python3
"""Writes tests/data/malformed/: small malformed mesh files of every format, each of which skullcut must refuse with
an IoError naming the file (tests/engine/mesh_io_test.cpp), and tests/fuzz/seeds/: small valid files that seed the
fuzzers (scripts/fuzz.sh). Deterministic: running it again gives the same bytes.

Usage: python3 scripts/make_malformed_corpus.py   (from anywhere; paths are relative to the repository)
"""

import base64
import json
import os
import random
import struct

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MALFORMED = os.path.join(ROOT, "tests", "data", "malformed")
SEEDS = os.path.join(ROOT, "tests", "fuzz", "seeds")

rng = random.Random(20240501)
written = {}


def put(name, data, why):
    if isinstance(data, str):
        data = data.encode()
    written[name] = why
    with open(os.path.join(MALFORMED, name), "wb") as f:
        f.write(data)


def noise(n):
    return bytes(rng.randrange(256) for _ in range(n))


# A tetrahedron, outward oriented.
TET_V = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)]
TET_F = [(0, 2, 1), (0, 1, 3), (1, 2, 3), (0, 3, 2)]


def stl_binary(tris, header=b"malformed corpus", declared=None):
    out = header.ljust(80, b" ")[:80]
    out += struct.pack("<I", len(tris) if declared is None else declared)
    for t in tris:
        out += struct.pack("<3f", 0, 0, 0)
        for p in t:
            out += struct.pack("<3f", *p)
        out += b"\0\0"
    return out


def tet_tris():
    return [[TET_V[i] for i in f] for f in TET_F]


def stl_ascii(tris):
    s = "solid tet\n"
    for t in tris:
        s += " facet normal 0 0 0\n  outer loop\n"
        for p in t:
            s += "   vertex %s %s %s\n" % p
        s += "  endloop\n endfacet\n"
    return s + "endsolid tet\n"


def obj(verts, faces):
    s = "".join("v %s %s %s\n" % v for v in verts)
    return s + "".join("f " + " ".join(str(i) for i in f) + "\n" for f in faces)


def ply_header(fmt, nv, nf, vtype="float", count="uchar", index="int", extra=""):
    return ("ply\nformat %s 1.0\nelement vertex %d\nproperty %s x\nproperty %s y\nproperty %s z\n%s"
            "element face %d\nproperty list %s %s vertex_indices\nend_header\n" %
            (fmt, nv, vtype, vtype, vtype, extra, nf, count, index))


def ply_binary(verts, faces, big=False, declared_v=None, declared_f=None):
    e = ">" if big else "<"
    h = ply_header("binary_big_endian" if big else "binary_little_endian",
                   len(verts) if declared_v is None else declared_v, len(faces) if declared_f is None else declared_f)
    body = b"".join(struct.pack(e + "3f", *v) for v in verts)
    body += b"".join(struct.pack(e + "B", len(f)) + struct.pack(e + "%di" % len(f), *f) for f in faces)
    return h.encode() + body


def ply_ascii(verts, faces, declared_v=None):
    h = ply_header("ascii", len(verts) if declared_v is None else declared_v, len(faces))
    return h + "".join("%s %s %s\n" % v for v in verts) + "".join(
        "%d %s\n" % (len(f), " ".join(str(i) for i in f)) for f in faces)


def off(verts, faces, counts=None):
    c = counts or (len(verts), len(faces), 0)
    return "OFF\n%s %s %s\n" % c + "".join("%s %s %s\n" % v for v in verts) + "".join(
        "%d %s\n" % (len(f), " ".join(str(i) for i in f)) for f in faces)


def gltf_parts(positions=None, indices=None):
    positions = positions if positions is not None else TET_V
    indices = indices if indices is not None else [i for f in TET_F for i in f]
    pos = b"".join(struct.pack("<3f", *p) for p in positions)
    idx = b"".join(struct.pack("<I", i) for i in indices)
    data = pos + idx
    doc = {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "mode": 4}]}],
        "buffers": [{"byteLength": len(data)}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": len(pos)},
            {"buffer": 0, "byteOffset": len(pos), "byteLength": len(idx)},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "type": "VEC3", "count": len(positions),
             "min": [0, 0, 0], "max": [1, 1, 1]},
            {"bufferView": 1, "componentType": 5125, "type": "SCALAR", "count": len(indices)},
        ],
    }
    return doc, data


def gltf_text(doc, data):
    doc = json.loads(json.dumps(doc))
    doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(data).decode()
    return json.dumps(doc)


def glb(doc, data, bin_length=None, total=None):
    j = json.dumps(doc).encode()
    j += b" " * (-len(j) % 4)
    data += b"\0" * (-len(data) % 4)
    body = struct.pack("<II", len(j), 0x4E4F534A) + j
    body += struct.pack("<II", len(data) if bin_length is None else bin_length, 0x004E4942) + data
    length = 12 + len(body) if total is None else total
    return struct.pack("<III", 0x46546C67, 2, length) + body


def main():
    os.makedirs(MALFORMED, exist_ok=True)
    for f in os.listdir(MALFORMED):
        os.remove(os.path.join(MALFORMED, f))
    nan, inf = float("nan"), float("inf")
    tris = tet_tris()

    # --- STL
    put("stl_empty.stl", b"", "zero bytes")
    put("stl_binary_truncated.stl", stl_binary(tris)[:-30], "last triangle cut short")
    put("stl_binary_4billion.stl", stl_binary(tris, declared=0xFFFFFFFF), "header claims 4294967295 triangles")
    put("stl_binary_count_too_small.stl", stl_binary(tris, declared=2), "declares 2 triangles, holds 4")
    put("stl_binary_nan.stl", stl_binary([[(nan, 0, 0), (1, 0, 0), (0, 1, 0)]]), "NaN coordinate")
    put("stl_binary_inf.stl", stl_binary([[(0, 0, 0), (inf, 0, 0), (0, 1, 0)]]), "infinite coordinate")
    put("stl_short_header.stl", noise(50), "shorter than the 84-byte header")
    put("stl_random_bytes.stl", noise(1000), "random bytes, size not 84 + 50 n")
    put("stl_solid_then_random.stl", b"solid x\n" + noise(500), "'solid' then garbage")
    put("stl_solid_binary_truncated.stl", stl_binary(tris, header=b"solid but binary")[:-7],
        "binary with a 'solid' header, truncated: neither valid binary nor ASCII")
    a = stl_ascii(tris)
    put("stl_ascii_truncated.stl", a[: len(a) // 2], "ASCII cut in the middle of a facet")
    put("stl_ascii_no_endsolid.stl", a.replace("endsolid tet\n", ""), "no endsolid")
    put("stl_ascii_bad_number.stl", a.replace("vertex 1.0 0.0 0.0", "vertex 1.0 0.0 zero", 1), "non-number")
    put("stl_ascii_nan.stl", a.replace("vertex 0.0 0.0 1.0", "vertex nan 0.0 1.0", 1), "NaN coordinate")
    put("stl_ascii_inf.stl", a.replace("vertex 0.0 0.0 1.0", "vertex 0.0 -inf 1.0", 1), "infinite coordinate")
    put("stl_ascii_four_vertices.stl",
        a.replace("  endloop", "   vertex 0 0 0\n  endloop", 1), "a facet with 4 vertices")
    put("stl_ascii_overflow.stl", a.replace("vertex 1.0 0.0 0.0", "vertex 1e999 0.0 0.0", 1),
        "number beyond double range")

    # --- OBJ
    put("obj_empty.obj", b"", "zero bytes")
    put("obj_comments_only.obj", "# nothing here\n# at all\n", "no v or f lines")
    put("obj_random_bytes.obj", noise(800), "random bytes")
    put("obj_index_out_of_range.obj", obj(TET_V, [(1, 2, 5)]), "index 5 of 4 vertices")
    put("obj_index_zero.obj", obj(TET_V, [(0, 1, 2)]), "index 0")
    put("obj_negative_out_of_range.obj", obj(TET_V, [(-1, -2, -5)]), "relative index before the first vertex")
    put("obj_huge_index.obj", obj(TET_V, [(1, 2, 99999999999999999999)]), "index beyond int64")
    put("obj_index_beyond_uint32.obj", obj(TET_V, [(1, 2, 5000000000)]), "index beyond uint32")
    put("obj_nan.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "NaN coordinate")
    put("obj_inf.obj", "v 0 0 0\nv inf 0 0\nv 0 1 0\nf 1 2 3\n", "infinite coordinate")
    put("obj_overflow.obj", "v 0 0 0\nv 1e400 0 0\nv 0 1 0\nf 1 2 3\n", "number beyond double range")
    put("obj_bad_number.obj", "v 0 0 0\nv 1 0 abc\nv 0 1 0\nf 1 2 3\n", "non-number")
    put("obj_too_few_coordinates.obj", "v 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "vertex with 2 coordinates")
    put("obj_face_two_vertices.obj", obj(TET_V, [(1, 2)]), "face with 2 vertices")
    put("obj_bad_index.obj", obj(TET_V, []) + "f 1 2 x/1\n", "non-number index")
    put("obj_truncated.obj", obj(TET_V, [(a + 1, b + 1, c + 1) for a, b, c in TET_F])[:-3],
        "file cut inside the last face line (2 corners left)")

    # --- PLY
    good_b = ply_binary(TET_V, TET_F)
    good_a = ply_ascii(TET_V, TET_F)
    put("ply_empty.ply", b"", "zero bytes")
    put("ply_no_magic.ply", good_a[3:], "missing 'ply' line")
    put("ply_no_end_header.ply", good_a.split("end_header")[0], "header never ends")
    put("ply_bad_format.ply", good_a.replace("ascii", "binary_middle_endian"), "unknown format")
    put("ply_no_format.ply", good_a.replace("format ascii 1.0\n", ""), "no format line")
    put("ply_unknown_type.ply", good_a.replace("property float x", "property float128 x"), "unknown type")
    put("ply_missing_x.ply", good_a.replace("property float x\n", "property float w\n"), "no x property")
    put("ply_no_vertex_element.ply", "ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int vertex_indices\n"
        "end_header\n", "no vertex element")
    put("ply_negative_count.ply", ply_ascii(TET_V, TET_F, declared_v=-3), "element vertex -3")
    put("ply_enormous_vertex_count.ply", ply_binary(TET_V, TET_F, declared_v=4000000000), "4e9 vertices in 100 bytes")
    put("ply_enormous_face_count.ply", ply_binary(TET_V, TET_F, declared_f=2 ** 62), "2^62 faces")
    put("ply_element_without_properties.ply",
        good_b.replace(b"end_header", b"element nothing 4000000000\nend_header"), "element without properties")
    put("ply_truncated_binary.ply", good_b[:-5], "binary body cut short")
    put("ply_truncated_big_endian.ply", ply_binary(TET_V, TET_F, big=True)[:-9], "big endian body cut short")
    put("ply_truncated_ascii.ply", good_a[: good_a.index("end_header") + 11 + 20], "ASCII body cut short")
    put("ply_index_out_of_range_ascii.ply", ply_ascii(TET_V, [(0, 1, 7)]), "index 7 of 4 vertices")
    put("ply_index_out_of_range_binary.ply", ply_binary(TET_V, [(0, 1, 4)]), "index 4 of 4 vertices")
    put("ply_negative_index.ply", ply_ascii(TET_V, [(0, -1, 2)]), "index -1")
    put("ply_nan_binary.ply", ply_binary([(nan, 0, 0)] + TET_V[1:], TET_F), "NaN coordinate")
    put("ply_inf_ascii.ply", ply_ascii([(0, 0, 0), (1, 0, 0), (0, inf, 0), (0, 0, 1)], TET_F), "infinite coordinate")
    put("ply_face_two_vertices.ply", ply_ascii(TET_V, [(0, 1)]), "face with 2 vertices")
    put("ply_list_count_too_big.ply",
        ply_header("binary_little_endian", 4, 1).encode() + b"".join(struct.pack("<3f", *v) for v in TET_V) +
        struct.pack("<B", 255) + struct.pack("<3i", 0, 1, 2), "list count 255 with 3 indices present")
    put("ply_int_count_negative.ply",
        ply_header("binary_little_endian", 4, 1, count="int").encode() +
        b"".join(struct.pack("<3f", *v) for v in TET_V) + struct.pack("<i", -5) + struct.pack("<3i", 0, 1, 2),
        "negative list count")
    put("ply_float_list_count.ply", good_a.replace("list uchar int", "list float int"), "list count of type float")
    put("ply_ascii_float_index.ply", ply_ascii(TET_V, []).replace("element face 0", "element face 1") + "3 0 1.5 2\n",
        "non-integer index")
    put("ply_random_bytes.ply", b"ply\n" + noise(600), "'ply' then garbage")

    # --- OFF
    put("off_empty.off", b"", "zero bytes")
    put("off_no_header.off", off(TET_V, TET_F)[4:], "counts without OFF keyword")
    put("off_enormous_counts.off", "OFF\n1000000000 1000000000 0\n0 0 0\n", "1e9 vertices in 30 bytes")
    put("off_negative_counts.off", "OFF\n-4 -4 0\n", "negative counts")
    put("off_vertex_count_beyond_uint32.off", "OFF\n5000000000 0 0\n", "5e9 vertices")
    put("off_truncated.off", off(TET_V, TET_F)[:-12], "last faces missing")
    put("off_index_out_of_range.off", off(TET_V, [(0, 1, 4)]), "index 4 of 4 vertices")
    put("off_negative_index.off", off(TET_V, [(0, -1, 2)]), "index -1")
    put("off_nan.off", off([(0, 0, 0), (nan, 0, 0), (0, 1, 0), (0, 0, 1)], TET_F), "NaN coordinate")
    put("off_inf.off", off([(0, 0, 0), (1, 0, 0), (0, 1, -inf), (0, 0, 1)], TET_F), "infinite coordinate")
    put("off_face_too_few.off", off(TET_V, [(0, 1)]), "face with 2 vertices")
    put("off_face_count_huge.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n2000000000 0 1 2\n",
        "face declaring 2e9 vertices")
    put("off_bad_number.off", off(TET_V, TET_F).replace("1.0 0.0 0.0", "1.0 zero 0.0", 1), "non-number")
    put("off_binary.off", b"OFF BINARY\n" + struct.pack(">3i", 4, 4, 0) + noise(40), "binary OFF")
    put("off_4d.off", "4OFF\n1 0 0\n0 0 0 0\n", "4D OFF")
    put("off_random_bytes.off", noise(700), "random bytes")
    put("off_missing_edge_count.off", "OFF\n4 4", "header cut short")

    # --- glTF / GLB
    doc, data = gltf_parts()
    put("gltf_empty.gltf", b"", "zero bytes")
    put("gltf_not_json.gltf", "this is not { json", "not JSON")
    put("gltf_random_bytes.gltf", noise(500), "random bytes")
    put("gltf_json_array.gltf", "[1, 2, 3]", "root is not an object")
    put("gltf_deep_nesting.gltf", '{"asset":{"version":"2.0"},"extras":' + "[" * 100000 + "]" * 100000 + "}",
        "nesting 100000 deep")
    put("gltf_missing_asset.gltf", json.dumps({"meshes": []}), "no asset")
    d = json.loads(json.dumps(doc))
    d["accessors"][0]["count"] = 1000000
    put("gltf_accessor_beyond_view.gltf", gltf_text(d, data), "accessor count beyond its buffer view")
    d = json.loads(json.dumps(doc))
    d["bufferViews"][1]["byteOffset"] = 4000
    put("gltf_view_beyond_buffer.gltf", gltf_text(d, data), "buffer view beyond its buffer")
    d = json.loads(json.dumps(doc))
    d["accessors"][0]["bufferView"] = 7
    put("gltf_missing_view.gltf", gltf_text(d, data), "accessor refers to buffer view 7")
    put("gltf_index_out_of_range.gltf", gltf_text(*gltf_parts(indices=[0, 1, 9])), "index 9 of 4 vertices")
    put("gltf_nan_position.gltf", gltf_text(*gltf_parts(positions=[(nan, 0, 0)] + TET_V[1:])), "NaN coordinate")
    d = json.loads(json.dumps(doc))
    d["nodes"] = [{"mesh": 0, "children": [1]}, {"children": [0]}]
    put("gltf_node_cycle.gltf", gltf_text(d, data), "nodes in a cycle")
    d = json.loads(json.dumps(doc))
    d["nodes"] = [{"mesh": 3}]
    put("gltf_missing_mesh.gltf", gltf_text(d, data), "node refers to mesh 3")
    d = json.loads(json.dumps(doc))
    d["scene"] = 5
    put("gltf_missing_scene.gltf", gltf_text(d, data), "default scene 5 of 1")
    d = json.loads(json.dumps(doc))
    d["accessors"][0]["type"] = "VEC2"
    put("gltf_position_vec2.gltf", gltf_text(d, data), "POSITION is VEC2")
    put("gltf_index_count_not_triple.gltf", gltf_text(*gltf_parts(indices=[0, 1, 2, 0, 1])), "5 indices for triangles")
    d = json.loads(json.dumps(doc))
    d["buffers"][0]["byteLength"] = len(data) + 100
    put("gltf_buffer_length_mismatch.gltf", gltf_text(d, data), "byteLength larger than the data")
    d = json.loads(json.dumps(doc))
    d["buffers"][0]["uri"] = "missing.bin"
    put("gltf_external_buffer_missing.gltf", json.dumps(d), "external buffer that does not exist")
    d = json.loads(json.dumps(doc))
    d["nodes"] = [{"mesh": 0, "matrix": [1, 0, 0]}]
    put("gltf_bad_matrix.gltf", gltf_text(d, data), "matrix with 3 numbers")
    put("glb_empty.glb", b"", "zero bytes")
    good_glb = glb(doc, data)
    put("glb_bad_magic.glb", b"gLTF" + good_glb[4:], "wrong magic")
    put("glb_version_1.glb", good_glb[:4] + struct.pack("<I", 1) + good_glb[8:], "version 1")
    put("glb_truncated.glb", good_glb[:-20], "declared length beyond the file")
    put("glb_short.glb", good_glb[:15], "shorter than the header")
    put("glb_bin_chunk_overflow.glb", glb(doc, data, bin_length=len(data) + 8 + (-len(data) % 4)),
        "BIN chunk declared 8 bytes longer than the file (tinygltf would read past the end)")
    put("glb_json_chunk_overflow.glb", good_glb[:12] + struct.pack("<I", 0xFFFFFFF0) + good_glb[16:],
        "JSON chunk length beyond the file")
    put("glb_random_bytes.glb", b"glTF" + noise(400), "magic then garbage")
    put("glb_buffer_larger_than_bin.glb",
        glb(dict(doc, buffers=[{"byteLength": len(data) + 64}]), data), "buffer byteLength beyond the BIN chunk")

    with open(os.path.join(MALFORMED, "README.md"), "w") as f:
        f.write("# Malformed mesh files\n\nGenerated by `scripts/make_malformed_corpus.py`; each must be refused with "
                "an IoError naming the file\n(tests/engine/mesh_io_test.cpp, `MeshIoMalformed`). They also seed the "
                "fuzzers (scripts/fuzz.sh).\n\n")
        for name in sorted(written):
            f.write("- `%s`: %s\n" % (name, written[name]))

    # --- Valid seeds for the fuzzers, one folder per loader.
    seeds = {
        "stl": {"tet.stl": stl_binary(tris), "tet_ascii.stl": stl_ascii(tris).encode()},
        "obj": {"tet.obj": ("# tet\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvn 0 0 1\nvt 0 0\n"
                            "f 1/1/1 3/1/1 2/1/1\nf 1//1 2//1 4//1\nf -3 -2 -1\nf 1 4 3\n").encode()},
        "ply": {"tet.ply": ply_binary(TET_V, TET_F), "tet_ascii.ply": ply_ascii(TET_V, TET_F).encode(),
                "tet_be.ply": ply_binary(TET_V, TET_F, big=True)},
        "off": {"tet.off": off(TET_V, TET_F).encode(),
                "tet_coff.off": b"COFF\n# c\n4 4 0\n0 0 0 1 0 0 1\n1 0 0 0 1 0 1\n0 1 0 0 0 1 1\n0 0 1 1 1 1 1\n"
                                b"3 0 2 1 255 0 0\n3 0 1 3\n3 1 2 3\n3 0 3 2\n"},
        "gltf": {"tet.gltf": gltf_text(doc, data).encode()},
        "glb": {"tet.glb": good_glb},
    }
    for fmt, files in seeds.items():
        d = os.path.join(SEEDS, fmt)
        os.makedirs(d, exist_ok=True)
        for name, data_ in files.items():
            with open(os.path.join(d, name), "wb") as f:
                f.write(data_)
    print("wrote %d malformed files to %s and fuzz seeds to %s" % (len(written), MALFORMED, SEEDS))


if __name__ == "__main__":
    main()
