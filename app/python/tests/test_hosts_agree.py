"""Every host sets methods up through core's Workbench, so they give the same
frames: the CLI (`skinning deform --out FRAMES.npy`) and the Python module, each
with no method named at all (the defaults) and with the default methods named
explicitly, on a course folder and on a glTF file. Bit-identical, not close.

Run by ctest as part of `python.module` (PYTHONPATH=<build>/python,
SKINNING_SHARED_DATA, SKINNING_CLI=<build>/bin/skinning).
"""
import csv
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


def read_course_dmat(path):
    """A text .dmat: 'cols rows', then the values column by column."""
    with open(path) as f:
        cols, rows = (int(x) for x in f.readline().split())
        values = np.array([float(x) for x in f.read().split()])
    return values.reshape(cols, rows).T


def test_the_evaluation_harness_measures_the_frames_the_other_hosts_make():
    """`skinning evaluate` (its Python entry, the same harness) with no method
    named and with the defaults named: equal rows, and the RMS distance to each
    example equals the one computed here from the Python module's frames."""
    path = REPO / "data" / "default"
    character = skinning.load(str(path))
    selector = skinning.default_handle_selector(character)
    plans = {
        "defaults": {"characters": [str(path)], "deformers": ["lbs"], "poses": ["examples"]},
        "explicit": {"characters": [str(path)], "handles": selector, "solver": {"name": "harmonic"},
                     "deformers": [{"name": "lbs"}], "poses": ["examples"]},
    }
    header = next(csv.reader([skinning.evaluation_csv_header().strip()]))
    rows = {}
    for name, plan in plans.items():
        rows[name] = [dict(zip(header, fields)) for fields in csv.reader(skinning.evaluate_cell(plan, 0, 0).splitlines())]
    timing = {"deform_ms", "bind_ms"}
    strip = lambda rs: [{k: v for k, v in r.items() if k not in timing} for r in rs]
    assert strip(rows["defaults"]) == strip(rows["explicit"])
    assert [r["handles"] for r in rows["defaults"]] == [selector] * character.example_count

    session = skinning.Session(character)
    session.select_handles()
    session.solve_weights()
    session.bind()
    V0 = np.array(character.V)
    diagonal = np.linalg.norm(V0.max(axis=0) - V0.min(axis=0))
    for row, name in zip(rows["defaults"], character.example_names):
        Q = read_course_dmat(path / f"{name}.dmat")
        V = session.deform_pose(Q)
        target = read_obj_vertices(path / f"{name}.obj")
        rms = 100.0 * np.sqrt(np.mean(np.sum((V - target) ** 2, axis=1))) / diagonal
        assert rms > 1e-3, "the example differs from LBS (otherwise this shows nothing)"
        assert float(row["rms_percent"]) == pytest.approx(rms, rel=1e-7), name


def read_obj_vertices(path):
    V = []
    with open(path) as f:
        for line in f:
            if line.startswith("v "):
                V.append([float(x) for x in line.split()[1:4]])
    return np.array(V)
