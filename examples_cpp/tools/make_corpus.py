#!/usr/bin/env python3
"""Writes the parity corpus (examples_cpp/corpus/): small meshes, each showing one kind of
surface or one oddity, in OBJ, OFF, PLY (ASCII and binary) and STL. The files are committed;
run this script to regenerate them after changing it.

usage: make_corpus.py [CORPUS_DIR]
"""
import math
import os
import struct
import sys


def obj(verts, faces, comment):
    lines = [f"# {comment}"] + ["v %g %g %g" % v for v in verts]
    lines += ["f " + " ".join(str(i + 1) for i in f) for f in faces]
    return "\n".join(lines) + "\n"


def off(verts, faces, comment, comment_after_header=False):
    head = ["OFF", f"# {comment}"] if comment_after_header else ["OFF"]
    lines = head + [f"{len(verts)} {len(faces)} 0"] + ["%g %g %g" % v for v in verts]
    lines += [" ".join(str(x) for x in [len(f), *f]) for f in faces]
    return "\n".join(lines) + "\n"


def ply_header(verts, faces, comment, fmt):
    return (
        f"ply\nformat {fmt} 1.0\ncomment {comment}\nelement vertex {len(verts)}\n"
        "property float x\nproperty float y\nproperty float z\n"
        f"element face {len(faces)}\nproperty list uchar int vertex_indices\nend_header\n"
    )


def ply_ascii(verts, faces, comment):
    lines = ["%g %g %g" % v for v in verts]
    lines += [" ".join(str(x) for x in [len(f), *f]) for f in faces]
    return ply_header(verts, faces, comment, "ascii") + "\n".join(lines) + "\n"


def ply_binary(verts, faces, comment):
    body = b"".join(struct.pack("<3f", *v) for v in verts)
    body += b"".join(struct.pack(f"<B{len(f)}i", len(f), *f) for f in faces)
    return ply_header(verts, faces, comment, "binary_little_endian").encode() + body


def stl(verts, faces, comment):
    lines = [f"solid {comment}"]
    for f in faces:
        lines += ["  facet normal 0 0 0", "    outer loop"]
        lines += ["      vertex %g %g %g" % verts[i] for i in f]
        lines += ["    endloop", "  endfacet"]
    return "\n".join(lines + [f"endsolid {comment}"]) + "\n"


def cube():
    v = [(x, y, z) for x in (0, 1) for y in (0, 1) for z in (0, 1)]
    f = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    return v, f


def tube(around=12, along=16, radius=0.5, length=4.0):
    """Closed cylinder along y: quad sides, one n-gon cap at each end."""
    v = [
        (radius * math.cos(2 * math.pi * a / around), length * s / along,
         radius * math.sin(2 * math.pi * a / around))
        for s in range(along + 1) for a in range(around)
    ]
    f = []
    for s in range(along):
        for a in range(around):
            b = (a + 1) % around
            f.append((s * around + a, (s + 1) * around + a, (s + 1) * around + b, s * around + b))
    f.append(tuple(range(around)))
    f.append(tuple(along * around + a for a in reversed(range(around))))
    return v, f


def grid(n=4):
    """Open n x n quad sheet."""
    v = [(x, y, 0) for y in range(n + 1) for x in range(n + 1)]
    f = [(y * (n + 1) + x, y * (n + 1) + x + 1, (y + 1) * (n + 1) + x + 1, (y + 1) * (n + 1) + x)
         for y in range(n) for x in range(n)]
    return v, f


def hexagonal_prism():
    """Closed prism: two hexagons and six quads."""
    ring = [(math.cos(k * math.pi / 3), math.sin(k * math.pi / 3)) for k in range(6)]
    v = [(x, y, 0) for x, y in ring] + [(x, y, 1) for x, y in ring]
    f = [tuple(reversed(range(6))), tuple(range(6, 12))]
    f += [(k, (k + 1) % 6, 6 + (k + 1) % 6, 6 + k) for k in range(6)]
    return v, f


def icosphere():
    t = (1 + 5 ** 0.5) / 2
    v = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t),
         (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    f = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
         (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
         (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    return v, f


def annulus(around=8):
    """Open ring of quads: two boundary loops."""
    v = [(r * math.cos(2 * math.pi * a / around), r * math.sin(2 * math.pi * a / around), 0)
         for r in (1, 2) for a in range(around)]
    f = [(a, (a + 1) % around, around + (a + 1) % around, around + a) for a in range(around)]
    return v, f


def seam_strip():
    """A 2x1 quad strip whose middle column is stored twice (a UV seam): coincident copies."""
    v = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (1, 1, 0),  # left quad
         (1, 0, 0), (2, 0, 0), (1, 1, 0), (2, 1, 0)]  # right quad, its own copies of x = 1
    return v, [(0, 1, 3, 2), (4, 5, 7, 6)]


def tetra():
    v = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
    return v, [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]


MESHES = {
    "closed_cube_quads.obj": (obj, cube(), "closed surface of quads"),
    "closed_tube_quads.obj": (obj, tube(), "closed cylinder: quads and two 12-gon caps"),
    "open_grid_quads.off": (off, grid(), "open 4x4 quad sheet"),
    "closed_prism_ngons.obj": (obj, hexagonal_prism(), "closed prism: hexagons and quads"),
    "closed_icosphere_binary.ply": (ply_binary, icosphere(), "closed triangles, binary PLY"),
    "open_annulus.ply": (ply_ascii, annulus(), "open ring: two boundary loops"),
    "closed_tetra.stl": (stl, tetra(), "closed tetrahedron, ASCII STL"),
    "coincident_duplicates.obj": (obj, seam_strip(), "seam: coincident copies of 2 vertices"),
    "unreferenced_vertices.ply": (
        ply_ascii,
        (tetra()[0] + [(5, 5, 5), (6, 6, 6)], tetra()[1]),
        "closed tetrahedron plus 2 vertices no face uses",
    ),
    "degenerate_faces.off": (
        off,
        (grid(2)[0] + [(3, 0, 0), (4, 0, 0), (5, 0, 0)],
         grid(2)[1] + [(0, 1, 1), (9, 10, 11), (2, 9, 5, 9)]),
        "sheet plus a face with a repeated index, a zero-area triangle, and a quad"
        " with 3 distinct corners",
    ),
    "obj_repeated_corners.obj": (
        obj,
        (grid(2)[0], grid(2)[1] + [(0, 1, 1), (2, 5, 5, 2)]),
        "OpenMesh's OBJ reader removes repeated corners and skips what is left with < 3",
    ),
    "nonmanifold_fin.obj": (
        obj,
        ([(0, 0, 0), (1, 0, 0), (0.5, 1, 0), (0.5, -1, 0), (0.5, 0, 1)],
         [(0, 1, 2), (1, 0, 3), (0, 1, 4)]),
        "three triangles on one edge (a fin)",
    ),
    "nonmanifold_bowtie.off": (
        off,
        ([(0, 0, 0), (1, 1, 0), (1, -1, 0), (-1, 1, 0), (-1, -1, 0)], [(0, 2, 1), (0, 3, 4)]),
        "two triangles sharing only a vertex (a bowtie)",
    ),
    "inconsistent_orientation.obj": (
        obj,
        (grid(2)[0], [grid(2)[1][0], grid(2)[1][1][::-1], grid(2)[1][2], grid(2)[1][3]]),
        "2x2 sheet with one quad flipped",
    ),
    "off_comment_after_header.off": (
        lambda v, f, c: off(v, f, c, comment_after_header=True),
        cube(),
        "a comment after the OFF header (OpenMesh 9 reads this as an empty mesh)",
    ),
}

BAD = {
    # (A PLY whose header has an unknown line after "format" makes OpenMesh 9's reader loop
    # forever, so the garbage file has no PLY magic at all.)
    "bad/garbage.ply": b"this is not a mesh\n\x00\x01\x02",
    "bad/unknown_header_line.ply": b"ply\nformat ascii 1.0\nthis is not a header\nelement vertex 3\n"
    b"property float x\nproperty float y\nproperty float z\nelement face 1\n"
    b"property list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    "bad/truncated.off": b"OFF\n3 1 0\n0 0 0\n1 0 0\n",
    "bad/empty.off": b"OFF\n0 0 0\n",
    "bad/points_only.obj": b"# vertices but no faces\nv 0 0 0\nv 1 0 0\nv 0 1 0\n",
    "bad/mesh.xyz": b"0 0 0\n1 0 0\n0 1 0\n",
}


def main(argv):
    root = argv[1] if len(argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "corpus")
    os.makedirs(os.path.join(root, "bad"), exist_ok=True)
    for name, (writer, (verts, faces), comment) in MESHES.items():
        data = writer(verts, faces, comment)
        with open(os.path.join(root, name), "wb") as f:
            f.write(data if isinstance(data, bytes) else data.encode())
    for name, data in BAD.items():
        with open(os.path.join(root, name), "wb") as f:
            f.write(data)
    print(f"wrote {len(MESHES)} meshes and {len(BAD)} bad files to {root}")


if __name__ == "__main__":
    main(sys.argv)
