"""Gf's row-vector matrices versus the C API's column-major column-vector storage."""

import math

from pxr import Gf, Vt

from deltamush_usd.matrices import flatten_matrices, transform_points


def _column_major_apply(flat, p):
    """Applies a column-major 4x4 (column vectors) to point ``p``: M[r][c] = flat[4c + r]."""
    return tuple(sum(flat[4 * c + r] * (list(p) + [1.0])[c] for c in range(4)) for r in range(3))


def test_gf_storage_is_the_column_major_column_vector_matrix():
    m = (
        Gf.Matrix4d().SetScale(Gf.Vec3d(1.5, 0.5, 2.0))
        * Gf.Matrix4d().SetRotate(Gf.Rotation(Gf.Vec3d(1, 2, 3), 37))
        * Gf.Matrix4d().SetTranslate(Gf.Vec3d(4, -5, 6))
    )
    flat = flatten_matrices(Vt.Matrix4dArray([m]))
    assert len(flat) == 16
    # The translation must land in the last column of the column-vector matrix.
    assert (flat[12], flat[13], flat[14], flat[15]) == (4.0, -5.0, 6.0, 1.0)
    for p in [(0, 0, 0), (1, 0, 0), (0.3, -2, 5)]:
        expected = m.Transform(Gf.Vec3d(*p))
        got = _column_major_apply(flat, p)
        assert math.dist(got, expected) < 1e-5


def test_extra_identities_are_appended():
    flat = flatten_matrices(Vt.Matrix4dArray([Gf.Matrix4d(2.0)]), extra_identities=1)
    assert len(flat) == 32
    assert list(flat[16:]) == [1.0 if r == c else 0.0 for c in range(4) for r in range(4)]
    assert flat[0] == 2.0


def test_transform_points_uses_row_vectors():
    m = Gf.Matrix4d().SetRotate(Gf.Rotation(Gf.Vec3d(0, 0, 1), 90)) * Gf.Matrix4d().SetTranslate(
        Gf.Vec3d(1, 0, 0)
    )
    out = transform_points(m, Vt.Vec3fArray([(1, 0, 0)]))
    # Rotate (1,0,0) by 90 degrees about Z to (0,1,0), then translate by (1,0,0).
    assert math.dist(out[0], (1, 1, 0)) < 1e-6
    same = Vt.Vec3fArray([(1, 2, 3)])
    assert transform_points(Gf.Matrix4d(1), same) is same


def test_transform_points_matches_gf_on_many_points():
    m = Gf.Matrix4d().SetRotate(Gf.Rotation(Gf.Vec3d(1, 1, 0), 50)) * Gf.Matrix4d().SetTranslate(
        Gf.Vec3d(-2, 0.5, 3)
    )
    points = Vt.Vec3fArray([(0.01 * i, 1 - 0.02 * i, 0.5) for i in range(200)])
    out = transform_points(m, points)
    assert len(out) == len(points)
    for p, q in zip(points, out):
        assert math.dist(q, m.Transform(Gf.Vec3d(p))) < 1e-5
