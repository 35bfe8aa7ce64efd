"""Assembling chunked bakes (``bake --frames A:B`` run on several machines) into one.

Each chunk is a stage file written by ``bake``: subLayers = [its cache layer, the input].
Stitching checks that every chunk was baked from the same input with the same settings
and frame rate, merges the chunks' time samples into one cache layer with
``pxr.UsdUtils.StitchLayers`` (points and extent per time code; where chunks overlap, the
earlier chunk on the command line wins) and writes a stage file that sublayers it over the
input, exactly as a single bake of the whole range would.
"""

from pathlib import Path

from pxr import Sdf, Tf, UsdUtils

from deltamush_usd.cache import (
    CUSTOM_DATA_KEY,
    cache_path_for,
    check_output_path,
    export_atomically,
    relative_asset_path,
    set_time_metadata,
    stage_layer,
)
from deltamush_usd.errors import AdapterError
from deltamush_usd.rig import open_stage


def _open_layer(path):
    """The Sdf layer at ``path``, or an :class:`AdapterError`."""
    try:
        layer = Sdf.Layer.FindOrOpen(str(path))
    except Tf.ErrorException as error:
        raise AdapterError(f"cannot read {path}: {str(error).strip()}") from None
    if layer is None:
        raise AdapterError(f"cannot read {path}")
    return layer


class Chunk:
    """One chunk's stage file, its cache layer and the input it sublayers."""

    def __init__(self, path):
        self.path = Path(path)
        stage = _open_layer(self.path)
        sublayers = list(stage.subLayerPaths)
        if len(sublayers) != 2:
            raise AdapterError(f"{path}: not a stage written by `bake` (expected 2 sublayers)")
        self.cache_path = self._resolve(sublayers[0])
        self.input_path = self._resolve(sublayers[1])
        self.cache = _open_layer(self.cache_path)
        self.settings = dict(self.cache.customLayerData.get(CUSTOM_DATA_KEY, {}))
        if not self.settings:
            raise AdapterError(f"{self.cache_path}: not a cache layer written by `bake`")

    def _resolve(self, asset_path):
        """A sublayer path of the chunk's stage as an absolute path."""
        return (self.path.parent / asset_path).resolve()


def stitch(chunk_paths, output_path):
    """Stitches the chunk stage files into ``output_path`` (and its cache layer beside it).

    Returns ``(cache_path, time_codes)``; raises :class:`AdapterError` when chunks disagree.
    """
    if not chunk_paths:
        raise AdapterError("stitch needs at least one chunk")
    chunks = [Chunk(p) for p in chunk_paths]
    first = chunks[0]
    output_path = Path(output_path)
    check_output_path(
        output_path, [first.input_path] + [c.path for c in chunks] + [c.cache_path for c in chunks]
    )
    for chunk in chunks[1:]:
        _check_same(first, chunk)
    merged = Sdf.Layer.CreateAnonymous(".usda")
    for chunk in chunks:
        UsdUtils.StitchLayers(merged, chunk.cache)
    times = sorted(set().union(*(c.cache.ListAllTimeSamples() for c in chunks)))
    input_stage = open_stage(first.input_path)
    set_time_metadata(
        merged, first.cache.timeCodesPerSecond, first.cache.framesPerSecond, times[0], times[-1]
    )
    cache_path = cache_path_for(output_path)
    sublayers = [
        relative_asset_path(cache_path, output_path.parent),
        relative_asset_path(first.input_path, output_path.parent),
    ]
    stage = stage_layer(input_stage, sublayers, times[0], times[-1])
    export_atomically([(cache_path, merged), (output_path, stage)])
    return cache_path, times


def _check_same(first, other):
    """Fails unless two chunks come from the same input, settings and rates."""
    if other.input_path != first.input_path:
        raise AdapterError(
            f"{other.path} was baked from {other.input_path}, {first.path} from {first.input_path}"
        )
    if other.settings != first.settings:
        raise AdapterError(
            f"{other.path} was baked with {other.settings}, {first.path} with {first.settings}"
        )
    for name in ("timeCodesPerSecond", "framesPerSecond"):
        if getattr(other.cache, name) != getattr(first.cache, name):
            raise AdapterError(f"{other.path} and {first.path} differ in {name}")
