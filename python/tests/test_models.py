"""slds.learn, Model.evaluate / synthesize / save and slds.load_model against slds_learn,
slds_evaluate and slds_synthesize on the shipped clips (same files, same numbers)."""
import math
import os

import numpy as np
import pytest

import slds
from conftest import (ASF, HELD_OUT, SMALL_MODEL, SMALL_MODEL_FLAGS, TRAINING, clip_path,
                      run_program)

HORIZONS = [1, 10, 40]


def read_bytes(path):
    with open(path, "rb") as f:
        return f.read()


def test_learn_writes_the_model_slds_learn_writes(small_model, tmp_path):
    ours = tmp_path / "python.json"
    small_model.save(str(ours))
    theirs = tmp_path / "program.json"
    run_program("slds_learn", "--inputs=" + ",".join(clip_path(n) for n in TRAINING),
                "--asf=" + ASF, "--model_out=" + str(theirs), *SMALL_MODEL_FLAGS,
                summary_dir=tmp_path)
    assert read_bytes(ours) == read_bytes(theirs)
    assert small_model.pca_components == 4
    assert small_model.num_modes == 2
    assert small_model.fps == 120.0
    # The summary is slds_learn's: the contacts it segmented each clip at are the
    # detector's heel strikes.
    switches = small_model.learn_summary["switches"]
    assert sorted(switches) == TRAINING
    clip = slds.load_clip(clip_path(TRAINING[0]))
    assert switches[TRAINING[0]] == slds.detect_contacts(clip)["heel_strikes"]


def test_evaluate_gives_the_numbers_slds_evaluate_reports(small_model, tmp_path):
    held_out = slds.load_clip(clip_path(HELD_OUT))
    errors = small_model.evaluate(held_out, horizons=HORIZONS)
    model_path = tmp_path / "model.json"
    small_model.save(str(model_path))
    summary = run_program("slds_evaluate", "--model=" + str(model_path),
                          "--inputs=" + clip_path(HELD_OUT), "--asf=" + ASF,
                          "--horizons=" + ",".join(map(str, HORIZONS)), summary_dir=tmp_path)
    table = summary["clips"][0]["horizons"]
    predictors = {p for row in table for p in row if p != "frames"}
    assert set(errors) == predictors
    for name in ("switching", "linear", "var", "zero_velocity", "previous_stride"):
        assert name in errors
    compared = 0
    for row in table:
        k = row["frames"]
        for predictor, rms in row.items():
            if predictor == "frames":
                continue
            assert errors[predictor][k] == pytest.approx(rms, rel=1e-12, abs=1e-9), (predictor, k)
            compared += 1
    assert compared >= 3 * 6
    # What the numbers mean: at 40 frames (a third of a second) a gait model predicts
    # better than repeating the last frame.
    assert errors["switching"][40] < errors["zero_velocity"][40]
    near = small_model.evaluate(held_out, horizons=HORIZONS, near_switches=True)
    near_table = summary["clips"][0]["horizons_near_switches"]
    for row in near_table:
        assert near["switching"][row["frames"]] == pytest.approx(row["switching"], rel=1e-12)


def test_evaluate_options_by_name(small_model):
    held_out = slds.load_clip(clip_path(HELD_OUT))
    carry = small_model.evaluate(held_out, horizons=[10])
    none = small_model.evaluate(held_out, horizons=[10], residual_carry="none")
    # The zero-velocity baseline has no subspace; the model predictors change with it.
    assert carry["zero_velocity"][10] == none["zero_velocity"][10]
    assert carry["switching"][10] != none["switching"][10]
    with pytest.raises(TypeError, match="unknown option 'horizon'"):
        small_model.evaluate(held_out, horizon=[10])
    with pytest.raises(ValueError, match="residual_carry"):
        small_model.evaluate(held_out, horizons=[10], residual_carry="mean")


def test_synthesize_writes_what_slds_synthesize_writes(small_model, tmp_path):
    model_path = tmp_path / "model.json"
    small_model.save(str(model_path))
    motion = small_model.synthesize(240, seed=3)
    motion.write_bvh(str(tmp_path / "python.bvh"))
    motion.write_amc(str(tmp_path / "python.amc"))
    run_program("slds_synthesize", "--model=" + str(model_path), "--frames=240", "--seed=3",
                "--bvh_out=" + str(tmp_path / "program.bvh"),
                "--amc_out=" + str(tmp_path / "program.amc"), summary_dir=tmp_path)
    assert read_bytes(tmp_path / "python.bvh") == read_bytes(tmp_path / "program.bvh")
    assert read_bytes(tmp_path / "python.amc") == read_bytes(tmp_path / "program.amc")
    assert motion.num_frames == 240 and motion.fps == 120.0
    values = motion.values
    assert values.shape == (240, len(motion.channel_names))
    assert np.isfinite(values).all()
    assert len(motion.switches) >= 2  # 2 s of walking: several steps
    assert motion.summary["frames"] == 240
    # Same seed, same motion; another seed, another motion.
    assert np.array_equal(small_model.synthesize(240, seed=3).values, values)
    assert not np.array_equal(small_model.synthesize(240, seed=4).values, values)


def test_save_and_load_model_round_trip(small_model, tmp_path):
    first = tmp_path / "a.json"
    small_model.save(str(first))
    loaded = slds.load_model(str(first))
    second = tmp_path / "b.json"
    loaded.save(str(second))
    assert read_bytes(first) == read_bytes(second)
    assert loaded.learn_summary is None
    assert loaded.channel_names == small_model.channel_names
    held_out = slds.load_clip(clip_path(HELD_OUT))
    assert loaded.evaluate(held_out, horizons=[10]) == small_model.evaluate(held_out, horizons=[10])


def test_learn_options_by_name():
    clip = slds.load_clip(clip_path(TRAINING[0]))
    with pytest.raises(TypeError, match="unknown option 'pca_dims'"):
        slds.learn([clip], pca_dims=4)
    with pytest.raises(TypeError, match="pca_components: expected an int"):
        slds.learn([clip], pca_components=4.5)
    with pytest.raises(TypeError, match="refine: expected True or False"):
        slds.learn([clip], refine=1)
    with pytest.raises(ValueError, match="learn\\(\\):"):
        slds.learn([clip], pca_components=0)
    with pytest.raises(ValueError, match="mode_family: expected var or state_space"):
        slds.learn([clip], mode_family="hmm")
    # As slds_learn: options the mode family never reads are refused.
    with pytest.raises(ValueError, match="switching_max_iterations has no effect"):
        slds.learn([clip], switching_max_iterations=3)
    with pytest.raises(ValueError, match="tie_weight has no effect"):
        slds.learn([clip], mode_family="state_space", tie_weight=1.0)
    with pytest.raises(ValueError, match="no clips"):
        slds.learn([])
    with pytest.raises(TypeError, match="Clip"):
        slds.learn([clip_path(TRAINING[0])])
