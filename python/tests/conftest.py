"""Shared fixtures of the slds module tests: where the sources, programs and clips are,
a runner for the programs of build/bin, and one small model learned once per session.

ctest sets SLDS_SOURCE_DIR, SLDS_BINARY_DIR and PYTHONPATH (python/CMakeLists.txt); run by
hand: PYTHONPATH=build/python python3 -m pytest python/tests (defaults: the repository
holding this file and its build/)."""
import json
import os
import subprocess

import pytest

import slds

SOURCE_DIR = os.environ.get(
    "SLDS_SOURCE_DIR", os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
BINARY_DIR = os.environ.get("SLDS_BINARY_DIR", os.path.join(SOURCE_DIR, "build"))
CMU = os.path.join(SOURCE_DIR, "data", "cmu")  # the shipped sample: subject 35
# ../shared/data next to the source tree, or $SLDS_SHARED_DATA (as tests/testing/test_util.cc).
SHARED_DATA = os.environ.get("SLDS_SHARED_DATA") or os.path.join(SOURCE_DIR, "..", "shared", "data")
BANDAI = os.path.join(SHARED_DATA, "bandai")
ASF = os.path.join(CMU, "35.asf")

# A small model, quick to learn (about a second): what the tests learn and the programs
# are compared on. The options are GaitLearnOptions field names.
SMALL_MODEL = dict(pca_components=4, state_dim=6, max_iterations=3)
SMALL_MODEL_FLAGS = ["--pca_components=4", "--state_dim=6", "--max_iterations=3"]
TRAINING = ["35_01", "35_02"]
HELD_OUT = "35_03"


def clip_path(name):
    return os.path.join(CMU, name + ".amc")


def run_program(name, *flags, summary_dir):
    """Runs build/bin/NAME with flags and --summary_json; returns the summary."""
    summary = os.path.join(str(summary_dir), name + ".json")
    program = os.path.join(BINARY_DIR, "bin", name)
    completed = subprocess.run([program, *flags, "--summary_json=" + summary],
                               capture_output=True, text=True)
    assert completed.returncode == 0, f"{name} failed: {completed.stderr}"
    with open(summary) as f:
        return json.load(f)


@pytest.fixture(scope="session")
def small_model():
    clips = [slds.load_clip(clip_path(name)) for name in TRAINING]
    return slds.learn(clips, **SMALL_MODEL)
