"""The structure of what a bake writes: sublayers, time metadata, extents, blocked skinning."""

import hashlib

import pytest
from conftest import CESIUM_MAN, require, run_bake, skinned_mesh_paths
from pxr import Sdf, Usd, UsdGeom

MESH = "/CesiumMan/Cesium_Man_0"


@pytest.fixture(scope="module")
def baked(tmp_path_factory):
    """CesiumMan, frames 0..2 with Delta Mush, into a .usda stage; plus the input's hash."""
    source = require(CESIUM_MAN)
    before = hashlib.sha256(source.read_bytes()).hexdigest()
    out = tmp_path_factory.mktemp("layers") / "shot.usda"
    summary = run_bake(source, out, (0, 2), collisions=False)
    return summary, out, before


def test_stage_sublayers_cache_over_input_with_relative_paths(baked):
    summary, out, _ = baked
    layer = Sdf.Layer.FindOrOpen(str(out))
    cache_path, input_path = list(layer.subLayerPaths)
    assert cache_path == "./shot.cache.usda"
    assert not input_path.startswith("/") and input_path.endswith("CesiumMan.usda")
    assert (out.parent / input_path).resolve() == CESIUM_MAN.resolve()
    assert summary.cache_path == out.parent / "shot.cache.usda"


def test_time_metadata_is_copied(baked):
    _, out, _ = baked
    source = Sdf.Layer.FindOrOpen(str(CESIUM_MAN))
    for path in (out, out.parent / "shot.cache.usda"):
        layer = Sdf.Layer.FindOrOpen(str(path))
        assert layer.timeCodesPerSecond == source.timeCodesPerSecond == 30
        assert layer.framesPerSecond == source.framesPerSecond
        assert (layer.startTimeCode, layer.endTimeCode) == (0, 2)
    stage = Usd.Stage.Open(str(out))
    assert UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.y
    assert UsdGeom.GetStageMetersPerUnit(stage) == 1
    assert stage.GetDefaultPrim().GetPath() == "/CesiumMan"


def test_every_sample_has_points_and_matching_extent(baked):
    _, out, _ = baked
    cache = Sdf.Layer.FindOrOpen(str(out.parent / "shot.cache.usda"))
    points_path = Sdf.Path(MESH).AppendProperty("points")
    extent_path = Sdf.Path(MESH).AppendProperty("extent")
    assert cache.ListTimeSamplesForPath(points_path) == [0.0, 1.0, 2.0]
    assert cache.ListTimeSamplesForPath(extent_path) == [0.0, 1.0, 2.0]
    stage = Usd.Stage.Open(str(out))
    mesh = UsdGeom.Mesh(stage.GetPrimAtPath(MESH))
    for t in (0, 1, 2):
        points = mesh.GetPointsAttr().Get(t)
        assert list(mesh.GetExtentAttr().Get(t)) == list(UsdGeom.PointBased.ComputeExtent(points))
    # Samples differ from frame to frame: the cache is animated.
    assert mesh.GetPointsAttr().Get(0) != mesh.GetPointsAttr().Get(2)


def test_skinning_is_blocked_in_the_output(baked):
    _, out, _ = baked
    assert skinned_mesh_paths(Usd.Stage.Open(str(CESIUM_MAN))) == [Sdf.Path(MESH)]
    assert skinned_mesh_paths(Usd.Stage.Open(str(out))) == []
    cache = Sdf.Layer.FindOrOpen(str(out.parent / "shot.cache.usda"))
    rel = cache.GetRelationshipAtPath(Sdf.Path(MESH).AppendProperty("skel:skeleton"))
    assert (
        rel is not None and rel.targetPathList.isExplicit and not rel.targetPathList.explicitItems
    )


def test_input_is_never_modified(baked):
    _, _, before = baked
    assert hashlib.sha256(CESIUM_MAN.read_bytes()).hexdigest() == before


@pytest.mark.parametrize("ext,magic", [(".usdc", b"PXR-USDC"), (".usda", b"#usda")])
def test_format_follows_the_extension(tmp_path, rig_file, ext, magic):
    out = tmp_path / f"rig{ext}"
    run_bake(rig_file, out, (1, 1), check=False)
    for path in (out, tmp_path / f"rig.cache{ext}"):
        assert path.read_bytes().startswith(magic)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([out.name, f"rig.cache{ext}"])


def test_skel_root_is_retyped_so_bounds_cover_the_baked_points(baked):
    _, out, _ = baked
    stage = Usd.Stage.Open(str(out))
    root = stage.GetPrimAtPath("/CesiumMan")
    assert root.GetTypeName() == "Xform"
    mesh = UsdGeom.Mesh(stage.GetPrimAtPath(MESH))
    for t in (0, 2):
        lo, hi = mesh.GetExtentAttr().Get(t)
        bound = UsdGeom.BBoxCache(t, [UsdGeom.Tokens.default_]).ComputeWorldBound(root)
        box = bound.ComputeAlignedRange()
        # Everything baked is inside the root's bound (a SkelRoot would bound the joints only).
        assert all(
            box.GetMin()[i] <= lo[i] + 1e-6 and hi[i] - 1e-6 <= box.GetMax()[i] for i in range(3)
        )
