"""Render-farm use: chunks baked independently, then stitched, equal one bake."""

import pytest
from conftest import CESIUM_MAN, require, run_bake
from pxr import Sdf, Usd, UsdGeom

from deltamush_usd.errors import AdapterError
from deltamush_usd.stitch import stitch

MESH = "/CesiumMan/Cesium_Man_0"


def _samples(stage_path):
    stage = Usd.Stage.Open(str(stage_path))
    mesh = UsdGeom.Mesh(stage.GetPrimAtPath(MESH))
    times = mesh.GetPointsAttr().GetTimeSamples()
    return {t: (mesh.GetPointsAttr().Get(t), mesh.GetExtentAttr().Get(t)) for t in times}


def test_chunked_bake_plus_stitch_equals_single_bake(tmp_path):
    source = require(CESIUM_MAN)
    run_bake(source, tmp_path / "single.usda", (0, 3), check=False)
    run_bake(source, tmp_path / "chunk_b.usdc", (2, 3), check=False)
    run_bake(source, tmp_path / "chunk_a.usda", (0, 1), check=False)
    cache_path, times = stitch(
        [tmp_path / "chunk_b.usdc", tmp_path / "chunk_a.usda"], tmp_path / "shot.usda"
    )
    assert times == [0.0, 1.0, 2.0, 3.0]
    single, stitched = _samples(tmp_path / "single.usda"), _samples(tmp_path / "shot.usda")
    assert sorted(stitched) == [0.0, 1.0, 2.0, 3.0]
    assert stitched == single  # bit for bit: every frame is baked independently
    single_layer = Sdf.Layer.FindOrOpen(str(tmp_path / "single.usda"))
    shot_layer = Sdf.Layer.FindOrOpen(str(tmp_path / "shot.usda"))
    for name in (
        "timeCodesPerSecond",
        "framesPerSecond",
        "startTimeCode",
        "endTimeCode",
        "defaultPrim",
    ):
        assert getattr(shot_layer, name) == getattr(single_layer, name)
    assert list(shot_layer.subLayerPaths)[0] == "./shot.cache.usda"
    assert list(shot_layer.subLayerPaths)[1] == list(single_layer.subLayerPaths)[1]
    cache = Sdf.Layer.FindOrOpen(str(cache_path))
    assert (cache.startTimeCode, cache.endTimeCode) == (0, 3)


def test_stitch_refuses_chunks_baked_with_other_settings(tmp_path):
    source = require(CESIUM_MAN)
    run_bake(source, tmp_path / "a.usda", (0, 0), check=False, collisions=False)
    run_bake(source, tmp_path / "b.usda", (1, 1), check=False, mush=False, collisions=False)
    with pytest.raises(AdapterError, match="was baked with"):
        stitch([tmp_path / "a.usda", tmp_path / "b.usda"], tmp_path / "shot.usda")
    assert not (tmp_path / "shot.usda").exists()
    assert not (tmp_path / "shot.cache.usda").exists()
