"""Which time codes a bake covers, and ``--frames`` parsing (no C library needed)."""

import pytest
from pxr import Usd

from deltamush_usd import rig
from deltamush_usd.bake import bake_times, parse_frames
from deltamush_usd.errors import AdapterError


def test_parse_frames():
    assert parse_frames("0:29") == (0.0, 29.0)
    assert parse_frames("12") == (12.0, 12.0)
    assert parse_frames("-1.5:2") == (-1.5, 2.0)
    for bad in ["", "a:b", "3:1", "1:2:3", "nan:1"]:
        with pytest.raises(AdapterError):
            parse_frames(bad)


def test_stage_range_plus_fractional_samples(rig_file):
    stage = rig.open_stage(rig_file)
    characters = rig.read_characters(stage)
    assert bake_times(stage, characters, None) == [1.0, 2.0, 2.5, 3.0]
    assert bake_times(stage, characters, (2, 3)) == [2.0, 2.5, 3.0]
    assert bake_times(stage, characters, (2.2, 2.7)) == [2.5]


def test_without_a_stage_range_the_animation_range_is_used(tmp_path, rig_file):
    stage = Usd.Stage.Open(str(rig_file))
    layer = stage.GetRootLayer()
    copy = tmp_path / "no_range.usda"
    layer.Export(str(copy))
    stage = rig.open_stage(copy)
    stage.GetRootLayer().ClearStartTimeCode()
    stage.GetRootLayer().ClearEndTimeCode()
    assert not stage.HasAuthoredTimeCodeRange()
    assert bake_times(stage, rig.read_characters(stage), None) == [1.0, 2.0, 2.5, 3.0]
