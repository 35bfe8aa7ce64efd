"""With Delta Mush and collisions off, the bake must equal ``UsdSkel.BakeSkinning``."""

import pytest
from conftest import (
    CESIUM_MAN,
    MAKEHUMAN,
    bbox_diagonal,
    build_rig,
    max_distance,
    require,
    run_bake,
    usd_baked_stage,
    world_points,
)
from pxr import Usd, UsdSkel

#: Relative tolerance: 1e-5 of the rest mesh's bounding-box diagonal.
TOLERANCE = 1e-5

CASES = [
    pytest.param(CESIUM_MAN, (0, 3), id="CesiumMan"),
    # 30 = the elbow_flex pose (t = 1 s at 30 fps), 90 the deep squat.
    pytest.param(MAKEHUMAN, (29, 30), id="MakeHuman"),
    pytest.param(MAKEHUMAN, (90, 90), id="MakeHuman-squat"),
]


def _compare_with_usd(input_path, output_path, frames):
    summary = run_bake(input_path, output_path, frames, mush=False, collisions=False, check=False)
    assert summary.times == [float(t) for t in range(frames[0], frames[1] + 1)]
    ours = Usd.Stage.Open(str(output_path))
    reference = usd_baked_stage(input_path, *frames)
    rest = Usd.Stage.Open(str(input_path))
    worst = 0.0
    for mesh_path in [
        m
        for m in (p.GetPath() for p in rest.Traverse())
        if rest.GetPrimAtPath(m).GetTypeName() == "Mesh"
    ]:
        diagonal = bbox_diagonal(world_points(rest, mesh_path, Usd.TimeCode.Default()))
        for t in summary.times:
            error = max_distance(
                world_points(ours, mesh_path, t), world_points(reference, mesh_path, t)
            )
            worst = max(worst, error / diagonal)
    return worst


@pytest.mark.parametrize("input_path,frames", CASES)
def test_plain_skinning_equals_usd_bake_skinning(tmp_path, input_path, frames):
    worst = _compare_with_usd(require(input_path), tmp_path / "out.usdc", frames)
    assert worst <= TOLERANCE, f"max deviation {worst:.3g} of the bbox diagonal"


def test_synthetic_rig_equals_usd_bake_skinning(tmp_path, rig_file):
    """Joint mapper with a missing joint, constant influences, geomBindTransform, quads,
    mesh and skeleton transforms, a fractional time sample: all as UsdSkel does them."""
    summary = run_bake(
        rig_file, tmp_path / "out.usda", None, mush=False, collisions=False, check=False
    )
    assert summary.times == [1.0, 2.0, 2.5, 3.0]
    ours = Usd.Stage.Open(str(tmp_path / "out.usda"))
    reference = usd_baked_stage(rig_file, 1, 3)
    for mesh_path in ["/Rig/Body/Strip", "/Rig/Prop"]:
        for t in summary.times:
            assert (
                max_distance(
                    world_points(ours, mesh_path, t), world_points(reference, mesh_path, t)
                )
                < 1e-5
            )


def test_dual_quaternion_skinning_equals_usd_bake_skinning(tmp_path):
    """``skel:skinningMethod = "dualQuaternion"`` selects the library's DQS, as UsdSkel's."""
    path = build_rig(tmp_path / "dq.usda", with_constant=False)
    stage = Usd.Stage.Open(str(path))
    binding = UsdSkel.BindingAPI(stage.GetPrimAtPath("/Rig/Body/Strip"))
    binding.CreateSkinningMethodAttr().Set(UsdSkel.Tokens.dualQuaternion)
    stage.GetRootLayer().Save()
    summary = run_bake(path, tmp_path / "out.usda", None, mush=False, collisions=False, check=False)
    ours = Usd.Stage.Open(str(tmp_path / "out.usda"))
    reference = usd_baked_stage(path, 1, 3)
    linear = usd_baked_stage(build_rig(tmp_path / "lbs.usda", with_constant=False), 1, 3)
    mesh = "/Rig/Body/Strip"
    for t in summary.times:
        expected = world_points(reference, mesh, t)
        assert max_distance(world_points(ours, mesh, t), expected) < 1e-5
    # Non-vacuous: at the strongest bend DQS and LBS differ visibly.
    assert max_distance(world_points(linear, mesh, 3), world_points(reference, mesh, 3)) > 1e-2
