"""With collisions on, the static check finds no new intersecting pairs where the mush has none.

"New" means not already intersecting in the rest pose. "The mush" is the smoothed skinned
surface that Delta Mush restores its deltas onto (the sweep's state at t = 0, DESIGN
section 3): the library only promises an intersection-free result where the mush is free
of intersections. The test computes the mush itself (uniform Laplacian smoothing of
UsdSkel's skinning over the position-welded polygon edges, the library's default settings)
and asks the library's static check (``dm_deformer_find_self_intersections``) about it.
"""

import pytest
from conftest import CESIUM_MAN, MAKEHUMAN, require, run_bake
from pxr import Sdf, Usd, UsdGeom

from deltamush_usd import rig
from deltamush_usd.cache import CUSTOM_DATA_KEY
from deltamush_usd.deformer import Deformer

CASES = [
    # CesiumMan's walk: the shared asset README lists 101 LBS pairs at t = 0.531 s (frame 16).
    pytest.param(CESIUM_MAN, (15, 17), id="CesiumMan"),
    # MakeHuman on its way to the elbow flex (frame 30): the mush is still free there, plain
    # Delta Mush already intersects (64 new pairs, measured when this test was written).
    pytest.param(MAKEHUMAN, (14, 14), id="MakeHuman"),
]


def _neighbours(character):
    """Welded id of every input vertex and the welded ids adjacent through polygon edges."""
    welded, ids = {}, []
    points = character.rest_points
    for v in range(character.vertex_count):
        ids.append(welded.setdefault(tuple(points[3 * v : 3 * v + 3]), len(welded)))
    adjacent = [set() for _ in welded]
    start = 0
    for size in character.face_sizes:
        corners = [ids[i] for i in character.face_indices[start : start + size]]
        for a, b in zip(corners, corners[1:] + corners[:1]):
            if a != b:
                adjacent[a].add(b)
                adjacent[b].add(a)
        start += size
    return ids, [sorted(n) for n in adjacent]


def _mush(positions, ids, adjacent, iterations, step):
    """Uniform Laplacian smoothing, ``p += step * (mean of neighbours - p)``, Jacobi."""
    current = [None] * len(adjacent)
    for v, w in enumerate(ids):
        current[w] = positions[3 * v : 3 * v + 3]
    for _ in range(iterations):
        current = [
            [p[c] + step * (sum(current[j][c] for j in n) / len(n) - p[c]) for c in range(3)]
            if n
            else p
            for p, n in zip(current, adjacent)
        ]
    out = type(positions)("f")
    for w in ids:
        out.extend(current[w])
    return out


@pytest.mark.parametrize("input_path,frames", CASES)
def test_no_new_intersections_where_the_mush_has_none(tmp_path, input_path, frames):
    source = require(input_path)
    stage = rig.open_stage(source)
    (character,) = rig.read_characters(stage)
    checker = Deformer(character.rest_points, character.face_sizes, character.face_indices)
    settings = checker.default_settings()
    ids, adjacent = _neighbours(character)
    rest_pairs = checker.self_intersections(character.rest_points)

    free_mush = []
    for t in range(frames[0], frames[1] + 1):
        mush = _mush(
            character.usd_skinned_points(t),
            ids,
            adjacent,
            settings.smoothing_iterations,
            settings.smoothing_step,
        )
        if not checker.self_intersections(mush) - rest_pairs:
            free_mush.append(float(t))
    assert free_mush, "the mush intersects itself at every frame tested: pick other frames"

    plain = run_bake(source, tmp_path / "plain.usda", frames, collisions=False)
    resolved = run_bake(source, tmp_path / "resolved.usda", frames)
    by_time = {f.time: f for f in resolved.frames}
    plain_by_time = {f.time: f for f in plain.frames}
    # Non-vacuous: without resolution, Delta Mush does intersect at some of these frames.
    assert any(plain_by_time[t].new_pairs_after > 0 for t in free_mush)
    left = {t: by_time[t].new_pairs_after for t in free_mush if by_time[t].new_pairs_after}
    assert not left, f"new intersecting pairs left where the mush has none: {left}"


def test_min_separation_reaches_the_library(tmp_path):
    """A larger gap stops the colliding vertices elsewhere, and the cache layer records it."""
    source = require(CESIUM_MAN)
    mesh_path, frames = "/CesiumMan/Cesium_Man_0", (16, 16)
    default = run_bake(source, tmp_path / "default.usda", frames)
    wider = run_bake(source, tmp_path / "wider.usda", frames, min_separation=3e-3)
    for summary in (default, wider):
        (frame,) = summary.frames
        assert frame.events > 0 and frame.new_pairs_after == 0, frame

    def points(name):
        stage = Usd.Stage.Open(str(tmp_path / name))
        return UsdGeom.Mesh(stage.GetPrimAtPath(mesh_path)).GetPointsAttr().Get(16)

    assert points("default.usda") != points("wider.usda")
    cache = Sdf.Layer.FindOrOpen(str(tmp_path / "wider.cache.usda"))
    assert abs(cache.customLayerData[CUSTOM_DATA_KEY]["min_separation"] - 3e-3) < 1e-9
    # 3e-3 is below CesiumMan's median edge (about 1.1e-2 of the diagonal): no warning.
    assert not [w for w in wider.warnings if "median edge" in w], wider.warnings


def test_median_edge_length_is_the_welded_meshs():
    """The library's median edge, relative to the diagonal, from the polygon edges welded by
    position (the upper middle length), computed here from the rest points."""
    source = require(CESIUM_MAN)
    (character,) = rig.read_characters(rig.open_stage(source))
    ids, adjacent = _neighbours(character)
    points = [None] * len(adjacent)
    for v, w in enumerate(ids):
        points[w] = character.rest_points[3 * v : 3 * v + 3]
    lengths = sorted(
        sum((points[a][c] - points[b][c]) ** 2 for c in range(3)) ** 0.5
        for a, near in enumerate(adjacent)
        for b in near
        if a < b
    )
    extent = [max(p[c] for p in points) - min(p[c] for p in points) for c in range(3)]
    expected = lengths[len(lengths) // 2] / sum(e * e for e in extent) ** 0.5
    with Deformer(character.rest_points, character.face_sizes, character.face_indices) as d:
        assert d.median_edge_length() == pytest.approx(expected, rel=1e-5)


def test_a_separation_above_the_median_edge_warns_and_bakes(tmp_path):
    """2e-2 is above CesiumMan's median edge: the bake says it will be slow, and still
    resolves the frame."""
    source = require(CESIUM_MAN)
    summary = run_bake(source, tmp_path / "thick.usda", (16, 16), min_separation=2e-2)
    (frame,) = summary.frames
    assert frame.events > 0 and frame.new_pairs_after == 0, frame
    slow = [w for w in summary.warnings if "above its median edge length" in w]
    assert len(slow) == 1, summary.warnings
    assert any(line == f"warning: {slow[0]}" for line in summary.lines())
