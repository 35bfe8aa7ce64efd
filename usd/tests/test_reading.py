"""Reading UsdSkel characters (no C library needed)."""

import pytest
from conftest import CESIUM_MAN, MAKEHUMAN, build_rig, require
from pxr import Gf, Sdf, Usd, UsdGeom, UsdSkel, Vt

from deltamush_usd import rig
from deltamush_usd.errors import AdapterError


def test_shared_characters_read_as_one_character_each():
    for path, vertices, faces, joints in [
        (CESIUM_MAN, 3273, 4672, 19),
        (MAKEHUMAN, 13380, 26756, 53),
    ]:
        (character,) = rig.read_characters(rig.open_stage(require(path)))
        assert character.vertex_count == vertices
        assert len(character.face_indices) == 3 * faces
        assert set(character.face_sizes) == {3}  # all triangles
        assert character.bone_count == character.joint_count == joints
        assert len(character.bone_indices) == vertices * character.influences
        assert max(character.bone_indices) < joints
        assert len(character.bone_matrices(1)) == 16 * joints


def test_meshes_of_one_skeleton_are_concatenated(rig_file):
    (character,) = rig.read_characters(rig.open_stage(rig_file))
    strip, prop = character.meshes
    assert (strip.offset, strip.point_count) == (0, 18)
    assert (prop.offset, prop.point_count) == (18, 8)
    assert character.vertex_count == 26
    # Quads stay polygons; the prop's faces are offset past the strip's vertices.
    assert list(character.face_sizes) == [4] * 14
    assert min(character.face_indices[32:]) == 18
    # K is the largest of the meshes' element sizes; the prop's constant influence is
    # expanded to every vertex and padded with zero weights.
    assert character.influences == 3
    k = character.influences
    for v in range(18, 26):
        assert list(character.bone_indices[v * k : v * k + 3])[0] == 1
        assert list(character.bone_weights[v * k : v * k + 3]) == [1.0, 0.0, 0.0]


def test_joint_mapper_maps_to_skeleton_order_and_missing_joints_to_identity(rig_file):
    (character,) = rig.read_characters(rig.open_stage(rig_file))
    k = character.influences
    # The strip names ["a/b/c", "a", "z"]; its indices [1, 0, 2] are a, a/b/c, z.
    assert list(character.bone_indices[:k]) == [0, 2, 3]
    assert character.bone_count == 4  # three joints plus the identity bone for "z"
    flat = character.bone_matrices(2)
    assert list(flat[48:64]) == [1.0 if r == c else 0.0 for c in range(4) for r in range(4)]


def test_rest_points_are_premultiplied_by_geom_bind_transform(rig_file):
    stage = rig.open_stage(rig_file)
    (character,) = rig.read_characters(stage)
    mesh = UsdGeom.Mesh(stage.GetPrimAtPath("/Rig/Body/Strip"))
    gbt = UsdSkel.BindingAPI(mesh.GetPrim()).GetGeomBindTransformAttr().Get()
    assert gbt != Gf.Matrix4d(1)
    p = mesh.GetPointsAttr().Get()[5]
    expected = gbt.Transform(Gf.Vec3d(p))
    got = character.rest_points[15:18]
    assert max(abs(a - b) for a, b in zip(got, expected)) < 1e-6


def test_time_samples_include_fractional_animation_samples(rig_file):
    (character,) = rig.read_characters(rig.open_stage(rig_file))
    assert 2.5 in character.time_samples(Gf.Interval(1, 3))


def _stage_with(tmp_path, edit):
    """The synthetic rig with ``edit(stage)`` applied, saved to a new file."""
    path = build_rig(tmp_path / "edited.usda")
    stage = Usd.Stage.Open(str(path))
    edit(stage)
    stage.GetRootLayer().Save()
    return rig.open_stage(path)


def test_no_skel_root_is_an_error(tmp_path):
    stage = Usd.Stage.CreateNew(str(tmp_path / "plain.usda"))
    UsdGeom.Mesh.Define(stage, "/Mesh")
    with pytest.raises(AdapterError, match="no SkelRoot"):
        rig.read_characters(stage)


def test_mesh_bound_without_influences_is_an_error(tmp_path):
    def drop_influences(stage):
        binding = UsdSkel.BindingAPI(stage.GetPrimAtPath("/Rig/Prop"))
        prim = stage.GetPrimAtPath("/Rig/Prop")
        prim.RemoveProperty(binding.GetJointIndicesPrimvar().GetAttr().GetName())
        prim.RemoveProperty(binding.GetJointWeightsPrimvar().GetAttr().GetName())

    with pytest.raises(
        AdapterError, match="/Rig/Prop: bound to a skeleton but has no joint influences"
    ):
        rig.read_characters(_stage_with(tmp_path, drop_influences))


def test_mismatched_influence_count_is_an_error(tmp_path):
    def truncate(stage):
        binding = UsdSkel.BindingAPI(stage.GetPrimAtPath("/Rig/Body/Strip"))
        binding.GetJointIndicesPrimvar().Set(Vt.IntArray([0, 1, 2] * 5))
        binding.GetJointWeightsPrimvar().Set(Vt.FloatArray([1, 0, 0] * 5))

    with pytest.raises(AdapterError, match="/Rig/Body/Strip"):
        rig.read_characters(_stage_with(tmp_path, truncate))


def test_face_index_out_of_range_is_an_error(tmp_path):
    def corrupt(stage):
        mesh = UsdGeom.Mesh(stage.GetPrimAtPath("/Rig/Body/Strip"))
        indices = list(mesh.GetFaceVertexIndicesAttr().Get())
        indices[-1] = 99
        mesh.GetFaceVertexIndicesAttr().Set(indices)

    with pytest.raises(AdapterError, match="faceVertexIndices refer to points outside"):
        rig.read_characters(_stage_with(tmp_path, corrupt))


def test_face_counts_must_match_indices(tmp_path):
    def corrupt(stage):
        mesh = UsdGeom.Mesh(stage.GetPrimAtPath("/Rig/Body/Strip"))
        mesh.GetFaceVertexCountsAttr().Set([4] * 7)

    with pytest.raises(AdapterError, match="faceVertexCounts add up to 28"):
        rig.read_characters(_stage_with(tmp_path, corrupt))


def test_unreadable_file_is_an_error(tmp_path):
    bad = tmp_path / "bad.usda"
    bad.write_text("#usda 1.0\nthis is not usd {\n")
    with pytest.raises(AdapterError, match="cannot read"):
        rig.open_stage(bad)


def test_every_skel_root_gives_a_character(tmp_path):
    def add_second_rig(stage):
        layer = stage.GetRootLayer()
        assert Sdf.CopySpec(layer, "/Rig", layer, "/Rig2")
        UsdSkel.BindingAPI(stage.GetPrimAtPath("/Rig2/Body/Strip")).GetSkeletonRel().SetTargets(
            ["/Rig2/Skel"]
        )
        UsdSkel.BindingAPI(stage.GetPrimAtPath("/Rig2/Prop")).GetSkeletonRel().SetTargets(
            ["/Rig2/Skel"]
        )
        anim_rel = UsdSkel.BindingAPI(stage.GetPrimAtPath("/Rig2/Skel")).GetAnimationSourceRel()
        anim_rel.SetTargets(["/Rig2/Skel/Anim"])

    characters = rig.read_characters(_stage_with(tmp_path, add_second_rig))
    assert [str(c.skeleton_path) for c in characters] == ["/Rig/Skel", "/Rig2/Skel"]
    assert [len(c.meshes) for c in characters] == [2, 2]


def test_mixed_skinning_methods_are_refused(tmp_path):
    def mix(stage):
        binding = UsdSkel.BindingAPI(stage.GetPrimAtPath("/Rig/Prop"))
        binding.CreateSkinningMethodAttr().Set(UsdSkel.Tokens.dualQuaternion)

    with pytest.raises(AdapterError, match="mix skinning methods"):
        rig.read_characters(_stage_with(tmp_path, mix))


def test_unnormalised_weights_are_counted_and_warned(tmp_path):
    def scale_weights(stage):
        primvar = UsdSkel.BindingAPI(stage.GetPrimAtPath("/Rig/Prop")).GetJointWeightsPrimvar()
        primvar.Set(Vt.FloatArray([0.5]))

    (character,) = rig.read_characters(_stage_with(tmp_path, scale_weights))
    assert character.unnormalised_vertex_count == 8  # the prop's constant weight, expanded
    assert any("not summing to 1" in w for w in character.warnings)
