"""The ctypes binding against the real header and library."""

import ctypes
import re
from array import array

import pytest
from conftest import REPO

from deltamush_usd import library
from deltamush_usd.deformer import Deformer
from deltamush_usd.errors import AdapterError

HEADER = REPO / "include" / "deltamush.h"

_C_TYPES = {
    "uint32_t": ctypes.c_uint32,
    "uint64_t": ctypes.c_uint64,
    "float": ctypes.c_float,
    "double": ctypes.c_double,
    "const float *": ctypes.POINTER(ctypes.c_float),
    "const uint32_t *": ctypes.POINTER(ctypes.c_uint32),
}


def _header_structs():
    """``{name: [(field, c_type), ...]}`` of every ``typedef struct`` in the header."""
    text = re.sub(r"/\*.*?\*/", "", HEADER.read_text(), flags=re.S)
    structs = {}
    for name, body in re.findall(r"typedef struct (\w+) \{(.*?)\} \1;", text, flags=re.S):
        fields = []
        for line in filter(None, (part.strip() for part in body.split(";"))):
            match = re.fullmatch(r"(.*?)\s*(\w+)(\[\d+\])?", line)
            fields.append((match.group(2), " ".join(match.group(1).split()).replace(" *", " *")))
        structs[name] = fields
    return structs


def test_mirrors_match_the_header_field_by_field():
    assert HEADER.is_file(), f"{HEADER} is missing"
    structs = _header_structs()
    for name, mirror in library.STRUCTS.items():
        header_fields = structs[name]
        assert [f for f, _ in mirror._fields_] == [f for f, _ in header_fields], name
        for (field, ctype), (_, c_type) in zip(mirror._fields_, header_fields):
            assert ctype == _C_TYPES[c_type], f"{name}.{field}: {c_type}"


def test_header_prototypes_match_the_declared_ones():
    text = HEADER.read_text()
    for name, (_, argtypes) in library._PROTOTYPES.items():
        match = re.search(rf"\b{name}\((.*?)\);", text)
        assert match, name
        params = [p for p in match.group(1).split(",") if p.strip() != "void"]
        assert len(params) == len(argtypes), name


def test_library_loads_and_reports_its_version():
    lib = library.load()
    assert lib.dm_version() >> 16 == library.ABI_MAJOR
    assert re.fullmatch(r"\d+\.\d+\.\d+", library.version_string(lib))
    assert lib.dm_status_name(0) == b"DM_STATUS_OK"


@pytest.mark.parametrize("name", ["dm_mesh_desc", "dm_skin_desc", "dm_settings"])
def test_defaults_come_from_the_library(name):
    struct = library.STRUCTS[name]
    value = library.new_struct(library.load(), struct, name + "_default")
    assert value.struct_size == ctypes.sizeof(struct)


def test_library_errors_carry_the_status_and_message():
    triangle = array("f", [0, 0, 0, 1, 0, 0, 0, 1, 0])
    with pytest.raises(
        AdapterError, match="dm_deformer_create failed: DM_STATUS_INDEX_OUT_OF_RANGE: .+"
    ):
        Deformer(triangle, array("I", [3]), array("I", [0, 1, 7]))


def test_missing_library_is_a_clear_error(monkeypatch, tmp_path):
    monkeypatch.setenv(library.LIBRARY_ENV, str(tmp_path / "nowhere.so"))
    monkeypatch.setattr(library, "_LOADED", None)
    with pytest.raises(AdapterError, match="deltamush library was not found"):
        library.load()


class _FakeVersion:
    """Stands in for a library's ``dm_version`` (ctypes sets attributes on it)."""

    def __init__(self, value):
        self.value = value

    def __call__(self):
        return self.value


class _FakeLibrary:
    def __init__(self, major, minor):
        self.dm_version = _FakeVersion(major << 16 | minor << 8)


@pytest.mark.parametrize(
    "major,minor,accepted",
    [(1, 0, False), (1, library.ABI_MINOR, True), (1, 9, True), (0, 9, False), (2, 0, False)],
)
def test_only_a_library_with_every_function_is_loaded(major, minor, accepted):
    fake = _FakeLibrary(major, minor)
    if accepted:
        library._check_version(fake, "libfake.so")
    else:
        with pytest.raises(AdapterError, match=f"has C ABI version {major}.{minor}, this adapter"):
            library._check_version(fake, "libfake.so")
