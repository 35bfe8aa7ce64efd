"""One ``dm_deformer`` as a Python object: create, skin, bind, evaluate, check.

Buffers are ``array.array`` objects (``'f'`` for floats, ``'I'`` for 32-bit indices), so
no numpy is needed and USD arrays convert through the buffer protocol.
"""

import ctypes
from array import array

from deltamush_usd import library
from deltamush_usd.errors import AdapterError


def _pointer(buffer, ctype):
    """A ``ctype`` pointer to the first element of an ``array.array`` (NULL for None).

    The array must outlive the call and must not be resized during it.
    """
    if buffer is None:
        return None
    address, _ = buffer.buffer_info()
    return ctypes.cast(ctypes.c_void_p(address), ctypes.POINTER(ctype))


def _check_typecode(buffer, typecode, what):
    """Fails unless ``buffer`` is an ``array.array`` of 4-byte ``typecode`` elements."""
    if not isinstance(buffer, array) or buffer.typecode != typecode or buffer.itemsize != 4:
        raise TypeError(f"{what} must be an array.array('{typecode}') of 4-byte items")


class Deformer:
    """A deltamush deformer for one rest mesh (input vertices, polygon faces).

    Use as a context manager, or call :meth:`close`; the C object is also freed when the
    Python object is collected.
    """

    def __init__(self, positions, face_sizes, face_indices, lib=None):
        """Creates the deformer from packed xyz ``positions`` (``array('f')``), polygon
        ``face_sizes`` (``array('I')``, None = all triangles) and ``face_indices``."""
        self._lib = lib or library.load()
        self._handle = None
        _check_typecode(positions, "f", "positions")
        _check_typecode(face_indices, "I", "face_indices")
        if face_sizes is not None:
            _check_typecode(face_sizes, "I", "face_sizes")
        self.vertex_count = len(positions) // 3
        desc = library.new_struct(self._lib, library.MeshDesc, "dm_mesh_desc_default")
        desc.vertex_count = self.vertex_count
        desc.positions = _pointer(positions, ctypes.c_float)
        desc.face_count = len(face_sizes) if face_sizes is not None else len(face_indices) // 3
        desc.face_sizes = _pointer(face_sizes, ctypes.c_uint32)
        desc.face_indices = _pointer(face_indices, ctypes.c_uint32)
        handle = ctypes.c_void_p()
        self._call("dm_deformer_create", ctypes.byref(desc), ctypes.byref(handle))
        self._handle = handle
        self._output = array("f", bytes(4 * 3 * self.vertex_count))
        self.bone_count = 0

    def _call(self, name, *args):
        """Calls ``name`` and raises :class:`AdapterError` with the library's message on failure."""
        library.check(self._lib, getattr(self._lib, name)(*args), name)

    def _require_open(self):
        """Fails once :meth:`close` has been called."""
        if self._handle is None:
            raise AdapterError("the deformer was closed")

    def set_skin(self, bone_count, influences, bone_indices, bone_weights):
        """Sets K = ``influences`` bone indices and weights per input vertex; bone matrices
        passed to :meth:`evaluate` are skinning matrices (inverse binds are the identity)."""
        self._require_open()
        _check_typecode(bone_indices, "I", "bone_indices")
        _check_typecode(bone_weights, "f", "bone_weights")
        skin = library.new_struct(self._lib, library.SkinDesc, "dm_skin_desc_default")
        skin.bone_count = bone_count
        skin.inverse_bind_matrices = None
        skin.influences_per_vertex = influences
        skin.bone_indices = _pointer(bone_indices, ctypes.c_uint32)
        skin.bone_weights = _pointer(bone_weights, ctypes.c_float)
        self._call("dm_deformer_set_skin", self._handle, ctypes.byref(skin))
        self.bone_count = bone_count

    def default_settings(self):
        """The library's default ``dm_settings`` (change fields, then :meth:`bind`)."""
        return library.new_struct(self._lib, library.Settings, "dm_settings_default")

    def bind(self, settings):
        """Binds the rest pose with ``settings`` (a :class:`library.Settings`)."""
        self._require_open()
        self._call("dm_deformer_bind", self._handle, ctypes.byref(settings))

    def evaluate(self, bone_matrices):
        """Deforms the mesh for ``bone_matrices`` (``array('f')``, 16 column-major floats per
        bone); returns the packed output positions (an ``array('f')`` reused by the next call)."""
        self._require_open()
        _check_typecode(bone_matrices, "f", "bone_matrices")
        if len(bone_matrices) != 16 * self.bone_count:
            raise AdapterError(
                f"{len(bone_matrices) // 16} bone matrices given, the skin has {self.bone_count}"
            )
        self._call(
            "dm_deformer_evaluate",
            self._handle,
            _pointer(bone_matrices, ctypes.c_float),
            self.bone_count,
            _pointer(self._output, ctypes.c_float),
            0,
        )
        return self._output

    def collision_report(self):
        """Figures of the last evaluation as a dict (``event_count``, ``frozen_vertex_count``,
        ``mush_contact_count``, timings in ms, ...)."""
        self._require_open()
        report = library.CollisionReport()
        report.struct_size = ctypes.sizeof(report)
        self._call("dm_deformer_collision_report", self._handle, ctypes.byref(report))
        return {name: getattr(report, name) for name, _ in report._fields_ if name != "struct_size"}

    def topology(self):
        """Counts of the welded rest mesh as a dict (``vertex_count``, ``triangle_count``, ...)."""
        self._require_open()
        info = library.TopologyInfo()
        info.struct_size = ctypes.sizeof(info)
        self._call("dm_deformer_topology", self._handle, ctypes.byref(info))
        return {name: getattr(info, name) for name, _ in info._fields_ if name != "struct_size"}

    def median_edge_length(self):
        """The median edge length of the welded rest mesh, as a fraction of its bounding-box
        diagonal (the unit of ``min_separation``, which should stay below it)."""
        self._require_open()
        median = ctypes.c_float()
        self._call("dm_deformer_median_edge_length", self._handle, ctypes.byref(median))
        return median.value

    def self_intersections(self, positions):
        """The intersecting triangle pairs of the mesh at ``positions`` (packed
        ``array('f')``, one xyz per input vertex), as a set of ``(i, j)`` with ``i < j``."""
        self._require_open()
        _check_typecode(positions, "f", "positions")
        if len(positions) != 3 * self.vertex_count:
            raise AdapterError(
                f"{len(positions) // 3} positions given, the mesh has {self.vertex_count}"
            )
        count = ctypes.c_size_t()
        args = (self._handle, _pointer(positions, ctypes.c_float), 0)
        self._call("dm_deformer_find_self_intersections", *args, None, 0, ctypes.byref(count))
        pairs = array("I", bytes(4 * 2 * count.value))
        if count.value:
            self._call(
                "dm_deformer_find_self_intersections",
                *args,
                _pointer(pairs, ctypes.c_uint32),
                count.value,
                ctypes.byref(count),
            )
        return {tuple(sorted(pairs[2 * k : 2 * k + 2])) for k in range(count.value)}

    def close(self):
        """Frees the C deformer (idempotent)."""
        if self._handle is not None:
            self._lib.dm_deformer_destroy(self._handle)
            self._handle = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        self.close()
