"""What each mesh format needs before and after trimesh reads it (shade.loaders calls these): the
headers trimesh would trust checked against the file (glTF accessors charged to the unpack budget,
glTF node trees bounded, STL sizes, PLY element and list counts, OFF counts), and what trimesh
misreads rewritten in memory (OBJ relative indices and `1.#IND`-style numbers, PLY headers ending
lines in a bare CR, PLY triangle strips, the OFF keyword's case, binary OFF).
"""
from __future__ import annotations

import json
import re

import numpy as np

from .errors import ShadeError

MAX_NODES = 10_000  # glTF nodes (trimesh walks their tree once per geometry)


def nonfinite_error(where: str, count: int, first: int) -> ShadeError:
    """The error for vertices with NaN or infinite coordinates; `first` numbered as the file does."""
    have = "vertex has" if count == 1 else "vertices have"
    return ShadeError(f"{where}: {count} {have} NaN or infinite coordinates (first: vertex {first}); "
                      "repair the mesh before rendering")


def declared_faces(ext: str, data: bytes) -> str | None:
    """What a file says it holds in faces, when trimesh read none of them."""
    if ext == "obj":
        n = len(re.findall(rb"(?m)^[ \t]*f[ \t]", data))
        return f"{n} face line{'s' * (n != 1)}" if n else None
    if ext == "ply":
        header = _ply_header(data)
        if header is None:
            return None
        rows = [f"{count} {name} row{'s' * (count != 1)} ({', '.join(p[0] for p in props)})"
                for name, count, props in header[1] if name != "vertex" and count > 0]
        return "; ".join(rows) if rows else None
    if ext == "off" and (counts := _off_counts(data)) and counts[1] > 0:
        return f"an OFF header counting {counts[1]} face{'s' * (counts[1] != 1)}"
    return None


# ---- glTF ----------------------------------------------------------------------------------------

_GLTF_COMPONENTS = {5120: 1, 5121: 1, 5122: 2, 5123: 2, 5125: 4, 5126: 4}  # BYTE ... FLOAT: bytes
_GLTF_TYPES = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
MAX_NODE_DEPTH = 1000


def gltf_json(data: bytes, ext: str):
    """The JSON of a glTF or GLB, or None when it cannot be parsed (trimesh says why)."""
    if ext == "glb":
        if len(data) < 20 or data[:4] != b"glTF" or data[16:20] != b"JSON":
            return None
        data = data[20:20 + int.from_bytes(data[12:16], "little")]
    try:
        header = json.loads(data)
    except (ValueError, UnicodeDecodeError, RecursionError):
        return None
    return header if isinstance(header, dict) else None


def check_gltf(data: bytes, ext: str, where: str, budget) -> None:
    """Refuse a glTF whose JSON trimesh would trust: indices out of range, negative offsets,
    unknown types, broken data: URIs, node trees with cycles or too many nodes; and charge what
    its accessors ask for (trimesh fills one without a bufferView with zeros) to the budget."""
    header = gltf_json(data, ext)
    if header is None:
        return

    def bad(what):
        raise ShadeError(f"cannot read mesh {where}: {what}; the glTF is malformed or unsupported")

    def items(key):
        value = header.get(key, [])
        if not isinstance(value, list) or not all(isinstance(x, dict) for x in value):
            bad(f"its {key} is not a list of objects")
        return value

    def index(value, key, what):
        if not _whole(value) or not 0 <= value < len(header.get(key, [])):
            bad(f"{what} is {value!r}, but the file has {len(header.get(key, []))} {key}")

    def size(value, what, least=0):
        if not _whole(value) or value < least:
            bad(f"{what} is {value!r}, not a whole number of at least {least}")

    accessors, views, nodes = items("accessors"), items("bufferViews"), items("nodes")
    for key in ("buffers", "meshes", "scenes", "images", "materials", "textures"):
        items(key)
    for k, image in enumerate(header.get("images", [])):
        if "uri" in image and not isinstance(image["uri"], str):
            bad(f"image {k}'s uri is {_short(image['uri'])}, not a string")
    for k, material in enumerate(header.get("materials", [])):
        pbr = material.get("pbrMetallicRoughness", {})
        if not isinstance(pbr, dict):
            bad(f"material {k}'s pbrMetallicRoughness is not an object")
        for key, entry in [(key, pbr.get(key)) for key in ("baseColorTexture", "metallicRoughnessTexture")] + [
                (key, material.get(key)) for key in ("normalTexture", "occlusionTexture", "emissiveTexture")]:
            if entry is not None and not (isinstance(entry, dict) and "index" in entry):
                bad(f"material {k}'s {key} is {_short(entry)}, not an object with an index")
            if entry is not None:
                index(entry["index"], "textures", f"material {k}'s {key} index")
    for k, texture in enumerate(header.get("textures", [])):
        if "source" in texture:
            index(texture["source"], "images", f"texture {k}'s source")
    for k, b in enumerate(header.get("buffers", [])):
        uri = b.get("uri")
        if isinstance(uri, str) and uri.startswith("data:") and not _data_uri(uri):
            bad(f"buffer {k} has a data: URI that is not base64 data (data:...;base64,...)")
    for k, v in enumerate(views):
        index(v.get("buffer"), "buffers", f"bufferView {k}'s buffer")
        size(v.get("byteOffset", 0), f"bufferView {k}'s byteOffset")
        size(v.get("byteLength"), f"bufferView {k}'s byteLength")
        if "byteStride" in v:
            size(v["byteStride"], f"bufferView {k}'s byteStride", 1)
    if accessors and "bufferViews" not in header:  # trimesh fails ("... local variable 'access' ...")
        bad("it has accessors but no bufferViews (add \"bufferViews\": [] for accessors of zeros)")
    asked, on_view = 0, [0] * len(views)  # bytes trimesh makes beyond the buffers' (charged as read)
    for k, a in enumerate(accessors):
        kind, component = a.get("type"), a.get("componentType")
        if kind not in _GLTF_TYPES:
            bad(f"accessor {k} has type {kind!r}, which glTF does not have ({', '.join(_GLTF_TYPES)})")
        if component not in _GLTF_COMPONENTS:
            bad(f"accessor {k} has componentType {component!r}, which glTF does not have "
                f"({', '.join(map(str, _GLTF_COMPONENTS))})")
        size(a.get("count"), f"accessor {k}'s count", 1)
        size(a.get("byteOffset", 0), f"accessor {k}'s byteOffset")
        if "bufferView" in a:
            index(a["bufferView"], "bufferViews", f"accessor {k}'s bufferView")
        element = _GLTF_TYPES[kind] * _GLTF_COMPONENTS[component]
        if "bufferView" in a:  # a copy of a slice of the view (whose bytes the buffer's read counts once)
            on_view[a["bufferView"]] += a["count"] * element
        else:  # zeros of the size it says
            asked += a["count"] * element
        sparse = a.get("sparse")
        if sparse is not None:
            if not isinstance(sparse, dict):
                bad(f"accessor {k}'s sparse is not an object")
            size(sparse.get("count"), f"accessor {k}'s sparse count", 1)
            asked += sparse["count"] * (element + 4)
    asked += sum(max(0, n - v["byteLength"]) for n, v in zip(on_view, views))
    budget.take(asked, f"{where}: its glTF accessors ask for")
    for k, mesh in enumerate(header.get("meshes", [])):
        primitives = mesh.get("primitives", [])
        if not isinstance(primitives, list) or not all(isinstance(p, dict) for p in primitives):
            bad(f"mesh {k}'s primitives are not a list of objects")
        for p in primitives:
            attributes = p.get("attributes", {})
            if not isinstance(attributes, dict):
                bad(f"a primitive of mesh {k} has attributes that are not an object")
            for name, value in attributes.items():
                index(value, "accessors", f"mesh {k}'s {name} accessor")
            if "indices" in p:
                index(p["indices"], "accessors", f"mesh {k}'s indices accessor")
            for name, value in (("POSITION", attributes.get("POSITION")), ("indices", p.get("indices"))):
                a = None if value is None else accessors[value]
                if a is not None and a["type"] != (kind := "VEC3" if name == "POSITION" else "SCALAR"):
                    bad(f"mesh {k}'s {name} (accessor {value}) has type {a['type']}, not {kind}")
                if a is not None and "bufferView" not in a and "sparse" not in a and not p.get("extensions"):
                    bad(f"mesh {k}'s {name} (accessor {value}) has no bufferView, sparse values or extension to "
                        f"decode it: its {a['count']} items are zeros, which draw nothing")
            if "material" in p:
                index(p["material"], "materials", f"mesh {k}'s material")
    _check_nodes(header, nodes, bad, index)


def _check_nodes(header, nodes, bad, index) -> None:
    """Nodes that form trees: at most MAX_NODES, each child of one parent, no cycle, no deeper
    than MAX_NODE_DEPTH; and the scenes' and nodes' indices in range."""
    if len(nodes) > MAX_NODES:
        bad(f"it has {len(nodes)} nodes, over the {MAX_NODES} shade reads")
    parent = [None] * len(nodes)
    for k, node in enumerate(nodes):
        children = node.get("children", [])
        if not isinstance(children, list):
            bad(f"node {k}'s children are not a list")
        for c in children:
            index(c, "nodes", f"a child of node {k}")
            if parent[c] is not None or c == k:
                bad(f"node {c} is a child of node {parent[c] if parent[c] is not None else k} and of node {k} "
                    "(glTF nodes form trees)")
            parent[c] = k
        if "mesh" in node:
            index(node["mesh"], "meshes", f"node {k}'s mesh")
    depth = [0 if p is None else None for p in parent]
    todo = [k for k, p in enumerate(parent) if p is None]
    while todo:
        k = todo.pop()
        if depth[k] > MAX_NODE_DEPTH:
            bad(f"its nodes are nested more than {MAX_NODE_DEPTH} deep")
        for c in nodes[k].get("children", []):
            depth[c] = depth[k] + 1
            todo.append(c)
    if None in depth:
        bad(f"its nodes form a cycle (node {depth.index(None)} is its own ancestor)")
    for k, scene in enumerate(header.get("scenes", [])):
        roots = scene.get("nodes", [])
        if not isinstance(roots, list):
            bad(f"scene {k}'s nodes are not a list")
        for r in roots:
            index(r, "nodes", f"a node of scene {k}")
    if "scene" in header:
        index(header["scene"], "scenes", "its scene")


def _short(value) -> str:
    text = json.dumps(value)
    return text if len(text) <= 40 else text[:40] + "..."


def _whole(value) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _data_uri(uri: str) -> bool:
    """Whether a data: URI holds base64 data that decodes."""
    import base64
    import binascii

    head, comma, body = uri.partition(",")
    if not comma or not head.endswith(";base64"):
        return False
    try:
        base64.b64decode(body, validate=True)
    except (binascii.Error, ValueError):
        return False
    return True


# ---- STL -----------------------------------------------------------------------------------------

def stl_truncated(data: bytes) -> str | None:
    """Why a binary STL is broken, if it is: its header counts triangles the file does not hold."""
    if len(data) < 84 or data[:5].lower() == b"solid":
        return None
    n = int.from_bytes(data[80:84], "little")
    if 84 + 50 * n != len(data):
        return (f"a binary STL whose header counts {n} triangles ({84 + 50 * n} bytes) but the file has "
                f"{len(data)} bytes (truncated or corrupt)")
    return None


# ---- OBJ -----------------------------------------------------------------------------------------

# Old Windows C runtimes print NaN and infinity as 1.#IND, -1.#QNAN, 1.#INF (and 1.#IND00 ...)
_MSVC_SPECIAL = re.compile(rb"(?i)([-+]?)\d+\.#(IND|QNAN|SNAN|NAN|INF)\d*")


def fix_obj(data: bytes) -> bytes:
    """The OBJ with 1.#IND-style numbers written as nan/inf, and every relative (negative) index
    of its f and l lines made absolute (trimesh 5 misreads them in files with several objects):
    index -k is the k-th last v, vt or vn line read so far (the OBJ specification)."""
    if b".#" in data:  # a quick look first: the substitution takes 0.2 s per MB
        data = _MSVC_SPECIAL.sub(lambda m: b"nan" if m[2].upper() != b"INF" else m[1] + b"inf", data)
    if not re.search(rb"(?m)^[ \t]*[fl][ \t].*?(?:^|[\s/])-\d", data):
        return data
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        return data
    counts = {"v": 0, "vt": 0, "vn": 0}
    out = []
    for line in text.splitlines():
        words = line.split()
        if words and words[0] in counts:
            counts[words[0]] += 1
        elif words and words[0] in ("f", "l"):
            def fix(token):
                parts = token.split("/")
                for k, (part, kind) in enumerate(zip(parts, ("v", "vt", "vn"))):
                    if part.startswith("-") and part[1:].isdigit():
                        parts[k] = str(counts[kind] + 1 + int(part))
                return "/".join(parts)
            line = " ".join([words[0]] + [fix(t) for t in words[1:]])
        out.append(line)
    return "\n".join(out).encode("utf-8")


def check_obj_vertices(data: bytes, where: str) -> None:
    """Refuse an OBJ with a v line whose x, y or z is NaN or infinite, numbered as f lines number
    vertices (trimesh drops unused vertices and renumbers the others)."""
    from trimesh.util import decode_text

    bad = []
    for line in decode_text(data).splitlines():
        words = line.split()
        if words[:1] == ["v"]:
            bad.append(_nonfinite_words(words[1:4]))
    if any(bad):
        raise nonfinite_error(where, sum(bad), bad.index(True) + 1)


def _nonfinite_words(words) -> bool:
    try:
        return not all(np.isfinite(float(w)) for w in words)
    except ValueError:
        return False  # trimesh's problem to report


# ---- PLY -----------------------------------------------------------------------------------------

# PLY property types as numpy codes (the names trimesh knows)
_PLY_TYPES = {"char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "i2", "int16": "i2",
              "ushort": "u2", "uint16": "u2", "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
              "int64": "i8", "uint64": "u8", "float16": "f2", "float": "f4", "float32": "f4", "double": "f8",
              "float64": "f8"}


def _size(kind: str) -> int:
    return np.dtype(_PLY_TYPES[kind]).itemsize


def _ply_header(data: bytes):
    """(format, [(element, count, [(property, type or (count type, item type))]], start of the
    body) of a PLY header, or None when it is not one that can be parsed here."""
    end = data.find(b"end_header")
    if not data.startswith(b"ply") or end < 0:
        return None
    start = end + len(b"end_header")
    start += 2 if data[start:start + 2] == b"\r\n" else 1
    fmt, elements = None, []
    try:
        for line in data[:end].decode("ascii").splitlines():
            words = line.split()
            if words[:1] == ["format"]:
                fmt = words[1]
            elif words[:1] == ["element"]:
                elements.append((words[1], int(words[2]), []))
            elif words[:1] == ["property"] and elements:
                if words[1] == "list":
                    elements[-1][2].append((words[4], (words[2], words[3])))
                else:
                    elements[-1][2].append((words[2], words[1]))
    except (UnicodeDecodeError, IndexError, ValueError):
        return None
    return fmt, elements, start


def ply(data: bytes, where: str):
    """(the PLY with bare-CR header lines ending in LF, triangles of its tristrips or None), once
    its element counts are checked against its size: trimesh allocates what a header says."""
    if data.startswith(b"ply\r") and not data.startswith(b"ply\r\n"):
        end = data.find(b"end_header")
        if end > 0:  # the same length: a binary body is unchanged
            data = data[:end + 11].replace(b"\r", b"\n") + data[end + 11:]
    header = _ply_header(data)
    if header is None:
        if data.startswith(b"ply") and b"end_header" in data:
            raise ShadeError(f"cannot read mesh {where}: its PLY header has an element or property line that "
                             "cannot be read (missing words or a count that is not a number?)")
        return data, None
    fmt, elements, start = header
    body = len(data) - start
    for name, count, props in elements:
        for prop, kind in props:
            for k in kind if isinstance(kind, tuple) else (kind,):
                if k not in _PLY_TYPES:
                    raise ShadeError(f"cannot read mesh {where}: its PLY property {name}.{prop} has type {k!r}, "
                                     f"which shade does not read ({', '.join(_PLY_TYPES)})")
        if count < 0:
            raise ShadeError(f"cannot read mesh {where}: its PLY header counts {count} {name!r} rows")
        if not props and (count or fmt != "ascii"):  # trimesh fails (binary: "... 'prop_pop' ...")
            raise ShadeError(f"cannot read mesh {where}: its PLY element {name!r} has no properties; "
                             "it is not supported")
    rows = sum(count for _, count, _ in elements)
    if fmt == "ascii" and rows > (body + 1) // 2:
        raise ShadeError(f"cannot read mesh {where}: an ASCII PLY whose header counts {rows} rows but whose "
                         f"{body} bytes of data hold at most {(body + 1) // 2} (truncated or corrupt)")
    if fmt != "ascii":
        least = sum(count * _row_bytes(props) for _, count, props in elements)
        if least > body:
            raise ShadeError(f"cannot read mesh {where}: a binary PLY whose header counts {rows} rows "
                             f"(at least {least} bytes) but the file has {body} bytes of data (truncated or corrupt)")
        _check_ply_lists(data, fmt, elements, start, where)
    for name, count, props in elements:
        lists = [p[0] for p in props if isinstance(p[1], tuple)]
        if name == "face" and count > 0 and not {"vertex_indices", "vertex_index"} & set(lists):
            raise ShadeError(f"cannot read mesh {where}: its PLY faces have no vertex_indices list "
                             f"(lists: {', '.join(lists) or 'none'}); it is not supported")
    strips = None
    if any(name == "tristrips" and count > 0 for name, count, _ in elements):
        strips = _tristrips(data, fmt, elements, start, where)
    return data, strips


def _check_ply_lists(data, fmt, elements, start, where) -> None:
    """Refuse a binary PLY whose first row of an element (where trimesh reads the lengths of
    every row's lists) has a list of a negative length or one past the end of the file."""
    endian = ">" if fmt == "binary_big_endian" else "<"
    pos = start
    for name, count, props in elements:
        row = 0
        if count == 0:
            continue
        for prop, kind in props:
            if not isinstance(kind, tuple):
                row += _size(kind)
                continue
            t, item = (np.dtype(endian + _PLY_TYPES[k]) for k in kind)
            n = int(np.frombuffer(data, t, 1, pos + row)[0]) if pos + row + t.itemsize <= len(data) else 0
            if n < 0 or pos + row + t.itemsize + n * item.itemsize > len(data):
                raise ShadeError(f"cannot read mesh {where}: a binary PLY whose first {name} row has a "
                                 f"{prop} list of {n} items, {'a negative length' if n < 0 else 'past the end of the file'} "
                                 "(truncated or corrupt)")
            row += t.itemsize + n * item.itemsize
        pos += count * row


def _row_bytes(props) -> int:
    """The fewest bytes a binary PLY row of these properties takes (lists may be empty)."""
    return sum(_size(p[1][0] if isinstance(p[1], tuple) else p[1]) for p in props)


def _tristrips(data, fmt, elements, start, where) -> np.ndarray:
    """(k, 3) triangles of a PLY's tristrips element: each list a run of strips separated by -1;
    triangle j of a strip is (s[j], s[j+1], s[j+2]), every other one reversed (s[j+1], s[j],
    s[j+2]) so that all keep the strip's winding; triangles with a repeated vertex are dropped."""
    index = [k for k, (name, _, _) in enumerate(elements) if name == "tristrips"][0]
    props = elements[index][2]
    names = [p[0] for p in props]
    key = "vertex_indices" if "vertex_indices" in names else "vertex_index"
    if key not in names or not isinstance(props[names.index(key)][1], tuple):
        raise ShadeError(f"cannot read mesh {where}: its PLY tristrips have no vertex_indices list; "
                         "shade reads strips from a list property named vertex_indices")
    lists = []
    if fmt == "ascii":
        lines = data[start:].decode("ascii", "replace").splitlines()
        row = sum(count for _, count, _ in elements[:index])
        for line in lines[row:row + elements[index][1]]:
            words, pos = line.split(), 0
            for name, kind in props:
                n = int(words[pos]) + 1 if isinstance(kind, tuple) else 1
                if name == key:
                    lists.append(np.array(words[pos + 1:pos + n], np.int64))
                pos += n
    else:
        if any(isinstance(p[1], tuple) for _, _, ps in elements[:index] for p in ps):
            raise ShadeError(f"cannot read mesh {where}: a binary PLY whose tristrips follow an element with "
                             "lists is not supported; convert the strips to faces (element face)")
        endian = ">" if fmt == "binary_big_endian" else "<"
        pos = start + sum(count * _row_bytes(ps) for _, count, ps in elements[:index])
        for _ in range(elements[index][1]):
            for name, kind in props:
                if isinstance(kind, tuple):
                    t, item = (np.dtype(endian + _PLY_TYPES[k]) for k in kind)
                    n = int(np.frombuffer(data, t, 1, pos)[0])
                    values = np.frombuffer(data, item, n, pos + t.itemsize)
                    pos += t.itemsize + n * item.itemsize
                    if name == key:
                        lists.append(values.astype(np.int64))
                else:
                    pos += _size(kind)
    tris = []
    for values in lists:
        cuts = np.flatnonzero(values < 0)
        for s in np.split(values, cuts):
            s = s[s >= 0]
            if len(s) < 3:
                continue
            t = np.stack([s[:-2], s[1:-1], s[2:]], axis=1)
            t[1::2, :2] = t[1::2, 1::-1]
            tris.append(t)
    tris = np.concatenate(tris) if tris else np.zeros((0, 3), np.int64)
    return tris[(tris[:, 0] != tris[:, 1]) & (tris[:, 1] != tris[:, 2]) & (tris[:, 2] != tris[:, 0])]


def with_faces(loaded, tris: np.ndarray):
    """The loaded PLY (a PointCloud when it had only strips, else a Trimesh) with these triangles too."""
    import trimesh

    if isinstance(loaded, trimesh.PointCloud):
        colors = np.asarray(loaded.colors) if len(loaded.colors) == len(loaded.vertices) else None
        return trimesh.Trimesh(np.asarray(loaded.vertices), tris, vertex_colors=colors, process=False)
    loaded.faces = np.concatenate([np.asarray(loaded.faces, np.int64).reshape(-1, 3), tris])
    return loaded


# ---- OFF -----------------------------------------------------------------------------------------

OFF_KEYWORD = re.compile(rb"\A((?:\s*#[^\n]*\n)*\s*)([A-Za-z]*off)(?![A-Za-z])", re.I)  # its header, any case
BINARY_OFF = re.compile(rb"\A\s*(ST)?(C)?(N)?(4)?(n)?OFF[ \t]+BINARY[ \t]*\r?\n")


def _off_counts(data: bytes):
    """(vertices, faces, end of the counts) of a text OFF header, or None."""
    m = re.match(rb"\A(?:\s*#[^\n]*\n)*\s*[A-Z]*OFF\s*(?:#[^\n]*\n\s*)*(\d+)\s+(\d+)", data)
    return (int(m[1]), int(m[2]), m.end()) if m else None


def check_off(data: bytes, where: str) -> None:
    """Refuse a text OFF whose header counts more vertices and faces than its lines can hold."""
    if counts := _off_counts(data):
        nv, nf, end = counts
        body = len(data) - end
        if nv + nf > (body + 1) // 2:
            raise ShadeError(f"cannot read mesh {where}: an OFF file whose header counts {nv} vertices and {nf} "
                             f"faces but whose {body} bytes after it hold at most {(body + 1) // 2} lines "
                             "(truncated or corrupt)")


def binary_off(data: bytes, where: str):
    """A Trimesh of a binary OFF (Geomview): after the `OFF BINARY` line, big-endian int32
    counts (vertices, faces, edges); per vertex float32 x y z, then nx ny nz with N, r g b a
    with C, s t with ST; per face int32 n, n indices, a colour count k and k float32 values.
    Polygons are triangulated as trimesh does for text OFF."""
    import trimesh

    m = BINARY_OFF.match(data)
    if m[4] or m[5]:
        raise ShadeError(f"cannot read mesh {where}: binary OFF with 4D or n-dimensional vertices is not "
                         "supported")
    stride = 3 + 3 * bool(m[3]) + 4 * bool(m[2]) + 2 * bool(m[1])
    ints = np.frombuffer(data, ">i4", (len(data) - m.end()) // 4, m.end())
    if len(ints) < 3 or ints[0] < 0 or ints[1] < 0:
        raise ShadeError(f"cannot read mesh {where}: a binary OFF without valid vertex and face counts")
    nv, nf = int(ints[0]), int(ints[1])
    if 3 + nv * stride + 2 * nf > len(ints):
        raise ShadeError(f"cannot read mesh {where}: a binary OFF whose header counts {nv} vertices and {nf} "
                         f"faces (at least {4 * (3 + nv * stride + 2 * nf)} bytes) but the file has "
                         f"{len(data) - m.end()} bytes after its first line (truncated or corrupt)")
    V = ints[3:3 + nv * stride].view(">f4").reshape(nv, stride)[:, :3].astype(np.float64)
    rest = ints[3 + nv * stride:]
    if len(rest) >= 5 * nf and (rest[0:5 * nf:5] == 3).all() and (rest[4:5 * nf:5] == 0).all():
        F = rest[:5 * nf].reshape(nf, 5)[:, 1:4].astype(np.int64)  # all triangles without colours
    else:
        faces, pos = [], 0
        for _ in range(nf):
            n = int(rest[pos]) if pos < len(rest) else -1
            if n < 0 or pos + n + 2 > len(rest) or not 0 <= int(rest[pos + n + 1]) <= len(rest) - pos - n - 2:
                raise ShadeError(f"cannot read mesh {where}: a binary OFF whose faces run past the end of the "
                                 "file (truncated or corrupt)")
            faces.append(rest[pos + 1:pos + 1 + n].astype(np.int64))
            pos += n + 2 + int(rest[pos + n + 1])
        F = trimesh.geometry.triangulate_quads([f for f in faces if len(f) >= 3]).reshape(-1, 3)
    if len(F) and (F.min() < 0 or F.max() >= nv):
        raise ShadeError(f"cannot read mesh {where}: a face refers to a vertex the file does not have "
                         f"(only {nv} vertices)")
    return trimesh.Trimesh(V, F, process=False)
