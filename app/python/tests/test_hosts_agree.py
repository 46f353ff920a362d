"""Every host sets methods up through core's Workbench, so they give the same
frames: the CLI (`skinning deform --out FRAMES.npy`) and the Python module, each
with no method named at all (the defaults) and with the default methods named
explicitly, on a course folder and on a glTF file. Bit-identical, not close.

Run by ctest as part of `python.module` (PYTHONPATH=<build>/python,
SKINNING_SHARED_DATA, SKINNING_CLI=<build>/bin/skinning).
"""
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

import skinning

REPO = Path(__file__).resolve().parents[3]
DATA = Path(os.environ.get("SKINNING_SHARED_DATA") or REPO.parent / "shared" / "data")
CLI = os.environ.get("SKINNING_CLI")
FRAMES = 7


def characters():
    return [
        pytest.param(REPO / "data" / "default", id="course-folder"),
        pytest.param(DATA / "gltf" / "RiggedSimple" / "RiggedSimple.gltf", id="gltf"),
    ]


def cli_frames(path, tmp_path, name, *method_flags):
    out = tmp_path / f"{name}.npy"
    result = subprocess.run(
        [CLI, "deform", str(path), "--frames", str(FRAMES), "--out", str(out), *method_flags],
        capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    return np.load(out)


def python_frames(path, explicit):
    session = skinning.Session(str(path))
    D = session.character.default_duration
    if explicit:
        session.select_handles(skinning.default_handle_selector(session.character))
        session.solve_weights("harmonic")
        session.bind("lbs")
    else:
        session.select_handles()
        session.solve_weights()
        session.bind()
    times = [D * i / (FRAMES - 1) for i in range(FRAMES)]
    return session.deform_frames(times)


@pytest.mark.parametrize("path", characters())
def test_cli_and_python_give_the_same_frames_with_defaults_and_explicit_methods(path, tmp_path):
    if not path.exists():
        pytest.skip(f"{path} not found")
    if not CLI:
        pytest.skip("SKINNING_CLI not set")
    selector = skinning.default_handle_selector(skinning.load(str(path)))
    frames = {
        "cli defaults": cli_frames(path, tmp_path, "defaults"),
        "cli explicit": cli_frames(path, tmp_path, "explicit", "--handles", selector, "--solver", "harmonic",
                                   "--deformer", "lbs"),
        "python defaults": python_frames(path, explicit=False),
        "python explicit": python_frames(path, explicit=True),
    }
    reference = frames["cli defaults"]
    assert reference.shape[0] == FRAMES and reference.shape[2] == 3
    # The frames move (a test of identical rest poses would show nothing).
    assert np.abs(reference[-1] - reference[0]).max() > 0 or np.abs(reference[FRAMES // 2] - reference[0]).max() > 0
    for name, f in frames.items():
        assert f.shape == reference.shape, name
        assert np.array_equal(f, reference), f"{name}: largest difference {np.abs(f - reference).max()}"


def test_sessions_of_one_character_share_the_weights_they_solve():
    path = REPO / "data" / "default"
    character = skinning.load(str(path))
    first, second = skinning.Session(character), skinning.Session(character)
    for s in (first, second):
        s.select_handles()
        s.solve_weights()
    assert np.array_equal(first.weights, second.weights)
    # The second session took them from the character's workbench: no solve time of its own is
    # measured again (it reports the first solve's time) and the statistics are the same.
    assert second.weights_milliseconds == first.weights_milliseconds
    assert second.weight_statistics() == first.weight_statistics()
