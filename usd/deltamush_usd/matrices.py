"""Gf matrices to the C API's matrix layout.

Gf uses row vectors: a point transforms as ``p' = p * M`` and the translation sits in the
last row. The C API uses column vectors (``p' = M p``, translation in the last column) and
stores matrices column-major. The column-vector matrix is the transpose of the row-vector
one, and the column-major storage of a transpose is the row-major storage of the original:
so a Gf matrix's own flat (row-major) storage already is the C API's column-major storage.
``tests/test_matrices.py`` checks this against a transform computed both ways.
"""

from array import array

from pxr import Gf, UsdSkel, Vt

_IDENTITY = Gf.Matrix4d(1.0)


def flatten_matrices(matrices, extra_identities=0):
    """Column-major float32 storage (16 floats each) of a ``Vt.Matrix4dArray``.

    ``extra_identities`` identity matrices are appended (the bone that joints a mesh names
    but its skeleton lacks are mapped to, as UsdSkel's joint mapper does).
    """
    if not isinstance(matrices, Vt.Matrix4dArray):
        matrices = Vt.Matrix4dArray(list(matrices))
    flat = array("f", memoryview(matrices).cast("B").cast("d"))
    for _ in range(extra_identities):
        flat.extend(_IDENTITY_FLAT)
    return flat


_IDENTITY_FLAT = array("f", [float(_IDENTITY[r][c]) for r in range(4) for c in range(4)])


def is_identity(matrix, tolerance=0.0):
    """Whether a ``Gf.Matrix4d`` equals the identity within ``tolerance`` per entry."""
    return all(abs(matrix[r][c] - _IDENTITY[r][c]) <= tolerance for r in range(4) for c in range(4))


def transform_points(matrix, points):
    """``points`` (``Vt.Vec3fArray``) times ``matrix`` (row vectors), as a new array; the
    array itself when ``matrix`` is the identity.

    Runs in C++: UsdSkel's linear blend skinning with ``matrix`` as the geomBindTransform and
    one identity joint of weight 1 is exactly ``p * matrix`` (a Python loop is ~1000x slower).
    """
    if matrix == _IDENTITY:
        return points
    n = len(points)
    out = Vt.Vec3fArray(points)
    joints = Vt.Matrix4dArray([_IDENTITY])
    if not UsdSkel.SkinPointsLBS(
        matrix, joints, Vt.IntArray(n), Vt.FloatArray(n, 1.0), 1, out, True
    ):
        raise ValueError("UsdSkel.SkinPointsLBS refused to transform the points")
    return out
