"""The command line: a good bake, and bad input failing cleanly with nothing left behind."""

import subprocess
import sys

import pytest
from conftest import CESIUM_MAN, build_rig, require
from pxr import Usd, UsdGeom, UsdSkel


def _run(*args, cwd):
    return subprocess.run(
        [sys.executable, "-m", "deltamush_usd", *map(str, args)],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=300,
    )


def test_bake_and_stitch_from_the_command_line(tmp_path):
    source = require(CESIUM_MAN)
    done = _run(
        "bake", source, "-o", "a.usda", "--frames", "0:1", "--iterations", "5", cwd=tmp_path
    )
    assert done.returncode == 0, done.stderr
    assert "baked 2 frames (0..1) of 1 mesh (3273 vertices" in done.stdout
    assert "before (UsdSkel skinning):" in done.stdout and "after (baked):" in done.stdout
    assert "2/2 frames" in done.stderr  # the progress bar
    done = _run(
        "bake", source, "-o", "b.usda", "--frames", "2:2", "--iterations", "5", "-q", cwd=tmp_path
    )
    assert done.returncode == 0, done.stderr
    done = _run("stitch", "a.usda", "b.usda", "-o", "shot.usda", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert "stitched 2 chunks (3 time codes, 0..2)" in done.stdout
    stage = Usd.Stage.Open(str(tmp_path / "shot.usda"))
    mesh = UsdGeom.Mesh(stage.GetPrimAtPath("/CesiumMan/Cesium_Man_0"))
    assert mesh.GetPointsAttr().GetTimeSamples() == [0.0, 1.0, 2.0]


def _mesh_without_influences(path):
    build_rig(path)
    stage = Usd.Stage.Open(str(path))
    prim = stage.GetPrimAtPath("/Rig/Prop")
    binding = UsdSkel.BindingAPI(prim)
    prim.RemoveProperty(binding.GetJointIndicesPrimvar().GetAttr().GetName())
    prim.RemoveProperty(binding.GetJointWeightsPrimvar().GetAttr().GetName())
    stage.GetRootLayer().Save()


def _no_skel_root(path):
    stage = Usd.Stage.CreateNew(str(path))
    UsdGeom.Mesh.Define(stage, "/Mesh").CreatePointsAttr([(0, 0, 0)])
    stage.GetRootLayer().Save()


def _mismatched_counts(path):
    build_rig(path)
    stage = Usd.Stage.Open(str(path))
    binding = UsdSkel.BindingAPI(stage.GetPrimAtPath("/Rig/Body/Strip"))
    binding.GetJointWeightsPrimvar().Set([1.0, 0.0, 0.0] * 4)
    stage.GetRootLayer().Save()


def _unreadable(path):
    path.write_text('#usda 1.0\ndef Mesh "A" { this is not usd\n')


BAD_INPUTS = [
    pytest.param(_no_skel_root, "no SkelRoot prim found", id="no-skelroot"),
    pytest.param(
        _mesh_without_influences,
        "/Rig/Prop: bound to a skeleton but has no joint influences",
        id="no-influences",
    ),
    pytest.param(
        _mismatched_counts,
        "/Rig/Body/Strip: joint influences do not match its 18 points",
        id="mismatched-counts",
    ),
    pytest.param(_unreadable, "cannot read", id="unreadable"),
    pytest.param(None, "no such file", id="missing"),
]


@pytest.mark.parametrize("make,message", BAD_INPUTS)
def test_bad_input_fails_cleanly(tmp_path, make, message):
    source = tmp_path / "in" / "bad.usda"
    source.parent.mkdir()
    if make is not None:
        make(source)
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    done = _run("bake", source, "-o", out_dir / "shot.usda", cwd=tmp_path)
    assert done.returncode == 1
    assert message in done.stderr
    assert "Traceback" not in done.stderr
    assert list(out_dir.iterdir()) == []  # no partial output


def test_output_may_not_overwrite_the_input(tmp_path, rig_file):
    done = _run("bake", rig_file, "-o", rig_file, cwd=tmp_path)
    assert done.returncode == 1 and "would overwrite the input" in done.stderr


def test_bad_frames_argument(tmp_path, rig_file):
    done = _run("bake", rig_file, "-o", "x.usda", "--frames", "5:2", cwd=tmp_path)
    assert done.returncode == 1 and "after the last" in done.stderr
    assert not (tmp_path / "x.usda").exists()


def test_bad_min_separation_argument(tmp_path, rig_file):
    done = _run("bake", rig_file, "-o", "x.usda", "--min-separation", "-1", cwd=tmp_path)
    assert done.returncode == 1 and "--min-separation must be a finite number" in done.stderr
    assert not (tmp_path / "x.usda").exists()
