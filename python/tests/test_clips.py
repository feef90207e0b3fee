"""slds.load_clip and slds.detect_contacts against slds_detect on the shipped clips."""
import os
import subprocess

import numpy as np
import pytest

import slds
from conftest import ASF, BANDAI, BINARY_DIR, CMU, clip_path, run_program

CLIPS = sorted(f[:-4] for f in os.listdir(CMU) if f.endswith(".amc"))


def test_version_is_the_programs_version():
    line = subprocess.run([os.path.join(BINARY_DIR, "bin", "slds_detect"), "--version"],
                          capture_output=True, text=True, check=True).stdout.strip()
    assert line == "slds_detect (slds) " + slds.__version__
    assert slds.__version__.count(".") == 2


def test_load_clip_shapes_and_names():
    clip = slds.load_clip(clip_path("35_01"))
    assert clip.name == "35_01"
    assert clip.fps == 120.0
    assert clip.skeleton_path == os.path.join(CMU, "35.asf")  # SUBJECT.asf beside it
    names = clip.channel_names
    assert len(names) == 56  # the 62 AMC channels of the CMU skeleton less root's 6
    assert not any(n.startswith("root.") for n in names)
    assert {"lfemur.rx", "rfemur.rx", "ltibia.rx", "rtibia.rx"} <= set(names)
    angles = clip.angles
    assert angles.dtype == np.float64
    assert angles.shape == (clip.num_frames, 56)
    assert np.isfinite(angles).all()
    # Degrees: the knee flexes by tens of degrees in a walk (radians would stay below 3.2).
    knee = angles[:, names.index("ltibia.rx")]
    assert 30.0 < knee.max() - knee.min() < 120.0
    # A read-only view: writing must fail rather than change a copy nobody sees.
    with pytest.raises(ValueError):
        angles[0, 0] = 1.0


def test_load_clip_with_explicit_asf_matches_default():
    a = slds.load_clip(clip_path("35_02"))
    b = slds.load_clip(clip_path("35_02"), asf=ASF)
    assert np.array_equal(a.angles, b.angles)


@pytest.mark.parametrize("name", CLIPS)
def test_heel_strikes_are_slds_detect_switches(name, tmp_path):
    clip = slds.load_clip(clip_path(name))
    contacts = slds.detect_contacts(clip)
    summary = run_program("slds_detect", "--input=" + clip_path(name), "--asf=" + ASF,
                          summary_dir=tmp_path)
    assert summary["frames"] == clip.num_frames
    assert summary["used_gait_cues"]
    assert contacts["heel_strikes"] == summary["switches"]
    assert contacts["toe_offs"] == sorted(e["frame"] for e in summary["events"]
                                          if e["kind"] == "toe_off")
    assert contacts["events"] == summary["events"]
    # A walk or run of 1-3 s has strikes on both feet, alternating with toe-offs.
    assert len(contacts["heel_strikes"]) >= 2 and len(contacts["toe_offs"]) >= 1


@pytest.mark.parametrize("name", ["walk_normal_001", "run_normal_001"])
def test_bvh_clip_heel_strikes_are_slds_detect_switches(name, tmp_path):
    path = os.path.join(BANDAI, name + ".bvh")
    if not os.path.exists(path):
        pytest.skip(BANDAI + " not present (the shared Bandai-Namco BVH clips)")
    clip = slds.load_clip(path)
    assert clip.fps == pytest.approx(30.0)  # the file's Frame Time
    assert clip.angles.shape == (clip.num_frames, len(clip.channel_names))
    contacts = slds.detect_contacts(clip)
    summary = run_program("slds_detect", "--input=" + path, summary_dir=tmp_path)
    assert summary["frames"] == clip.num_frames
    assert contacts["heel_strikes"] == summary["switches"]
    assert len(contacts["heel_strikes"]) >= 2
