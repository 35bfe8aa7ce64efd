"""Finding and loading the deltamush C library, and the ctypes mirror of its header.

The structures below mirror ``include/deltamush.h`` field by field (``tests/test_library.py``
parses the header and fails on any drift). They are never filled by hand: every one is
initialised by its ``*_default()`` function, which also tells us the library's own
``sizeof``; a library whose struct differs in size from this mirror is refused instead of
being handed a buffer of the wrong size.
"""

import ctypes
import ctypes.util
import os
import sys
from pathlib import Path

from deltamush_usd.errors import AdapterError

#: Major ABI version this binding was written against (``dm_version() >> 16``).
ABI_MAJOR = 1

#: Oldest minor version of that major one with every function the adapter calls (1.1 added
#: ``dm_deformer_median_edge_length``).
ABI_MINOR = 1

#: Environment variable naming the library file to load.
LIBRARY_ENV = "DELTAMUSH_LIBRARY"

DM_STATUS_OK = 0
DM_STATUS_BUFFER_TOO_SMALL = 10

DM_SKINNING_LINEAR = 0
DM_SKINNING_DUAL_QUATERNION = 1

_c_float_p = ctypes.POINTER(ctypes.c_float)
_c_uint32_p = ctypes.POINTER(ctypes.c_uint32)


class MeshDesc(ctypes.Structure):
    """``dm_mesh_desc``: the rest mesh of a deformer."""

    _fields_ = [
        ("struct_size", ctypes.c_uint32),
        ("vertex_count", ctypes.c_uint32),
        ("positions", _c_float_p),
        ("position_stride", ctypes.c_uint32),
        ("face_count", ctypes.c_uint32),
        ("face_sizes", _c_uint32_p),
        ("face_indices", _c_uint32_p),
        ("weld_tolerance", ctypes.c_float),
    ]


class SkinDesc(ctypes.Structure):
    """``dm_skin_desc``: bones and K influences per input vertex."""

    _fields_ = [
        ("struct_size", ctypes.c_uint32),
        ("bone_count", ctypes.c_uint32),
        ("inverse_bind_matrices", _c_float_p),
        ("influences_per_vertex", ctypes.c_uint32),
        ("bone_indices", _c_uint32_p),
        ("bone_weights", _c_float_p),
    ]


class Settings(ctypes.Structure):
    """``dm_settings``: smoothing, skinning method, collision resolution, threads."""

    _fields_ = [
        ("struct_size", ctypes.c_uint32),
        ("smoothing_iterations", ctypes.c_uint32),
        ("smoothing_step", ctypes.c_float),
        ("smoothing_weights", ctypes.c_uint32),
        ("pin_boundaries", ctypes.c_uint32),
        ("smoothing_mask", _c_float_p),
        ("skinning_method", ctypes.c_uint32),
        ("resolve_collisions", ctypes.c_uint32),
        ("min_separation", ctypes.c_float),
        ("ccd_tolerance", ctypes.c_double),
        ("ccd_max_iterations", ctypes.c_uint32),
        ("tangential_smoothing_iterations", ctypes.c_uint32),
        ("scale_smoothing_iterations", ctypes.c_uint32),
        ("collision_mask", _c_float_p),
        ("thread_count", ctypes.c_uint32),
    ]


class TopologyInfo(ctypes.Structure):
    """``dm_topology_info``: counts of the welded rest mesh."""

    _fields_ = [
        ("struct_size", ctypes.c_uint32),
        ("vertex_count", ctypes.c_uint32),
        ("edge_count", ctypes.c_uint32),
        ("face_count", ctypes.c_uint32),
        ("boundary_edge_count", ctypes.c_uint32),
        ("nonmanifold_edge_count", ctypes.c_uint32),
        ("input_vertex_count", ctypes.c_uint32),
        ("triangle_count", ctypes.c_uint32),
        ("boundary_loop_count", ctypes.c_uint32),
        ("nonmanifold_vertex_count", ctypes.c_uint32),
        ("isolated_vertex_count", ctypes.c_uint32),
        ("degenerate_face_count", ctypes.c_uint32),
    ]


class CollisionReport(ctypes.Structure):
    """``dm_collision_report``: figures of the last evaluation."""

    _fields_ = [
        ("struct_size", ctypes.c_uint32),
        ("event_count", ctypes.c_uint32),
        ("frozen_vertex_count", ctypes.c_uint32),
        ("min_delta_scale", ctypes.c_float),
        ("candidate_pair_count", ctypes.c_uint32),
        ("excluded_pair_count", ctypes.c_uint32),
        ("mush_contact_count", ctypes.c_uint32),
        ("skinning_ms", ctypes.c_double),
        ("smoothing_ms", ctypes.c_double),
        ("collision_ms", ctypes.c_double),
    ]


#: Every mirrored struct, by its C name (the header drift test walks this).
STRUCTS = {
    "dm_mesh_desc": MeshDesc,
    "dm_skin_desc": SkinDesc,
    "dm_settings": Settings,
    "dm_topology_info": TopologyInfo,
    "dm_collision_report": CollisionReport,
}

_status = ctypes.c_int32
_deformer_p = ctypes.c_void_p

#: name -> (restype, argtypes) of every function the adapter calls.
_PROTOTYPES = {
    "dm_version": (ctypes.c_uint32, []),
    "dm_last_error_message": (ctypes.c_size_t, [ctypes.c_char_p, ctypes.c_size_t]),
    "dm_status_name": (ctypes.c_char_p, [_status]),
    "dm_mesh_desc_default": (None, [ctypes.c_void_p]),
    "dm_skin_desc_default": (None, [ctypes.c_void_p]),
    "dm_settings_default": (None, [ctypes.c_void_p]),
    "dm_deformer_create": (_status, [ctypes.POINTER(MeshDesc), ctypes.POINTER(_deformer_p)]),
    "dm_deformer_destroy": (None, [_deformer_p]),
    "dm_deformer_set_skin": (_status, [_deformer_p, ctypes.POINTER(SkinDesc)]),
    "dm_deformer_bind": (_status, [_deformer_p, ctypes.POINTER(Settings)]),
    "dm_deformer_evaluate": (
        _status,
        [_deformer_p, _c_float_p, ctypes.c_uint32, _c_float_p, ctypes.c_uint32],
    ),
    "dm_deformer_evaluate_points": (
        _status,
        [_deformer_p, _c_float_p, ctypes.c_uint32, _c_float_p, ctypes.c_uint32],
    ),
    "dm_deformer_collision_report": (
        _status,
        [_deformer_p, ctypes.POINTER(CollisionReport)],
    ),
    "dm_deformer_find_self_intersections": (
        _status,
        [
            _deformer_p,
            _c_float_p,
            ctypes.c_uint32,
            _c_uint32_p,
            ctypes.c_size_t,
            ctypes.POINTER(ctypes.c_size_t),
        ],
    ),
    "dm_deformer_topology": (_status, [_deformer_p, ctypes.POINTER(TopologyInfo)]),
    "dm_deformer_median_edge_length": (_status, [_deformer_p, _c_float_p]),
}


def _library_file_name():
    """The platform's file name of the shared library."""
    if sys.platform == "darwin":
        return "libdeltamush.dylib"
    if sys.platform == "win32":
        return "deltamush.dll"
    return "libdeltamush.so"


def candidate_paths():
    """Where the library is looked for, in order.

    ``$DELTAMUSH_LIBRARY`` alone when it is set; otherwise the release build of the
    repository this package sits in (``../target/release`` of ``usd/``), then
    ``target/release`` under the current directory.
    """
    explicit = os.environ.get(LIBRARY_ENV)
    if explicit:
        return [Path(explicit)]
    name = _library_file_name()
    repo = Path(__file__).resolve().parents[2]
    return [repo / "target" / "release" / name, Path.cwd() / "target" / "release" / name]


def _find_library():
    """The first existing candidate path, or an :class:`AdapterError` listing them."""
    candidates = candidate_paths()
    for path in candidates:
        if path.is_file():
            return path
    found = ctypes.util.find_library("deltamush")
    if found and not os.environ.get(LIBRARY_ENV):
        return Path(found)
    tried = ", ".join(str(p) for p in candidates)
    raise AdapterError(
        f"the deltamush library was not found (tried {tried}); build it with "
        f"`cargo build --release --lib` or set {LIBRARY_ENV} to its path"
    )


def _declare(lib):
    """Sets restype/argtypes of every function the adapter uses, failing on a missing one."""
    for name, (restype, argtypes) in _PROTOTYPES.items():
        try:
            function = getattr(lib, name)
        except AttributeError:
            raise AdapterError(
                f"{lib._name} does not export {name}: wrong or old library"
            ) from None
        function.restype = restype
        function.argtypes = argtypes


def _check_version(lib, path):
    """Fails unless the library's C ABI is ``ABI_MAJOR.x`` with ``x >= ABI_MINOR``."""
    try:
        lib.dm_version.restype = ctypes.c_uint32
        lib.dm_version.argtypes = []
    except AttributeError:
        raise AdapterError(f"{path} does not export dm_version: not the deltamush library") from None
    version = lib.dm_version()
    major, minor = version >> 16, (version >> 8) & 0xFF
    if major != ABI_MAJOR or minor < ABI_MINOR:
        raise AdapterError(
            f"{path} has C ABI version {major}.{minor}, this adapter needs "
            f"{ABI_MAJOR}.{ABI_MINOR} or a later {ABI_MAJOR}.x"
        )


_LOADED = None


def load():
    """The loaded library (loaded once per process), with every prototype declared.

    Fails with :class:`AdapterError` when it is missing, cannot be loaded, or has another
    major ABI version.
    """
    global _LOADED
    if _LOADED is not None:
        return _LOADED
    path = _find_library()
    try:
        lib = ctypes.CDLL(str(path))
    except OSError as error:
        raise AdapterError(f"cannot load the deltamush library {path}: {error}") from None
    _check_version(lib, path)
    _declare(lib)
    _LOADED = lib
    return lib


def version_string(lib):
    """``major.minor.patch`` of the loaded library."""
    v = lib.dm_version()
    return f"{v >> 16}.{(v >> 8) & 0xFF}.{v & 0xFF}"


def last_error_message(lib):
    """The calling thread's last error message from the library."""
    length = lib.dm_last_error_message(None, 0)
    buffer = ctypes.create_string_buffer(length + 1)
    lib.dm_last_error_message(buffer, len(buffer))
    return buffer.value.decode("utf-8", "replace")


def check(lib, status, what):
    """Raises :class:`AdapterError` naming ``what``, the status and the library's message
    unless ``status`` is ``DM_STATUS_OK``."""
    if status == DM_STATUS_OK:
        return
    name = lib.dm_status_name(status)
    name = name.decode() if name else f"status {status}"
    raise AdapterError(f"{what} failed: {name}: {last_error_message(lib)}")


def new_struct(lib, struct_type, default_function):
    """A ``struct_type`` filled by the library's ``*_default()`` function.

    The default function writes the library's own struct, so it is called on a scratch
    buffer far larger than any struct; the ``struct_size`` it writes must equal the
    mirror's size, or the library and this binding disagree and nothing is passed on.
    """
    scratch = (ctypes.c_double * 512)()
    getattr(lib, default_function)(ctypes.cast(scratch, ctypes.c_void_p))
    library_size = ctypes.c_uint32.from_buffer(scratch).value
    if library_size != ctypes.sizeof(struct_type):
        raise AdapterError(
            f"{default_function} reports a {library_size}-byte struct, the adapter's mirror "
            f"has {ctypes.sizeof(struct_type)} bytes: rebuild the adapter for this library"
        )
    value = struct_type()
    ctypes.memmove(ctypes.addressof(value), scratch, ctypes.sizeof(struct_type))
    return value
