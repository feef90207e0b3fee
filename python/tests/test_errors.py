"""Library errors reach Python as exceptions with the library's one-line message."""
import pytest

import slds
from conftest import clip_path


def test_error_is_a_runtime_error():
    assert issubclass(slds.Error, RuntimeError)


def test_missing_clip_names_the_file(tmp_path):
    missing = str(tmp_path / "07_01.amc")
    with pytest.raises(slds.Error) as raised:
        slds.load_clip(missing)
    message = str(raised.value)
    assert message == missing + ": no such file"


def test_missing_skeleton_names_it(tmp_path):
    with pytest.raises(slds.Error, match="no such file \\(the skeleton of 35_01"):
        slds.load_clip(clip_path("35_01"), asf=str(tmp_path / "none.asf"))


def test_a_clip_that_is_not_amc_names_its_line(tmp_path):
    bad = tmp_path / "35_09.amc"
    bad.write_text("not an amc file\n")
    asf = clip_path("35_01").replace("35_01.amc", "35.asf")
    with pytest.raises(slds.Error) as raised:
        slds.load_clip(str(bad), asf=asf)
    message = str(raised.value)
    assert message.startswith(str(bad)) and "\n" not in message


def test_a_path_names_one_clip_file():
    with pytest.raises(ValueError, match="path is empty"):
        slds.load_clip("")
    folder = clip_path("35_01").replace("/35_01.amc", "")
    with pytest.raises(ValueError, match="is a folder"):
        slds.load_clip(folder)
    with pytest.raises(slds.Error, match="names 2 clips"):
        slds.load_clip(clip_path("35_01") + "," + clip_path("35_02"))


def test_a_missing_skeleton_map_names_it(tmp_path):
    missing = str(tmp_path / "map.json")
    with pytest.raises(slds.Error, match="map.json"):
        slds.load_clip(clip_path("35_01"), skeleton_map=missing)


def test_unreadable_model(tmp_path):
    bad = tmp_path / "model.json"
    bad.write_text("{}")
    with pytest.raises(slds.Error) as raised:
        slds.load_model(str(bad))
    assert str(raised.value).startswith(str(bad))
    with pytest.raises(slds.Error, match="no_model.json"):
        slds.load_model(str(tmp_path / "no_model.json"))


def test_model_write_to_missing_folder(tmp_path, small_model):
    with pytest.raises(slds.Error):
        small_model.save(str(tmp_path / "no" / "such" / "folder" / "m.json"))
