"""Shared fixtures: the shared USD characters, small synthetic rigs, bake helpers.

The shared data lives in ``../shared/data`` beside the repository (``$DELTAMUSH_DATA``
overrides it). The library is found like the adapter finds it (``$DELTAMUSH_LIBRARY``).
"""

import math
import os
from pathlib import Path

import pytest
from pxr import Gf, Sdf, Usd, UsdGeom, UsdSkel, Vt

from deltamush_usd.bake import BakeOptions, bake

REPO = Path(__file__).resolve().parents[2]

# The command-line tests run in other directories: a relative library path (as in the
# README's test command) must keep pointing at the same file there.
if os.environ.get("DELTAMUSH_LIBRARY"):
    os.environ["DELTAMUSH_LIBRARY"] = str(Path(os.environ["DELTAMUSH_LIBRARY"]).resolve())
DATA = Path(os.environ.get("DELTAMUSH_DATA", REPO.parent / "shared" / "data"))
USD_ASSETS = DATA / "assets" / "usd"
CESIUM_MAN = USD_ASSETS / "CesiumMan.usda"
MAKEHUMAN = USD_ASSETS / "MakeHuman_female_game_engine.usdc"


def require(path):
    """``path``, failing the test with a clear message when it is missing."""
    if not path.is_file():
        pytest.fail(f"test data {path} is missing (set DELTAMUSH_DATA to the shared data dir)")
    return path


def run_bake(input_path, output_path, frames=None, **options):
    """Bakes without a progress bar and returns the summary."""
    return bake(input_path, output_path, BakeOptions(frames=frames, **options), progress=False)


def world_points(stage, mesh_path, time):
    """A mesh's points at ``time`` in world space, as a list of ``Gf.Vec3d``."""
    prim = stage.GetPrimAtPath(mesh_path)
    points = UsdGeom.Mesh(prim).GetPointsAttr().Get(Usd.TimeCode(time))
    to_world = UsdGeom.Xformable(prim).ComputeLocalToWorldTransform(Usd.TimeCode(time))
    return [to_world.Transform(Gf.Vec3d(p)) for p in points]


def skinned_mesh_paths(stage):
    """Paths of every mesh UsdSkel skins on ``stage``."""
    cache = UsdSkel.Cache()
    paths = []
    for prim in stage.Traverse():
        if prim.IsA(UsdSkel.Root):
            root = UsdSkel.Root(prim)
            cache.Populate(root, Usd.PrimDefaultPredicate)
            for binding in cache.ComputeSkelBindings(root, Usd.PrimDefaultPredicate):
                paths.extend(t.GetPrim().GetPath() for t in binding.GetSkinningTargets())
    return paths


def usd_baked_stage(input_path, first, last):
    """A stage over ``input_path`` whose (anonymous, strongest) root layer holds
    ``UsdSkel.BakeSkinning`` over ``first..last``: the reference result."""
    root_layer = Sdf.Layer.CreateAnonymous(".usda")
    # Same rate as the input, or USD would rescale the input's time samples.
    root_layer.timeCodesPerSecond = Sdf.Layer.FindOrOpen(str(input_path)).timeCodesPerSecond
    root_layer.subLayerPaths.append(str(input_path))
    stage = Usd.Stage.Open(root_layer)
    stage.SetEditTarget(Usd.EditTarget(root_layer))
    roots = [UsdSkel.Root(p) for p in stage.Traverse() if p.IsA(UsdSkel.Root)]
    for root in roots:
        assert UsdSkel.BakeSkinning(root, Gf.Interval(first, last))
    return stage


def bbox_diagonal(points):
    """Length of the axis-aligned bounding box diagonal of ``points``."""
    lo = [min(p[i] for p in points) for i in range(3)]
    hi = [max(p[i] for p in points) for i in range(3)]
    return math.dist(lo, hi)


def max_distance(a, b):
    """Largest distance between corresponding points."""
    assert len(a) == len(b)
    return max((Gf.Vec3d(p) - Gf.Vec3d(q)).GetLength() for p, q in zip(a, b))


def _joint_animation(stage, anim_path, joints, angles_by_time):
    """A SkelAnimation rotating each joint about X by ``angles_by_time[t][j]`` degrees."""
    anim = UsdSkel.Animation.Define(stage, anim_path)
    anim.CreateJointsAttr(joints)
    rests = [(0, 0, 0)] + [(0, 1, 0)] * (len(joints) - 1)
    anim.CreateTranslationsAttr(Vt.Vec3fArray(rests))
    anim.CreateScalesAttr(Vt.Vec3hArray([(1, 1, 1)] * len(joints)))
    rotations = anim.CreateRotationsAttr()
    for t, angles in angles_by_time.items():
        quats = [Gf.Quatf(Gf.Rotation(Gf.Vec3d(1, 0, 0), a).GetQuat()) for a in angles]
        rotations.Set(Vt.QuatfArray(quats), t)
    return anim


def _box_grid(width, height, rows):
    """Points and quad faces of an open strip in the XY plane, ``rows`` quads high."""
    points, counts, indices = [], [], []
    for r in range(rows + 1):
        y = height * r / rows
        points += [(0.0, y, 0.0), (width, y, 0.2 * width)]
    for r in range(rows):
        a = 2 * r
        counts.append(4)
        indices += [a, a + 1, a + 3, a + 2]
    return points, counts, indices


def _skin_strip(stage, path, skel_path, points, counts, indices, joint_indices, weights, k):
    mesh = UsdGeom.Mesh.Define(stage, path)
    mesh.CreatePointsAttr(Vt.Vec3fArray(points))
    mesh.CreateFaceVertexCountsAttr(counts)
    mesh.CreateFaceVertexIndicesAttr(indices)
    binding = UsdSkel.BindingAPI.Apply(mesh.GetPrim())
    if skel_path is not None:
        binding.CreateSkeletonRel().SetTargets([skel_path])
    constant = len(joint_indices) == k
    binding.CreateJointIndicesPrimvar(constant, k).Set(Vt.IntArray(joint_indices))
    binding.CreateJointWeightsPrimvar(constant, k).Set(Vt.FloatArray(weights))
    return mesh, binding


def build_rig(path, with_mapper=True, with_constant=True):
    """A small rig exercising what the shared characters do not: two skinned meshes on one
    skeleton (one with quads, a geomBindTransform, its own transform and a ``skel:joints``
    order naming a joint the skeleton lacks; one rigidly bound with constant influences),
    a transformed skeleton and a sample at a fractional time code. Saved to ``path``."""
    stage = Usd.Stage.CreateNew(str(path))
    stage.SetTimeCodesPerSecond(24)
    stage.SetFramesPerSecond(24)
    stage.SetStartTimeCode(1)
    stage.SetEndTimeCode(3)
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.y)
    UsdSkel.Root.Define(stage, "/Rig")
    skel = UsdSkel.Skeleton.Define(stage, "/Rig/Skel")
    UsdGeom.Xformable(skel).AddTranslateOp().Set(Gf.Vec3d(0.5, 0, -1))
    joints = ["a", "a/b", "a/b/c"]
    skel.CreateJointsAttr(joints)
    world = [Gf.Matrix4d(1).SetTranslate(Gf.Vec3d(0, float(i), 0)) for i in range(3)]
    local = [world[0]] + [Gf.Matrix4d(1).SetTranslate(Gf.Vec3d(0, 1, 0))] * 2
    skel.CreateBindTransformsAttr(Vt.Matrix4dArray(world))
    skel.CreateRestTransformsAttr(Vt.Matrix4dArray(local))
    angles = {1: [0, 10, 5], 2: [5, 60, 40], 2.5: [8, 75, 60], 3: [10, 90, 70]}
    anim = _joint_animation(stage, "/Rig/Skel/Anim", joints, angles)
    UsdSkel.BindingAPI.Apply(skel.GetPrim()).CreateAnimationSourceRel().SetTargets([anim.GetPath()])

    UsdGeom.Xform.Define(stage, "/Rig/Body").AddTranslateOp().Set(Gf.Vec3d(0.25, 0, 0))
    points, counts, indices = _box_grid(0.5, 2.0, 8)
    # The mesh's own joint order: "a/b/c" first, then "a", then "z" (not in the skeleton).
    order = ["a/b/c", "a", "z"] if with_mapper else joints
    # Mapped: indices [1, 0, 2] are a, a/b/c, z. Unmapped: a, a/b/c, a/b.
    per_vertex = [1, 0, 2] if with_mapper else [0, 2, 1]
    ji, jw = [], []
    for p in points:
        t = p[1] / 2.0
        ji += per_vertex
        jw += [1 - t, 0.9 * t, 0.1 * t]
    body, binding = _skin_strip(
        stage, "/Rig/Body/Strip", skel.GetPath(), points, counts, indices, ji, jw, 3
    )
    body.AddRotateYOp().Set(15.0)
    if with_mapper:
        binding.CreateJointsAttr(order)
    geom_bind = Gf.Matrix4d(1).SetRotate(Gf.Rotation(Gf.Vec3d(0, 1, 0), -10))
    binding.CreateGeomBindTransformAttr(
        geom_bind * Gf.Matrix4d(1).SetTranslate(Gf.Vec3d(0.1, 0.05, 0))
    )
    if with_constant:
        cube_points = [(x, y + 1.2, z + 0.6) for x in (0, 0.2) for y in (0, 0.2) for z in (0, 0.2)]
        cube_faces = [0, 1, 3, 2, 4, 6, 7, 5, 0, 4, 5, 1, 2, 3, 7, 6, 0, 2, 6, 4, 1, 5, 7, 3]
        _skin_strip(
            stage, "/Rig/Prop", skel.GetPath(), cube_points, [4] * 6, cube_faces, [1], [1.0], 1
        )
    stage.GetRootLayer().Save()
    return path


@pytest.fixture(scope="session")
def rig_file(tmp_path_factory):
    """The synthetic rig of :func:`build_rig`, saved as .usda."""
    return build_rig(tmp_path_factory.mktemp("rig") / "rig.usda")
