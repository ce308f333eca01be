#!/usr/bin/python3
"""Writes the fuzz targets' seed corpora (fuzz/corpus/<target>/) from the bundled data: small inputs that each
reach a parser's success path, so that mutations explore its fields rather than its first check.

Usage: /usr/bin/python3 fuzz/make_seeds.py [--models DIR]
  --models DIR: the learned-model blobs written by `fuzz_model_blob -write_seeds=DIR` ... see docs/fuzzing.md;
                without it the model seeds already in fuzz/corpus are kept.
Deterministic: the same data give the same bytes.
"""
import argparse
import json
import pathlib
import struct
import zlib

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
CORPUS = ROOT / "fuzz" / "corpus"
SEP = b"\n--tipgrasp-fuzz-part--\n"


def put(target, name, data):
    d = CORPUS / target
    d.mkdir(parents=True, exist_ok=True)
    (d / name).write_bytes(data if isinstance(data, bytes) else data.encode())


# ---- PCD: a 16 x 12 patch of a real Kinect frame (tests/data/real), NaNs kept --------------------------------
def lzf_decompress(src, size):
    out = bytearray()
    i = 0
    while i < len(src):
        ctrl = src[i]
        i += 1
        if ctrl < 32:
            out += src[i:i + ctrl + 1]
            i += ctrl + 1
        else:
            length = ctrl >> 5
            if length == 7:
                length += src[i]
                i += 1
            ref = len(out) - ((ctrl & 0x1F) << 8) - src[i] - 1
            i += 1
            for _ in range(length + 2):
                out.append(out[ref])
                ref += 1
    assert len(out) == size
    return bytes(out)


def lzf_literals(data):  # a valid LZF stream of literal runs only
    out = bytearray()
    for k in range(0, len(data), 32):
        chunk = data[k:k + 32]
        out.append(len(chunk) - 1)
        out += chunk
    return bytes(out)


def real_patch(w=16, h=12):
    raw = (ROOT / "tests/data/real/frame_20121214T142256.068683.pcd").read_bytes()
    head, body = raw.split(b"DATA binary_compressed\n", 1)
    width = int(head.split(b"WIDTH ")[1].split()[0])
    height = int(head.split(b"HEIGHT ")[1].split()[0])
    comp, size = struct.unpack("<II", body[:8])
    soa = lzf_decompress(body[8:8 + comp], size)
    n = width * height
    x, y, z = (np.frombuffer(soa, "<f4", n, 4 * n * k).reshape(height, width) for k in range(3))
    rgba = np.frombuffer(soa, "<u4", n, 12 * n).reshape(height, width)
    r0, c0 = 200, 300  # the table and an object's edge, with a few NaNs
    sl = (slice(r0, r0 + h), slice(c0, c0 + w))
    return x[sl].ravel(), y[sl].ravel(), z[sl].ravel(), rgba[sl].ravel(), w, h


def pcd_header(fields, sizes, types, w, h, data):
    return ("# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS %s\nSIZE %s\nTYPE %s\nCOUNT %s\n"
            "WIDTH %d\nHEIGHT %d\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS %d\nDATA %s\n" %
            (" ".join(fields), " ".join(map(str, sizes)), " ".join(types), " ".join("1" * len(fields)), w, h,
             w * h, data)).encode()


def cloud_seeds():
    x, y, z, rgba, w, h = real_patch()
    xyz = np.stack([x, y, z], 1)
    lines = "".join("%s %s %s %d\n" % (a, b, c, d) for (a, b, c), d in zip(xyz.tolist(), rgba.tolist()))
    put("cloud_file", "organized_ascii.pcd",
        pcd_header("x y z rgba".split(), [4] * 4, "F F F U".split(), w, h, "ascii") + lines.encode())
    rec = np.zeros(w * h, dtype=[("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("rgba", "<u4")])
    rec["x"], rec["y"], rec["z"], rec["rgba"] = x, y, z, rgba
    put("cloud_file", "organized_binary.pcd",
        pcd_header("x y z rgba".split(), [4] * 4, "F F F U".split(), w, h, "binary") + rec.tobytes())
    soa = x.astype("<f4").tobytes() + y.astype("<f4").tobytes() + z.astype("<f4").tobytes() + \
        rgba.astype("<u4").tobytes()
    comp = lzf_literals(soa)
    put("cloud_file", "organized_binary_compressed.pcd",
        pcd_header("x y z rgba".split(), [4] * 4, "F F F U".split(), w, h, "binary_compressed") +
        struct.pack("<II", len(comp), len(soa)) + comp)
    finite = xyz[np.isfinite(xyz).all(1)][:40]
    put("cloud_file", "unorganized_xyz_ascii.pcd",
        pcd_header("x y z".split(), [4] * 3, "F F F".split(), len(finite), 1, "ascii") +
        "".join("%s %s %s\n" % tuple(p) for p in finite.tolist()).encode())
    ply = "ply\nformat ascii 1.0\nelement vertex %d\nproperty float x\nproperty float y\nproperty float z\n" \
          "end_header\n" % len(finite)
    put("cloud_file", "xyz_ascii.ply", ply + "".join("%s %s %s\n" % tuple(p) for p in finite.tolist()))
    plyb = ("ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty float x\nproperty float y\n"
            "property float z\nend_header\n" % len(finite)).encode()
    put("cloud_file", "xyz_binary.ply", plyb + finite.astype("<f4").tobytes())


# ---- meshes: the first byte chooses STL (0), OBJ (1), PLY (2) -------------------------------------------------
def box(half=(0.03, 0.02, 0.05)):
    v = np.array([[sx * half[0], sy * half[1], sz * half[2]] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    f = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                  [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])
    return v, f


def mesh_seeds():
    raw = (ROOT / "datasets/objects/cheezit.stl").read_bytes()
    tris = raw[84:84 + 50 * 24]  # 24 of the cereal box's triangles (metres)
    put("mesh_file", "cheezit_part_binary.stl", b"\0" + raw[:80] + struct.pack("<I", 24) + tris)
    v, f = box()
    ascii_stl = "solid box\n"
    for t in f:
        a, b, c = v[t]
        n = np.cross(b - a, c - a)
        n /= np.linalg.norm(n)
        ascii_stl += "facet normal %g %g %g\n outer loop\n" % tuple(n)
        ascii_stl += "".join("  vertex %g %g %g\n" % tuple(p) for p in (a, b, c))
        ascii_stl += " endloop\nendfacet\n"
    put("mesh_file", "box_ascii.stl", b"\0" + (ascii_stl + "endsolid box\n").encode())
    obj = "".join("v %g %g %g\n" % tuple(p) for p in v) + "".join("f %d %d %d\n" % tuple(t + 1) for t in f)
    put("mesh_file", "box.obj", b"\1" + obj.encode())
    ply = "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\n" \
          "element face 12\nproperty list uchar int vertex_indices\nend_header\n"
    ply += "".join("%g %g %g\n" % tuple(p) for p in v) + "".join("3 %d %d %d\n" % tuple(t) for t in f)
    put("mesh_file", "box_ascii.ply", b"\2" + ply.encode())
    # A cloud with normals (no faces): fromFile's point-cloud fallback; the rivella's first 64 vertices.
    raw = (ROOT / "datasets/objects/rivella.ply").read_bytes()
    head, body = raw.split(b"end_header\n", 1)
    verts = np.frombuffer(body, "<f4,<f4,<f4,<f4,<f4,<f4,<i4", 64)
    plyb = ("ply\nformat binary_little_endian 1.0\nelement vertex 64\nproperty float x\nproperty float y\n"
            "property float z\nproperty float nx\nproperty float ny\nproperty float nz\nproperty int flags\n"
            "end_header\n").encode()
    put("mesh_file", "rivella_points_binary.ply", b"\2" + plyb + verts.tobytes())


# ---- hands, contacts, cells, requests -------------------------------------------------------------------------
def text_seeds():
    sdh = ROOT / "datasets/hands/sdh"
    put("hand_urdf", "sdh", (sdh / "sdh.urdf").read_bytes() + SEP + (sdh / "sdh.hand.json").read_bytes())
    ff = ROOT / "tests/data/hands/four_finger"
    put("hand_urdf", "four_finger",
        (ff / "four_finger.urdf").read_bytes() + SEP + (ff / "four_finger.hand.json").read_bytes())
    tri = {"contacts": [{"p": [0.03, 0, 0], "n": [-1, 0, 0]}, {"p": [-0.03, 0.01, 0], "n": [1, 0, 0]},
                        {"p": [-0.03, -0.01, 0.0], "n": [1, 0, 0]}], "com": [0, 0, 0]}
    put("contacts_json", "three_fingers.json", json.dumps(tri))
    four = {"contacts": tri["contacts"] + [{"p": [0, 0, 0.05], "n": [0, 0, -1]}], "com": [0, 0, 0.01]}
    put("contacts_json", "four_fingers.json", json.dumps(four))
    put("contacts_json", "parallel_no_closure.json",
        json.dumps({"contacts": tri["contacts"][:1] + [{"p": [0.03, 0.02, 0], "n": [-1, 0, 0]}], "com": [0, 0, 0]}))
    put("cell_file", "kr5_table.json", (ROOT / "datasets/cells/kr5_table.json").read_bytes())
    cell = json.loads((ROOT / "datasets/cells/kr5_table.json").read_text())
    for k in ("camera", "obstacles", "placement", "units", "frames"):
        cell.pop(k, None)
    put("cell_file", "kr5_minimal.json", json.dumps(cell))
    requests = {
        "plan_named": b"\0" + json.dumps({"object": "box", "seed": 3, "time_limit": 0.5}).encode(),
        "plan_many": b"\0" + json.dumps({"object": "ball", "grasps": 5, "threads": 2, "budget_s": 2,
                                         "heuristic": "kdtree", "alpha": 0.5, "record": True}).encode(),
        "plan_mesh": b"\0" + json.dumps({"mesh": {"vertices": box()[0].tolist(), "triangles": box()[1].tolist()},
                                         "unit": "m", "name": "brick"}).encode(),
        "plan_cloud": b"\0" + json.dumps({"cloud": {"points": [[0, 0, 0], [0.01, 0, 0], [0, 0.01, 0]],
                                                    "normals": [[0, 0, 1], [0, 0, 1], [0, 0, 1]]},
                                          "unit": "cm"}).encode(),
        "plan_cloud_file": b"\0" + json.dumps({"cloud": "scene.pcd", "hand": "sdh"}).encode(),
        "execute": b"\1" + json.dumps({"object": "jug", "pose": [0.0, 0.05, 1.2], "max_trials": 2,
                                       "seed": 7}).encode(),
        "record": b"\2" + json.dumps({"object": "box", "grasp": {
            "q": [0.1, -0.2, 0.3, 0.1, 0.2, -0.3, 0.1], "q1": 0.12, "epsilon_cm": 0.3,
            "contacts": tri["contacts"]}, "outcome": "succeeded"}).encode(),
    }
    for name, body in requests.items():
        put("service_request", name, body)


# ---- a recording: 8 x 6 pixels, one frame, its depth and labels -----------------------------------------------
def png(pixels, bit_depth):
    h, w = pixels.shape
    dtype = ">u2" if bit_depth == 16 else "u1"
    raw = b"".join(b"\0" + pixels[r].astype(dtype).tobytes() for r in range(h))

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, bit_depth, 0, 0, 0, 0)) + \
        chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")


def recording_seeds():
    scene = json.loads((ROOT / "datasets/scenes/tabletop_a/recording.json").read_text())
    w, h = 8, 6
    scene["intrinsics"] = {"width": w, "height": h, "fx": 6.5, "fy": 6.5, "cx": 3.5, "cy": 2.5}
    scene["frames"] = [dict(scene["frames"][0], color=None)]
    del scene["frames"][0]["color"]
    depth = np.full((h, w), 800, dtype=np.uint16)
    depth[1:4, 2:5] = 700
    depth[0, 0] = 0
    labels = np.zeros((h, w), dtype=np.uint8)
    labels[1:4, 2:5] = 1
    put("recording", "tabletop_a_8x6", json.dumps(scene).encode() + SEP + png(depth, 16) + SEP + b"" + SEP +
        png(labels, 8))


# ---- the memory: rows of a fresh SDH memory --------------------------------------------------------------------
def memory_seeds(models):
    rng = np.random.default_rng(1)
    M = rng.uniform(-0.5, 0.5, (7, 5))
    mat = struct.pack("<qq", 7, 5) + M.T.astype("<f8").tobytes()  # column-major, as Eigen stores it
    q = rng.uniform(-0.5, 0.5, 7).astype("<f8").tobytes()
    contacts = np.array([[0.03, 0, 0, -1, 0, 0], [-0.03, 0.01, 0, 1, 0, 0], [-0.03, -0.01, 0, 1, 0, 0]])
    forest = models.get("forest", b"")
    parts = [mat, mat, q, contacts.astype("<f8").tobytes(), b"succeeded", b'{"dreaming_s": 1.5}',
             b'{"N_i": 1000}', b'{"success_rate": 0.9}', forest, b"", b'{"note": "seed"}']
    put("memory_database", "one_generation", SEP.join(parts))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--models", type=pathlib.Path, help="folder with forest.bin and heuristic.bin")
    a = ap.parse_args()
    cloud_seeds()
    mesh_seeds()
    text_seeds()
    recording_seeds()
    models = {}
    if a.models:
        forest = (a.models / "forest.bin").read_bytes()
        heuristic = (a.models / "heuristic.bin").read_bytes()
        put("model_blob", "forest", b"\3" + forest)
        put("model_blob", "heuristic", b"\1" + heuristic)
        models["forest"] = heuristic
    else:
        seed = CORPUS / "model_blob" / "heuristic"
        if seed.exists():
            models["forest"] = seed.read_bytes()[1:]
    memory_seeds(models)


if __name__ == "__main__":
    main()
