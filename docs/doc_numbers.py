#!/usr/bin/env python3
"""Every number the docs quote that the project can compute, computed.

A quoted number in docs/*.md is marked by an HTML comment right before it,
naming the claim that computes it (invisible in the rendered page):

    DQS keeps the tube round (<!--=twist.dqs_vs_lbs.max-->4.55% of the diagonal)

Each claim below is a function that computes the value through the project's
own pipeline (the Python module `skinning`: the CLI's plugins, defaults and
Session; `skinning.evaluate_cell` for the evaluation harness's metrics; the CLI
itself where a doc quotes its output), with its format and tolerance. A table
the docs show whole is written between <!--table:NAME--> and <!--/table-->.

    doc_numbers.py check     recompute every claim and compare with the docs
                         (ctest docs.numbers): a changed behaviour that makes a
                         doc wrong fails, naming the file, line, claim, the
                         quoted and the fresh value
    doc_numbers.py update    rewrite the marked numbers and tables with fresh values
                         (docs/figures/make_figures.sh runs it)
    doc_numbers.py list      every claim with its fresh value and how it is computed

Environment: PYTHONPATH holding the built module (build/python), SKINNING_CLI
(default build/bin/skinning), SKINNING_SHARED_DATA (default ../shared/data).
Timings are not claims: they depend on the machine and come from the Google
Benchmark programs, whose command the docs give beside each time.
"""
import csv
import functools
import io
import math
import os
import re
import subprocess
import sys
import tempfile

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DATA = os.environ.get("SKINNING_SHARED_DATA", os.path.join(ROOT, "..", "shared", "data"))
CLI = os.environ.get("SKINNING_CLI", os.path.join(ROOT, "build", "bin", "skinning"))
DOCS = os.path.join(ROOT, "docs")

import skinning  # noqa: E402  (after the path set-up above; PYTHONPATH names the build)

CLAIMS = {}  # id -> Claim
TABLES = {}  # name -> function returning the table's Markdown


class Claim:
    def __init__(self, name, function, fmt, tolerance, relative, factor):
        self.name, self.function, self.fmt = name, function, fmt
        self.tolerance, self.relative, self.factor = tolerance, relative, factor
        self.__doc__ = function.__doc__

    @functools.cached_property
    def value(self):
        return float(self.function())

    def text(self):
        return self.fmt(self.value) if callable(self.fmt) else self.fmt.format(self.value)

    def agrees(self, quoted):
        return numbers_agree(quoted, self.value, self.tolerance, self.relative, self.factor)


def numbers_agree(quoted, value, tolerance=0.0, relative=0.0, factor=None):
    """The quoted number (text) stands for the fresh value: within half a unit of
    its last digit (the rounding) and 0.1% of the value (the machine), plus
    `tolerance` (absolute) plus `relative` * |value|; or, with
    `factor`, both at most 1e-9 and within that factor of each other (round-off
    levels, which move with the machine's vector width)."""
    q = float(quoted.replace(",", ""))
    if math.isnan(value):
        return False
    if factor is not None:
        small = max(abs(q), abs(value)) <= 1e-9
        tiny = 1e-300
        return small and max(abs(q), tiny) / max(abs(value), tiny) <= factor and \
            max(abs(value), tiny) / max(abs(q), tiny) <= factor
    return abs(q - value) <= 0.5 * last_digit_unit(quoted) + tolerance + (relative + 0.001) * abs(value)


def last_digit_unit(text):
    """One unit of the last digit of a number as written: 0.328 -> 0.001, 5.7 -> 0.1,
    4780 -> 1, 7e-17 -> 1e-17, 1.8e-3 -> 1e-4."""
    mantissa, _, exponent = text.replace(",", "").lower().partition("e")
    decimals = len(mantissa.partition(".")[2])
    return 10.0 ** (-decimals + (int(exponent) if exponent else 0))


def short_scientific(x):
    """Two significant digits in the docs' short scientific form: 6.6e-4, 1.1e-4."""
    mantissa, exponent = f"{x:.1e}".split("e")
    return f"{mantissa}e{int(exponent)}"


def claim(name, fmt="{:.3g}", tolerance=0.0, relative=0.0, factor=None):
    """Registers a claim: `fmt` writes the value as the docs quote it (a format or
    a function); `tolerance` (absolute) and `relative` (a fraction of the value)
    are what it may move beyond the last quoted digit across machines before the
    doc counts as wrong; `factor` for values that only matter to their order of
    magnitude (round-off levels such as 1e-16: within that factor, both <= 1e-9)."""
    def register(function):
        assert name not in CLAIMS, name
        CLAIMS[name] = Claim(name, function, fmt, tolerance, relative, factor)
        return function
    return register


def table(name):
    def register(function):
        TABLES[name] = function
        return function
    return register


# --- the pipeline, cached --------------------------------------------------

def dataset(name):
    return os.path.join(ROOT, "data", "default") if name == "default" else os.path.join(DATA, name)


@functools.lru_cache(maxsize=None)
def character(name):
    return skinning.load(dataset(name))


def method(text):
    """'cylinder(separation=0)' -> ('cylinder', {'separation': '0'}); None -> (None, {})."""
    if not text:
        return None, {}
    name, _, rest = text.partition("(")
    parameters = {}
    for assignment in filter(None, rest.rstrip(")").split(",")):
        key, _, value = assignment.partition("=")
        parameters[key.strip()] = value.strip()
    return name, parameters


@functools.lru_cache(maxsize=None)
def session(name, deformer, handles=None, solver=None):
    """A bound session of the default pipeline; handles/solver/deformer as method
    texts ('lbs', 'context(mode=vertex)'); None: the default of every host."""
    s = skinning.Session(character(name))
    h, hp = method(handles)
    s.select_handles(h, hp) if h else s.select_handles()
    w, wp = method(solver)
    s.solve_weights(w, wp) if w else s.solve_weights()
    d, dp = method(deformer)
    s.bind(d, dp)
    return s


def diagonal(name):
    V = character(name).V
    return float(np.linalg.norm(V.max(axis=0) - V.min(axis=0)))


def distance_percent(name, A, B):
    """(RMS, max) of the per-vertex distances between A and B, % of the rest diagonal."""
    d = np.linalg.norm(A - B, axis=1)
    return 100 * math.sqrt(float(np.mean(d * d))) / diagonal(name), 100 * float(d.max()) / diagonal(name)


@functools.lru_cache(maxsize=None)
def frame(name, deformer, t, duration, handles=None):
    return session(name, deformer, handles).deform(t, duration)


@functools.lru_cache(maxsize=None)
def bone_posed(name, deformer, bone, twist=0.0, bend=0.0, handles=None):
    return session(name, deformer, handles).deform_pose(**character(name).bone_pose(bone, twist=twist, bend=bend))


def rest_posed(name, deformer):
    K = character(name).bone_count
    return session(name, deformer).deform_pose(np.tile([0.0, 0.0, 0.0, 1.0], (K, 1)))


@functools.lru_cache(maxsize=None)
def evaluation(name, deformers, poses, handles=None, stress_bones=None, stress_steps=7):
    """The evaluation harness's rows (results.csv) for one character, as dicts."""
    plan = {"characters": [dataset(name)], "deformers": list(deformers), "poses": list(poses),
            "stress_steps": stress_steps}
    if handles:
        plan["handles"] = handles
    if stress_bones is not None:
        plan["stress_bones"] = list(stress_bones)
    text = skinning.evaluation_csv_header()
    for c, d, _ in skinning.evaluation_cells(plan):
        text += skinning.evaluate_cell(plan, c, d)
    return list(csv.DictReader(io.StringIO(text)))


def row(rows, deformer, pose):
    for r in rows:
        if r["deformer"] == deformer and r["pose"] == pose:
            return r
    raise KeyError(f"no row {deformer} / {pose}")


def cli(*arguments):
    return subprocess.run([CLI, *arguments], check=True, capture_output=True, text=True).stdout


def edge_distortion_max(name, V):
    """max over the edges of | length / rest length - 1 | (numpy, independent of core's metric)."""
    F = character(name).F
    E = np.unique(np.sort(np.vstack([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1), axis=0)
    rest = np.linalg.norm(character(name).V[E[:, 0]] - character(name).V[E[:, 1]], axis=1)
    posed = np.linalg.norm(V[E[:, 0]] - V[E[:, 1]], axis=1)
    keep = rest > 0
    return float(np.max(np.abs(posed[keep] / rest[keep] - 1)))


# --- docs/results.md -------------------------------------------------------

def child_offsets(name):
    """Per child bone: the distance of its head from its parent's tail, % of the diagonal."""
    c = character(name)
    heads, tails, parents = np.asarray(c.heads), np.asarray(c.tails), np.asarray(c.parents)
    children = [b for b in range(c.bone_count) if parents[b] >= 0]
    return np.array([np.linalg.norm(heads[b] - tails[parents[b]]) for b in children]) / diagonal(name) * 100


@claim("skeleton.vegas.children", "{:.0f}")
def _():
    """big_vegas: bones with a parent (rest.skel)."""
    return len(child_offsets("big_vegas"))


@claim("skeleton.vegas.offset", "{:.0f}")
def _():
    """big_vegas: child bones whose head is not exactly at the parent's tail."""
    return int(np.sum(child_offsets("big_vegas") > 0))


@claim("skeleton.vegas.offset_large", "{:.0f}")
def _():
    """big_vegas: child bones whose head is more than 0.1% of the diagonal from the parent's tail."""
    return int(np.sum(child_offsets("big_vegas") > 0.1))


@functools.lru_cache(maxsize=None)
def handle_output(name, handles):
    """`skinning handles DIR --handles H [--param k=v] --compare-to file`: (stdout, stderr)."""
    h, p = method(handles)
    arguments = ["handles", dataset(name), "--handles", h]
    for k, v in p.items():
        arguments += ["--param", f"{k}={v}"]
    done = subprocess.run([CLI, *arguments, "--compare-to", "file"], check=True, capture_output=True, text=True)
    return done.stdout, done.stderr


def handle_table_text(name, handles):
    """The comparison table of that command (per bone, 'all', the mean line), without the timings above it."""
    text = handle_output(name, handles)[0]
    start = text.index(" bone  selected")
    end = text.index("\n", text.index("mean over the"))
    return text[start:end]


@functools.lru_cache(maxsize=None)
def handle_comparison(name, handles):
    """`skinning handles DIR --handles H --compare-to file`: (mean IoU, mean coverage, IoU of all handles)."""
    text = handle_output(name, handles)[0]
    m = re.search(r"IoU ([0-9.]+), coverage ([0-9.]+)", text)
    everything = re.search(r"^\s*all(?:\s+\d+){4}\s+([0-9.]+)", text, re.M)
    return float(m.group(1)), float(m.group(2)), float(everything.group(1))


for _data in ("hand", "doozy"):
    for _handles, _key in (("geometric", "geometric"), ("cylinder(separation=0)", "cylinder0"),
                           ("cylinder", "cylinder")):
        for _i, _what in ((0, "iou"), (1, "coverage")):
            claim(f"handles.{_data}.{_key}.{_what}", "{:.3f}")(
                (lambda d, h, i: lambda: handle_comparison(d, h)[i])(_data, _handles, _i))
            CLAIMS[f"handles.{_data}.{_key}.{_what}"].__doc__ = (
                f"`skinning handles {_data} --handles {_handles} --compare-to file`: mean {_what} of the reference")


for _data, _handles, _key in (("doozy", "cylinder", "cylinder"), ("doozy", "geometric", "geometric")):
    claim(f"handles.{_data}.{_key}.all_iou", "{:.3f}")(
        (lambda d, h: lambda: handle_comparison(d, h)[2])(_data, _handles))
    CLAIMS[f"handles.{_data}.{_key}.all_iou"].__doc__ = (
        f"`skinning handles {_data} --handles {_handles} --compare-to file`: IoU of all handles together (row 'all')")
for _i, _what in ((0, "iou"), (1, "coverage")):
    claim(f"handles.hand.cylinder1.{_what}", "{:.3f}")((lambda i: lambda: handle_comparison(
        "hand", "cylinder(separation=1)")[i])(_i))
    CLAIMS[f"handles.hand.cylinder1.{_what}"].__doc__ = (
        f"`skinning handles hand --handles cylinder --param separation=1 --compare-to file`: mean {_what}")


@claim("handles.hand.cylinder.freed", "{:.0f}")
def _():
    """`skinning handles hand --handles cylinder`: 'vertices freed between bones' (separation=2)."""
    return float(re.search(r"vertices freed between bones: (\d+)", handle_output("hand", "cylinder")[0]).group(1))


@claim("handles.hand.cylinder0.cross_edges", "{:.0f}")
def _():
    """hand, cylinder(separation=0) handles: mesh edges whose two vertices are handles of different bones (numpy)."""
    H = np.asarray(session("hand", "lbs", "cylinder(separation=0)").handles)
    F = character("hand").F
    E = np.unique(np.sort(np.vstack([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1), axis=0)
    a, b = H[E[:, 0]], H[E[:, 1]]
    return int(np.sum((a >= 0) & (b >= 0) & (a != b)))


def fist_volumes():
    """Volume / rest of LBS at the closed fist for separation 0, 1, 2 (numpy divergence theorem; the hand is closed)."""
    F = character("hand").F

    def volume(V):
        return float(np.sum(np.einsum("ij,ij->i", V[F[:, 0]], np.cross(V[F[:, 1]], V[F[:, 2]])))) / 6

    rest = volume(character("hand").V)
    return [volume(frame("hand", "lbs", 1.0, 2.0, f"cylinder(separation={sep})")) / rest * 100 for sep in (0, 1, 2)]


claim("fist.volume.min", "{:.1f}")(lambda: min(fist_volumes()))
CLAIMS["fist.volume.min"].__doc__ = "hand, LBS at the closed fist, cylinder handles, separation 0/1/2: smallest volume, % of rest"
claim("fist.volume.max", "{:.1f}")(lambda: max(fist_volumes()))
CLAIMS["fist.volume.max"].__doc__ = "the same: largest volume, % of rest"


def reference_share(name):
    """Share of the vertices that are reference handles (handles.dmat), %."""
    text = handle_output(name, "geometric")[0]
    reference = int(re.search(r"^\s*all\s+\d+\s+(\d+)", text, re.M).group(1))
    return 100 * reference / character(name).vertex_count


claim("handles.context.reference_share", "{:.0f}")(lambda: reference_share("context-aware"))
CLAIMS["handles.context.reference_share"].__doc__ = "context-aware: reference handle vertices / all vertices, %"
claim("handles.cylinder.reference_share", "{:.0f}")(lambda: reference_share("cylinder"))
CLAIMS["handles.cylinder.reference_share"].__doc__ = "cylinder: reference handle vertices / all vertices, %"
claim("handles.cylinder0.coverage.min3", "{:.0f}")(
    lambda: 100 * min(handle_comparison(d, "cylinder(separation=0)")[1] for d in ("hand", "doozy", "mousey")))
CLAIMS["handles.cylinder0.coverage.min3"].__doc__ = "cylinder(separation=0) on hand, doozy, mousey: smallest mean coverage, %"
claim("handles.cylinder0.coverage.max3", "{:.0f}")(
    lambda: 100 * max(handle_comparison(d, "cylinder(separation=0)")[1] for d in ("hand", "doozy", "mousey")))
CLAIMS["handles.cylinder0.coverage.max3"].__doc__ = "the same: largest mean coverage, %"

def filled_bones(name, handles):
    """Bones the selector's own rule left empty (then filled with the nearest free vertices)."""
    m = re.search(r"(\d+) of \d+ bones got no vertex by their own rule", handle_output(name, handles)[1])
    return int(m.group(1)) if m else 0


ALL_DATASETS = ("hand", "cylinder", "context-aware", "doozy", "mousey", "big_vegas", "sphere")


@table("handles_all")
def _():
    """Per dataset: mean IoU / coverage of the reference handles for each selector, bones filled in brackets."""
    selectors = ("geometric", "cylinder(separation=0)", "cylinder")
    lines = ["| dataset | #V | K | reference handle vertices (bones without) | geometric | cylinder, separation=0 "
             "| cylinder (default, separation=2) |", "|---|---|---|---|---|---|---|"]
    for name in ALL_DATASETS:
        c = character(name)
        text = handle_output(name, "geometric")[0]
        reference = int(re.search(r"^\s*all\s+\d+\s+(\d+)", text, re.M).group(1))
        with_reference = int(re.search(r"mean over the (\d+) bones", text).group(1))
        cells = [f"{handle_comparison(name, h)[0]:.3f} / {handle_comparison(name, h)[1]:.3f} ({filled_bones(name, h)})"
                 for h in selectors]
        lines.append(f"| {name} | {c.vertex_count} | {c.bone_count} | {reference} ({c.bone_count - with_reference}) | "
                     + " | ".join(cells) + " |")
    return "\n".join(lines)


for _name, _data, _handles in (("handles_hand_geometric", "hand", "geometric"),
                               ("handles_hand_cylinder0", "hand", "cylinder(separation=0)"),
                               ("handles_doozy_cylinder0", "doozy", "cylinder(separation=0)")):
    table(_name)((lambda d, h: lambda: "```\n" + handle_table_text(d, h) + "\n```")(_data, _handles))


for _separation in (0, 1, 2):
    claim(f"fist.separation{_separation}.edge_max", "{:.2g}")(
        (lambda sep: lambda: edge_distortion_max(
            "hand", frame("hand", "lbs", 1.0, 2.0, f"cylinder(separation={sep})")))(_separation))
    CLAIMS[f"fist.separation{_separation}.edge_max"].__doc__ = (
        f"hand, cylinder(separation={_separation}) handles, harmonic, LBS at the closed fist (t = 1 s of 2 s): "
        "largest |edge length / rest - 1|")


@claim("weights.pou_before_clamping", "{:.0e}", factor=100)
def _():
    """Largest partition-of-unity error of the harmonic weights before clamping, over the course datasets."""
    return max(session(d, "lbs").weight_statistics()["partition of unity error before clamping"]
               for d in ("hand", "cylinder", "sphere", "context-aware", "big_vegas", "doozy", "mousey"))


@claim("weights.pou_after_clamping", "{:.0e}", factor=100)
def _():
    """Largest partition-of-unity error of the harmonic weights after clamping, over the course datasets."""
    return max(session(d, "lbs").weight_statistics()["partition of unity error after clamping"]
               for d in ("hand", "cylinder", "sphere", "context-aware", "big_vegas", "doozy", "mousey"))


@claim("weights.doozy.handleless_components", "{:.0f}")
def _():
    """doozy: connected components without a handle vertex (harmonic weights' statistics)."""
    return session("doozy", "lbs").weight_statistics()["handle-less components"]


@claim("weights.doozy.handleless_vertices", "{:.0f}")
def _():
    """doozy: vertices of the components without a handle vertex."""
    return session("doozy", "lbs").weight_statistics()["handle-less component vertices"]


def fist(deformer):
    return frame("hand", deformer, 1.0, 2.0)


for _d in ("dqs", "perface"):
    for _i, _what in ((0, "rms"), (1, "max")):
        claim(f"hand.fist.{_d}_vs_lbs.{_what}", "{:.3g}")(
            (lambda d, i: lambda: distance_percent("hand", fist(d), fist("lbs"))[i])(_d, _i))
        CLAIMS[f"hand.fist.{_d}_vs_lbs.{_what}"].__doc__ = (
            f"hand at the closed fist (t = 1 s of 2 s): {_what} distance of {_d} from LBS, % of the diagonal")

TWIST = 150.0  # the twist figure's angle (docs/figures/experiments/twist_lbs_dqs_perface.json)


def twisted(deformer):
    return bone_posed("cylinder", deformer, 1, twist=TWIST, handles="cylinder")


for _d in ("dqs", "perface"):
    for _i, _what in ((0, "rms"), (1, "max")):
        claim(f"twist.{_d}_vs_lbs.{_what}", "{:.3g}")(
            (lambda d, i: lambda: distance_percent("cylinder", twisted(d), twisted("lbs"))[i])(_d, _i))
        CLAIMS[f"twist.{_d}_vs_lbs.{_what}"].__doc__ = (
            f"cylinder, bone 1 twisted {TWIST:g} degrees at rest, cylinder handles: {_what} distance of {_d} from "
            "LBS, % of the diagonal")


def stress(name, deformers=("lbs", "dqs", "perface"), bone=1, handles=None):
    return evaluation(name, tuple(deformers), ("stress",), handles, (bone,))


for _d in ("lbs", "dqs", "perface"):
    for _angle in (150, 180):
        claim(f"twist{_angle}.{_d}.volume", "{:.1f}")(
            (lambda d, a: lambda: 100 * float(row(stress("cylinder", handles="cylinder"), d,
                                                    f"bone 1 twist {a}")["volume_ratio"]))(_d, _angle))
        CLAIMS[f"twist{_angle}.{_d}.volume"].__doc__ = (
            f"skinning evaluate cylinder --handles cylinder --deformer {_d} --poses stress --stress-bones 1: "
            f"volume at twist {_angle}, % of rest")
        claim(f"twist{_angle}.{_d}.collapse", "{:.2f}")(
            (lambda d, a: lambda: float(row(stress("cylinder", handles="cylinder"), d,
                                              f"bone 1 twist {a}")["twist_collapse"]))(_d, _angle))
        CLAIMS[f"twist{_angle}.{_d}.collapse"].__doc__ = (
            f"the same evaluation: twist collapse (smallest cross-section about its centre / rest) at twist {_angle}")
        if _angle != 180:
            continue
        claim(f"twist{_angle}.{_d}.self_intersecting", "{:.0f}", tolerance=2, relative=0.05)(
            (lambda d, a: lambda: float(row(stress("cylinder", handles="cylinder"), d,
                                              f"bone 1 twist {a}")["self_intersecting_faces"]))(_d, _angle))
        CLAIMS[f"twist{_angle}.{_d}.self_intersecting"].__doc__ = (
            f"the same evaluation: self-intersecting faces at twist {_angle}")


for _d in ("lbs", "perface"):
    claim(f"hand.stress.{_d}.volume", "{:.3f}")(
        (lambda d: lambda: min(float(r["volume_ratio"]) for r in stress("hand", ("lbs", "dqs", "perface"),
                                                                          handles="cylinder") if r["deformer"] == d))(_d))
    CLAIMS[f"hand.stress.{_d}.volume"].__doc__ = (
        f"skinning evaluate hand --handles cylinder --deformer lbs,dqs,perface --poses stress --stress-bones 1: "
        f"the smallest volume ratio of {_d}")


for _name, _a, _b, _t, _D in (("big_vegas", "dqs", "lbs", 3.0, 6.0), ("doozy", "perface", "dqs", 3.0, 6.0)):
    for _i, _what in ((0, "rms"), (1, "max")):
        _id = f"{_name}.mid.{_a}_vs_{_b}.{_what}"
        claim(_id, "{:.3g}")((lambda n, a, b, t, D, i: lambda: distance_percent(
            n, frame(n, a, t, D), frame(n, b, t, D))[i])(_name, _a, _b, _t, _D, _i))
        CLAIMS[_id].__doc__ = f"{_name} at t = {_t:g} s of {_D:g} s: {_what} distance of {_a} from {_b}, % of the diagonal"


# --- context-aware deformation ----------------------------------------------

CONTEXT = "context-aware"


@functools.lru_cache(maxsize=None)
def unposed_rms(mode):
    """Per example: RMS distance of the unposed example to the rest shape, % of the diagonal."""
    s = session(CONTEXT, f"context(mode={mode})")
    rest = character(CONTEXT).V
    return [distance_percent(CONTEXT, U, rest)[0] for U in s.unposed_examples()]


for _mode, _key in (("vertex", "vertex"), ("face-polar", "face")):
    claim(f"unpose.{_key}.min", "{:.2f}")((lambda m: lambda: min(unposed_rms(m)))(_mode))
    CLAIMS[f"unpose.{_key}.min"].__doc__ = f"context(mode={_mode}): smallest RMS of an unposed example to rest, % of the diagonal"
    claim(f"unpose.{_key}.max", "{:.2f}")((lambda m: lambda: max(unposed_rms(m)))(_mode))
    CLAIMS[f"unpose.{_key}.max"].__doc__ = f"context(mode={_mode}): largest RMS of an unposed example to rest, % of the diagonal"


CONTEXT_DEFORMERS = ("lbs", "context(mode=vertex)", "perface", "context(mode=face-linear)",
                     "context(mode=face-polar)", "context(mode=face-linear,nuance=per-face)",
                     "context(mode=face-polar,nuance=per-face)",
                     "context(include-rest=false)", "context")


@functools.lru_cache(maxsize=None)
def context_rows(name=CONTEXT):
    return evaluation(name, CONTEXT_DEFORMERS if name == CONTEXT else ("lbs", "context"), ("examples", "loo"))


def example_rms(deformer, example, name=CONTEXT, pose_set="examples"):
    """RMS distance to the example shape at its pose, % of the diagonal (the evaluation's examples / loo rows)."""
    rows = [r for r in context_rows(name) if r["pose_set"] == pose_set and r["deformer"] == deformer]
    if not rows and pose_set == "loo":
        # A deformer that does not learn from examples has no leave-one-out cell:
        # held out or not, it deforms the same way.
        return example_rms(deformer, example, name, "examples")
    pose = f"eg{example}" if pose_set == "examples" else f"without eg{example}"
    for r in rows:
        if r["pose"] == pose:
            return float(r["rms_percent"])
    raise KeyError(f"{name} {deformer} {pose_set} {pose}: poses {[r['pose'] for r in rows]}")


def example_max_over(deformer, name=CONTEXT, field="rms_percent"):
    return max(float(r[field]) for r in context_rows(name) if r["pose_set"] == "examples" and r["deformer"] == deformer)


for _deformer, _key, _fmt in (("context(mode=vertex)", "vertex", "{:.0e}"), ("context(mode=face-polar)", "face", "{:.2g}"),
                              ("context(mode=face-polar,nuance=per-face)", "face_nuance", "{:.0e}")):
    claim(f"context.exact.{_key}", _fmt, factor=(100 if _fmt == "{:.0e}" else None))((lambda d: lambda: example_max_over(d) / 100)(_deformer))
    CLAIMS[f"context.exact.{_key}"].__doc__ = (
        f"{CONTEXT}, {_deformer} at the example poses: largest RMS distance to the example / diagonal")

claim("context.eg1.lbs.rms", "{:.2f}")(lambda: example_rms("lbs", 1))
claim("context.eg1.lbs.max", "{:.2f}")(
    lambda: float(row([r for r in context_rows() if r["pose_set"] == "examples"], "lbs", "eg1")["max_percent"]))
claim("context.eg1.vertex.rms", "{:.0e}", factor=100)(lambda: example_rms("context(mode=vertex)", 1))
claim("context.eg1.context.max", "{:.0e}", factor=100)(
    lambda: float(row([r for r in context_rows() if r["pose_set"] == "examples"], "context", "eg1")["max_percent"]))


def loo(deformer):
    return [example_rms(deformer, j, pose_set="loo") for j in range(character(CONTEXT).example_count)]


claim("context.loo.mean", "{:.3f}")(lambda: float(np.mean(loo("context"))))
claim("context.loo.max", "{:.3f}")(lambda: float(np.max(loo("context"))))
claim("context.loo_without_rest.mean", "{:.3f}")(lambda: float(np.mean(loo("context(include-rest=false)"))))
claim("context.loo_without_rest.max", "{:.3f}")(lambda: float(np.max(loo("context(include-rest=false)"))))


CONTEXT_MODES = (("vertex", "context(mode=vertex)"), ("face-linear", "context(mode=face-linear)"),
                 ("face-polar", "context(mode=face-polar)"),
                 ("face-linear, nuance=per-face", "context(mode=face-linear,nuance=per-face)"),
                 ("face-polar, nuance=per-face", "context(mode=face-polar,nuance=per-face)"))


@table("context_exactness")
def _():
    """context-aware, each context mode at the example poses: worst RMS and max error / diagonal (evaluation,
    --poses examples), and the deformer's 'unposing residual' statistic."""
    lines = ["| mode | RMS error at P_j (worst example) | max error | unposing residual |", "|---|---|---|---|"]
    for label, deformer in CONTEXT_MODES:
        rms = example_max_over(deformer) / 100
        largest = example_max_over(deformer, field="max_percent") / 100
        residual = session(CONTEXT, deformer).statistics().get("unposing residual")
        lines.append(f"| {label} | {short_scientific(rms)} | {short_scientific(largest)} | "
                     + ("—" if residual is None else f"{residual:.3f}") + " |")
    return "\n".join(lines)


@table("loo_all")
def _():
    """Leave-one-out on context-aware for every mode: RMS distance to the held-out example / diagonal."""
    columns = (("lbs", "lbs"), ("context vertex", "context(mode=vertex)"), ("perface", "perface"),
               ("face-linear", "context(mode=face-linear)"), ("face-polar", "context(mode=face-polar)"),
               ("face-linear (per-face nuance)", "context(mode=face-linear,nuance=per-face)"),
               ("face-polar (per-face nuance)", "context(mode=face-polar,nuance=per-face)"))
    lines = ["| held out | " + " | ".join(c for c, _ in columns) + " |", "|---" * (len(columns) + 1) + "|"]
    for j in range(character(CONTEXT).example_count):
        cells = [f"{example_rms(d, j, pose_set='loo') * 10:.2f}e-3" for _, d in columns]
        best = min(range(len(columns)), key=lambda k: example_rms(columns[k][1], j, pose_set="loo"))
        cells[best] = f"**{cells[best]}**"
        lines.append(f"| eg{j} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


@table("loo")
def _():
    """Leave-one-out on context-aware: RMS distance to the held-out example / diagonal (evaluation, --poses loo)."""
    columns = (("lbs", "lbs"), ("context vertex", "context(mode=vertex)"), ("perface", "perface"),
               ("eq. 9", "context(mode=face-linear)"), ("eq. 10", "context(mode=face-polar)"))
    lines = ["| held out | " + " | ".join(c for c, _ in columns) + " |", "|---" * (len(columns) + 1) + "|"]
    for j in range(character(CONTEXT).example_count):
        lines.append(f"| eg{j} | " + " | ".join(f"{example_rms(d, j, pose_set='loo') * 10:.2f}e-3" for _, d in columns)
                     + " |")
    return "\n".join(lines)


@claim("context.rest.with_rest", "{:.0e}", factor=1e4)
def _():
    """context-aware at the rest pose: largest distance of context (include-rest=true) from LBS, % of the diagonal."""
    return max(distance_percent(CONTEXT, rest_posed(CONTEXT, "context"), rest_posed(CONTEXT, "lbs"))[1], 1e-300)


for _i, _what in ((0, "rms"), (1, "max")):
    claim(f"context.rest.without_rest.{_what}", "{:.2f}")((lambda i: lambda: distance_percent(
        CONTEXT, rest_posed(CONTEXT, "context(include-rest=false)"), character(CONTEXT).V)[i])(_i))


for _i, _what in ((0, "rms"), (1, "max")):
    claim(f"context.eq9_vs_eq10.{_what}", "{:.2g}")((lambda i: lambda: distance_percent(
        CONTEXT, frame(CONTEXT, "context(mode=face-linear)", 4.0, 8.0),
        frame(CONTEXT, "context(mode=face-polar)", 4.0, 8.0))[i])(_i))


@functools.lru_cache(maxsize=None)
def eq9_vs_eq10_over_animation(name, duration, frames):
    """Per frame of the animation: RMS distance of eq. 9 from eq. 10 / diagonal."""
    out = []
    for k in range(frames):
        t = duration * k / (frames - 1)
        out.append(distance_percent(name, frame(name, "context(mode=face-linear)", t, duration),
                                    frame(name, "context(mode=face-polar)", t, duration))[0] / 100)
    return out


claim("context.anim.eq9_vs_eq10.mean", short_scientific)(lambda: float(np.mean(eq9_vs_eq10_over_animation(CONTEXT, 8.0, 81))))
CLAIMS["context.anim.eq9_vs_eq10.mean"].__doc__ = (
    "context-aware, 81 frames of its 8 s animation: mean RMS distance of eq. 9 from eq. 10 / diagonal")
claim("context.anim.eq9_vs_eq10.max", short_scientific)(lambda: float(np.max(eq9_vs_eq10_over_animation(CONTEXT, 8.0, 81))))
CLAIMS["context.anim.eq9_vs_eq10.max"].__doc__ = "the same: the largest frame's RMS / diagonal"

claim("default.context.exact", "{:.0e}", factor=1e3)(
    lambda: example_max_over("context", "default") / 100)
claim("default.lbs.eg0", "{:.2f}")(lambda: example_rms("lbs", 0, "default"))


@claim("default.eq9_vs_eq10.mean", "{:.1g}")
def _():
    """data/default over 41 frames of its 2 s animation: mean RMS distance of eq. 9 from eq. 10, % of the diagonal."""
    values = []
    for k in range(41):
        t = 2.0 * k / 40
        values.append(distance_percent("default", frame("default", "context(mode=face-linear)", t, 2.0),
                                       frame("default", "context(mode=face-polar)", t, 2.0))[0])
    return float(np.mean(values))



for _name, _text in {
        "context.eg1.lbs.rms": "context-aware, reference handles, LBS at eg1's pose: RMS distance to eg1, % of the diagonal",
        "context.eg1.lbs.max": "the same: largest distance, % of the diagonal",
        "context.eg1.vertex.rms": "context (per-vertex) at eg1's pose: RMS distance to eg1, % of the diagonal",
        "context.eg1.context.max": "context (the defaults) at eg1's pose: largest distance to eg1, % of the diagonal",
        "context.loo.mean": "context, leave-one-out: mean over the held-out examples of the RMS distance, % of the diagonal",
        "context.loo.max": "the same: the largest of the four",
        "context.loo_without_rest.mean": "context(include-rest=false), leave-one-out: mean RMS distance, % of the diagonal",
        "context.loo_without_rest.max": "the same: the largest of the four",
        "context.rest.without_rest.rms": "context(include-rest=false) at the rest pose: RMS distance to the rest shape, %",
        "context.rest.without_rest.max": "the same: largest distance, % of the diagonal",
        "context.eq9_vs_eq10.rms": "context-aware at t = 4 s of 8 s: RMS distance of eq. 9 (face-linear) from eq. 10 (face-polar), %",
        "context.eq9_vs_eq10.max": "the same: largest distance, % of the diagonal",
        "default.context.exact": "data/default, context at its example poses: largest RMS distance to the example / diagonal",
        "default.lbs.eg0": "data/default, LBS at eg0's pose: RMS distance to eg0, % of the diagonal"}.items():
    CLAIMS[_name].__doc__ = _text


# --- docs/deformers.md: the methods over the course animations ---------------

ANIMATED = ("hand", "cylinder", "context-aware", "big_vegas", "doozy", "mousey")


@functools.lru_cache(maxsize=None)
def animation_gap(name, deformer, frames=21):
    """Over `frames` instants of the animation (its default duration): per frame the RMS distance of
    `deformer` from LBS, % of the diagonal; and the deformer's 'stitching residual' per frame (or [])."""
    c = character(name)
    D = c.default_duration
    gaps, residuals = [], []
    s = session(name, deformer)
    for k in range(frames):
        t = D * k / (frames - 1)
        V = s.deform(t, D)
        residual = s.statistics().get("stitching residual")
        if residual is not None:
            residuals.append(residual)
        gaps.append(distance_percent(name, V, frame(name, "lbs", t, D))[0])
    return gaps, residuals


for _d in ("dqs", "perface"):
    claim(f"anim.{_d}.mean_gap.min", "{:.2g}")(
        (lambda d: lambda: min(np.mean(animation_gap(n, d)[0]) for n in ANIMATED))(_d))
    CLAIMS[f"anim.{_d}.mean_gap.min"].__doc__ = (
        f"the six animated course datasets, 21 instants each: smallest mean RMS distance of {_d} from LBS, %")
    claim(f"anim.{_d}.mean_gap.max", "{:.2g}")(
        (lambda d: lambda: max(np.mean(animation_gap(n, d)[0]) for n in ANIMATED))(_d))
    CLAIMS[f"anim.{_d}.mean_gap.max"].__doc__ = f"the same: largest mean RMS distance of {_d} from LBS, %"
    claim(f"anim.{_d}.frame_gap.max", "{:.2g}")(
        (lambda d: lambda: max(max(animation_gap(n, d)[0]) for n in ANIMATED))(_d))
    CLAIMS[f"anim.{_d}.frame_gap.max"].__doc__ = f"the same: the largest single frame's RMS distance of {_d} from LBS, %"

for _n in ("hand", "context-aware", "big_vegas", "doozy"):
    for _stat, _f in (("mean", np.mean), ("max", max)):
        claim(f"anim.residual.{_n}.{_stat}", "{:.3f}")(
            (lambda n, f: lambda: float(f(animation_gap(n, "perface")[1])))(_n, _f))
        CLAIMS[f"anim.residual.{_n}.{_stat}"].__doc__ = (
            f"{_n}, perface over 21 instants of its animation: {_stat} of the 'stitching residual' statistic")

claim("examples.perface.worst", short_scientific)(lambda: example_max_over("perface") / 100)
CLAIMS["examples.perface.worst"].__doc__ = "context-aware, perface at the example poses: worst RMS / diagonal"
for _stat, _f in (("min", min), ("max", max)):
    claim(f"examples.lbs.{_stat}", short_scientific)(
        (lambda f: lambda: f(example_rms("lbs", j) for j in range(4)) / 100)(_f))
    CLAIMS[f"examples.lbs.{_stat}"].__doc__ = f"context-aware, LBS at the example poses: {_stat} RMS / diagonal"


# --- docs/evaluation.md: the grid of docs/examples/evaluation/methods_grid.json

GRID_CHARACTERS = ("cylinder", "hand", "context-aware", "big_vegas")


@functools.lru_cache(maxsize=None)
def grid():
    """`skinning evaluate --config docs/examples/evaluation/methods_grid.json` on the four
    characters: (report.md's table without the machine-dependent time column, the rows)."""
    with tempfile.TemporaryDirectory() as out:
        cli("evaluate", "--config", os.path.join(ROOT, "docs", "examples", "evaluation", "methods_grid.json"),
            *[dataset(c) for c in GRID_CHARACTERS], "--out-dir", out, "--no-plots", "--workers", "1")
        report = open(os.path.join(out, "report.md"), encoding="utf-8").read()
        with open(os.path.join(out, "results.csv"), newline="") as f:
            rows = list(csv.DictReader(f))
    lines = [line for line in report.splitlines() if line.startswith("|")]
    table_lines = ["|".join(line.split("|")[:-2]) + "|" for line in lines]  # drop "deform ms (mean)"
    return "\n".join(table_lines), rows


@table("methods_grid")
def _():
    """The evaluation grid's summary table (report.md), without its timing column."""
    return grid()[0]


def grid_stat(character, deformer, pose_set, field, pick=min):
    values = [float(r[field]) for r in grid()[1] if r["character"] == character and r["deformer"] == deformer
              and r["pose_set"] == pose_set and r[field] != ""]
    return pick(values)


for _id, _args, _text in (
        ("grid.context.examples.context", ("context-aware", "context", "examples", "rms_percent", max), "{:.0e}"),
        ("grid.context.loo.mean", ("context-aware", "context", "loo", "rms_percent", np.mean), "{:.2f}"),
        ("grid.context.loo.max", ("context-aware", "context", "loo", "rms_percent", max), "{:.2f}"),
        ("grid.context.examples.lbs", ("context-aware", "lbs", "examples", "rms_percent", np.mean), "{:.2f}"),
        ("grid.context.examples.lbs2", ("context-aware", "lbs(max-influences=2)", "examples", "rms_percent", np.mean),
         "{:.2f}"),
        ("grid.hand.lbs.collapse", ("hand", "lbs", "stress", "twist_collapse", min), "{:.2f}"),
        ("grid.hand.perface.collapse", ("hand", "perface", "stress", "twist_collapse", min), "{:.2f}"),
        ("grid.vegas.lbs.collapse", ("big_vegas", "lbs", "stress", "twist_collapse", min), "{:.2f}"),
        ("grid.vegas.perface.collapse", ("big_vegas", "perface", "stress", "twist_collapse", min), "{:.2f}"),
        ("grid.vegas.dqs.collapse", ("big_vegas", "dqs", "stress", "twist_collapse", min), "{:.2f}"),
        ("grid.hand.dqs.area_max", ("hand", "dqs", "stress", "area_change_max", max), "{:.1f}"),
        ("grid.hand.lbs.edge_p95", ("hand", "lbs", "stress", "edge_distortion_p95", np.mean), "{:.2f}")):
    claim(_id, _text, factor=(100 if _text == "{:.0e}" else None))((lambda a: lambda: float(grid_stat(*a)))(_args))
    CLAIMS[_id].__doc__ = (f"the grid of docs/examples/evaluation/methods_grid.json: {_args[0]}, {_args[1]}, "
                           f"{_args[2]} poses, {_args[4].__name__} of {_args[3]}")


# --- docs/weights.md "Fitted weights: the yardstick" and docs/evaluation.md: the gap to fitted LBS

FITTED_GRID = os.path.join(ROOT, "docs", "examples", "evaluation", "fitted_weights.json")


@functools.lru_cache(maxsize=None)
def fitted_grid():
    """`skinning evaluate --config docs/examples/evaluation/fitted_weights.json --workers 1`: (the gap table of
    report.md, the rows of results.csv)."""
    with tempfile.TemporaryDirectory() as out:
        cli("evaluate", "--config", FITTED_GRID, "--out-dir", out, "--no-plots", "--workers", "1")
        report = open(os.path.join(out, "report.md"), encoding="utf-8").read()
        with open(os.path.join(out, "results.csv"), newline="") as f:
            rows = list(csv.DictReader(f))
    gaps = report.split("## Gap to fitted weights", 1)[1]
    return "\n".join(line for line in gaps.splitlines() if line.startswith("|")), rows


@table("fitted_gaps")
def _():
    """The gap table (report.md, "Gap to fitted weights") of the fitted-weights grid."""
    return fitted_grid()[0]


def fitted_mean(character, solver, deformer, pose_set):
    """Mean RMS (% of the diagonal) of one method of the fitted-weights grid over a pose set, from results.csv."""
    values = [float(r["rms_percent"]) for r in fitted_grid()[1] if r["character"] == character
              and r["solver"] == solver and r["deformer"] == deformer and r["pose_set"] == pose_set]
    assert values, (character, solver, deformer, pose_set)
    return float(np.mean(values))


for _character, _key in (("context-aware", "context"), ("default", "default")):
    for _set in ("examples", "loo"):
        for _solver, _deformer in (("fit", "lbs"), ("fit", "dqs"), ("harmonic", "lbs"), ("bbw", "lbs"),
                                   ("heat", "lbs"), ("harmonic", "context")):
            if _set == "loo" and _solver != "fit" and _deformer != "context":
                continue  # only methods that learn from examples have loo rows
            if _set == "examples" and _deformer == "context":
                continue  # round-off (it reproduces its examples): quoted in evaluation.md
            _id = f"fitgap.{_key}.{_set}.{_solver}.{_deformer}"
            claim(_id, "{:.3g}")((lambda a: lambda: fitted_mean(*a))((_character, _solver, _deformer, _set)))
            CLAIMS[_id].__doc__ = (f"docs/examples/evaluation/fitted_weights.json: {_character}, {_solver} weights "
                                   f"with {_deformer}, mean RMS % over the {_set} poses")


def grid_pose(character, deformer, pose, field):
    return float(row([r for r in grid()[1] if r["character"] == character], deformer, pose)[field])


for _pose, _key in (("bone 1 twist 30", "twist30"), ("bone 1 bend 150", "bend150")):
    claim(f"grid.hand.lbs.edge_p95.{_key}", "{:.2f}")(
        (lambda p: lambda: grid_pose("hand", "lbs", p, "edge_distortion_p95"))(_pose))
    CLAIMS[f"grid.hand.lbs.edge_p95.{_key}"].__doc__ = f"the grid: hand, lbs, '{_pose}': 95th percentile edge distortion"
claim("grid.hand.dqs.crossing.bend150", "{:.0f}", tolerance=2, relative=0.05)(lambda: grid_pose("hand", "dqs", "bone 1 bend 150",
                                                                      "self_intersecting_faces"))
CLAIMS["grid.hand.dqs.crossing.bend150"].__doc__ = "the grid: hand, dqs, 'bone 1 bend 150': self-intersecting faces"


for _d in ("lbs", "dqs"):
    claim(f"hand.file.bend150.{_d}.area_max", "{:.3g}")(
        (lambda d: lambda: float(row(evaluation("hand", ("lbs", "dqs"), ("stress",), None, (1,)), d,
                                     "bone 1 bend 150")["area_change_max"]))(_d))
    CLAIMS[f"hand.file.bend150.{_d}.area_max"].__doc__ = (
        f"skinning evaluate hand --deformer lbs,dqs --poses stress --stress-bones 1 (reference handles): largest "
        f"area change of {_d} at 'bone 1 bend 150'")


def default_stress():
    return evaluation("default", ("lbs", "dqs"), ("stress",), None, (1,))


for _d in ("lbs", "dqs"):
    for _pose, _key in (("bone 1 twist 180", "twist180"), ("bone 1 bend 150", "bend150")):
        claim(f"default.{_key}.{_d}.self_intersecting", "{:.0f}", tolerance=2, relative=0.05)(
            (lambda d, p: lambda: float(row(default_stress(), d, p)["self_intersecting_faces"]))(_d, _pose))
        CLAIMS[f"default.{_key}.{_d}.self_intersecting"].__doc__ = (
            f"skinning evaluate data/default --deformer lbs,dqs --poses stress --stress-bones 1: self-intersecting "
            f"faces of {_d} at '{_pose}'")


# --- the docs ----------------------------------------------------------------

MARK = re.compile(r"<!--=([A-Za-z0-9_.\-]+)-->([-+]?(?:\d[\d,]*(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?)")
TABLE = re.compile(r"<!--table:([A-Za-z0-9_.\-]+)-->\n(.*?)<!--/table-->", re.S)


NUMBER = re.compile(r"[-+]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?")


def tables_agree(quoted, fresh):
    """A table in a doc still says what a fresh one says: the same text around the
    numbers, and each number within its last digit (numbers at round-off level,
    <= 1e-9, within a factor of 100; counts of crossing triangles within 5%)."""
    a, b = quoted.strip(), fresh.strip()
    if NUMBER.sub("#", a) != NUMBER.sub("#", b):
        return False
    for q, v in zip(NUMBER.findall(a), NUMBER.findall(b)):
        value = float(v)
        if abs(value) <= 1e-9 and abs(float(q)) <= 1e-9:
            if not numbers_agree(q, value, factor=100):
                return False
        elif not numbers_agree(q, value):
            return False
    return True


def doc_files():
    return sorted(os.path.join(DOCS, f) for f in os.listdir(DOCS) if f.endswith(".md")) + \
        [os.path.join(ROOT, "README.md")]


def problems(text, where, seen):
    """What is wrong with one doc's text: quoted numbers and tables that disagree
    with their claims, names that are no claim. `where` names the file; the
    claims quoted are added to `seen`."""
    failures = []
    for m in MARK.finditer(text):
        line = text.count("\n", 0, m.start()) + 1
        name, quoted = m.group(1), m.group(2)
        seen.add(name)
        if name not in CLAIMS:
            failures.append(f"{where}:{line}: no claim named '{name}' in docs/doc_numbers.py")
            continue
        try:
            ok = CLAIMS[name].agrees(quoted)
            fresh = CLAIMS[name].text()
        except Exception as e:  # noqa: BLE001  (a claim that cannot be computed is a failure, named)
            failures.append(f"{where}:{line}: claim '{name}' could not be computed: {e}")
            continue
        if not ok:
            failures.append(f"{where}:{line}: '{name}' quoted {quoted}, computed {fresh} ({CLAIMS[name].value!r})")
    for m in TABLE.finditer(text):
        line = text.count("\n", 0, m.start()) + 1
        name = m.group(1)
        if name not in TABLES:
            failures.append(f"{where}:{line}: no table named '{name}'")
        elif not tables_agree(m.group(2), TABLES[name]()):
            failures.append(f"{where}:{line}: table '{name}' differs from a fresh one:\n" + TABLES[name]())
    return failures


def self_test():
    """The check can fail: a wrong number, a wrong table cell, an unknown claim and a
    round-off value off by orders of magnitude are each reported; right ones are not."""
    claim("selftest.value", "{:.3g}")(lambda: 0.7531)
    claim("selftest.tiny", "{:.0e}", factor=100)(lambda: 4e-15)
    table("selftest.table")(lambda: "| a | 1.25 |\n| b | 3e-16 |")
    good = ("<!--=selftest.value-->0.753 <!--=selftest.tiny-->7e-15\n"
            "<!--table:selftest.table-->\n| a | 1.25 |\n| b | 1e-16 |\n<!--/table-->")
    cases = {"right": (good, 0),
             "a wrong number": (good.replace("0.753", "0.76"), 1),
             "a round-off value grown": (good.replace("7e-15", "7e-11"), 1),
             "a wrong table cell": (good.replace("| 1.25 |", "| 1.27 |"), 1),
             "an unknown claim": (good + " <!--=selftest.nothing-->1", 1)}
    failed = []
    for what, (text, expected) in cases.items():
        found = problems(text, "selftest", set())
        if len(found) != expected:
            failed.append(f"self-test '{what}': expected {expected} problem(s), got {found}")
    for name in ("selftest.value", "selftest.tiny"):
        del CLAIMS[name]
    del TABLES["selftest.table"]
    return failed


MACHINE_PATH = re.compile(r"(?<![\w.])/(?:tmp|work|home|root|usr/src)/\S*")


def machine_paths():
    """The command outputs saved beside the figures name no path of the machine that made them."""
    found = []
    folder = os.path.join(DOCS, "figures")
    for name in sorted(os.listdir(folder)):
        if name.endswith(".txt"):
            text = open(os.path.join(folder, name), encoding="utf-8").read()
            for m in MACHINE_PATH.finditer(text):
                line = text.count("\n", 0, m.start()) + 1
                found.append(f"docs/figures/{name}:{line}: a path of the machine that made it: {m.group(0)}")
    return found


def check():
    failures, seen = self_test() + machine_paths(), set()
    for path in doc_files():
        failures += problems(open(path, encoding="utf-8").read(), os.path.relpath(path, ROOT), seen)
    unused = sorted(set(CLAIMS) - seen)
    if unused:
        failures.append("claims no doc quotes (quote them or remove them): " + ", ".join(unused))
    for f in failures:
        print(f)
    print(f"{len(seen)} claims quoted, {len(failures)} problem(s)")
    return 1 if failures else 0


def update():
    for path in doc_files():
        text = open(path, encoding="utf-8").read()
        new = MARK.sub(lambda m: f"<!--={m.group(1)}-->{CLAIMS[m.group(1)].text()}", text)
        new = TABLE.sub(lambda m: f"<!--table:{m.group(1)}-->\n{TABLES[m.group(1)]().strip()}\n<!--/table-->", new)
        if new != text:
            # All or nothing: the new text goes beside the doc, then is renamed over it.
            with tempfile.NamedTemporaryFile("w", dir=os.path.dirname(path), delete=False, encoding="utf-8") as f:
                f.write(new)
            os.replace(f.name, path)
            print(f"updated {os.path.relpath(path, ROOT)}")
    return 0


def listing():
    for name, c in sorted(CLAIMS.items()):
        print(f"{name} = {c.text()}    # {(c.__doc__ or '').strip()}")
    return 0


if __name__ == "__main__":
    command = sys.argv[1] if len(sys.argv) > 1 else "check"
    commands = {"check": check, "update": update, "list": listing}
    if command not in commands:
        sys.exit(f"usage: doc_numbers.py check|update|list (not '{command}')")
    sys.exit(commands[command]())
