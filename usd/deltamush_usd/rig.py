"""Reading UsdSkel characters: one :class:`Character` per skeleton bound under a SkelRoot.

Every skinned mesh of a skeleton goes into one character (so the deformer sees them as one
surface and collisions between them count). Points are taken to the skeleton's space the
way UsdSkel skins them, ``p' = sum_j w_j (p * geomBindTransform) * skinningXform_j`` in Gf's
row-vector convention: the character's rest points are ``p * geomBindTransform``, its bone
matrices are the skeleton's skinning transforms, and its inverse bind matrices are the
identity. Indices of meshes with their own ``skel:joints`` order are mapped to the
skeleton's order; a joint the skeleton lacks maps to an extra identity bone, as UsdSkel's
joint mapper does.
"""

import math
from array import array
from dataclasses import dataclass, field

from pxr import Gf, Tf, Usd, UsdGeom, UsdSkel, Vt

from deltamush_usd.errors import AdapterError
from deltamush_usd.matrices import flatten_matrices, is_identity

#: A vertex whose weights sum further than this from 1 is counted as unnormalised.
WEIGHT_SUM_TOLERANCE = 1e-4


@dataclass
class SkinnedMesh:
    """One skinned mesh of a character: its prim and where its vertices sit in the
    character's concatenated arrays."""

    prim: Usd.Prim
    skinning_query: UsdSkel.SkinningQuery
    offset: int
    point_count: int
    rest_points: Vt.Vec3fArray  # the mesh's own points (mesh space), as UsdSkel skins them

    @property
    def path(self):
        """The mesh prim's path."""
        return self.prim.GetPath()


@dataclass
class Character:
    """Everything the deformer needs for one skeleton and its skinned meshes."""

    stage: Usd.Stage  # kept so the prims and queries below stay valid
    root: Usd.Prim
    skeleton_query: UsdSkel.SkeletonQuery
    meshes: list
    rest_points: array  # 'f', xyz per vertex, skeleton space
    face_sizes: array  # 'I', corners of each face (given even for triangles)
    face_indices: array  # 'I', offsets applied
    joint_count: int
    bone_count: int  # joint_count, plus one identity bone when a mesh names a missing joint
    influences: int
    bone_indices: array  # 'I', bone_count space, K per vertex
    bone_weights: array  # 'f', K per vertex
    skinning_method: str
    unnormalised_vertex_count: int = 0
    warnings: list = field(default_factory=list)

    @property
    def skeleton_path(self):
        """The bound Skeleton prim's path."""
        return self.skeleton_query.GetSkeleton().GetPrim().GetPath()

    @property
    def vertex_count(self):
        """Vertices of all meshes together."""
        return len(self.rest_points) // 3

    def bone_matrices(self, time):
        """The skinning matrices at ``time`` in the C API's layout (``array('f')``)."""
        transforms = self.skeleton_query.ComputeSkinningTransforms(Usd.TimeCode(time))
        if transforms is None or len(transforms) != self.joint_count:
            raise AdapterError(
                f"{self.skeleton_path}: cannot compute skinning transforms at time {time}"
            )
        return flatten_matrices(transforms, self.bone_count - self.joint_count)

    def usd_skinned_points(self, time):
        """UsdSkel's own skinning of every mesh at ``time``, in skeleton space, concatenated
        (``array('f')``): the input as a renderer would show it."""
        transforms = self.skeleton_query.ComputeSkinningTransforms(Usd.TimeCode(time))
        out = array("f")
        for mesh in self.meshes:
            points = Vt.Vec3fArray(mesh.rest_points)
            if not mesh.skinning_query.ComputeSkinnedPoints(transforms, points, Usd.TimeCode(time)):
                raise AdapterError(f"{mesh.path}: UsdSkel could not skin the mesh at time {time}")
            out.frombytes(memoryview(points).cast("B"))
        return out

    def skeleton_to_mesh(self, mesh, xform_cache):
        """The matrix taking skeleton-space points to ``mesh``'s local space (row vectors)
        at the xform cache's time: skeleton-to-world times world-to-mesh."""
        skel_to_world = xform_cache.GetLocalToWorldTransform(
            self.skeleton_query.GetSkeleton().GetPrim()
        )
        mesh_to_world = xform_cache.GetLocalToWorldTransform(mesh.prim)
        return skel_to_world * mesh_to_world.GetInverse()

    def time_samples(self, interval):
        """Time codes inside ``interval`` at which the character's animation, skeleton or
        mesh transforms have samples."""
        times = set()
        anim = self.skeleton_query.GetAnimQuery()
        if anim:
            times.update(anim.GetJointTransformTimeSamplesInInterval(interval))
        prims = [self.skeleton_query.GetSkeleton().GetPrim()] + [m.prim for m in self.meshes]
        for prim in prims:
            while prim and prim.IsA(UsdGeom.Xformable):
                times.update(UsdGeom.Xformable(prim).GetTimeSamplesInInterval(interval))
                prim = prim.GetParent()
        return times


def open_stage(path):
    """Opens a USD file, failing with :class:`AdapterError` when it cannot be read."""
    try:
        stage = Usd.Stage.Open(str(path), Usd.Stage.LoadAll)
    except Exception as error:  # pxr raises Tf.ErrorException with the parser's message
        raise AdapterError(f"cannot read {path}: {str(error).strip()}") from None
    if stage is None:
        raise AdapterError(f"cannot read {path}")
    return stage


def read_characters(stage):
    """Every character of ``stage`` (one per skeleton bound under each SkelRoot).

    Fails with :class:`AdapterError` when there is no SkelRoot, no skinned mesh, a mesh bound
    to a skeleton has no (or invalid) joint influences, or counts do not agree.
    """
    roots = [p for p in stage.Traverse() if p.IsA(UsdSkel.Root)]
    if not roots:
        raise AdapterError(f"{stage.GetRootLayer().identifier}: no SkelRoot prim found")
    cache = UsdSkel.Cache()
    characters = []
    for root_prim in roots:
        root = UsdSkel.Root(root_prim)
        cache.Populate(root, Usd.PrimDefaultPredicate)
        bindings = cache.ComputeSkelBindings(root, Usd.PrimDefaultPredicate)
        skinned = set()
        for binding in bindings:
            targets = list(binding.GetSkinningTargets())
            if not targets:
                continue
            skel_query = cache.GetSkelQuery(binding.GetSkeleton())
            if not skel_query:
                raise AdapterError(f"{binding.GetSkeleton().GetPath()}: invalid skeleton")
            characters.append(_build_character(root_prim, skel_query, targets))
            skinned.update(t.GetPrim().GetPath() for t in targets)
        _check_unskinned_meshes(root_prim, skinned)
    if not characters:
        raise AdapterError(
            f"{stage.GetRootLayer().identifier}: no skinned mesh under any SkelRoot "
            "(a skinned mesh needs skel:skeleton and primvars:skel:jointIndices/jointWeights)"
        )
    return characters


def _check_unskinned_meshes(root_prim, skinned):
    """Fails for a mesh under ``root_prim`` that is bound to a skeleton but that UsdSkel
    does not skin (its joint influences are missing or invalid)."""
    for prim in Usd.PrimRange(root_prim):
        if not prim.IsA(UsdGeom.Mesh) or prim.GetPath() in skinned:
            continue
        binding = UsdSkel.BindingAPI(prim)
        skeleton = binding.GetInheritedSkeleton()
        if skeleton and skeleton.GetPrim().IsValid():
            raise AdapterError(
                f"{prim.GetPath()}: bound to skeleton {skeleton.GetPath()} but has no valid "
                "joint influences (primvars:skel:jointIndices and jointWeights missing, or "
                "their lengths do not match the points)"
            )


def _build_character(root_prim, skel_query, skinning_queries):
    """Concatenates the meshes of one skeleton into a :class:`Character`."""
    joint_count = len(skel_query.GetJointOrder())
    parts = [_MeshPart(q, joint_count) for q in skinning_queries]
    influences = max(p.influences for p in parts)
    methods = {q.GetSkinningMethod() for q in skinning_queries}
    if len(methods) > 1:
        skeleton = skel_query.GetSkeleton().GetPath()
        raise AdapterError(f"{skeleton}: its meshes mix skinning methods {sorted(methods)}")
    needs_identity = any(p.needs_identity for p in parts)
    bone_count = joint_count + (1 if needs_identity else 0)
    rest, face_sizes, face_indices = array("f"), array("I"), array("I")
    bone_indices, bone_weights = array("I"), array("f")
    meshes, warnings, unnormalised = [], [], 0
    for query, part in zip(skinning_queries, parts):
        offset = len(rest) // 3
        meshes.append(SkinnedMesh(query.GetPrim(), query, offset, part.point_count, part.points))
        rest.extend(part.skeleton_space_points())
        face_sizes.extend(part.face_sizes)
        face_indices.extend(i + offset for i in part.face_indices)
        part.append_influences(influences, joint_count, bone_indices, bone_weights)
        unnormalised += part.unnormalised_vertex_count
        warnings.extend(part.warnings)
    if unnormalised:
        warnings.append(
            f"{unnormalised} vertices have joint weights not summing to 1: deltamush normalises "
            "them, UsdSkel does not, so those vertices differ from UsdSkel's skinning"
        )
    return Character(
        stage=root_prim.GetStage(),
        root=root_prim,
        skeleton_query=skel_query,
        meshes=meshes,
        rest_points=rest,
        face_sizes=face_sizes,
        face_indices=face_indices,
        joint_count=joint_count,
        bone_count=bone_count,
        influences=influences,
        bone_indices=bone_indices,
        bone_weights=bone_weights,
        skinning_method=methods.pop(),
        unnormalised_vertex_count=unnormalised,
        warnings=warnings,
    )


class _MeshPart:
    """One mesh's points, faces and influences, validated, before concatenation."""

    def __init__(self, query, joint_count):
        prim = query.GetPrim()
        self.path = prim.GetPath()
        self.warnings = []
        mesh = UsdGeom.Mesh(prim)
        points_attr = mesh.GetPointsAttr()
        self.points = points_attr.Get(Usd.TimeCode.EarliestTime())
        if not self.points:
            raise AdapterError(f"{self.path}: the mesh has no points")
        if points_attr.GetNumTimeSamples() > 1:
            self.warnings.append(
                f"{self.path}: points are animated; the first sample is used as the rest pose"
            )
        if query.HasBlendShapes():
            self.warnings.append(f"{self.path}: blend shapes are not applied by this adapter")
        self.point_count = len(self.points)
        self.geom_bind = query.GetGeomBindTransform()
        self._read_faces(mesh)
        self._read_influences(query, joint_count)

    def _read_faces(self, mesh):
        """Face sizes and indices, checked against each other and the point count."""
        counts = mesh.GetFaceVertexCountsAttr().Get() or []
        indices = mesh.GetFaceVertexIndicesAttr().Get() or []
        if not counts:
            raise AdapterError(f"{self.path}: the mesh has no faces")
        if sum(counts) != len(indices):
            raise AdapterError(
                f"{self.path}: faceVertexCounts add up to {sum(counts)} but faceVertexIndices "
                f"has {len(indices)} entries"
            )
        if min(counts) < 3:
            raise AdapterError(f"{self.path}: a face has fewer than 3 vertices")
        if min(indices) < 0 or max(indices) >= self.point_count:
            raise AdapterError(
                f"{self.path}: faceVertexIndices refer to points outside 0..{self.point_count - 1}"
            )
        self.face_sizes = array("I", counts)
        self.face_indices = array("I", indices)

    def _read_influences(self, query, joint_count):
        """Joint indices and weights per point (constant ones expanded), checked, and the
        map from the mesh's joint order to the skeleton's."""
        if not query.HasJointInfluences():
            raise AdapterError(
                f"{self.path}: bound to a skeleton but has no joint influences "
                "(primvars:skel:jointIndices and primvars:skel:jointWeights)"
            )
        try:
            influences = query.ComputeVaryingJointInfluences(self.point_count)
        except Tf.ErrorException:
            influences = None
        indices, weights = influences if influences else (None, None)
        k = query.GetNumInfluencesPerComponent()
        if indices is None or len(indices) != self.point_count * k or len(weights) != len(indices):
            raise AdapterError(
                f"{self.path}: joint influences do not match its {self.point_count} points "
                f"with {k} influences each"
            )
        order = query.GetJointOrder() if query.GetJointMapper() else None
        local_count = len(order) if order is not None else joint_count
        if len(indices) and (min(indices) < 0 or max(indices) >= local_count):
            raise AdapterError(f"{self.path}: a joint index is outside 0..{local_count - 1}")
        if not all(math.isfinite(w) and w >= 0 for w in weights):
            raise AdapterError(f"{self.path}: a joint weight is negative or not finite")
        self.influences = k
        self.indices, self.weights = indices, weights
        self.to_skeleton = _joint_map(query, joint_count)
        self.needs_identity = any(j < 0 for j in self.to_skeleton) if self.to_skeleton else False
        self.unnormalised_vertex_count = sum(
            1
            for v in range(self.point_count)
            if abs(sum(weights[v * k : (v + 1) * k]) - 1.0) > WEIGHT_SUM_TOLERANCE
        )

    def skeleton_space_points(self):
        """The points times geomBindTransform, as packed floats."""
        if is_identity(self.geom_bind):
            return array("f", memoryview(self.points).cast("B").cast("f"))
        out = array("f")
        for p in self.points:
            out.extend(self.geom_bind.Transform(Gf.Vec3d(p)))
        return out

    def append_influences(self, influences, joint_count, bone_indices, bone_weights):
        """Appends this mesh's influences, padded to ``influences`` per vertex with zero
        weights and mapped to skeleton joint order (missing joints -> identity bone)."""
        k = self.influences
        identity_bone = joint_count
        for v in range(self.point_count):
            for i in range(influences):
                if i < k:
                    j = self.indices[v * k + i]
                    if self.to_skeleton is not None:
                        j = self.to_skeleton[j]
                        j = identity_bone if j < 0 else j
                    bone_indices.append(j)
                    bone_weights.append(self.weights[v * k + i])
                else:
                    bone_indices.append(0)
                    bone_weights.append(0.0)


def _joint_map(query, joint_count):
    """For each joint of the mesh's own order, its skeleton index or -1; None when the mesh
    uses the skeleton's order."""
    mapper = query.GetJointMapper()
    if mapper is None or mapper.IsIdentity():
        return None
    return list(mapper.Remap(Vt.IntArray(list(range(joint_count))), None, 1, -1))
