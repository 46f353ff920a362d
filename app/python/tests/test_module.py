"""Contracts of the `skinning` Python module (app/python, docs/python.md).

Run by ctest as `python.module` with PYTHONPATH=<build>/python,
SKINNING_SHARED_DATA=<datasets> and SKINNING_CLI=<build>/bin/skinning. Tests
that need a dataset skip when it is missing.
"""
import gc
import os
import shutil
import subprocess
import sys
import textwrap
import threading
import warnings
from pathlib import Path

import numpy as np
import pytest

import skinning

REPO = Path(__file__).resolve().parents[3]
DATA = Path(os.environ.get("SKINNING_SHARED_DATA") or REPO.parent / "shared" / "data")
HAND = DATA / "hand"
SPHERE = DATA / "sphere"
RIGGED_SIMPLE = DATA / "gltf" / "RiggedSimple" / "RiggedSimple.gltf"


def need(path):
    if not path.exists():
        pytest.skip(f"dataset {path} not found (set SKINNING_SHARED_DATA)")
    return path


def read_obj(path):
    """The v and f lines of an OBJ file: (#V x 3 float64, #F x 3 int, 0-based)."""
    V, F = [], []
    with open(path) as f:
        for line in f:
            fields = line.split()
            if not fields:
                continue
            if fields[0] == "v":
                V.append([float(x) for x in fields[1:4]])
            elif fields[0] == "f":
                F.append([int(x.split("/")[0]) - 1 for x in fields[1:4]])
    return np.array(V, dtype=np.float64), np.array(F, dtype=np.int64)


def rest_rotations(K):
    return np.tile([0.0, 0.0, 0.0, 1.0], (K, 1))


# ---- fixtures: one harmonic solve per dataset for the whole run --------------


@pytest.fixture(scope="module")
def hand():
    return skinning.load(need(HAND))


@pytest.fixture(scope="module")
def hand_weights(hand):
    """Handles and harmonic weights of the hand with the hosts' defaults."""
    s = skinning.Session(hand)
    s.select_handles()  # default_handle_selector: "file" for the dataset folder
    s.solve_weights("harmonic")
    return s.handles, s.weights


@pytest.fixture(scope="module")
def hand_lbs(hand, hand_weights):
    s = skinning.Session(hand)
    s.set_handles(hand_weights[0])
    s.set_weights(hand_weights[1])
    s.bind("lbs")
    return s


@pytest.fixture(scope="module")
def sphere():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", skinning.Warning)  # its pose.dmat has non-unit quaternions
        return skinning.load(need(SPHERE))


# ---- module and plugins -------------------------------------------------------


def test_version_and_error_classes():
    assert isinstance(skinning.__version__, str)
    assert skinning.__version__.count(".") >= 1 and skinning.__version__[0].isdigit()
    assert issubclass(skinning.Error, RuntimeError)
    assert issubclass(skinning.FileError, skinning.Error)
    assert issubclass(skinning.Cancelled, skinning.Error)
    assert issubclass(skinning.Warning, UserWarning)


def test_plugins_lists_the_methods():
    plugins = skinning.plugins()
    by_kind = {}
    for p in plugins:
        assert set(p) >= {"kind", "name", "description", "parameters", "library", "extensions", "capabilities"}
        by_kind.setdefault(p["kind"], set()).add(p["name"])
        for q in p["parameters"]:
            assert set(q) == {"name", "type", "default", "min", "max", "choices", "help"}
            assert q["type"] in {"number", "integer", "bool", "choice", "path"}
    assert {"lbs", "dqs"} <= by_kind["deformer"]
    assert "harmonic" in by_kind["weight solver"]
    assert {"file", "cylinder"} <= by_kind["handle selector"]
    assert set(by_kind) <= {"deformer", "weight solver", "handle selector", "character reader", "character writer"}
    lbs = next(p for p in plugins if p["kind"] == "deformer" and p["name"] == "lbs")
    (influences,) = [q for q in lbs["parameters"] if q["name"] == "max-influences"]
    assert influences["type"] == "integer" and influences["default"] == 0
    assert influences["min"] == 0 and influences["max"] == 64
    cylinder = next(p for p in plugins if p["kind"] == "handle selector" and p["name"] == "cylinder")
    radius = next(q for q in cylinder["parameters"] if q["name"] == "radius")
    assert radius["type"] == "number" and radius["default"] == 2.0


def test_refused_plugins_and_search_path():
    refused = skinning.refused_plugins()
    assert isinstance(refused, list)
    assert all(isinstance(f, tuple) and len(f) == 2 and all(isinstance(x, str) for x in f) for f in refused)
    assert all(isinstance(d, str) for d in skinning.plugin_search_path())
    assert any("skinning_plugin_lbs" in lib for lib in skinning.plugin_libraries())


# ---- characters ---------------------------------------------------------------


def test_load_hand_shapes_dtypes_and_views(hand):
    V_obj, F_obj = read_obj(HAND / "rest.obj")
    V, F = hand.V, hand.F
    assert V.shape == (4780, 3) == V_obj.shape and V.dtype == np.float64
    assert F.shape == (9556, 3) == F_obj.shape and F.dtype == np.int32
    assert np.array_equal(V, V_obj) and np.array_equal(F, F_obj)
    assert V.flags.f_contiguous and not V.flags.writeable and not F.flags.writeable
    with pytest.raises(ValueError):
        V[0, 0] = 1.0
    K = hand.bone_count
    assert K == 20
    assert hand.heads.shape == (K, 3) and hand.tails.shape == (K, 3) and hand.heads.dtype == np.float64
    assert hand.parents.shape == (K,) and hand.parents.dtype == np.int32
    assert np.flatnonzero(hand.parents == -1).tolist() == [10]  # rest.skel's one root
    assert hand.parents.min() >= -1 and hand.parents.max() < K
    assert hand.frame_count == 2 and hand.default_duration == 2.0 and hand.has_animation
    assert hand.example_count == 0 and hand.bone_names == [] and not hand.has_weights and hand.weights is None
    assert skinning.default_handle_selector(hand) == "file"
    assert hand.vertex_count == 4780 and hand.face_count == 9556


def test_views_keep_their_character_alive():
    c = skinning.load(need(HAND))
    V, parents = c.V, c.parents
    expected = np.array(V)
    del c
    gc.collect()
    assert np.array_equal(V, expected) and parents[10] == -1


def test_sample_pose(hand):
    pose = hand.sample_pose(0.0)
    assert pose["rotations"].shape == (20, 4) and pose["translations"] is None and pose["stretch"] is None
    assert pose["world_translation"].shape == (3,)
    np.testing.assert_allclose(np.linalg.norm(pose["rotations"], axis=1), 1.0, atol=1e-12)


# ---- weights ------------------------------------------------------------------


def test_harmonic_weights_partition_of_unity_and_exact_handles(hand, hand_weights):
    H, W = hand_weights
    n, K = hand.vertex_count, hand.bone_count
    assert H.shape == (n,) and H.dtype == np.int32 and H.min() >= -1 and H.max() < K
    assert W.shape == (n, K) and W.dtype == np.float64 and W.flags.f_contiguous
    assert np.all(np.isfinite(W)) and W.min() >= 0.0 and W.max() <= 1.0
    assert np.max(np.abs(W.sum(axis=1) - 1.0)) <= 1e-12
    handles = np.flatnonzero(H >= 0)
    assert handles.size > 0
    own = W[handles, H[handles]]
    assert np.max(np.abs(own - 1.0)) <= 1e-12
    others = W[handles].copy()
    others[np.arange(handles.size), H[handles]] = 0.0
    assert np.max(others) <= 1e-12


def test_set_weights_with_the_sessions_own_weights_deforms_identically(hand, hand_weights, hand_lbs):
    H, W = hand_weights
    expected = hand_lbs.deform(0.5)
    for layout in (np.ascontiguousarray(W), np.asfortranarray(W)):
        s = skinning.Session(hand)
        s.set_weights(layout)
        assert np.array_equal(s.weights, W)
        s.bind("lbs")
        assert np.array_equal(s.deform(0.5), expected)


def test_a_huge_broadcast_array_is_refused_by_its_shape_before_any_copy(hand):
    huge = np.broadcast_to(np.zeros((1, hand.bone_count)), (10**9, hand.bone_count))
    s = skinning.Session(hand)
    with pytest.raises(skinning.Error, match=r"weights: expected shape \(%d, %d\)" % (hand.vertex_count, hand.bone_count)):
        s.set_weights(huge)


def test_a_fifo_as_a_handle_file_is_an_error_not_a_hang(hand, tmp_path):
    fifo = tmp_path / "handles.dmat"
    os.mkfifo(fifo)
    s = skinning.Session(hand)
    with pytest.raises(skinning.FileError, match="empty file"):
        s.select_handles("file", {"path": str(fifo)})


def test_handles_roundtrip_and_types(hand, hand_weights):
    H = hand_weights[0]
    s = skinning.Session(hand)
    assert s.handles is None and s.weights is None and not s.has_handles
    s.set_handles(H.astype(np.int64).tolist())
    assert np.array_equal(s.handles, H) and s.has_handles
    s.set_handles(H.reshape(-1, 1).astype(np.float64))
    assert np.array_equal(s.handles, H)
    with pytest.raises(skinning.Error, match="not an integer"):
        s.set_handles(np.full(hand.vertex_count, 0.5))
    with pytest.raises(skinning.Error, match="entry 0 is 20"):
        s.set_handles(np.full(hand.vertex_count, 20))
    with pytest.raises(skinning.Error, match="expected 4780 entries"):
        s.set_handles(H[:-1])
    assert np.array_equal(s.handles, H)  # unchanged by the failures


# ---- deformation --------------------------------------------------------------


def test_thread_count_changes_nothing_but_speed(hand_lbs):
    default = skinning.threads()
    assert default >= 1
    try:
        skinning.set_threads(1)
        assert skinning.threads() == 1
        one = hand_lbs.deform(0.5)
        skinning.set_threads(2)
        two = hand_lbs.deform(0.5)
        assert one.tobytes() == two.tobytes()  # bit-identical
        with pytest.raises(skinning.Error):
            skinning.set_threads(-1)
    finally:
        skinning.set_threads(0)
    assert skinning.threads() == default


@pytest.mark.parametrize("deformer", ["lbs", "dqs"])
def test_agrees_with_the_cli(tmp_path, hand, hand_weights, deformer):
    cli = os.environ.get("SKINNING_CLI") or shutil.which("skinning")
    if not cli or not Path(cli).exists():
        pytest.skip("the skinning CLI was not found (set SKINNING_CLI)")
    out = tmp_path / f"{deformer}.obj"
    subprocess.run([cli, "deform", str(HAND), "--deformer", deformer, "--time", "0.5", "--out", str(out)],
                   check=True, capture_output=True, timeout=120)
    V_cli, F_cli = read_obj(out)
    # The module with the same defaults: default handles, harmonic, default duration.
    s = skinning.Session(str(HAND))
    s.select_handles(skinning.default_handle_selector(s.character))
    s.solve_weights("harmonic")
    assert np.array_equal(s.weights, hand_weights[1])
    s.bind(deformer)
    V = s.deform(0.5)
    assert V.shape == V_cli.shape and V.flags.f_contiguous
    assert np.max(np.abs(V - V_cli)) <= 1e-12
    assert np.array_equal(F_cli, hand.F)
    assert np.max(np.abs(V - hand.V)) > 1e-3  # the pose at 0.5 s is not the rest pose


@pytest.mark.parametrize("deformer", ["lbs", "dqs"])
def test_rest_rotations_give_the_rest_mesh(hand, hand_weights, deformer):
    s = skinning.Session(hand)
    s.set_weights(hand_weights[1])
    s.bind(deformer)
    V = s.deform_pose(rest_rotations(hand.bone_count))
    assert np.max(np.abs(V - hand.V)) <= 1e-12
    V = s.deform_pose(rest_rotations(hand.bone_count), np.zeros((hand.bone_count, 3)), [0, 0, 0],
                      np.tile(np.eye(3), (hand.bone_count, 1, 1)))
    assert np.max(np.abs(V - hand.V)) <= 1e-12


def test_deform_pose_of_a_sampled_pose_equals_deform(hand, hand_lbs):
    for t in (0.0, 0.5, 1.3, 2.0):
        pose = hand.sample_pose(t)
        assert np.max(np.abs(hand_lbs.deform_pose(**pose) - hand_lbs.deform(t))) <= 1e-12
    # C-ordered, F-ordered and list input are the same pose
    R = hand.sample_pose(0.5)["rotations"]
    a = hand_lbs.deform_pose(np.ascontiguousarray(R))
    assert np.array_equal(a, hand_lbs.deform_pose(np.asfortranarray(R)))
    assert np.array_equal(a, hand_lbs.deform_pose(R.tolist()))


def test_world_translation_moves_the_mesh(hand, hand_lbs):
    V = hand_lbs.deform_pose(rest_rotations(hand.bone_count), world_translation=np.array([1.0, -2.0, 0.5]))
    assert np.max(np.abs(V - (hand.V + [1.0, -2.0, 0.5]))) <= 1e-12


def test_non_unit_quaternions_are_normalized_with_a_warning(hand, hand_lbs):
    with pytest.warns(skinning.Warning, match="not of unit length"):
        V = hand_lbs.deform_pose(2.0 * rest_rotations(hand.bone_count))
    assert np.max(np.abs(V - hand.V)) <= 1e-12


def test_deform_frames_matches_deform(hand, hand_lbs):
    times = np.linspace(0.0, hand.default_duration, 5)
    frames = hand_lbs.deform_frames(times)
    assert frames.shape == (5, hand.vertex_count, 3) and frames.flags.c_contiguous
    for i, t in enumerate(times):
        assert np.array_equal(frames[i], hand_lbs.deform(t))
    looped = hand_lbs.deform_frames([2.5], loop=True)
    assert np.array_equal(looped[0], hand_lbs.deform(2.5, loop=True))


@pytest.mark.parametrize("deformer", ["lbs", "dqs"])
def test_float32_frames_come_from_the_float_kernel(hand, hand_weights, deformer):
    sessions = {}
    for precision in ("float64", "float32"):
        s = skinning.Session(hand)
        s.set_handles(hand_weights[0])
        s.set_weights(hand_weights[1])
        s.bind(deformer, {"precision": precision})
        sessions[precision] = s
    s64, s32 = sessions["float64"], sessions["float32"]
    V32 = s32.deform(0.5, dtype=np.float32)
    # A new (#V, 3) C-ordered float32 array of its own, which the deformer filled.
    assert V32.dtype == np.float32 and V32.shape == (hand.vertex_count, 3)
    assert V32.flags.c_contiguous and V32.flags.owndata and V32.flags.writeable
    # The double overload of a float32 deformer widens its float frame ...
    assert np.array_equal(s32.deform(0.5), V32.astype(np.float64))
    # ... which lies within 1e-6 of the bounding-box diagonal of the double path,
    # and is not the double path rounded.
    V64 = s64.deform(0.5)
    diagonal = np.linalg.norm(hand.V.max(axis=0) - hand.V.min(axis=0))
    error = np.max(np.linalg.norm(V32.astype(np.float64) - V64, axis=1)) / diagonal
    assert 0 < error <= 1e-6
    assert not np.array_equal(V32, V64.astype(np.float32))
    # The default precision's float frames are its double ones rounded.
    assert np.array_equal(s64.deform(0.5, dtype=np.float32), V64.astype(np.float32))
    times = [0.0, 0.5, 1.25]
    frames = s32.deform_frames(times, dtype=np.float32)
    assert frames.dtype == np.float32 and frames.shape == (3, hand.vertex_count, 3) and frames.flags.c_contiguous
    for i, t in enumerate(times):
        assert np.array_equal(frames[i], s32.deform(t, dtype=np.float32))
    rest = s32.deform_pose(rest_rotations(hand.bone_count), dtype="float32")
    assert rest.dtype == np.float32 and np.max(np.abs(rest - hand.V)) <= 1e-6 * diagonal
    with pytest.raises(skinning.Error, match="dtype must be numpy.float64 or numpy.float32"):
        s32.deform(0.5, dtype=np.int32)


def test_statistics_are_dicts_of_floats(hand_lbs):
    stats = hand_lbs.statistics()
    assert isinstance(stats, dict) and all(isinstance(v, float) for v in stats.values())
    assert isinstance(hand_lbs.weight_statistics(), dict) and isinstance(hand_lbs.handle_statistics(), dict)
    assert hand_lbs.deformer_name == "lbs" and hand_lbs.has_deformer and hand_lbs.bind_milliseconds >= 0


def test_parameters_as_dict_or_list(hand, hand_weights):
    s = skinning.Session(hand)
    s.set_weights(hand_weights[1])
    s.bind("lbs", {"max-influences": np.int64(4)})
    a = s.deform(0.5)
    s.bind("lbs", ["max-influences=4"])
    assert np.array_equal(a, s.deform(0.5))
    s.bind("dqs", {"max-influences": 4, "hemisphere-fix": False})
    s.bind("dqs", {"hemisphere-fix": np.True_})
    with pytest.raises(TypeError):
        s.bind("lbs", {"max-influences": [4]})


# ---- errors -------------------------------------------------------------------


def test_unknown_plugins_name_themselves(hand, hand_lbs):
    with pytest.raises(skinning.Error, match="no deformer plugin named 'no-such-deformer'"):
        hand_lbs.bind("no-such-deformer")
    assert hand_lbs.deformer_name == "lbs"  # the failed step kept the previous state
    s = skinning.Session(hand)
    with pytest.raises(skinning.Error, match="no handle selector plugin named 'nope'"):
        s.select_handles("nope")
    with pytest.raises(RuntimeError, match="no weight solver plugin named 'nope'"):
        s.solve_weights("nope")


def test_bad_parameters_and_order_of_steps(hand, hand_weights):
    s = skinning.Session(hand)
    with pytest.raises(skinning.Error, match="select handles first"):
        s.solve_weights("harmonic")
    with pytest.raises(skinning.Error, match="compute weights first"):
        s.bind("lbs")
    with pytest.raises(skinning.Error, match="no deformer bound"):
        s.deform(0.5)
    s.set_weights(hand_weights[1])
    with pytest.raises(skinning.Error, match="max-influences"):
        s.bind("lbs", {"max-influences": 1000})
    with pytest.raises(skinning.Error, match="nonsense"):
        s.bind("lbs", {"nonsense": 1})
    s.bind("lbs")
    with pytest.raises(skinning.Error, match="outside the animation"):
        s.deform(5.0)
    with pytest.raises(skinning.Error, match="duration must be positive"):
        s.deform(0.0, duration=0.0)
    with pytest.raises(skinning.Error, match="shape \\(20, 4\\)"):
        s.deform_pose(np.zeros((19, 4)))
    with pytest.raises(skinning.Error, match="bone 3"):
        R = rest_rotations(20)
        R[3] = 0.0
        s.deform_pose(R)


def test_wrong_weights_raise_errors_not_crashes(hand, hand_weights):
    W = hand_weights[1]
    s = skinning.Session(hand)
    with pytest.raises(skinning.Error, match=r"expected shape \(4780, 20\) \(#V x K\), got \(4780, 19\)"):
        s.set_weights(W[:, :-1])
    with pytest.raises(skinning.Error, match="2-D array"):
        s.set_weights(np.zeros((2, 3, 4)))
    with pytest.raises(skinning.Error, match="2-D array"):
        s.set_weights(np.zeros(4780))
    with pytest.raises(skinning.Error, match="NaN"):
        bad = W.copy()
        bad[7, 3] = np.nan
        s.set_weights(bad)
    with pytest.raises(skinning.Error, match="real numbers"):
        s.set_weights(W.astype(np.complex128))
    with pytest.raises(skinning.Error, match="real numbers"):
        s.set_weights("W.dmat")
    with pytest.raises(skinning.Error, match="got None"):
        s.set_weights(None)
    assert s.weights is None


def test_missing_file_names_the_path(tmp_path):
    missing = tmp_path / "no_such_character"
    with pytest.raises(skinning.Error) as info:
        skinning.load(missing)
    assert str(missing) in str(info.value)
    assert isinstance(info.value, skinning.FileError) and info.value.file == str(missing)
    with pytest.raises(skinning.Error, match="no_such_character"):
        skinning.Session(str(missing))
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "rest.obj").write_text("v 0 0 0\nv 1 0 0\nf 1 2 7\n")
    (broken / "rest.skel").write_text("")
    with pytest.raises(skinning.Error, match="broken"):
        skinning.load(broken)
    with pytest.raises(skinning.Error, match="no character reader for '.xyz'"):
        (tmp_path / "model.xyz").write_text("")
        skinning.load(tmp_path / "model.xyz")


# ---- progress, cancellation, threads ------------------------------------------


def test_progress_and_cancellation(sphere):
    s = skinning.Session(sphere)
    s.select_handles()
    calls = []
    s.solve_weights("harmonic", progress=lambda f, stage: calls.append((f, stage)))
    assert calls and all(0.0 <= f <= 1.0 and isinstance(stage, str) for f, stage in calls)
    W = s.weights
    with pytest.raises(skinning.Cancelled):
        s.solve_weights("harmonic", progress=lambda f, stage: False)
    assert np.array_equal(s.weights, W)  # kept

    def fail(f, stage):
        raise ValueError("stop here")

    with pytest.raises(ValueError, match="stop here"):
        s.solve_weights("harmonic", progress=fail)
    with pytest.raises(skinning.Error, match="busy"):
        s.solve_weights("harmonic", progress=lambda f, stage: s.weights)
    assert np.array_equal(s.weights, W)


def test_warnings_follow_the_warning_filters(hand_lbs):
    R = 2.0 * rest_rotations(20)
    with warnings.catch_warnings():
        warnings.simplefilter("error", skinning.Warning)
        with pytest.raises(skinning.Warning, match="not of unit length"):
            hand_lbs.deform_pose(R)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", skinning.Warning)
        hand_lbs.deform_pose(R)


def test_exit_with_daemon_threads_inside_the_module():
    need(HAND)
    script = textwrap.dedent(f"""
        import threading, time
        import skinning
        s = skinning.Session({str(HAND)!r})
        s.select_handles(); s.solve_weights(); s.bind("dqs")
        def deform():
            while True:
                s.deform(0.5)
        def solve():
            t = skinning.Session({str(HAND)!r}); t.select_handles()
            while True:
                t.solve_weights()
        for f in (deform, deform, solve):
            threading.Thread(target=f, daemon=True).start()
        time.sleep(0.3)
        print("exiting", flush=True)
    """)
    r = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert "exiting" in r.stdout


def test_threads_share_sessions_safely(hand, hand_weights, hand_lbs):
    times = np.linspace(0.0, 2.0, 8)
    expected = [hand_lbs.deform(t) for t in times]
    other = skinning.Session(hand)
    other.set_weights(hand_weights[1])
    other.bind("lbs")
    results, errors = {}, []

    def work(session, key):
        try:
            results[key] = [session.deform(t) for t in times]
        except Exception as e:  # pragma: no cover - reported below
            errors.append(e)

    threads = [threading.Thread(target=work, args=(s, i)) for i, s in enumerate([hand_lbs, other, hand_lbs, other])]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    for frames in results.values():
        assert all(np.array_equal(a, b) for a, b in zip(frames, expected))


# ---- imported files -----------------------------------------------------------


def test_gltf_file_with_its_own_weights():
    c = skinning.load(need(RIGGED_SIMPLE))
    assert c.has_weights and c.weights.shape == (c.vertex_count, c.bone_count)
    assert c.has_animation and len(c.clips) >= 1 and len(c.bone_names) == c.bone_count
    s = skinning.Session(c)
    s.solve_weights("file")  # the character's own weights; needs no handles
    assert np.array_equal(s.weights, c.weights)
    s.bind("lbs")
    t = min(0.5, c.default_duration)
    V = s.deform(t)
    assert V.shape == (c.vertex_count, 3) and np.all(np.isfinite(V))
    assert np.max(np.abs(s.deform_pose(rest_rotations(c.bone_count)) - c.V)) <= 1e-9 * max(1.0, np.abs(c.V).max())


def test_the_clip_rule_is_the_clis():
    # RiggedSimple's two clips animate different joints: at once by default; `all` plays them one after another.
    c = skinning.load(need(RIGGED_SIMPLE))
    assert c.playing.startswith("together: the 2 clips at once")
    assert any(outcome.startswith("skinned by skin 0") for _, outcome in c.parts)
    a = skinning.load(need(RIGGED_SIMPLE), animation="all")
    assert a.playing.startswith("all: the 2 clips one after another")
    assert abs(a.default_duration - sum(clip["duration"] for clip in a.clips)) < 1e-12
    cli = os.environ.get("SKINNING_CLI") or shutil.which("skinning")
    if cli:
        info = subprocess.run([cli, "info", str(need(RIGGED_SIMPLE))], capture_output=True, text=True, check=True)
        assert "playing:              " + c.playing in info.stdout


# ---- the documented example -----------------------------------------------------


def test_volume_example_runs(tmp_path):
    pytest.importorskip("matplotlib")
    need(HAND)
    script = REPO / "docs" / "examples" / "python" / "compare_lbs_dqs_volume.py"
    if not script.exists():
        pytest.skip(f"{script} not found")
    out = tmp_path / "volume.png"
    env = dict(os.environ, PYTHONPATH=str(Path(skinning.__file__).parent))
    r = subprocess.run([sys.executable, str(script), str(HAND), "--out", str(out), "--frames", "12"],
                       capture_output=True, text=True, timeout=120, env=env)
    assert r.returncode == 0, r.stderr
    assert "closed mesh" in r.stdout and out.stat().st_size > 10000
    ratios = {line.split(":")[0]: float(line.split("min ")[1].split()[0])
              for line in r.stdout.splitlines() if line.startswith(("LBS:", "DQS:"))}
    assert 0.85 < ratios["LBS"] < ratios["DQS"] < 1.0  # DQS keeps more of the volume than LBS
