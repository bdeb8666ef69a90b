"""From columns to a TimeHistory: units, signs, shift, window, baselines and bad input."""

from __future__ import annotations

import numpy as np
import pytest

from hoist.core.errors import MappingError
from hoist.core.scenario import load_scenario
from hoist.reference import load_reference

DT = 0.01


@pytest.fixture
def scenario():
    """The paper's Fig. 6 case, 20 s of a 150 m lowering."""
    return load_scenario("paper-fig6").replace("motion", travel=150.0).replace("output", t_end=20.0)


def _csv(tmp_path, t, **columns):
    names = ["time", *columns]
    table = np.column_stack([t, *columns.values()])
    np.savetxt(tmp_path / "data.csv", table, delimiter=",", header=",".join(names), comments="")


def _one(write_mapping, time=None, **channel):
    return write_mapping(
        "data.csv", [{"channel": "u1", "column": "y", **channel}], time or {"column": "time"}
    )


def test_shift_and_window_drop_samples_with_a_note(tmp_path, write_mapping, scenario):
    t = np.arange(0.0, 25.0 + DT / 2, DT)  # the file starts 2 s before the motion
    _csv(tmp_path, t, y=np.sin(t))
    ref = load_reference(_one(write_mapping, {"column": "time", "shift": -2.0}), scenario)
    assert ref.t[0] == pytest.approx(0.0, abs=1e-12) and ref.t[-1] == pytest.approx(20.0)
    np.testing.assert_allclose(ref["u1"], np.sin(ref.t + 2.0), atol=1e-9)
    # 200 samples before t = 0 and 300 after 20 s
    assert ref.meta["rows_dropped"] == 500
    assert (
        "500 samples outside the scenario's 0 to 20 s dropped (200 before, 300 after)"
        in (ref.meta["notes"])
    )


def test_time_in_milliseconds(tmp_path, write_mapping):
    t = np.arange(0.0, 1.0, DT)
    _csv(tmp_path, t * 1e3, y=t)
    ref = load_reference(_one(write_mapping, {"column": "time", "unit": "ms"}))
    np.testing.assert_allclose(ref.t, t, atol=1e-15)


def test_baseline_initial_subtracts_the_first_sample_at_t_0(tmp_path, write_mapping):
    t = np.arange(-0.5, 1.0, DT)
    _csv(tmp_path, t, y=5.0 + t**2)
    ref = load_reference(_one(write_mapping, baseline="initial", unit="mm", offset=1.0))
    # (value in mm as m) + offset, less its value at t = 0
    np.testing.assert_allclose(ref["u1"], 1e-3 * ref.t**2, atol=1e-15)


def test_quasi_static_baseline_recovers_the_dynamic_displacement(tmp_path, write_mapping, scenario):
    """An absolute Y-up position in mm, built from a known u, gives u back."""
    t = np.arange(0.0, 20.0 + DT / 2, DT)
    u = 2e-3 * np.sin(2 * np.pi * 0.7 * t) * (1 - np.exp(-t))
    length = scenario.rope_kinematics(0, t).position
    stretch = (
        scenario.gravity
        * (0.5 * scenario.suspended_mass * length + 0.5 * scenario.rope.density * length**2)
        / scenario.rope.axial_stiffness[0]
    )
    origin = 1234.5  # m: the sheave's height in the file's frame
    y_mm = 1e3 * (origin - (length + stretch + u))
    _csv(tmp_path, t, y=y_mm)
    mapping = _one(write_mapping, baseline="quasi-static", unit="mm", scale=-1.0)
    ref = load_reference(mapping, scenario)
    np.testing.assert_allclose(ref["u1"], u, atol=1e-9)  # 1 um of a 2 mm response
    # a 150 m lowering moves the end by 150 m: the baseline took it all out
    assert np.ptp(y_mm) > 1e5
    with pytest.raises(MappingError, match=r"channel\[0\].baseline.*needs the scenario"):
        load_reference(mapping)


def test_quasi_static_baseline_is_refused_for_a_total_quantity(tmp_path, write_mapping):
    _csv(tmp_path, np.arange(3.0), y=np.zeros(3))
    mapping = write_mapping(
        "data.csv",
        [{"channel": "T1", "column": "y", "baseline": "quasi-static"}],
        {"column": "time"},
    )
    with pytest.raises(MappingError, match=r"channel\[0\].baseline'.*T1 is a total quantity"):
        load_reference(mapping)


@pytest.mark.parametrize(
    ("channel", "time", "t", "y", "message"),
    [
        (
            {"unit": "kN"},
            None,
            np.arange(5.0),
            np.zeros(5),
            "key 'reference.channel[0].unit': unit 'kN' is a force; channel u1 is a length",
        ),
        (
            {"unit": "furlongz"},
            None,
            np.arange(5.0),
            np.zeros(5),
            "key 'reference.channel[0].unit': unknown unit 'furlongz'",
        ),
        # issue 28: pint evaluates a unit; these were internal errors (exit 1) or took 10 s
        (
            {"unit": '__import__("os")'},
            None,
            np.arange(5.0),
            np.zeros(5),
            "key 'reference.channel[0].unit': unknown unit '__import__(\"os\")'",
        ),
        (
            {"unit": "1/0*m"},
            None,
            np.arange(5.0),
            np.zeros(5),
            "key 'reference.channel[0].unit': unknown unit '1/0*m'",
        ),
        (
            {"unit": "m" * 40_000},
            None,
            np.arange(5.0),
            np.zeros(5),
            "key 'reference.channel[0].unit': unit 'mmmmmmmmmmmmmmmmmmmm...' is 40000 "
            "characters long; at most 64",
        ),
        (
            {},
            None,
            np.array([0.0, 0.1, 0.2, 0.2, 0.3]),
            np.zeros(5),
            "key 'reference.time.column': time must be strictly increasing: data row 4 "
            "has t = 0.2 s after t = 0.2 s (a restarted run repeats times: keep one run)",
        ),
        (
            {},
            None,
            np.arange(5.0),
            np.array([0.0, 1.0, np.nan, 0.0, 0.0]),
            "key 'reference.channel[0].column': NaN in data row 3 (t = 2 s)",
        ),
        (
            {},
            None,
            np.r_[np.arange(0.0, 1.0, 0.01), 1.2],
            np.zeros(101),
            "key 'reference.time.column': a gap of 0.21 s after t = 0.99 s (data row "
            "100): more than 10 output steps of 0.01 s",
        ),
        (
            {},
            {"column": "time", "shift": -100.0},
            np.arange(5.0),
            np.zeros(5),
            "key 'reference.time.shift': no overlap with the scenario's 0 to 20 s: the "
            "file holds -100 to -96 s after the shift",
        ),
        (
            {},
            {"column": "time", "unit": "m"},
            np.arange(5.0),
            np.zeros(5),
            "key 'reference.time.unit': unit 'm' is a length; the time is a time",
        ),
    ],
)
def test_bad_input_is_one_line_naming_the_key(
    tmp_path, write_mapping, scenario, channel, time, t, y, message
):
    _csv(tmp_path, t, y=y)
    mapping = _one(write_mapping, time, **channel)
    with pytest.raises(MappingError) as err:
        load_reference(mapping, scenario)
    assert str(err.value) == f"{mapping}: {message}"  # the file, the key, the reason


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (
            {"file": "missing.csv"},
            "key 'reference.file': file not found",
        ),
        (
            {"file": "data.dat"},
            "key 'reference.format': cannot tell the format of 'data.dat'",
        ),
        (
            {"channel": [{"channel": "u1", "column": "y"}, {"channel": "u1", "column": "time"}]},
            "key 'reference.channel[1].channel': channel u1 is mapped twice",
        ),
        (
            {"channel": [{"channel": "u1", "column": "y", "index": 0}]},
            "key 'reference.channel[0].index': only format matlab reads an index",
        ),
        (
            {"channel": [{"channel": "u9", "column": "y"}]},
            "key 'reference.channel[0].channel': must be one of u1, u2",
        ),
        (
            {"uncertainty": {"u2": 1e-3}},
            "key 'reference.uncertainty.u2': channel u2 is not mapped",
        ),
        ({"colour": "red"}, "key 'reference.colour': unknown key"),
    ],
)
def test_bad_mapping_keys_are_refused_before_reading(tmp_path, write_mapping, edit, message):
    _csv(tmp_path, np.arange(3.0), y=np.zeros(3))
    (tmp_path / "data.dat").write_text("")
    keys = {"file": "data.csv", "channel": [{"channel": "u1", "column": "y"}], **edit}
    path = write_mapping(keys.pop("file"), keys.pop("channel"), {"column": "time"}, **keys)
    with pytest.raises(MappingError) as err:
        load_reference(path)
    assert str(err.value).startswith(f"{path}: {message}")


def test_uncertainty_is_kept_per_channel_and_its_absence_said(tmp_path, write_mapping):
    _csv(tmp_path, np.arange(3.0), y=np.zeros(3))
    with_u = load_reference(
        write_mapping(
            "data.csv",
            [{"channel": "u1", "column": "y"}],
            {"column": "time"},
            uncertainty={"u1": 5e-4},
        )
    )
    assert with_u.meta["uncertainty"] == {"u1": 5e-4}
    without = load_reference(_one(write_mapping))
    assert without.meta["uncertainty"] == {"u1": 0.0}
    assert "no uncertainty given: the data are taken as exact" in without.meta["notes"]


def test_saved_reference_loads_back_with_only_its_channels(tmp_path, write_mapping):
    from hoist.core.results import TimeHistory

    _csv(tmp_path, np.arange(0.0, 1.0, DT), y=np.ones(100))
    ref = load_reference(_one(write_mapping, unit="mm"))
    back = TimeHistory.load(ref.save(tmp_path / "ref.csv"))
    assert list(back.channels) == ["u1"] and back.meta["source"] == "data.csv"
    np.testing.assert_array_equal(back["u1"], 1e-3)


def test_a_stored_model_result_becomes_a_reference_named_after_its_file(tmp_path):
    from hoist.core.channels import CHANNELS
    from hoist.core.results import TimeHistory
    from hoist.reference import as_reference

    t = np.arange(0.0, 1.0, DT)
    channels = {name: np.sin(t + k) for k, name in enumerate(CHANNELS)}
    TimeHistory(t, channels, {"model": "lumped"}).save(tmp_path / "rig-run.csv")
    ref = as_reference(tmp_path / "rig-run.csv")
    assert ref.meta["model"] == "reference" and ref.meta["source_model"] == "lumped"
    assert ref.meta["name"] == "rig-run" and list(ref.channels) == list(CHANNELS)


@pytest.mark.parametrize(
    ("channel", "y", "key", "step"),
    [
        ({"scale": 1e308}, 10.0, "scale", "the scale"),
        ({"offset": 1.7e308}, 1e308, "offset", "the offset"),
        ({"unit": "km"}, 1e306, "unit", "the unit conversion"),
    ],
)
def test_values_beyond_a_float_are_refused_naming_the_key(
    tmp_path, write_mapping, channel, y, key, step
):
    """`scale = 1e308` wrote inf into an imported result with exit 0."""
    _csv(tmp_path, np.arange(0.0, 1.0, DT), y=np.full(100, y))
    mapping = _one(write_mapping, **channel)
    with pytest.raises(MappingError) as err:
        load_reference(mapping)
    assert str(err.value).startswith(
        f"{mapping}: key 'reference.channel[0].{key}': not finite after {step}"
    )
    assert "data row 1 (t = 0 s)" in str(err.value)
