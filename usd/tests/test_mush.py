"""With Delta Mush on, the bake differs from plain skinning, stays finite and close to it."""

import math

import pytest
from conftest import CESIUM_MAN, MAKEHUMAN, bbox_diagonal, max_distance, require, run_bake
from pxr import Usd, UsdGeom

CASES = [
    pytest.param(CESIUM_MAN, "/CesiumMan/Cesium_Man_0", (15, 16), id="CesiumMan"),
    pytest.param(
        MAKEHUMAN,
        "/MakeHuman_female_game_engine/MakeHuman_female_game_engine_0",
        (30, 30),
        id="MakeHuman",
    ),
]


def _points(stage_path, mesh_path, t):
    stage = Usd.Stage.Open(str(stage_path))
    return UsdGeom.Mesh(stage.GetPrimAtPath(mesh_path)).GetPointsAttr().Get(t)


@pytest.mark.parametrize("input_path,mesh_path,frames", CASES)
def test_delta_mush_differs_from_skinning_and_stays_finite(tmp_path, input_path, mesh_path, frames):
    source = require(input_path)
    run_bake(source, tmp_path / "plain.usdc", frames, mush=False, collisions=False, check=False)
    run_bake(source, tmp_path / "mush.usdc", frames, collisions=False, check=False)
    run_bake(source, tmp_path / "mush3.usdc", frames, iterations=3, collisions=False, check=False)
    input_stage = Usd.Stage.Open(str(source))
    rest = UsdGeom.Mesh(input_stage.GetPrimAtPath(mesh_path)).GetPointsAttr().Get()
    diagonal = bbox_diagonal(rest)
    for t in range(frames[0], frames[1] + 1):
        plain = _points(tmp_path / "plain.usdc", mesh_path, t)
        mush = _points(tmp_path / "mush.usdc", mesh_path, t)
        mush3 = _points(tmp_path / "mush3.usdc", mesh_path, t)
        assert len(mush) == len(plain) == len(rest)
        assert all(math.isfinite(c) for p in mush for c in p)
        moved = max_distance(mush, plain) / diagonal
        # Delta Mush changes the skinned shape (bulges, collapsed joints) but only locally.
        assert 1e-4 < moved < 0.05, f"max |mush - skinning| = {moved:.3g} of the diagonal"
        # The iteration count reaches the library: 3 iterations give another result.
        assert max_distance(mush3, mush) / diagonal > 1e-6
