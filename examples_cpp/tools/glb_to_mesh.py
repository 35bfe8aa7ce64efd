#!/usr/bin/env python3
"""Write the rest mesh of a skinned glTF character as OBJ or ASCII PLY (by OUT's extension).

Every triangle primitive of every skinned mesh node, in file order, goes into one mesh, as
the deformer receives them. Vertices keep glTF's order and splitting (UV seams, unindexed
primitives), so OpenMesh sees exactly the vertices and faces the library is given.
Standard library only (a .glb is a JSON chunk plus one binary chunk).

usage: glb_to_mesh.py IN.glb OUT.obj|OUT.ply
"""
import json
import struct
import sys

COMPONENT_FORMATS = {5121: "B", 5123: "H", 5125: "I", 5126: "f"}
TYPE_SIZES = {"SCALAR": 1, "VEC3": 3}
TRIANGLES = 4


def read_glb(path):
    """Returns (gltf JSON, binary chunk) of a .glb file."""
    with open(path, "rb") as f:
        data = f.read()
    magic, _version, _length = struct.unpack_from("<4sII", data, 0)
    if magic != b"glTF":
        raise ValueError(f"{path}: not a binary glTF file")
    offset, doc, blob = 12, None, b""
    while offset < len(data):
        size, kind = struct.unpack_from("<I4s", data, offset)
        chunk = data[offset + 8 : offset + 8 + size]
        if kind == b"JSON":
            doc = json.loads(chunk)
        elif kind == b"BIN\x00":
            blob = chunk
        offset += 8 + size
    return doc, blob


def read_accessor(doc, blob, index):
    """Returns the elements of an accessor as a list of tuples."""
    acc = doc["accessors"][index]
    view = doc["bufferViews"][acc["bufferView"]]
    fmt = COMPONENT_FORMATS[acc["componentType"]]
    width = TYPE_SIZES[acc["type"]]
    item = struct.calcsize("<" + fmt * width)
    stride = view.get("byteStride", item)
    start = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
    return [
        struct.unpack_from("<" + fmt * width, blob, start + i * stride)
        for i in range(acc["count"])
    ]


def skinned_rest_mesh(doc, blob):
    """Concatenates the skinned triangle primitives: (positions, triangles)."""
    positions, triangles = [], []
    for node in doc.get("nodes", []):
        if "skin" not in node or "mesh" not in node:
            continue
        for prim in doc["meshes"][node["mesh"]]["primitives"]:
            if prim.get("mode", TRIANGLES) != TRIANGLES:
                continue
            points = read_accessor(doc, blob, prim["attributes"]["POSITION"])
            if "indices" in prim:
                corners = [i[0] for i in read_accessor(doc, blob, prim["indices"])]
            else:
                corners = list(range(len(points)))
            base = len(positions)
            positions.extend(points)
            triangles.extend(
                tuple(base + c for c in corners[k : k + 3])
                for k in range(0, len(corners) - 2, 3)
            )
    return positions, triangles


def obj_text(positions, triangles):
    """Wavefront OBJ (1-based indices)."""
    lines = ["# rest mesh written by examples_cpp/tools/glb_to_mesh.py"]
    lines += ["v %r %r %r" % p for p in positions]
    lines += ["f %d %d %d" % (a + 1, b + 1, c + 1) for a, b, c in triangles]
    return "\n".join(lines) + "\n"


def ply_text(positions, triangles):
    """ASCII PLY (0-based indices)."""
    lines = [
        "ply",
        "format ascii 1.0",
        "comment rest mesh written by examples_cpp/tools/glb_to_mesh.py",
        f"element vertex {len(positions)}",
        "property float x",
        "property float y",
        "property float z",
        f"element face {len(triangles)}",
        "property list uchar int vertex_indices",
        "end_header",
    ]
    lines += ["%r %r %r" % p for p in positions]
    lines += ["3 %d %d %d" % t for t in triangles]
    return "\n".join(lines) + "\n"


def main(argv):
    if len(argv) != 3:
        sys.exit("usage: glb_to_mesh.py IN.glb OUT.obj|OUT.ply")
    doc, blob = read_glb(argv[1])
    positions, triangles = skinned_rest_mesh(doc, blob)
    if not triangles:
        sys.exit(f"{argv[1]}: no skinned triangle primitive")
    writers = {"obj": obj_text, "ply": ply_text}
    ext = argv[2].rsplit(".", 1)[-1].lower()
    if ext not in writers:
        sys.exit(f"{argv[2]}: extension must be .obj or .ply")
    with open(argv[2], "w") as f:
        f.write(writers[ext](positions, triangles))
    print(f"{argv[2]}: {len(positions)} vertices, {len(triangles)} triangles")


if __name__ == "__main__":
    main(sys.argv)
