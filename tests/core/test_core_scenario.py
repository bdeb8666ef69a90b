"""hoist.core.scenario: presets, TOML round trip, replace, and strict rejection of bad input."""

import copy
import functools
import math
import re
import subprocess
import sys
import tomllib

import numpy as np
import pytest

from hoist.core.errors import HoistError, ScenarioError
from hoist.core.scenario import (
    Excitation,
    Gate,
    ValidateSettings,
    load_scenario,
    preset_names,
    scenario_from_dict,
)

PAPER_PRESETS = ("paper-fig6", "paper-fig13", "paper-fig14")


@functools.cache
def preset(name: str):
    """A loaded preset, cached to keep the file fast (Scenario objects are frozen)."""
    return load_scenario(name)


DELETE = object()


def edited(data: dict, path: str, value) -> dict:
    """A deep copy of ``data`` with the dotted ``path`` set to ``value`` (or deleted).

    ``"excitation.0.amplitude"`` addresses a list item by its index.
    """
    data = copy.deepcopy(data)
    *parents, last = path.split(".")
    node = data
    for p in parents:
        node = node[int(p)] if isinstance(node, list) else node.setdefault(p, {})
    if isinstance(node, list):
        last = int(last)
    if value is DELETE:
        del node[last]
    else:
        node[last] = value
    return data


def load_text(tmp_path, text: str, name: str = "s.toml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return load_scenario(path)


def expect_error(key: str, reason: str):
    """pytest.raises for a ScenarioError naming ``key`` and giving ``reason``."""
    return pytest.raises(ScenarioError, match=f"'{re.escape(key)}'.*{reason}")


# --- presets ---------------------------------------------------------------------------


def test_presets_are_listed(tmp_path):
    """The three paper presets ship as package data of the installed hoist.core.presets,
    listed by a fresh interpreter outside the repository (so the source tree cannot
    stand in for a broken package-data entry), and preset_names() lists the same."""
    listing = (
        "from importlib import resources; import hoist.core.presets as p; "
        "print(*sorted(f.name for f in resources.files(p).iterdir()))"
    )
    done = subprocess.run(
        [sys.executable, "-c", listing], capture_output=True, text=True, cwd=tmp_path, check=True
    )
    shipped = {name.removesuffix(".toml") for name in done.stdout.split() if name.endswith(".toml")}
    assert set(PAPER_PRESETS) <= shipped, f"installed presets: {sorted(shipped)}"
    assert shipped == set(preset_names())


def test_fig6_values():
    """paper-fig6 holds the parameters of Wang et al. 2015, Sec. 4.1.

    Fails if a preset value or the reader's mapping of keys to fields is wrong.
    """
    s = load_scenario("paper-fig6")
    assert s.name == "paper-fig6"
    assert s.rope.density == 12.6
    assert s.rope.damping == 0.01
    assert s.rope.axial_stiffness == (4.894e8, 4.894e8)
    assert s.conveyance.mass == 66500.0
    assert (s.lever.length, s.lever.mass) == (10.0, 1.0)
    m = s.motion
    assert (m.kind, m.initial_length, m.travel, m.max_speed, m.acceleration) == (
        "trapezoid",
        1.0,
        1500.0,
        10.0,
        1.0,
    )
    assert s.motion.duration == pytest.approx(160.0)
    assert s.t_end == pytest.approx(160.0)
    assert s.gravity == 9.81
    assert s.galerkin.modes == 10 and s.galerkin.basis == "paper"
    assert s.galerkin.damping_model == "paper"
    assert s.output.dt == 0.01 and s.output.t_end is None
    assert s.suspended_mass == 66501.0
    # e1 = 0.01 sin(pi t), e2 = 0.01 sin(2 pi t)
    t = np.linspace(0.0, 4.0, 401)
    np.testing.assert_allclose(s.excitation[0].signal(t).position, 0.01 * np.sin(np.pi * t))
    np.testing.assert_allclose(s.excitation[1].signal(t).position, 0.01 * np.sin(2 * np.pi * t))
    assert s.excitation[0].frequencies == (0.5,)
    assert s.excitation[1].frequencies == (1.0,)


def test_fig13_excitations():
    """paper-fig13: e1 = 0.01 sin(2 pi t + pi), e2 = 0.01 sin(2 pi t) (opposite phase)."""
    s = preset("paper-fig13")
    t = np.linspace(0.0, 3.0, 301)
    e1 = s.excitation[0].signal(t).position
    e2 = s.excitation[1].signal(t).position
    np.testing.assert_allclose(e1, 0.01 * np.sin(2 * np.pi * t + np.pi), atol=1e-15)
    np.testing.assert_allclose(e2, 0.01 * np.sin(2 * np.pi * t), atol=1e-15)
    np.testing.assert_allclose(e1, -e2, atol=1e-15)
    assert s.rope.axial_stiffness == (4.894e8, 4.894e8)


def test_fig14_unequal_stiffness():
    """paper-fig14: as fig13 but EA1 = 2.447e8 N (half of EA2 = 4.894e8 N)."""
    s13, s14 = preset("paper-fig13"), preset("paper-fig14")
    assert s14.rope.axial_stiffness == (2.447e8, 4.894e8)
    assert s14.excitation == s13.excitation
    assert s14.replace("rope", axial_stiffness=(4.894e8, 4.894e8)).rope == s13.rope


def test_rope_kinematics_add_excitation_to_travel():
    """l_i(t) = l(t) + e_i(t) for position, velocity and acceleration."""
    s = preset("paper-fig6")
    t = np.linspace(0.0, 20.0, 2001)
    k = s.rope_kinematics(1, t)
    m, e = s.motion.profile(t), s.excitation[1].signal(t)
    np.testing.assert_allclose(k.position, m.position + e.position)
    np.testing.assert_allclose(k.velocity, m.velocity + e.velocity)
    np.testing.assert_allclose(k.acceleration, m.acceleration + e.acceleration)


def test_times_grid():
    """times() runs 0, dt, ..., t_end with t_end included (16001 samples for fig6)."""
    t = preset("paper-fig6").times()
    assert len(t) == 16001
    assert t[0] == 0.0 and t[-1] == pytest.approx(160.0)


# --- TOML round trip -------------------------------------------------------------------


def roundtrip(s, tmp_path):
    path = tmp_path / "dumped.toml"
    path.write_text(s.to_toml(), encoding="utf-8")
    return load_scenario(path)


@pytest.mark.parametrize("name", PAPER_PRESETS)
def test_preset_roundtrip(name, tmp_path):
    """load(to_toml(s)) == s for every preset.

    Fails if to_toml writes a value the reader refuses or reads back differently
    (it used to write the resolved t_end, so output.t_end came back 160.0 instead of None).
    """
    s = preset(name)
    assert roundtrip(s, tmp_path) == s


def test_roundtrip_keeps_t_end_following_the_motion(tmp_path):
    """A dumped scenario without t_end still ends with its (changed) motion."""
    back = roundtrip(preset("paper-fig6"), tmp_path)
    assert back.output.t_end is None
    assert back.replace("motion", travel=500.0).t_end == pytest.approx(60.0)


def test_roundtrip_of_every_excitation_kind_and_gates(tmp_path):
    """Sines, table and none excitations, explicit t_end and gates survive the round trip.

    Fails if _excitation_dict / gate dumping drops or renames a key.
    """
    table = tmp_path / "e.csv"
    table.write_text("t,e\n0,0\n1,0.01\n2,0\n3,-0.01\n")
    s = preset("paper-fig13")
    s = s.replace(
        None,
        excitation=(
            Excitation("sines", (0.01, 0.002), (1.0, 4.0), (0.0, 0.5), index=0),
            Excitation("table", file=table.resolve(), index=1),
        ),
        validate=ValidateSettings(
            reference="lumped",
            lowpass_hz=2.0,
            t_start=1.0,
            gates=(
                Gate("T1", "rel_l2", max=0.05, reason="tension within 5 %", index=0),
                Gate("uc", "correlation", min=0.99, reason="in phase", index=1),
            ),
        ),
        description="round trip",
        gravity=9.80665,
    )
    s = s.replace("output", t_end=12.5, field_points=5)
    s = s.replace("galerkin", modes=6, basis="enriched", damping_model="material")
    back = roundtrip(s, tmp_path)
    assert back == s
    s_none = s.replace(None, excitation=(Excitation("none", index=0), s.excitation[1]))
    assert roundtrip(s_none, tmp_path) == s_none


def test_scenario_from_dict_equals_load(fig6_dict):
    """scenario_from_dict on the parsed preset gives the same object as load_scenario."""
    assert scenario_from_dict(fig6_dict) == preset("paper-fig6")


# --- replace ---------------------------------------------------------------------------


def test_replace_changes_one_section_only():
    """replace returns a changed copy and leaves the (frozen) original alone."""
    s = preset("paper-fig6")
    heavy = s.replace("conveyance", mass=80000.0)
    assert heavy.conveyance.mass == 80000.0
    assert s.conveyance.mass == 66500.0
    assert heavy.rope == s.rope and heavy.motion == s.motion
    assert s.replace(None, gravity=9.8).gravity == 9.8


@pytest.mark.parametrize(
    "section, changes, key, reason",
    [
        ("conveyance", {"mass": -1.0}, "conveyance.mass", "positive"),
        ("conveyance", {"mass": 0.0}, "conveyance.mass", "positive"),
        # a string used to escape as a bare TypeError from the comparison
        ("conveyance", {"mass": "heavy"}, "conveyance.mass", "number"),
        ("conveyance", {"mass": math.inf}, "conveyance.mass", "finite"),
        ("motion", {"travel": "down"}, "motion.travel", "number"),
        ("rope", {"axial_stiffness": (4.894e8,)}, "rope.axial_stiffness", "two values"),
        ("rope", {"density": math.nan}, "rope.density", "finite"),
        ("motion", {"travel": -1.0}, "motion.travel", "positive"),
        ("galerkin", {"modes": 0}, "galerkin.modes", "positive integer"),
        ("galerkin", {"basis": "foo"}, "galerkin.basis", "one of"),
        ("output", {"field_points": -1}, "output.field_points", "non-negative integer"),
        ("output", {"field_points": 2.5}, "output.field_points", "integer"),
        (None, {"gravity": 0.0}, "gravity", "positive"),
    ],
)
def test_replace_rechecks(section, changes, key, reason):
    """replace() re-runs the checks, so an override fails like a bad file would."""
    s = preset("paper-fig6")
    with expect_error(key, reason):
        s.replace(section, **changes)


def test_replace_checks_the_whole_scenario():
    """Cross-section checks run too: a large amplitude on a short rope is refused."""
    s = preset("paper-fig6")
    big = Excitation("sine", (2.0,), (1.0,), (0.0,), index=1)
    with expect_error("excitation[1]", "length reaches"):
        s.replace(None, excitation=(s.excitation[0], big))
    with expect_error("output.t_end", "required"):
        s.replace("motion", travel=0.0)
    assert s.replace("output", t_end=5.0).replace("motion", travel=0.0).t_end == 5.0


# --- bad input: dict edits -------------------------------------------------------------

BAD_EDITS = [
    # unknown keys
    ("colour", "red", "colour", "unknown key"),
    ("rope.colour", "red", "rope.colour", "unknown key"),
    ("galerkin.mode", 10, "galerkin.mode", "unknown key"),
    ("output.t_stop", 10.0, "output.t_stop", "unknown key"),
    ("excitation.0.amplitud", 0.01, "excitation[0].amplitud", "unknown key"),
    ("validate.refrence", "lumped", "validate.refrence", "unknown key"),
    # missing keys
    ("rope.density", DELETE, "rope.density", "missing"),
    ("rope.axial_stiffness", DELETE, "rope.axial_stiffness", "missing"),
    ("conveyance.mass", DELETE, "conveyance.mass", "missing"),
    ("motion", DELETE, "motion", "missing"),
    ("motion.travel", DELETE, "motion.travel", "missing"),
    ("lever", DELETE, "lever", "missing"),
    ("excitation", DELETE, "excitation", "missing"),
    ("excitation.0.kind", DELETE, "excitation[0].kind", "missing"),
    ("excitation.0.frequency", DELETE, "excitation[0].frequency", "missing"),
    ("name", DELETE, "name", "missing"),
    # wrong types
    ("conveyance.mass", "66500", "conveyance.mass", "must be a number"),
    ("conveyance.mass", True, "conveyance.mass", "must be a number"),
    ("motion.travel", False, "motion.travel", "must be a number"),
    ("rope.density", [12.6], "rope.density", "must be a number"),
    ("galerkin.modes", 10.0, "galerkin.modes", "must be an integer"),
    ("galerkin.modes", True, "galerkin.modes", "must be an integer"),
    ("output.field_points", 2.0, "output.field_points", "must be an integer"),
    ("galerkin.basis", 1, "galerkin.basis", "must be a string"),
    ("lumped.prestrain", 1, "lumped.prestrain", "true or false"),
    ("rope.axial_stiffness", [4.894e8, "4.894e8"], "rope.axial_stiffness", "number"),
    ("rope.axial_stiffness", [4.894e8, True], "rope.axial_stiffness", "number"),
    ("excitation.0.amplitude", "0.01", "excitation[0].amplitude", "number"),
    ("rope", 12.6, "rope", "must be a table"),
    ("excitation", {"kind": "none"}, "excitation", "two"),
    ("name", 6, "name", "must be a string"),
    # non-finite
    ("conveyance.mass", math.inf, "conveyance.mass", "finite"),
    ("rope.density", math.nan, "rope.density", "finite"),
    ("excitation.1.phase", math.nan, "excitation[1].phase", "number"),
    # non-positive physical values
    ("conveyance.mass", 0.0, "conveyance.mass", "positive"),
    ("conveyance.mass", -66500.0, "conveyance.mass", "positive"),
    ("rope.density", 0, "rope.density", "positive"),
    ("rope.density", -12.6, "rope.density", "positive"),
    ("rope.axial_stiffness", [4.894e8, 0.0], "rope.axial_stiffness[1]", "positive"),
    ("rope.axial_stiffness", [-4.894e8, 4.894e8], "rope.axial_stiffness[0]", "positive"),
    ("rope.damping", -0.01, "rope.damping", "negative"),
    ("lever.length", 0.0, "lever.length", "positive"),
    ("lever.mass", -1.0, "lever.mass", "negative"),
    ("motion.initial_length", 0.0, "motion.initial_length", "positive"),
    ("motion.max_speed", 0.0, "motion.max_speed", "positive"),
    ("motion.acceleration", -1.0, "motion.acceleration", "positive"),
    ("gravity", 0.0, "gravity", "positive"),
    ("galerkin.modes", 0, "galerkin.modes", "positive integer"),
    ("galerkin.time_step", 0.0, "galerkin.time_step", "positive"),
    ("lumped.segment_length", 0.0, "lumped.segment_length", "positive"),
    ("output.dt", 0.0, "output.dt", "positive"),
    ("output.t_end", -1.0, "output.t_end", "positive"),
    ("output.field_points", -1, "output.field_points", "negative"),
    ("excitation.0.frequency", -0.5, "excitation[0].frequency", "negative"),
    # axial stiffness needs one value per rope
    ("rope.axial_stiffness", [4.894e8], "rope.axial_stiffness", "two values"),
    ("rope.axial_stiffness", 4.894e8, "rope.axial_stiffness", "two values"),
    ("rope.axial_stiffness", [1e8, 1e8, 1e8], "rope.axial_stiffness", "two values"),
    # travel that makes the length zero or negative (initial length 1 m)
    ("motion.travel", -1.0, "motion.travel", "positive"),
    ("motion.travel", -1500.0, "motion.travel", "positive"),
    # bad choices
    ("galerkin.basis", "foo", "galerkin.basis", "one of paper, enriched"),
    ("galerkin.damping_model", "viscous", "galerkin.damping_model", "one of"),
    ("motion.kind", "scurve", "motion.kind", "one of trapezoid"),
    ("lumped.backend", "adams", "lumped.backend", "one of"),
    ("validate.reference", "adams", "validate.reference", "one of"),
    # a misspelt kind used to be reported as "amplitude: unknown key"
    ("excitation.0.kind", "sinus", "excitation[0].kind", "one of"),
    # sine component counts
    ("excitation.0.amplitude", [0.01, 0.02], "excitation[0].amplitude", "one value"),
    ("excitation.0.frequency", [0.5, 1.0], "excitation[0].frequency", "same number"),
]


@pytest.mark.parametrize(
    "path, value, key, reason", BAD_EDITS, ids=[f"{p}={v!r}" for p, v, *_ in BAD_EDITS]
)
def test_bad_value_rejected(fig6_dict, path, value, key, reason):
    """Each bad edit of paper-fig6 raises a ScenarioError naming the key and the reason.

    Fails if the value is accepted (a solver would get it) or the error names another key.
    """
    with expect_error(key, reason):
        scenario_from_dict(edited(fig6_dict, path, value))


def test_error_is_a_hoist_error(fig6_dict):
    """ScenarioError is a HoistError (the CLI prints it without a traceback) and a ValueError."""
    with pytest.raises(HoistError) as info:
        scenario_from_dict(edited(fig6_dict, "conveyance.mass", -1.0))
    assert isinstance(info.value, ValueError)
    assert info.value.key == "conveyance.mass"
    assert "positive" in info.value.reason


def test_sines_kind_with_mismatched_lists(fig6_dict):
    """kind 'sines' needs amplitude, frequency and phase of equal length."""
    data = edited(
        fig6_dict,
        "excitation.0",
        {"kind": "sines", "amplitude": [0.01, 0.01], "frequency": [1.0, 2.0], "phase": [0.0]},
    )
    with expect_error("excitation[0].frequency", "same number"):
        scenario_from_dict(data)
    data["excitation"][0]["phase"] = [0.0, 1.0]
    assert scenario_from_dict(data).excitation[0].amplitude == (0.01, 0.01)


def test_only_one_excitation(fig6_dict):
    """Two ropes need two [[excitation]] tables."""
    data = copy.deepcopy(fig6_dict)
    data["excitation"] = data["excitation"][:1]
    with expect_error("excitation", "exactly two"):
        scenario_from_dict(data)


@pytest.mark.parametrize("index", [0, 1])
def test_excitation_amplitude_reaching_zero_length(fig6_dict, index):
    """Initial length 1 m and a 2 m pay-out amplitude: a rope length goes negative.

    Fails if only the travel, not l + e_i over the whole run, is checked.
    """
    data = edited(fig6_dict, f"excitation.{index}.amplitude", 2.0)
    data["excitation"][index]["phase"] = math.pi  # e_i < 0 from the start
    with expect_error(f"excitation[{index}]", "length reaches"):
        scenario_from_dict(data)


def test_small_amplitude_on_short_rope_accepted(fig6_dict):
    """0.5 m on a 1 m rope stays positive and is accepted (the check is not too strict)."""
    data = edited(fig6_dict, "excitation.1.amplitude", 0.5)
    assert scenario_from_dict(data).excitation[1].amplitude == (0.5,)


def test_zero_travel_needs_t_end(fig6_dict):
    """travel = 0 gives a zero-length run unless output.t_end is set."""
    data = edited(fig6_dict, "motion.travel", 0.0)
    with expect_error("output.t_end", "required"):
        scenario_from_dict(data)
    data["output"]["t_end"] = 10.0
    assert scenario_from_dict(data).t_end == 10.0


@pytest.mark.parametrize(
    "gate, key, reason",
    [
        ({"channel": "T1", "metric": "rel_l2", "max": 0.1}, "validate.gate[0].reason", "missing"),
        ({"channel": "T3", "metric": "rel_l2", "max": 0.1, "reason": "x"}, "channel", "one of"),
        ({"channel": "T1", "metric": "l2", "max": 0.1, "reason": "x"}, "metric", "one of"),
        ({"channel": "T1", "metric": "rel_l2", "reason": "x"}, "max", "exactly one"),
        ({"channel": "T1", "metric": "rel_l2", "max": 1, "min": 0, "reason": "x"}, "max", "one"),
        ({"channel": "T1", "metric": "rel_l2", "max": 1, "reason": "x", "y": 1}, "y", "unknown"),
    ],
)
def test_bad_gate(fig6_dict, gate, key, reason):
    """Gates name a known channel and metric, exactly one bound and a reason."""
    data = edited(fig6_dict, "validate.gate", [gate])
    if not key.startswith("validate"):
        key = f"validate.gate[0].{key}"
    with expect_error(key, reason):
        scenario_from_dict(data)


def test_good_gate_read(fig6_dict):
    """A well-formed gate is read into ValidateSettings.gates."""
    gate = {"channel": "T1", "metric": "rel_l2", "max": 0.05, "reason": "tension"}
    s = scenario_from_dict(edited(fig6_dict, "validate.gate", [gate]))
    assert s.validate.gates == (Gate("T1", "rel_l2", max=0.05, reason="tension", index=0),)


# --- bad input: TOML text edits --------------------------------------------------------


def sub(text: str, old: str, new: str) -> str:
    """Replace the single occurrence of ``old`` (guards against a silently unchanged text)."""
    assert text.count(old) == 1, old
    return text.replace(old, new)


# each row: a regex replaced exactly once in the paper-fig6 file, the key and the reason
TEXT_EDITS = [
    # a misspelt key used to be reported as the correct key missing, hiding the typo
    (r"density = 12\.6", "densty = 12.6", "rope.densty", "unknown key.*did you mean 'density'"),
    # [rop] is an unknown top-level key, not rope missing
    (r"\[rope\]", "[rop]", "rop", "unknown key.*did you mean 'rope'"),
    (r"^", 'colour = "red"\n', "colour", "unknown key"),
    # dropping the whole [motion] table says motion is missing
    (r"\[motion\][^\[]*", "", "motion", "missing"),
    # a TOML string is a wrong type
    (r"mass = 66500\.0", 'mass = "66500.0"', "conveyance.mass", "must be a number"),
    # the number of trial functions must be an integer
    (r"\[galerkin\]\nmodes = 10\n", "[galerkin]\nmodes = 10.0\n", "galerkin.modes", "integer"),
    # one EA per rope
    (r"\[4\.894e8, 4\.894e8\]", "[4.894e8]", "rope.axial_stiffness", "two values"),
    (r'basis = "paper"', 'basis = "foo"', "galerkin.basis", "one of paper, enriched.*'foo'"),
    # -1 m from 1 m makes the rope length zero
    (r"travel = 1500\.0", "travel = -1.0", "motion.travel", "must stay positive"),
    # 2 m on rope 2 (1 m initial length) drives its length below zero
    (r"amplitude = 0\.01\n", "amplitude = 2.0\n", "excitation[1]", "rope 2 length reaches"),
]


@pytest.mark.parametrize(
    "pattern, new, key, reason", TEXT_EDITS, ids=[f"{k}:{r[:20]}" for _, _, k, r in TEXT_EDITS]
)
def test_bad_text_rejected(tmp_path, fig6_text, pattern, new, key, reason):
    """Each edit of the paper-fig6 file raises a ScenarioError naming the key and the reason.

    Fails if the edit is accepted, or the error names another key (a typo reported as
    the correct key missing), or the reason changes.
    """
    text, count = re.subn(pattern, new, fig6_text)
    assert count == 1, f"{pattern!r} matched {count} times, not once"
    with expect_error(key, reason):
        load_text(tmp_path, text)


def table_excitation_text(fig6_text: str, file: str) -> str:
    old = 'kind = "sine"\namplitude = 0.01\nfrequency = 1.0\nphase = 0.0\n'
    return sub(fig6_text, old, f'kind = "table"\nfile = "{file}"\n')


def test_table_file_relative_to_the_scenario(tmp_path, fig6_text):
    """A relative table path is resolved against the TOML file's folder, not the cwd."""
    (tmp_path / "data").mkdir()
    (tmp_path / "data" / "e2.csv").write_text("t,e\n0,0\n1,0.01\n2,0\n")
    s = load_text(tmp_path, table_excitation_text(fig6_text, "data/e2.csv"))
    assert s.excitation[1].kind == "table"
    assert s.excitation[1].file == (tmp_path / "data" / "e2.csv").resolve()
    assert float(s.excitation[1].signal(1.0).position) == pytest.approx(0.01)


def test_missing_table_file(tmp_path, fig6_text):
    """A table file that does not exist is refused at load time, naming the key."""
    with expect_error("excitation[1].file", "not found"):
        load_text(tmp_path, table_excitation_text(fig6_text, "nope.csv"))


def test_table_not_monotonic(tmp_path, fig6_text):
    """A table whose t goes back is refused at load time (the spline would fail later)."""
    (tmp_path / "e.csv").write_text("t,e\n0,0\n2,0.01\n1,0\n")
    with expect_error("excitation[1].file", "strictly increasing"):
        load_text(tmp_path, table_excitation_text(fig6_text, "e.csv"))


def test_table_unparsable(tmp_path, fig6_text):
    """A table with text in a data row is refused with a parse error."""
    (tmp_path / "e.csv").write_text("t,e\n0,0\n1,zero\n")
    with expect_error("excitation[1].file", "cannot parse"):
        load_text(tmp_path, table_excitation_text(fig6_text, "e.csv"))


def test_table_kind_without_file(tmp_path, fig6_text):
    """kind = "table" without file says file is missing."""
    text = table_excitation_text(fig6_text, "x.csv").replace('file = "x.csv"\n', "")
    with expect_error("excitation[1].file", "missing"):
        load_text(tmp_path, text)


def test_unknown_preset():
    """A name that is neither a file nor a preset lists the presets."""
    with expect_error("scenario", "neither a file nor a preset.*paper-fig6"):
        load_scenario("paper-fig99")


def test_invalid_toml(tmp_path, fig6_text):
    """A TOML syntax error is a ScenarioError, not a raw TOMLDecodeError."""
    with pytest.raises(ScenarioError, match=r"\.toml: not valid TOML"):
        load_text(tmp_path, sub(fig6_text, "mass = 66500.0", "mass = 66 500.0"))
    with pytest.raises(ScenarioError, match=r"\.toml: not valid TOML"):
        load_text(tmp_path, fig6_text + "\n[rope]\ndensity = 1.0\n")  # duplicate table


def test_not_utf8(tmp_path, fig6_text):
    """A file that is not UTF-8 gives a ScenarioError (it used to be a UnicodeDecodeError)."""
    path = tmp_path / "latin1.toml"
    path.write_bytes(sub(fig6_text, "Fig. 6", "Fig. 6 \u00e9").encode("latin-1"))
    with pytest.raises(ScenarioError, match="latin1.toml: not valid TOML"):
        load_scenario(path)


def test_non_ascii_utf8_read(tmp_path, fig6_text):
    """UTF-8 text (here a description with 'mu' and a degree sign) is read whatever the locale."""
    s = load_text(tmp_path, sub(fig6_text, "equal ropes", "equal ropes, \u03bc 20 \u00b0C"))
    assert s.description.endswith("\u03bc 20 \u00b0C")


def test_file_loaded_like_preset(tmp_path, fig6_text):
    """Loading the preset file by path equals loading it by name."""
    assert load_text(tmp_path, fig6_text) == preset("paper-fig6")


def test_parsed_toml_matches_dict(fig6_text):
    """tomllib and the preset agree (guards the fig6_dict fixture itself)."""
    assert tomllib.loads(fig6_text)["conveyance"]["mass"] == 66500.0


def test_backend_defaults_leave_the_keys_the_file_set(tmp_path, fig6_text):
    """One rule, for a file's own backend and for --backend: the backend's dx, step and
    top segment apply to the [lumped] keys the file left out. Fails if --backend
    overrode a segment length the file set (the docs promise it does not)."""
    own = load_text(tmp_path, fig6_text + "\n[lumped]\nsegment_length = 2.0\n")
    switched = own.lumped.for_backend("pybullet")
    assert (switched.backend, switched.segment_length) == ("pybullet", 2.0)
    assert (switched.time_step, switched.top_segment) == (0.002, "exact")
    chosen = load_text(tmp_path, fig6_text + '\n[lumped]\nbackend = "pybullet"\n')
    assert (chosen.lumped.segment_length, chosen.lumped.top_segment) == (10.0, "exact")
    assert load_scenario("paper-fig6").lumped.for_backend("pybullet").segment_length == 10.0


EXACT = 'top_segment = "exact"\n'


@pytest.mark.parametrize(
    ("backend", "lumped", "step"),
    [
        # Exudyn: whole segments lose accuracy at 5 ms, the exact top span holds 0.5 %
        ("exudyn", "", 0.002),
        ("exudyn", EXACT, 0.005),
        ("exudyn", EXACT + "[lumped.exudyn]\nexact_time_step = 0.004\n", 0.004),
        # PyBullet: 2 m segments diverge at 5 ms, whole or exact
        ("pybullet", "", 0.002),
        ("pybullet", 'top_segment = "whole"\n', 0.002),
        ("pybullet", EXACT, 0.002),
        # a step the file sets always wins
        ("exudyn", EXACT + "time_step = 0.001\n", 0.001),
        ("exudyn", "time_step = 0.004\n", 0.004),
        ("pybullet", "time_step = 0.001\n", 0.001),
    ],
)
def test_default_step_follows_backend_and_top_segment(tmp_path, fig6_text, backend, lumped, step):
    """The step a file leaves out is its backend's for the top segment then chosen, on
    reading the file and on switching to the backend (--backend, the compared run) alike.
    Fails if the exact top's 5 ms leaked to whole segments or to PyBullet, or overrode
    a step the file set."""
    chosen = load_text(tmp_path, f'{fig6_text}\n[lumped]\nbackend = "{backend}"\n{lumped}')
    switched = load_text(tmp_path, f"{fig6_text}\n[lumped]\n{lumped}").lumped.for_backend(backend)
    assert chosen.lumped.time_step == switched.time_step == step


def test_switching_backends_keeps_no_step_of_the_other(tmp_path, fig6_text):
    """There and back: the exact top's step with Exudyn, PyBullet's own with PyBullet,
    and Exudyn's again on return."""
    exact = load_text(tmp_path, fig6_text + "\n[lumped]\n" + EXACT).lumped
    there = exact.for_backend("pybullet")
    assert (exact.time_step, there.time_step, there.for_backend("exudyn").time_step) == (
        0.005,
        0.002,
        0.005,
    )


def test_a_step_set_in_python_wins_like_a_files():
    """Scenario.replace counts as setting the key: an exact top at 2 ms built in Python
    and compared with --backend exudyn keeps its 2 ms, and PyBullet keeps its dx."""
    from hoist.core.overrides import compared_settings

    built = load_scenario("paper-fig6").replace(
        "lumped", top_segment="exact", time_step=0.002, segment_length=2.0
    )
    assert compared_settings(built, backend="exudyn").lumped.time_step == 0.002
    assert compared_settings(built, backend="pybullet").lumped.segment_length == 2.0
    assert built.lumped.for_backend("exudyn") == built.lumped


def test_replace_holds_the_resolved_step_when_only_the_top_segment_changes():
    """A sweep over lumped.top_segment varies that key and holds the others: the step
    resolved at reading stays (a whole chain at 2 ms made exact runs at 2 ms), so the
    cases differ by the top segment alone; a file or --backend resolves it afresh."""
    whole = load_scenario("paper-fig6")
    exact = whole.replace("lumped", top_segment="exact")
    assert exact.lumped.time_step == whole.lumped.time_step == 0.002
    assert exact.lumped.for_backend("exudyn").time_step == exact.lumped.exudyn.exact_time_step
