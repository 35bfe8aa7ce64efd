"""Bake deltamush point caches for UsdSkel characters.

Reads every skinned mesh under every ``SkelRoot`` of a USD stage, runs the deltamush
deformer (Delta Mush plus self-intersection resolution, a C library loaded with ctypes)
at every time code, and writes the corrected points as a point-cache layer that a stage
file sublayers over the untouched input.

Modules, one concept each:

- :mod:`deltamush_usd.library`: finding and loading the C library, the ctypes mirror of
  ``include/deltamush.h``.
- :mod:`deltamush_usd.deformer`: a small Python object over one ``dm_deformer``.
- :mod:`deltamush_usd.matrices`: Gf (row-vector) matrices to the C API's column-major floats.
- :mod:`deltamush_usd.rig`: reading UsdSkel characters (one per bound skeleton).
- :mod:`deltamush_usd.cache`: writing the cache layer and the stage file, atomically.
- :mod:`deltamush_usd.bake`: the per-frame loop and its summary.
- :mod:`deltamush_usd.stitch`: assembling chunked (render-farm) bakes.
- :mod:`deltamush_usd.cli`: ``python -m deltamush_usd bake|stitch``.
"""

__version__ = "0.1.0"
