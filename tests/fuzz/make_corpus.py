#!/usr/bin/env python3
"""Writes the seed corpus tests/fuzz/corpus/<target>/ (small files only): samples from
data/scenes cut down, and every bad-input case of the README's table (Bad input and faults). Re-run to regenerate;
the files are committed. Usage: tests/fuzz/make_corpus.py [SCENES_DIR]"""
import json, os, re, struct, sys, zlib

here = os.path.dirname(os.path.abspath(__file__))
scenes = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "..", "..", "shared", "scenes")
out = os.path.join(here, "corpus")

def put(target, name, data):
    d = os.path.join(out, target)
    os.makedirs(d, exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)

def read(rel, limit=None):
    with open(os.path.join(scenes, rel), "rb") as f:
        return f.read() if limit is None else f.read(limit)

# ---- OBJ + MTL ("#@@MTL@@" line separates them; the OBJ names fuzz.mtl) ----------------------
for rel in ["cornell_box_mcguire/CornellBox-Original.obj", "cornell_box_mcguire/CornellBox-Mirror.obj",
            "cornell_box_tinyobjloader/cornell_box.obj"]:
    obj = read(rel).decode()
    mtl_name = re.search(r"^mtllib\s+(\S+)", obj, re.M).group(1)
    obj = re.sub(r"^mtllib\s+\S+", "mtllib fuzz.mtl", obj, flags=re.M)
    mtl = read(os.path.join(os.path.dirname(rel), mtl_name)).decode()
    put("obj", os.path.basename(rel), obj + "\n#@@MTL@@\n" + mtl)
put("obj", "glossy_cut.obj", read("cornell_box_mcguire/CornellBox-Glossy.obj", 4000))
put("obj", "face_beyond_vertices.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n")
put("obj", "nan.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf -1 -2 -3\n")
put("obj", "quad_emitter.obj", "mtllib fuzz.mtl\nusemtl L\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n"
    "#@@MTL@@\nnewmtl L\nKd 0.5 0.5 0.5\nKe 1 1 1\nNs 1e30\n")

# ---- PLY -------------------------------------------------------------------------------------
beethoven = read("beethoven/beethoven.ply")
put("ply", "beethoven_first3000.ply", beethoven[:3000])  # table: short face list -> assimp assert
bunny = read("stanford_bunny/bun_zipper_res4.ply").decode()
head, body = bunny.split("end_header\n", 1)
lines = body.splitlines()
nv = 40
verts = lines[:nv]
faces = [l for l in lines[453:] if all(int(i) < nv for i in l.split()[1:])][:30]
small = head.replace("element vertex 453", f"element vertex {nv}").replace("element face 948", f"element face {len(faces)}")
put("ply", "bunny_small.ply", small + "end_header\n" + "\n".join(verts + faces) + "\n")
tri_ascii = ("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
             "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
put("ply", "triangle_ascii.ply", tri_ascii)
# Table: a 252-byte ASCII PLY with a garbled face list.
garbled = ("ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
           "element face 2\nproperty list uchar int vertex_indices\nend_header\n"
           "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2\n3 x 2 3 3 3 3 9 9 9 9 9 9 9 9 9 9 9 9 9 9 9 9 9 9 9 9 9 9 9 9 9 9 9 9\n")
put("ply", "garbled_face_list.ply", garbled)
hdr = ("ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
       "property float z\nelement face 1\nproperty list uchar uint vertex_indices\n")
body_bin = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0) + struct.pack("<B3I", 3, 0, 1, 2)
put("ply", "triangle_binary.ply", hdr.encode() + b"end_header\n" + body_bin)
put("ply", "binary_no_end_header.ply", (hdr.encode() + body_bin)[:86])  # table: segfault in assimp
put("ply", "ascii_no_end_header.ply", tri_ascii.replace("end_header\n", ""))  # table: hang
put("ply", "ascii_end_header_semicolon.ply", tri_ascii.replace("end_header\n", "end_header;\n"))  # table: hang
put("ply", "malformed_header.ply", "ply\nformat ascii 1.0\nelement vertex three\nproperty floot x\nend_header\n")
put("ply", "huge_count.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 2147483646\nproperty float x\n"
    "end_header\n\0\0\0\0")
put("ply", "index_out_of_range.ply", tri_ascii.replace("3 0 1 2", "3 0 1 7"))

# ---- glTF / GLB ("@@BIN@@" line separates the JSON from fuzz.bin) ---------------------------
for rel, bin_name in [("gltf/Triangle/Triangle.gltf", "simpleTriangle.bin"), ("gltf/Box/Box.gltf", "Box0.bin"),
                      ("gltf/SimpleMeshes/SimpleMeshes.gltf", "triangle.bin"),
                      ("gltf/Cameras/Cameras.gltf", "simpleSquare.bin")]:
    g = read(rel).decode().replace(bin_name, "fuzz.bin")
    put("gltf", os.path.basename(rel), g.encode() + b"\n@@BIN@@\n" + read(os.path.join(os.path.dirname(rel), bin_name)))
# A GLB built from Box.gltf with its buffer as the BIN chunk.
box = json.loads(read("gltf/Box/Box.gltf"))
bin_data = read("gltf/Box/Box0.bin")
del box["buffers"][0]["uri"]
js = json.dumps(box, separators=(",", ":")).encode()
js += b" " * ((4 - len(js) % 4) % 4)
bn = bin_data + b"\0" * ((4 - len(bin_data) % 4) % 4)
glb = struct.pack("<4sII", b"glTF", 2, 12 + 8 + len(js) + 8 + len(bn)) + struct.pack("<I4s", len(js), b"JSON") + js \
    + struct.pack("<I4s", len(bn), b"BIN\0") + bn
put("gltf", "box.glb", glb)
put("gltf", "box_truncated.glb", glb[: len(glb) // 2])
put("gltf", "truncated.gltf", read("gltf/Triangle/Triangle.gltf")[:300])

# ---- Metrolux JSON scene (fuzz_mesh.obj is a quad next to it) --------------------------------
scene = {"meshes": [{"builtin": "cornell"},
                    {"file": "fuzz_mesh.obj", "transform": {"translate": [200, 90, 150], "scale": 50,
                                                            "rotate_deg": [0, 1, 0, 200]},
                     "material": {"kd": [0.8, 0.8, 0.8]}}],
         "materials": {"white": {"kd": [0.6, 0.6, 0.58], "ks": [0.1, 0.1, 0.1], "exponent": 30}},
         "emitters": [{"type": "quad", "corner": [100, 540, 100], "edge1": [60, 0, 0], "edge2": [0, 0, 60],
                       "radiance": [4, 4, 6], "two_sided": False}],
         "camera": {"eye": [278, 273, -800], "target": [278, 273, 0], "up": [0, 1, 0], "fov": 39.3,
                    "width": 64, "height": 64},
         "render": {"method": "metropolis", "rays": 20000, "spp": 8, "seed": 1, "patches": 1200}}
put("json", "readme_example.json", json.dumps(scene, indent=1))
s2 = json.loads(json.dumps(scene)); s2["render"]["time_seconds"] = 1e308
put("json", "time_1e308.json", json.dumps(s2))  # table: accepted, runs forever
s3 = json.loads(json.dumps(scene)); s3["meshes"][1]["transform"] = {"matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]}
put("json", "matrix.json", json.dumps(s3))
put("json", "wrong_type.json", '{"meshes": [{"file": 3}], "camera": {"eye": "x"}}')
put("json", "truncated.json", json.dumps(scene)[:200])
# Found by fuzz_json: a number beyond double range made nlohmann throw out_of_range past the loader.
put("json", "number_overflow_1e328.json", json.dumps(s2).replace("1e+308", "1e+328"))

# ---- Tungsten scene (cut down staircase: its camera, a few BSDFs, meshes -> fuzz_mesh.obj) ---
tung = json.loads(read("staircase_bitterli/scene.json"))
bsdfs = tung["bsdfs"][:6]
for b in bsdfs:
    if isinstance(b.get("albedo"), str):
        b["albedo"] = "fuzz_tex.png"
prims = []
for p in tung["primitives"]:
    if p.get("type") == "mesh" and len([q for q in prims if q.get("type") == "mesh"]) < 3:
        q = dict(p); q["file"] = "fuzz_mesh.obj"; q["bsdf"] = bsdfs[len(prims) % len(bsdfs)]["name"]; prims.append(q)
    elif p.get("type") != "mesh":
        prims.append(p)
t = {"bsdfs": bsdfs, "primitives": prims, "camera": tung.get("camera"), "renderer": tung.get("renderer")}
put("tungsten", "staircase_cut.json", json.dumps(t, indent=1))
put("tungsten", "minimal.json", json.dumps({"bsdfs": [{"name": "w", "type": "lambert", "albedo": 0.5}],
    "primitives": [{"type": "mesh", "file": "fuzz_mesh.obj", "bsdf": "w", "smooth": True},
                   {"type": "quad", "emission": [3, 3, 3], "bsdf": "w",
                    "transform": {"position": [0, 2, 0], "scale": 0.5, "rotation": [180, 0, 0]}}]}))

# ---- textures (fed as the albedo PNG of a fixed Tungsten scene) ------------------------------
def png(w, h, rows):
    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
    raw = b"".join(b"\0" + r for r in rows)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) + \
        chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")
put("texture", "rgb_2x2.png", png(2, 2, [b"\xff\0\0\0\xff\0", b"\0\0\xff\xff\xff\xff"]))
put("texture", "huge_claim.png", png(2, 2, [b"\0" * 6] * 2)[:16] + struct.pack(">II", 1 << 24, 1 << 24) +
    png(2, 2, [b"\0" * 6] * 2)[24:])
put("texture", "cesium_logo.png", read("gltf/BoxTextured/CesiumLogoFlat.png"))
put("texture", "metallic_roughness.png", read("gltf/Cube/Cube_MetallicRoughness.png"))

# ---- PFM -------------------------------------------------------------------------------------
put("pfm", "rgb_2x2.pfm", b"PF\n2 2\n-1.0\n" + struct.pack("<12f", *range(12)))
put("pfm", "grey_big_endian.pfm", b"Pf\n3 1\n1.0\n" + struct.pack(">3f", 1, 2, 3))
put("pfm", "claims_32768.pfm", b"PF\n32768 32768\n-1.0\n" + b"\0" * 16)  # table: 12 GiB zero-filled
put("pfm", "truncated.pfm", b"PF\n4 4\n-1.0\n" + b"\0" * 20)

# ---- EXR (hand-written scan-line files, FLOAT B, G, R channels) ----------------------------
def attr(name, type_, value):
    return name.encode() + b"\0" + type_.encode() + b"\0" + struct.pack("<i", len(value)) + value

def exr(w, h, compression=0, window=None, pad=0):
    x1, y1 = (w - 1, h - 1) if window is None else window
    chl = b"".join(c + b"\0" + struct.pack("<iBBBBii", 2, 0, 0, 0, 0, 1, 1) for c in (b"B", b"G", b"R")) + b"\0"
    header = b"\x76\x2f\x31\x01" + struct.pack("<I", 2) + attr("channels", "chlist", chl) + \
        attr("compression", "compression", bytes([compression])) + \
        attr("dataWindow", "box2i", struct.pack("<4i", 0, 0, x1, y1)) + \
        attr("displayWindow", "box2i", struct.pack("<4i", 0, 0, w - 1, h - 1)) + \
        attr("lineOrder", "lineOrder", b"\0") + attr("pixelAspectRatio", "float", struct.pack("<f", 1)) + \
        attr("screenWindowCenter", "v2f", struct.pack("<2f", 0, 0)) + \
        attr("screenWindowWidth", "float", struct.pack("<f", 1)) + b"\0"
    chunks = []
    for y in range(h):
        row = b"".join(struct.pack("<%df" % w, *[(c + 1) * 0.25 + x for x in range(w)]) for c in range(3))
        chunks.append(struct.pack("<ii", y, len(row)) + row)
    offsets, at = [], len(header) + 8 * h
    for c in chunks:
        offsets.append(at)
        at += len(c)
    return header + b"".join(struct.pack("<Q", o) for o in offsets) + b"".join(chunks) + b"\0" * pad

put("exr", "rgb_4x3.exr", exr(4, 3))
put("exr", "truncated.exr", exr(4, 3)[:200])
# Table: a 10 KB file whose ZIP data window claims 20000x20000 (4.8 GB of pixels).
big = exr(4, 1, compression=3, window=(19999, 19999))
put("exr", "window_20000.exr", big + b"\0" * (10240 - len(big)))
put("exr", "window_46340.exr", exr(4, 1, compression=3, window=(46339, 46339)))

# ---- option values (arguments of `metrolux render ... --dry-run`, one per line) -------------
for name, args in [("defaults", []), ("time_1e30", ["--time", "1e30"]),
                   ("rays_huge", ["--rays", "99999999999999999999"]), ("seed_negative", ["--seed", "-1"]),
                   ("size_16384", ["--width", "16384", "--height", "16384"]), ("time_empty", ["--time", ""]),
                   ("rays_empty", ["--rays="]), ("eye_target", ["--eye=-1,2,3", "--target", "0,0,nan"]),
                   ("path_spp", ["--method", "path", "--spp", "4", "--time", "0.5"]),
                   ("outputs", ["-o", "out.png", "--stats", "s.json", "--bake", "b.glb"]),
                   ("unwritable", ["-o", "/sys/o.png"]), ("room", ["room", "--patches", "200", "--chains", "3"])]:
    put("options", name + ".txt", "\0".join(args) if any(a == "" for a in args) else "\n".join(args))

# ---- hostile inputs: limits before reading, checked arithmetic, walks that cannot blow up ------
tri = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
def gltf27(views=None, accessors=None, nodes=None, **extra):
    import base64
    g = {"asset": {"version": "2.0"},
         "buffers": [{"byteLength": 36, "uri": "data:application/octet-stream;base64," + base64.b64encode(tri).decode()}],
         "bufferViews": views or [{"buffer": 0, "byteOffset": 0, "byteLength": 36}],
         "accessors": accessors or [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}],
         "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
         "nodes": nodes or [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0}
    g.update(extra)
    return json.dumps(g)
put("gltf", "accessor_end_wraps_2e64.gltf", gltf27(
    views=[{"buffer": 0, "byteOffset": 0, "byteLength": 36, "byteStride": 12}],
    accessors=[{"bufferView": 0, "componentType": 5126, "count": 2**64 // 12 + 2, "type": "VEC3"}]))
put("gltf", "accessor_count_2e62.gltf", gltf27(
    accessors=[{"bufferView": 0, "componentType": 5126, "count": 2**62, "type": "VEC3"}]))
put("gltf", "image_view_outside_buffer.gltf", gltf27(
    views=[{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 10**8, "byteLength": 100}],
    images=[{"bufferView": 1, "mimeType": "image/png"}]))
put("gltf", "dag_fanout2_40.gltf", gltf27(nodes=[{"children": [i + 1, i + 1]} for i in range(40)] + [{"mesh": 0}]))
put("gltf", "dag_fanout2_10.gltf", gltf27(nodes=[{"children": [i + 1, i + 1]} for i in range(10)] + [{"mesh": 0}]))
put("gltf", "node_cycle.gltf", gltf27(nodes=[{"mesh": 0, "children": [1]}, {"children": [0]}]))
put("obj", "index_2e32_plus_3.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4294967299\n")
put("obj", "face_4100_corners.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf" + " 1 2 3 1" * 1025 + "\n")
put("json", "camera_width_2e32_plus_16.json", json.dumps({"meshes": [{"file": "fuzz_mesh.obj"}],
    "camera": {"eye": [0, 0, 5], "target": [0, 0, 0], "width": 2**32 + 16, "height": 16}}))
put("json", "camera_fov_180.json", json.dumps({"meshes": [{"file": "fuzz_mesh.obj"}],
    "camera": {"eye": [0, 0, 5], "target": [0, 0, 0], "fov": 180}}))
put("json", "integer_2e64.json", '{"meshes": [{"file": "fuzz_mesh.obj"}], "camera": {"eye": [0, 0, 5], '
    '"target": [0, 0, 0], "width": 18446744073709551615}}')
put("json", "exponent_3e38.json", json.dumps({"meshes": [{"file": "fuzz_mesh.obj", "material": {"exponent": 3e38}}]}))
put("json", "vertex_1e39.json", '{"meshes": [{"file": "fuzz_mesh.obj", "transform": {"translate": [1e39, 0, 0]}}]}')
tscene = lambda cam: json.dumps({"bsdfs": [{"name": "w", "type": "lambert", "albedo": 0.5}],
                                 "primitives": [{"type": "quad", "bsdf": "w", "emission": 5}], "camera": cam})
put("tungsten", "fov_1e300.json", tscene({"fov": 1e300, "resolution": 64}))
put("tungsten", "resolution_2e32_plus_16.json", tscene({"resolution": [2**32 + 16, 64]}))
put("tungsten", "camera_same_point.json", tscene({"transform": {"position": [1, 2, 3], "look_at": [1, 2, 3]}}))
def chunk27(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)
# 68 bytes whose header claims 30000x30000 RGB (2.7 GB decoded).
put("texture", "claims_30000x30000.png", b"\x89PNG\r\n\x1a\n"
    + chunk27(b"IHDR", struct.pack(">IIBBBBB", 30000, 30000, 8, 2, 0, 0, 0))
    + chunk27(b"IDAT", zlib.compress(b"\0" * 10)) + chunk27(b"IEND", b""))
put("pfm", "crlf_header.pfm", b"PF\r\n2 1\r\n-1.0\r\n" + struct.pack("<6f", 1, 2, 3, 4, 5, 6))
for name, args in [("eye_1e39", ["--eye", "1e39,0,0"]), ("eye_target_overflow", ["--eye", "3e38,0,0", "--target", "-3e38,0,0"]),
                   ("width_2e32_plus_16", ["--width", "4294967312"]), ("fov_1e300", ["--fov", "1e300"])]:
    put("options", name + ".txt", "\n".join(args))

# ---- node walk (fuzz_nodes: byte 0 -> 1 + b % 64 nodes, then (parent, child) byte pairs) -------
put("nodes", "single.bin", bytes([0]))
put("nodes", "chain_8.bin", bytes([7] + [x for i in range(7) for x in (i, i + 1)]))
put("nodes", "dag_fanout2_40.bin", bytes([40] + [x for i in range(40) for x in (i, i + 1, i, i + 1)]))
put("nodes", "cycle_3.bin", bytes([2, 0, 1, 1, 2, 2, 0]))
put("nodes", "self_loop.bin", bytes([1, 0, 1, 1, 1]))  # 0 -> 1 -> 1 -> ...

# ---- camera (fuzz_camera: line 1 is the scene's "camera" object, the rest options) -----------
for name, text in [("plain", '{"eye":[0,0,5],"target":[0,0,0]}'),
                   ("width_2e32_plus_16", '{"eye":[0,0,5],"target":[0,0,0],"width":4294967312}'),
                   ("eye_1e39", '{"eye":[1e39,0,0],"target":[0,0,0]}'),
                   ("same_point", '{"eye":[0,0,5],"target":[0,0,5]}'),
                   ("up_parallel", '{"eye":[0,0,5],"target":[0,0,0],"up":[0,0,1]}'),
                   ("fov_1e300", '{"eye":[0,0,5],"target":[0,0,0],"fov":1e300}'),
                   ("option_eye_1e39", '{"eye":[0,0,5],"target":[0,0,0]}\n--eye\n1e39,0,0'),
                   ("option_overflow", '{"eye":[0,0,5],"target":[0,0,0]}\n--eye\n3e38,0,0\n--target\n-3e38,0,0')]:
    put("camera", name + ".txt", text)
