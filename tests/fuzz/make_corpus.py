#!/usr/bin/env python3
"""Writes the hand-made seed corpora of tests/fuzz/corpus/ (PCD, PLY, OBJ, STL, seed and broken
YAML files); the scene, sensor, gripper and experiment corpora also hold copies of the repository's
own files. The corpora's regression_* files are inputs the fuzzers found (each fixed, and pinned by a
test of the normal suite); this script leaves them alone. Run from anywhere: python3 tests/fuzz/make_corpus.py"""
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
CORPUS = os.path.join(HERE, "corpus")


def put(target, name, data):
    d = os.path.join(CORPUS, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data.encode() if isinstance(data, str) else data)


def copy(target, src):
    rel = os.path.relpath(src, ROOT).replace("/", "_")
    with open(src, "rb") as f:
        put(target, rel, f.read())


# ------------------------------------------------------------------------------------------ PCD
POINTS = [(0.1 * i, 0.05 * i * i, 0.75 + 0.01 * i, i % 3) for i in range(6)]


def pcd_header(fields, sizes, types, width, height, data, points=None):
    return ("# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n"
            f"FIELDS {' '.join(fields)}\nSIZE {' '.join(map(str, sizes))}\nTYPE {' '.join(types)}\n"
            f"COUNT {' '.join('1' for _ in fields)}\nWIDTH {width}\nHEIGHT {height}\n"
            "VIEWPOINT 0 -0.9 1.35 1 0 0 0\n"
            f"POINTS {width * height if points is None else points}\nDATA {data}\n")


def lzf_literal(raw):
    """LZF as literal runs only (control byte = run length - 1, runs of at most 32 bytes): valid LZF."""
    out = bytearray()
    for i in range(0, len(raw), 32):
        chunk = raw[i:i + 32]
        out.append(len(chunk) - 1)
        out += chunk
    return bytes(out)


HDR = (["x", "y", "z", "label"], [4, 4, 4, 4], ["F", "F", "F", "U"])
put("fuzz_pcd", "ascii.pcd", pcd_header(*HDR, 6, 1, "ascii") +
    "".join(f"{x} {y} {z} {l}\n" for x, y, z, l in POINTS))
put("fuzz_pcd", "ascii_nan_organized.pcd", pcd_header(*HDR, 3, 2, "ascii") +
    "nan nan nan 0\n" + "".join(f"{x} {y} {z} {l}\n" for x, y, z, l in POINTS[:5]))
binary = b"".join(struct.pack("<fffI", *p) for p in POINTS)
put("fuzz_pcd", "binary.pcd", pcd_header(*HDR, 6, 1, "binary").encode() + binary)
put("fuzz_pcd", "binary_truncated.pcd", pcd_header(*HDR, 6, 1, "binary").encode() + binary[:40])
soa = b"".join(b"".join(struct.pack("<f" if k < 3 else "<I", p[k]) for p in POINTS) for k in range(4))
comp = lzf_literal(soa)
put("fuzz_pcd", "binary_compressed.pcd",
    pcd_header(*HDR, 6, 1, "binary_compressed").encode() + struct.pack("<II", len(comp), len(soa)) + comp)
put("fuzz_pcd", "binary_compressed_lying_size.pcd",
    pcd_header(*HDR, 6, 1, "binary_compressed").encode() + struct.pack("<II", len(comp), 4 * len(soa)) + comp)
put("fuzz_pcd", "binary_compressed_backref.pcd",  # a back reference (length 3+2, offset 4) after 8 literals
    pcd_header(["x", "y", "z"], [4, 4, 4], ["F", "F", "F"], 1, 1, "binary_compressed").encode() +
    struct.pack("<II", 11, 12) + bytes([7]) + b"\x00\x00\x80\x3f\x00\x00\x00\x40" + bytes([0x40, 0x03]))
put("fuzz_pcd", "rgba_normals.pcd",
    pcd_header(["x", "y", "z", "rgba", "normal_x", "normal_y", "normal_z", "view", "part"],
               [4, 4, 4, 4, 4, 4, 4, 1, 4], ["F", "F", "F", "U", "F", "F", "F", "U", "U"], 2, 1, "ascii") +
    "0 0 1 4278190080 0 0 1 0 2\n0.1 0 1 4278190335 0 0 1 1 0\n")
put("fuzz_pcd", "double_int16_label.pcd",
    pcd_header(["x", "y", "z", "label"], [8, 8, 8, 2], ["F", "F", "F", "I"], 2, 1, "binary").encode() +
    struct.pack("<dddh", 1, 2, 3, 4) + struct.pack("<dddh", -1, 0.5, 1e6, -7))
put("fuzz_pcd", "no_z.pcd", pcd_header(["x", "y"], [4, 4], ["F", "F"], 1, 1, "ascii") + "1 2\n")
put("fuzz_pcd", "points_lie.pcd", pcd_header(*HDR, 6, 1, "ascii", points=1000000) + "0 0 0 1\n")

# ---------------------------------------------------------------------------------------- meshes
TET_V = [(0, 0, 0), (0.1, 0, 0), (0, 0.1, 0), (0, 0, 0.1)]
TET_F = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
put("fuzz_ply", "ascii.ply", "ply\nformat ascii 1.0\ncomment tetrahedron\nelement vertex 4\n"
    "property float x\nproperty float y\nproperty float z\nelement face 4\n"
    "property list uchar int vertex_indices\nend_header\n" +
    "".join("%g %g %g\n" % v for v in TET_V) + "".join("3 %d %d %d\n" % f for f in TET_F))
put("fuzz_ply", "ascii_quad_normals.ply", "ply\nformat ascii 1.0\nelement vertex 4\n"
    "property double x\nproperty double y\nproperty double z\nproperty float nx\nproperty float ny\n"
    "property float nz\nelement face 1\nproperty list uint8 uint32 vertex_indices\nend_header\n"
    "0 0 0 0 0 1\n1 0 0 0 0 1\n1 1 0 0 0 1\n0 1 0 0 0 1\n4 0 1 2 3\n")
bin_ply = ("ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
           "property float z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n").encode()
bin_ply += b"".join(struct.pack("<fff", *v) for v in TET_V)
bin_ply += b"".join(struct.pack("<Biii", 3, *f) for f in TET_F)
put("fuzz_ply", "binary.ply", bin_ply)
put("fuzz_ply", "binary_truncated.ply", bin_ply[:-7])
put("fuzz_ply", "lying_count.ply", "ply\nformat ascii 1.0\nelement vertex 400000000\nproperty float x\n"
    "property float y\nproperty float z\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n")
put("fuzz_ply", "bad_index.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
    "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n")

put("fuzz_obj", "tetra.obj", "# tetrahedron\n" + "".join("v %g %g %g\n" % v for v in TET_V) +
    "".join("f %d %d %d\n" % tuple(i + 1 for i in f) for f in TET_F))
put("fuzz_obj", "slashes_negative.obj", "o quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\n"
    "vn 0 0 1\ns off\nusemtl m\nf 1/1/1 2/2/1 3//1 4\nf -4 -3 -2\n")
put("fuzz_obj", "bad_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\nf 0 1 2\n")
put("fuzz_obj", "nan.obj", "v nan 0 0\nv 1e309 0 0\nv 0 1 0\nf 1 2 3\n")

stl_ascii = "solid tet\n"
for f in TET_F:
    stl_ascii += " facet normal 0 0 0\n  outer loop\n" + "".join(
        "   vertex %g %g %g\n" % TET_V[i] for i in f) + "  endloop\n endfacet\n"
put("fuzz_stl", "ascii.stl", stl_ascii + "endsolid tet\n")
stl_bin = b"binary tetrahedron".ljust(80, b" ") + struct.pack("<I", len(TET_F))
for f in TET_F:
    stl_bin += struct.pack("<fff", 0, 0, 0) + b"".join(struct.pack("<fff", *TET_V[i]) for i in f) + b"\0\0"
put("fuzz_stl", "binary.stl", stl_bin)
put("fuzz_stl", "binary_lying_count.stl", stl_bin[:80] + struct.pack("<I", 1000000000) + stl_bin[84:])
put("fuzz_stl", "ascii_truncated.stl", stl_ascii[:120])

# ----------------------------------------------------------------------------------------- seeds
put("fuzz_seeds", "all_ops.yaml", """format: s2g-seeds/1
operations:
  - {op: plane, id: floor, seeds: [[1.0, 0.6, 0], [2.0, 0.8, 0], [1.2, 2.0, 0]], support: true}
  - {op: plane, id: wall, seed: [0, 1.8, 1.0]}
  - {op: plane, id: side, seed: [1.8, 0, 1.0]}
  - {op: cylinder, id: pipe, seeds: [[0.52, 0.42, 0.3], [0.52, 0.42, 1.2], [0.44, 0.45, 0.75], [0.55, 0.34, 0.75]]}
  - {op: cylinder, id: drum, seed: [1, 1, 0.3]}
  - {op: random_surface, id: pit, normal: [0, 0, 1], region: {min: [-1, -0.8, -0.1], max: [1, 0.8, 0.05]}}
  - {op: random_surface, id: pit2, plane: floor, region: {min: [-1, -0.8, -0.1], max: [1, 0.8, 0.05]}}
  - {op: intersect, id: edge, planes: [floor, wall]}
  - {op: corner, id: room, planes: [floor, wall, side]}
  - {op: cylinder_on_plane, id: stand, cylinder: pipe, plane: floor}
  - {op: box_from_planes, id: crate, planes: [floor, wall, side]}
""")
put("fuzz_seeds", "collinear.yaml", "format: s2g-seeds/1\noperations:\n"
    "  - {op: plane, id: a, seeds: [[0, 0, 0], [1, 0, 0], [2, 0, 0]]}\n")
put("fuzz_seeds", "later_ref.yaml", "format: s2g-seeds/1\noperations:\n"
    "  - {op: intersect, id: e, planes: [a, b]}\n  - {op: plane, id: a, seed: [0, 0, 0]}\n")

# ------------------------------------------------------------------------------ copies and breaks
for d in ("scenes/library/tabletop", "scenes/library/industrial", "scenes/library/shelf"):
    for f in sorted(os.listdir(os.path.join(ROOT, d))):
        copy("fuzz_scene", os.path.join(ROOT, d, f))
put("fuzz_scene", "broken_types.yaml", "name: x\nsupport: {size: [1, 0.8], height: nan}\n"
    "objects:\n  - {name: a, shape: box, size: 0.1, position: [0, 0]}\n  - {name: a, shape: sphere, radius: -1}\n")
put("fuzz_scene", "lathe_terrain.yaml", "name: lt\nobjects:\n"
    "  - {name: t, shape: terrain, size: [0.5, 0.5], amplitude: 0.01, grain: 0.1, seed: 1, pose: {position: [0, 0, 0]}}\n"
    "  - {name: l, shape: lathe, profile: [[0, 0], [0.03, 0], [0.04, 0.05], [0, 0.06]], pose: {position: [0, 0, 0.2]}}\n"
    "  - {name: c, shape: cone, radius: 0.03, height: 0.05, pose: {position: [0.2, 0, 0.2], rpy_deg: [0, 90, 0]}}\n"
    "sensor: {model: sr4000, position: [0, -1, 1], look_at: [0, 0, 0], integration_time_us: 1000}\n")
for f in sorted(os.listdir(os.path.join(ROOT, "sim/sensors"))):
    copy("fuzz_sensor", os.path.join(ROOT, "sim/sensors", f))
put("fuzz_sensor", "unknown_key.yaml", "name: k\nkind: structured_light\nwidht: 640\n")
put("fuzz_sensor", "bad_values.yaml", "name: k\nkind: scanning_laser\nmin_range_m: -1\nmax_range_m: 1e308\n")
for f in sorted(os.listdir(os.path.join(ROOT, "grasp/grippers"))):
    copy("fuzz_gripper", os.path.join(ROOT, "grasp/grippers", f))
put("fuzz_gripper", "negative.yaml", "name: g\nmax_opening_m: -0.08\nmax_grip_force_n: 1e400\n"
    "palm_size_m: [0.1, 0.2]\nfinger: {thickness_m: 0.01, width_m: 0.02, length_m: 0.05, pad_length_m: 0.06}\n")
copy("fuzz_experiment", os.path.join(ROOT, "experiments/industrial.yaml"))
put("fuzz_experiment", "small.yaml", "name: small\nscenes: [tabletop/box_can]\nsensors: [kinect_v1]\n"
    "seeds: [1, 2]\nnoise: [0, 1, 2]\nmethods: [autonomous, supervised]\nviews: first\n"
    "grasps_per_object: 1\ngrippers: [panda, robotiq_2f85]\ngrasp: {friction: 0.5, placement_noise_m: 0.002}\n"
    "metric_samples: 1000\nsensor_page_scene: tabletop/box_can\n")
put("fuzz_experiment", "bad_seed.yaml", "name: bad\nscenes: [tabletop/box_can]\nseeds: [-1, 18446744073709551616]\n")
put("fuzz_experiment", "gripper_key.yaml", "gripper: panda\ngrippers: [panda]\ngrasp: {frictoin: 1}\n")
