"""The bake: every character of the input, every time code, into one cache layer.

Per time code and character: skinning matrices from UsdSkel, one ``dm_deformer_evaluate``
(skinning, Delta Mush, self-intersection resolution), then the points of each mesh are
taken from skeleton space to the mesh's local space (skeleton-to-world times
world-to-mesh, as ``UsdSkel.BakeSkinning`` does) and written with their extent. When
checking is on, the static check (``dm_deformer_find_self_intersections``) counts the
intersecting triangle pairs of UsdSkel's own skinning ("before") and of the result
("after") that the rest pose does not already have.
"""

import math
import sys
import time as clock
from dataclasses import dataclass, field
from pathlib import Path

from pxr import Gf, Usd, UsdGeom

from deltamush_usd import library, rig
from deltamush_usd.cache import CacheLayer, check_output_path, points_array, write_bake
from deltamush_usd.deformer import Deformer
from deltamush_usd.errors import AdapterError
from deltamush_usd.matrices import transform_points
from deltamush_usd.progress import ProgressBar


@dataclass
class BakeOptions:
    """What to bake and how. ``None`` means the library's default (``dm_settings_default``)."""

    frames: tuple = None  # (first, last) time codes, both included; None = the stage's range
    iterations: int = None  # smoothing iterations
    mush: bool = True  # False: plain skinning (0 iterations)
    collisions: bool = True  # False: no self-intersection resolution
    min_separation: float = None  # gap between colliding elements, fraction of the diagonal
    threads: int = None  # worker threads, 0 = all cores
    check: bool = True  # count intersecting pairs before and after


@dataclass
class FrameStats:
    """Figures of one time code, summed over characters."""

    time: float
    new_pairs_before: int = None  # UsdSkel skinning, pairs not in the rest pose
    new_pairs_after: int = None  # baked result, pairs not in the rest pose
    events: int = 0  # collision events resolved
    frozen_vertices: int = 0
    mush_contacts: int = 0


@dataclass
class BakeSummary:
    """What a bake did, for the command line's summary and for tests."""

    input_path: Path
    output_path: Path
    cache_path: Path
    mesh_count: int
    vertex_count: int
    character_count: int
    rest_pairs: int
    frames: list = field(default_factory=list)  # FrameStats per time code
    seconds: float = 0.0
    warnings: list = field(default_factory=list)
    library_version: str = ""

    @property
    def times(self):
        """The baked time codes."""
        return [f.time for f in self.frames]

    def lines(self):
        """The human-readable summary."""
        n = len(self.frames)
        out = [
            f"baked {n} frame{'s' * (n != 1)} ({self.frames[0].time:g}..{self.frames[-1].time:g}) "
            f"of {self.mesh_count} mesh{'es' * (self.mesh_count != 1)} "
            f"({self.vertex_count} vertices, {self.character_count} skeleton"
            f"{'s' * (self.character_count != 1)}) in {self.seconds:.1f} s "
            f"({self.seconds / max(n, 1):.3f} s/frame), deltamush {self.library_version}",
        ]
        if self.frames[0].new_pairs_before is not None:
            out.append(
                "intersecting triangle pairs not in the rest pose, sum over frames (worst frame):"
            )
            out.append(
                f"  before (UsdSkel skinning): {_sum_and_worst(self.frames, 'new_pairs_before')}"
            )
            out.append(
                f"  after (baked):             {_sum_and_worst(self.frames, 'new_pairs_after')}"
            )
            out.append(
                f"  the rest pose itself has {self.rest_pairs} intersecting pairs (not counted)"
            )
        events = sum(f.events for f in self.frames)
        contacts = sum(f.mush_contacts for f in self.frames)
        out.append(f"collision events resolved: {events}; pairs in contact in the mush: {contacts}")
        out.append(f"wrote {self.output_path} (open this) and {self.cache_path}")
        out.extend(f"warning: {w}" for w in self.warnings)
        return out


def _sum_and_worst(frames, name):
    """``sum (max M at t=T)`` of one FrameStats field over ``frames``."""
    values = [getattr(f, name) for f in frames]
    worst = max(range(len(values)), key=values.__getitem__)
    return f"{sum(values)} (max {values[worst]} at t={frames[worst].time:g})"


def parse_frames(text):
    """``"A:B"`` (both included) or ``"A"`` -> ``(A, B)`` as floats."""
    parts = text.split(":")
    try:
        values = [float(p) for p in parts]
    except ValueError:
        values = []
    if len(values) not in (1, 2) or not all(math.isfinite(v) for v in values):
        raise AdapterError(f"--frames {text}: expected A:B (time codes, both included)")
    first, last = values[0], values[-1]
    if first > last:
        raise AdapterError(f"--frames {text}: the first time code is after the last")
    return first, last


def bake_times(stage, characters, frames):
    """The time codes to bake: every integer time code in the range (``frames``, else the
    stage's time range, else the animation's) plus every sample time inside it."""
    if frames is None and stage.HasAuthoredTimeCodeRange():
        frames = (stage.GetStartTimeCode(), stage.GetEndTimeCode())
    if frames is None:
        everything = Gf.Interval.GetFullInterval()
        samples = set().union(*(c.time_samples(everything) for c in characters))
        frames = (min(samples), max(samples)) if samples else (0.0, 0.0)
    first, last = frames
    interval = Gf.Interval(first, last)
    times = {float(t) for t in range(math.ceil(first), math.floor(last) + 1)}
    for character in characters:
        times.update(character.time_samples(interval))
    if not times:
        raise AdapterError(f"no time code to bake in {first:g}..{last:g}")
    return sorted(times)


def _bind_deformer(character, options, lib):
    """A deformer for ``character`` bound with ``options``."""
    deformer = Deformer(character.rest_points, character.face_sizes, character.face_indices, lib)
    deformer.set_skin(
        character.bone_count, character.influences, character.bone_indices, character.bone_weights
    )
    settings = deformer.default_settings()
    if options.iterations is not None:
        settings.smoothing_iterations = options.iterations
    if not options.mush:
        settings.smoothing_iterations = 0
    settings.resolve_collisions = 1 if options.collisions else 0
    if options.min_separation is not None:
        settings.min_separation = options.min_separation
    if character.skinning_method == "dualQuaternion":
        settings.skinning_method = library.DM_SKINNING_DUAL_QUATERNION
    if options.threads is not None:
        settings.thread_count = options.threads
    deformer.bind(settings)
    return deformer


def _separation_warnings(characters, deformers, options):
    """A warning for each character whose median edge is shorter than the minimum
    separation in use: such a gap makes nearly every face a collision candidate of faces a
    few rings away, and a frame may take seconds to minutes (a mesh without edges, median 0,
    has nothing to collide)."""
    if not options.collisions:
        return []
    warnings = []
    for character, deformer in zip(characters, deformers):
        separation = options.min_separation
        if separation is None:
            separation = deformer.default_settings().min_separation
        median = deformer.median_edge_length()
        if 0 < median < separation:
            warnings.append(
                f"{character.root.GetPath()}: min_separation {separation:g} is "
                f"above its median edge length ({median:.2e} of the diagonal); frames may "
                "take seconds to minutes: keep it below the edge lengths"
            )
    return warnings


def bake(input_path, output_path, options=None, progress=True):
    """Bakes ``input_path`` into the stage ``output_path`` and its cache layer.

    Returns a :class:`BakeSummary`; raises :class:`AdapterError` on bad input, leaving no
    output behind. ``progress``: draw a progress bar on stderr.
    """
    options = options or BakeOptions()
    started = clock.perf_counter()
    input_path, output_path = Path(input_path), Path(output_path)
    if not input_path.is_file():
        raise AdapterError(f"{input_path}: no such file")
    check_output_path(output_path, [input_path])
    stage = rig.open_stage(input_path)
    characters = rig.read_characters(stage)
    times = bake_times(stage, characters, options.frames)
    lib = library.load()
    cache = CacheLayer(
        stage.GetTimeCodesPerSecond(), stage.GetFramesPerSecond(), _custom_data(options, lib)
    )
    for root in {c.root.GetPath() for c in characters}:
        cache.retype_skel_root(root)
    deformers = []
    try:
        deformers.extend(_bind_deformer(c, options, lib) for c in characters)
        slow = _separation_warnings(characters, deformers, options)
        for warning in slow if progress else ():
            print(f"warning: {warning}", file=sys.stderr)
        summary = _bake_frames(characters, deformers, times, cache, options, progress)
        summary.warnings.extend(slow)
    finally:
        for deformer in deformers:
            deformer.close()
    summary.input_path, summary.output_path = input_path, output_path
    summary.library_version = library.version_string(lib)
    summary.cache_path = write_bake(cache, stage, input_path, output_path)
    summary.seconds = clock.perf_counter() - started
    return summary


def _bake_frames(characters, deformers, times, cache, options, progress):
    """Evaluates every character at every time code into ``cache``; returns the summary
    (without paths and total time)."""
    rest_sets = [
        d.self_intersections(c.rest_points) if options.check else set()
        for c, d in zip(characters, deformers)
    ]
    summary = BakeSummary(
        input_path=None,
        output_path=None,
        cache_path=None,
        mesh_count=sum(len(c.meshes) for c in characters),
        vertex_count=sum(c.vertex_count for c in characters),
        character_count=len(characters),
        rest_pairs=sum(len(s) for s in rest_sets),
        warnings=[w for c in characters for w in c.warnings],
    )
    bar = ProgressBar(len(times), enabled=progress)
    for t in times:
        stats = FrameStats(t)
        xform_cache = UsdGeom.XformCache(Usd.TimeCode(t))
        for character, deformer, rest in zip(characters, deformers, rest_sets):
            _bake_frame(character, deformer, rest, t, xform_cache, cache, stats, options.check)
        summary.frames.append(stats)
        bar.advance(f"t={t:g}")
    bar.close()
    return summary


def _bake_frame(character, deformer, rest_pairs, t, xform_cache, cache, stats, check):
    """Evaluates one character at time ``t``, writes its meshes and adds to ``stats``."""
    result = deformer.evaluate(character.bone_matrices(t))
    report = deformer.collision_report()
    stats.events += report["event_count"]
    stats.frozen_vertices += report["frozen_vertex_count"]
    stats.mush_contacts += report["mush_contact_count"]
    if check:
        before = deformer.self_intersections(character.usd_skinned_points(t))
        after = deformer.self_intersections(result)
        stats.new_pairs_before = (stats.new_pairs_before or 0) + len(before - rest_pairs)
        stats.new_pairs_after = (stats.new_pairs_after or 0) + len(after - rest_pairs)
    view = memoryview(result)
    for mesh in character.meshes:
        points = points_array(view[3 * mesh.offset : 3 * (mesh.offset + mesh.point_count)])
        points = transform_points(character.skeleton_to_mesh(mesh, xform_cache), points)
        cache.add_sample(mesh.path, t, points)


def _custom_data(options, lib):
    """What the cache layer records about its bake (stitch checks chunks agree on it)."""
    return {
        "library_version": library.version_string(lib),
        "iterations": -1 if options.iterations is None else int(options.iterations),
        "mush": bool(options.mush),
        "collisions": bool(options.collisions),
        "min_separation": (
            -1.0 if options.min_separation is None else float(options.min_separation)
        ),
    }
