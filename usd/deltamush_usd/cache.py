"""Writing the point-cache layer and the stage file that sublayers it over the input.

Layout of a bake to ``shot.usda``::

    shot.usda          the stage to open: subLayers = [@./shot.cache.usda@, @<input>@]
    shot.cache.usda    over <mesh>: points and extent time samples, rel skel:skeleton = None;
                       over <SkelRoot> retyped to Xform (as UsdSkel.BakeSkinning does)

Both layers carry the input's timeCodesPerSecond and framesPerSecond (a sublayer with a
different rate would be rescaled) and the baked time range; the stage file also copies the
input root layer's upAxis, metersPerUnit and defaultPrim, which USD reads from the root
layer only. Sublayer paths are relative. Files are exported to temporary names in the
target directory and renamed into place only when everything has been written, so a
failure leaves no partial output behind. The file format follows each file's extension.
"""

import os
from pathlib import Path

from pxr import Sdf, Tf, UsdGeom, Vt

from deltamush_usd.errors import AdapterError

#: Extensions the adapter writes (``.usd`` is written as crate, like USD's own default).
EXTENSIONS = (".usda", ".usdc", ".usd")

#: Root-layer metadata USD reads from the root layer only, copied into the stage file.
_STAGE_METADATA = ("upAxis", "metersPerUnit", "kilogramsPerUnit")

#: Key of the adapter's entry in the cache layer's customLayerData.
CUSTOM_DATA_KEY = "deltamush"


def cache_path_for(output):
    """Where the cache layer of a stage file ``output`` goes: ``<stem>.cache<ext>`` beside it."""
    output = Path(output)
    return output.with_name(f"{output.stem}.cache{output.suffix}")


def check_output_path(output, protected):
    """Fails unless ``output`` has a USD extension, and neither it nor its cache layer is
    one of the ``protected`` (input) files."""
    output = Path(output)
    if output.suffix not in EXTENSIONS:
        raise AdapterError(f"{output}: the output must end in one of {', '.join(EXTENSIONS)}")
    if not output.parent.is_dir():
        raise AdapterError(f"{output.parent}: the output directory does not exist")
    for path in (output, cache_path_for(output)):
        for other in protected:
            if path.resolve() == Path(other).resolve():
                raise AdapterError(f"{path} would overwrite the input {other}")


def relative_asset_path(target, anchor_dir):
    """``target`` relative to ``anchor_dir`` as a USD asset path (``./x`` or ``../x``)."""
    relative = os.path.relpath(Path(target).resolve(), Path(anchor_dir).resolve())
    relative = relative.replace(os.sep, "/")
    return relative if relative.startswith("../") else f"./{relative}"


def set_time_metadata(layer, time_codes_per_second, frames_per_second, start, end):
    """Writes the frame rates and time range onto ``layer``."""
    layer.timeCodesPerSecond = time_codes_per_second
    layer.framesPerSecond = frames_per_second
    layer.startTimeCode = start
    layer.endTimeCode = end


class CacheLayer:
    """An in-memory cache layer being filled with points and extent time samples."""

    def __init__(self, time_codes_per_second, frames_per_second, custom_data=None):
        """An empty layer with the given rates; ``custom_data`` goes into customLayerData."""
        self.layer = Sdf.Layer.CreateAnonymous(".usda")
        self.time_codes_per_second = time_codes_per_second
        self.frames_per_second = frames_per_second
        self._attributes = {}
        if custom_data is not None:
            self.layer.customLayerData = {CUSTOM_DATA_KEY: custom_data}
        self.times = []

    def _mesh_attributes(self, mesh_path):
        """The points and extent attribute paths of ``mesh_path``, created (with skinning
        blocked on the mesh) on first use."""
        if mesh_path not in self._attributes:
            prim = Sdf.CreatePrimInLayer(self.layer, mesh_path)
            points = Sdf.AttributeSpec(prim, UsdGeom.Tokens.points, Sdf.ValueTypeNames.Point3fArray)
            extent = Sdf.AttributeSpec(prim, UsdGeom.Tokens.extent, Sdf.ValueTypeNames.Float3Array)
            skeleton = Sdf.RelationshipSpec(prim, "skel:skeleton", False)
            skeleton.targetPathList.ClearEditsAndMakeExplicit()  # authors `= None`
            self._attributes[mesh_path] = (points.path, extent.path)
        return self._attributes[mesh_path]

    def retype_skel_root(self, root_path):
        """Makes the SkelRoot at ``root_path`` an Xform in this layer, as
        ``UsdSkel.BakeSkinning`` does: a SkelRoot's computed bound comes from its skinned
        meshes, and with skinning blocked it would shrink to the joints alone."""
        Sdf.CreatePrimInLayer(self.layer, root_path).typeName = "Xform"

    def add_sample(self, mesh_path, time, points):
        """Writes ``points`` (``Vt.Vec3fArray``) and their extent at ``time``."""
        points_path, extent_path = self._mesh_attributes(mesh_path)
        self.layer.SetTimeSample(points_path, time, points)
        self.layer.SetTimeSample(extent_path, time, UsdGeom.PointBased.ComputeExtent(points))
        if not self.times or self.times[-1] != time:
            self.times.append(time)


def stage_layer(input_stage, sublayer_paths, start, end):
    """An in-memory stage file: ``sublayer_paths`` (strongest first) with the input's rates,
    root-layer metadata and defaultPrim, and the time range ``start..end``."""
    layer = Sdf.Layer.CreateAnonymous(".usda")
    source = input_stage.GetRootLayer()
    set_time_metadata(
        layer, input_stage.GetTimeCodesPerSecond(), input_stage.GetFramesPerSecond(), start, end
    )
    for key in _STAGE_METADATA:
        if source.pseudoRoot.HasInfo(key):
            layer.pseudoRoot.SetInfo(key, source.pseudoRoot.GetInfo(key))
    if source.defaultPrim:
        layer.defaultPrim = source.defaultPrim
    layer.subLayerPaths = list(sublayer_paths)
    return layer


def write_bake(cache, input_stage, input_path, output_path):
    """Writes ``cache`` beside ``output_path`` and the stage file ``output_path`` that
    sublayers it over ``input_path``, atomically. Returns the cache layer's path."""
    output_path = Path(output_path)
    cache_path = cache_path_for(output_path)
    start, end = min(cache.times), max(cache.times)
    set_time_metadata(cache.layer, cache.time_codes_per_second, cache.frames_per_second, start, end)
    sublayers = [
        relative_asset_path(cache_path, output_path.parent),
        relative_asset_path(input_path, output_path.parent),
    ]
    stage = stage_layer(input_stage, sublayers, start, end)
    export_atomically([(cache_path, cache.layer), (output_path, stage)])
    return cache_path


def _temporary_path(final):
    """A hidden sibling of ``final`` with the same extension (the format follows it)."""
    return final.with_name(f".{final.stem}.tmp{os.getpid()}{final.suffix}")


def export_atomically(layers):
    """Exports every ``(path, Sdf.Layer)`` to a temporary sibling, then renames them all
    into place; on any failure no temporary file is left and no final file is touched
    (unless the renames themselves fail half-way)."""
    written = []
    try:
        for final, layer in layers:
            final = Path(final)
            temporary = _temporary_path(final)
            written.append((temporary, final))
            if not layer.Export(str(temporary)):
                raise AdapterError(f"cannot write {final}")
        for temporary, final in written:
            os.replace(temporary, final)
    except (OSError, Tf.ErrorException) as error:
        raise AdapterError(f"cannot write the output: {str(error).strip()}") from None
    finally:
        for temporary, _ in written:
            if temporary.exists():
                temporary.unlink()
    for _, final in written:
        _reload_if_open(final)


def _reload_if_open(path):
    """Reloads ``path`` if this process already holds it open (USD caches layers by path)."""
    layer = Sdf.Layer.Find(str(path))
    if layer is not None:
        layer.Reload(True)


def points_array(floats):
    """A ``Vt.Vec3fArray`` from packed xyz floats (any float32 buffer)."""
    return Vt.Vec3fArray.FromBuffer(memoryview(floats))
