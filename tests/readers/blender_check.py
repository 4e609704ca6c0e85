# Imports exported files into Blender and checks that Blender sees what the studio wrote.
#   blender -b --factory-startup --python blender_check.py -- DIR [--report FILE.json]
# DIR/manifest.tsv lists the files (tests/readers/exports.sh: name, preset, known roots). For each
# file the expected numbers are computed here from the file itself (a plain Python reading of the
# glTF / OBJ / PLY, independent of Blender's importers): per object the strands and points (or
# triangles) and the bounding box, taken through the reader's axis convention into Blender's
# coordinates. The file is then imported with Blender's own importer, every line mesh is turned
# into a hair Curves object (mesh -> legacy curve -> Curves, the route Blender 3.4 offers), and
# the numbers of curves and points, the bounding box in metres and the known roots are compared.
#
# Reader conventions (Blender 3.4):
#   glTF: y up -> z up, file (x, y, z) -> Blender (x, -z, y), metres.
#   OBJ (the Python importer, io_scene_obj): y-up files with its defaults (forward -Z, up Y), which
#     also give (x, -z, y); z-up files with forward Y, up Z (as they are). The new C++ importer
#     (wm.obj_import) of 3.4 keeps only the first segment of an `l` polyline, so it is not used.
#   PLY: as written: a preset's axes must have been applied by the writer.
# Exit status 0 when every check passes, 1 otherwise.
import base64
import json
import math
import os
import struct
import sys
import time
import warnings

import bpy
import numpy

# Debian's Blender 3.4 glTF add-on uses numpy.bool, which numpy 1.24 removed.
with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    if not hasattr(numpy, "bool"):
        numpy.bool = bool

PRESETS = {  # name: (metres per unit, up)
    "studio": (1.0, "y"), "blender": (1.0, "z"), "unreal": (0.01, "z"),
    "maya": (0.01, "y"), "houdini": (1.0, "y"),
}

failures = []
report = {"files": []}


def fail(file, message):
    failures.append(f"{file}: {message}")
    print(f"  FAIL {message}")


def y_up_to_z_up(p):
    x, y, z = p
    return (x, -z, y)


def studio_to_file(p, preset):
    mpu, up = PRESETS[preset]
    q = tuple(c / mpu for c in p)
    return y_up_to_z_up(q) if up == "z" else q


# ---------------------------------------------------------------- reading the files in Python

def chains(vertex_count, edges):
    """Polylines formed by segments (pairs of vertex indices), each from one end to the other."""
    adj = {}
    for a, b in edges:
        adj.setdefault(a, []).append(b)
        adj.setdefault(b, []).append(a)
    seen, result = set(), []
    for start in adj:
        if start in seen or len(adj[start]) != 1:
            continue
        line, prev, cur = [start], None, start
        seen.add(start)
        while True:
            nxt = [n for n in adj[cur] if n != prev and n not in seen]
            if not nxt:
                break
            prev, cur = cur, nxt[0]
            seen.add(cur)
            line.append(cur)
        result.append(line)
    leftover = [v for v in adj if v not in seen]  # closed loops: not strands
    return result, leftover


def bounds(points):
    a = numpy.asarray(points, dtype=float).reshape(-1, 3)
    return a.min(axis=0).tolist(), a.max(axis=0).tolist()


def read_obj(path):
    verts, lines, faces = [], [], 0
    with open(path) as f:
        for raw in f:
            w = raw.split()
            if not w:
                continue
            if w[0] == "v":
                verts.append(tuple(float(c) for c in w[1:4]))
            elif w[0] in ("l", "f"):
                idx = [int(t.split("/")[0]) for t in w[1:]]
                idx = [i - 1 if i > 0 else len(verts) + i for i in idx]
                if w[0] == "l":
                    lines.append(idx)
                else:
                    faces += len(idx) - 2
    used = sorted({i for line in lines for i in line})
    return [{"name": None, "strands": len(lines), "points": sum(len(l) for l in lines),
             "triangles": faces, "positions": [verts[i] for i in used],
             "roots": [verts[l[0]] for l in lines]}]


PLY_TYPES = {"char": "b", "int8": "b", "uchar": "B", "uint8": "B", "short": "h", "int16": "h",
             "ushort": "H", "uint16": "H", "int": "i", "int32": "i", "uint": "I", "uint32": "I",
             "float": "f", "float32": "f", "double": "d", "float64": "d"}


def read_ply(path):
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header") + len(b"end_header")
    end = data.index(b"\n", end) + 1
    header = data[:end].decode("ascii").splitlines()
    fmt = header[1].split()[1]
    elements = []
    for line in header:
        w = line.split()
        if w[0] == "element":
            elements.append((w[1], int(w[2]), []))
        elif w[0] == "property":
            elements[-1][2].append((w[-1], w[1:-1]))
    values, pos = {}, end
    tokens = data[end:].split() if fmt == "ascii" else None
    ti = 0
    for name, count, props in elements:
        rows = []
        for _ in range(count):
            row = {}
            for pname, ptype in props:
                if ptype[0] == "list":
                    if tokens is not None:
                        n = int(tokens[ti]); ti += 1
                        row[pname] = [float(t) for t in tokens[ti:ti + n]]; ti += n
                    else:
                        c = PLY_TYPES[ptype[1]]
                        (n,) = struct.unpack_from("<" + c, data, pos); pos += struct.calcsize(c)
                        t = PLY_TYPES[ptype[2]]
                        row[pname] = list(struct.unpack_from(f"<{n}{t}", data, pos))
                        pos += n * struct.calcsize(t)
                elif tokens is not None:
                    row[pname] = float(tokens[ti]); ti += 1
                else:
                    t = PLY_TYPES[ptype[0]]
                    (row[pname],) = struct.unpack_from("<" + t, data, pos)
                    pos += struct.calcsize(t)
            rows.append(row)
        values[name] = rows
    verts = [(v["x"], v["y"], v["z"]) for v in values.get("vertex", [])]
    triangles = sum(len(next(iter(f.values()))) - 2 for f in values.get("face", []))
    if "strand" in values:
        roots, start = [], 0
        for s in values["strand"]:
            n = int(next(iter(s.values())))
            roots.append(verts[start])
            start += n + 1
        strands = len(values["strand"])
    else:
        edges = [(int(e["vertex1"]), int(e["vertex2"])) for e in values.get("edge", [])]
        lines, _ = chains(len(verts), edges)
        strands, roots = len(lines), [verts[l[0]] for l in lines]
    return [{"name": None, "strands": strands, "points": len(verts) if strands else 0,
             "triangles": triangles, "positions": verts, "roots": roots}]


GLTF_COMPONENTS = {5120: "b", 5121: "B", 5122: "h", 5123: "H", 5125: "I", 5126: "f"}
GLTF_SIZES = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}


def read_gltf(path):
    with open(path, "rb") as f:
        data = f.read()
    buffers = []
    if data[:4] == b"glTF":
        (json_len,) = struct.unpack_from("<I", data, 12)
        doc = json.loads(data[20:20 + json_len])
        rest = 20 + json_len
        if rest < len(data):
            (bin_len,) = struct.unpack_from("<I", data, rest)
            buffers.append(data[rest + 8:rest + 8 + bin_len])
    else:
        doc = json.loads(data)
    for i, b in enumerate(doc.get("buffers", [])):
        uri = b.get("uri")
        if uri is None:
            continue
        if uri.startswith("data:"):
            blob = base64.b64decode(uri.split(",", 1)[1])
        else:
            with open(os.path.join(os.path.dirname(path), uri), "rb") as f:
                blob = f.read()
        if i < len(buffers):
            buffers[i] = blob
        else:
            buffers.append(blob)

    def accessor(i):
        a = doc["accessors"][i]
        view = doc["bufferViews"][a["bufferView"]]
        c, n = GLTF_COMPONENTS[a["componentType"]], GLTF_SIZES[a["type"]]
        size = struct.calcsize(c)
        stride = view.get("byteStride", size * n)
        base = view.get("byteOffset", 0) + a.get("byteOffset", 0)
        buf = buffers[view["buffer"]]
        return [struct.unpack_from(f"<{n}{c}", buf, base + k * stride) for k in range(a["count"])]

    def local_matrix(node):
        if "matrix" in node:
            return numpy.array(node["matrix"], dtype=float).reshape(4, 4).T
        t = node.get("translation", [0, 0, 0])
        x, y, z, w = node.get("rotation", [0, 0, 0, 1])
        s = node.get("scale", [1, 1, 1])
        r = numpy.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                         [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                         [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
        m = numpy.eye(4)
        m[:3, :3] = r * numpy.array(s)
        m[:3, 3] = t
        return m

    objects = []

    def visit(index, parent):
        node = doc["nodes"][index]
        world = parent @ local_matrix(node)
        if "mesh" in node:
            obj = {"name": node.get("name", f"node{index}"), "strands": 0, "points": 0,
                   "triangles": 0, "positions": [], "roots": []}
            for prim in doc["meshes"][node["mesh"]]["primitives"]:
                pos = accessor(prim["attributes"]["POSITION"])
                idx = ([i[0] for i in accessor(prim["indices"])] if "indices" in prim
                       else list(range(len(pos))))
                mode = prim.get("mode", 4)
                hom = numpy.c_[numpy.asarray(pos, dtype=float), numpy.ones(len(pos))]
                wpos = (hom @ world.T)[:, :3]
                used = sorted(set(idx))
                obj["positions"] += [tuple(wpos[i]) for i in used]
                if mode == 1:  # LINES
                    lines, _ = chains(len(pos), list(zip(idx[0::2], idx[1::2])))
                    obj["strands"] += len(lines)
                    obj["points"] += len(used)
                    obj["roots"] += [tuple(wpos[l[0]]) for l in lines]
                elif mode == 3:  # LINE_STRIP
                    obj["strands"] += 1
                    obj["points"] += len(used)
                    obj["roots"].append(tuple(wpos[idx[0]]))
                elif mode == 4:
                    obj["triangles"] += len(idx) // 3
            objects.append(obj)
        for child in node.get("children", []):
            visit(child, world)

    for root in doc["scenes"][doc.get("scene", 0)]["nodes"]:
        visit(root, numpy.eye(4))
    return objects, bool(doc.get("animations"))


# ---------------------------------------------------------------- importing into Blender

def import_file(path, preset):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    ext = os.path.splitext(path)[1].lower()
    if ext in (".glb", ".gltf"):
        bpy.ops.import_scene.gltf(filepath=path)
    elif ext == ".obj":
        if PRESETS[preset][1] == "z":
            bpy.ops.import_scene.obj(filepath=path, axis_forward="Y", axis_up="Z")
        else:
            bpy.ops.import_scene.obj(filepath=path)
    elif ext == ".ply":
        bpy.ops.import_mesh.ply(filepath=path)
    else:
        raise ValueError(f"no importer for {ext}")


def to_curves(obj):
    """A mesh of loose edges as a hair Curves object (mesh -> legacy curve -> Curves)."""
    for o in bpy.context.view_layer.objects:
        o.select_set(o == obj)
    bpy.context.view_layer.objects.active = obj
    bpy.ops.object.convert(target="CURVE")
    bpy.ops.object.convert(target="CURVES")
    result = bpy.context.view_layer.objects.active
    if result.type != "CURVES":
        raise RuntimeError(f"converting {obj.name} gave a {result.type}, not CURVES")
    return result


def curves_numbers(obj):
    c = obj.data
    n = len(c.points)
    pos = numpy.empty(n * 3, dtype=numpy.float32)
    c.attributes["position"].data.foreach_get("vector", pos)
    pos = pos.reshape(-1, 3).astype(float)
    m = numpy.array(obj.matrix_world, dtype=float)
    world = pos @ m[:3, :3].T + m[:3, 3]
    offsets = numpy.empty(len(c.curves) + 1, dtype=numpy.int32)
    c.curve_offset_data.foreach_get("value", offsets)
    ends = numpy.concatenate([world[offsets[:-1]], world[offsets[1:] - 1]])
    return len(c.curves), n, world, ends


def mesh_world_positions(obj):
    me = obj.data
    pos = numpy.empty(len(me.vertices) * 3, dtype=numpy.float32)
    me.vertices.foreach_get("co", pos)
    m = numpy.array(obj.matrix_world, dtype=float)
    return pos.reshape(-1, 3).astype(float) @ m[:3, :3].T + m[:3, 3]


def check_flipbook(name, entry):
    """A baked animation holds its strands as one node per frame, scaled 0 outside its frame:
    Blender must show exactly one of them at every frame of the animation."""
    scene = bpy.context.scene
    frames = [o for o in scene.objects if o.type == "MESH" and " frame " in o.name]
    if not frames:
        return
    # The frames the animation spans (the importer leaves the scene's range at its 1-250).
    keys = [a.action.frame_range for o in scene.objects
            for a in [o.animation_data] if a is not None and a.action is not None]
    first = math.floor(min(k[0] for k in keys)) if keys else scene.frame_start
    last = math.ceil(max(k[1] for k in keys)) if keys else scene.frame_end
    shown = []
    for f in range(first, last + 1):
        scene.frame_set(f)
        visible = [o.name for o in frames if max(o.matrix_world.to_scale()) > 1e-6]
        shown.append(visible[0] if len(visible) == 1 else None)
        if len(visible) != 1:
            fail(name, f"at Blender frame {f} {len(visible)} strand frames are shown, not 1")
    entry["flipbook"] = {"frames": [first, last], "fps": scene.render.fps, "shown": shown}
    print(f"  flipbook: Blender frames {first}-{last} at {scene.render.fps} fps show "
          + ", ".join(str(n).replace("Hair frame ", "") for n in shown))
    scene.frame_set(scene.frame_start)


def close(a, b, tol):
    return all(abs(x - y) <= tol for x, y in zip(a, b))


def check_file(dir, name, preset, roots_spec, sidecar):
    path = os.path.join(dir, name)
    ext = os.path.splitext(name)[1].lower()
    mpu = PRESETS[preset][0]
    print(f"{name} (preset {preset}):")
    animated = False
    if ext in (".glb", ".gltf"):
        expected, animated = read_gltf(path)
        to_blender = y_up_to_z_up
        mpu = 1.0  # glTF is metres, y up, whatever the preset
        file_preset = "studio"
    elif ext == ".obj":
        expected = read_obj(path)
        to_blender = (lambda p: p) if PRESETS[preset][1] == "z" else y_up_to_z_up
        file_preset = preset
    else:
        expected = read_ply(path)
        to_blender = lambda p: p
        file_preset = preset

    known = {}  # object name (None: any) -> studio roots
    if roots_spec == "sidecar":
        for s in sidecar.get(os.path.basename(name), {}).get("strand_sets", []):
            known[s["name"]] = s["roots"]
            for e in expected:
                if e["name"] == s["name"] and (e["strands"], e["points"]) != (s["strands"], s["points"]):
                    fail(name, f"{s['name']}: the file holds {e['strands']} strands, {e['points']} "
                               f"points; the studio wrote {s['strands']}, {s['points']}")
    elif roots_spec != "-":
        known[None] = json.loads(roots_spec)

    t0 = time.time()
    import_file(path, preset)
    t_import = time.time() - t0
    entry = {"file": name, "preset": preset, "import_seconds": round(t_import, 3), "objects": []}
    if animated:
        check_flipbook(name, entry)
    meshes = [o for o in bpy.context.scene.objects if o.type == "MESH"]
    by_name = {o.name: o for o in meshes}
    for e in expected:
        if e["name"] is None:
            obj = meshes[0] if len(meshes) == 1 else None
            label = "the object"
        else:
            obj = by_name.get(e["name"])
            label = e["name"]
        if obj is None:
            fail(name, f"{label}: no such mesh object after import "
                       f"(Blender has {sorted(by_name)})")
            continue
        tol = 1e-4 * max(1.0, max(abs(c) for p in e["positions"][:1] for c in p) if e["positions"] else 1.0)
        lo, hi = bounds([to_blender(p) for p in e["positions"]]) if e["positions"] else ([0] * 3, [0] * 3)
        got = {"name": label}
        if e["strands"]:
            t1 = time.time()
            curves = to_curves(obj)
            n_curves, n_points, world, ends = curves_numbers(curves)
            got.update(curves=n_curves, points=n_points, convert_seconds=round(time.time() - t1, 3))
            if (n_curves, n_points) != (e["strands"], e["points"]):
                fail(name, f"{label}: Blender has {n_curves} curves, {n_points} points; the file "
                           f"holds {e['strands']} strands, {e['points']} points")
            blo, bhi = world.min(axis=0).tolist(), world.max(axis=0).tolist()
            # Every root of the file is a curve end in Blender (its conversion may reverse a curve).
            file_roots = numpy.asarray([to_blender(r) for r in e["roots"]], dtype=float)
            if len(file_roots) and len(ends) and not animated:  # animated: nodes move
                d = numpy.sqrt(((file_roots[:, None, :] - ends[None, :, :]) ** 2).sum(-1)).min(1) \
                    if len(file_roots) * len(ends) <= 4e7 else numpy.zeros(1)
                if d.max() > tol:
                    fail(name, f"{label}: {int((d > tol).sum())} of the file's roots are no curve end "
                               f"in Blender (worst {d.max():.6g})")
            roots = known.get(e["name"], known.get(None) if e["name"] is None else None)
            for k, r in enumerate(roots or []):
                want = to_blender(studio_to_file(r, file_preset))
                if k == 0:
                    got["first_known_root"] = {"studio": r, "blender": [round(c, 6) for c in want]}
                d = numpy.sqrt(((ends - numpy.asarray(want)) ** 2).sum(-1)).min()
                if d > tol:
                    fail(name, f"{label}: the studio root {r} should be at {tuple(round(c, 6) for c in want)} "
                               f"in Blender; the nearest curve end is {d:.6g} away")
            got["known_roots_checked"] = len(roots or [])
        else:
            world = mesh_world_positions(obj)
            got.update(triangles=len(obj.data.polygons))
            if len(obj.data.polygons) != e["triangles"]:
                fail(name, f"{label}: Blender has {len(obj.data.polygons)} faces; the file holds "
                           f"{e['triangles']} triangles")
            blo, bhi = world.min(axis=0).tolist(), world.max(axis=0).tolist()
        got["bbox_metres"] = [[round(c * mpu, 6) for c in blo], [round(c * mpu, 6) for c in bhi]]
        if not animated and not (close(blo, lo, tol) and close(bhi, hi, tol)):
            fail(name, f"{label}: Blender's bounding box {got['bbox_metres']} m differs from the "
                       f"file's {[[round(c * mpu, 6) for c in lo], [round(c * mpu, 6) for c in hi]]} m")
        print("  " + ", ".join(f"{k} {v}" for k, v in got.items() if k != "name") + f"  ({label})")
        entry["objects"].append(got)
    report["files"].append(entry)


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if not argv:
        print("usage: blender -b --factory-startup --python blender_check.py -- DIR [--report FILE]")
        return 2
    dir = argv[0]
    report_path = argv[argv.index("--report") + 1] if "--report" in argv else None
    sidecar_path = os.path.join(dir, "writer", "gltf_writer.json")
    sidecar = json.load(open(sidecar_path)) if os.path.exists(sidecar_path) else {}
    report["blender"] = bpy.app.version_string
    start = time.time()
    with open(os.path.join(dir, "manifest.tsv")) as f:
        rows = [line.rstrip("\n").split("\t") for line in f if line.strip()]
    for name, preset, roots in rows:
        try:
            check_file(dir, name, preset, roots, sidecar)
        except Exception as e:  # an importer that throws is a finding, not a crash of the check
            fail(name, f"{type(e).__name__}: {e}")
    report["seconds"] = round(time.time() - start, 3)
    report["failures"] = failures
    print(f"{len(rows)} files checked in {report['seconds']} s, {len(failures)} failures")
    for f in failures:
        print("FAIL " + f)
    if report_path:
        with open(report_path, "w") as f:
            json.dump(report, f, indent=2)
    return 1 if failures else 0


sys.stdout.flush()
code = main()
sys.stdout.flush()
os._exit(code)
