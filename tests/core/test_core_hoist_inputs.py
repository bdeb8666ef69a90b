"""Real hoist inputs: the jerk-limited s-curve, drive logs, head-sheave excitation, rope
safety numbers and their scenario keys."""

import dataclasses

import numpy as np
import pytest

from hoist.core.criteria import rope_safety
from hoist.core.motion import DriveLog, SCurveProfile, SheaveExcitation, TrapezoidProfile
from hoist.core.scenario import Criteria, Excitation, load_scenario

PAPER_S = SCurveProfile(1.0, 1500.0, 10.0, 1.0, 1.0)


def central(f, t, h):
    return (f(t + h) - f(t - h)) / (2.0 * h)


def boundaries(profile):
    return np.array([p.start for p in profile.phases] + [profile.duration])


# --- s-curve -------------------------------------------------------------------------


def test_s_curve_seven_phases_closed_form():
    """a = 1 m/s^2, J = 1 m/s^3, 10 m/s, 1500 m: t_j = a / J = 1 s, constant acceleration
    v / a - a / J = 9 s, each half covers v (2 t_j + t_a) / 2 = 55 m, cruise 1390 / 10 =
    139 s, 161 s in all; l after the first jerk phase J t_j^3 / 6.

    Fails if a phase duration, the distance of a half or a polynomial piece is wrong.
    """
    spans = [(p.name, p.end - p.start) for p in PAPER_S.phases]
    assert [d for _, d in spans] == pytest.approx([1, 9, 1, 139, 1, 9, 1])
    assert spans[3][0] == "cruise"
    assert PAPER_S.duration == pytest.approx(161.0)
    k = PAPER_S(np.array([1.0, 10.0, 11.0, 150.0, 161.0, 170.0]))
    np.testing.assert_allclose(
        k.position - 1.0, [1 / 6, 1 / 6 + 0.5 * 9 + 0.5 * 81, 55.0, 1445.0, 1500.0, 1500.0]
    )
    np.testing.assert_allclose(k.velocity, [0.5, 9.5, 10.0, 10.0, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(k.acceleration, [1.0, 1.0, 0.0, 0.0, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(PAPER_S.jerk_at(np.array([0.5, 5.0, 10.5, 150.5, 160.5])),
                               [1, 0, -1, -1, 1])  # fmt: skip


@pytest.mark.parametrize(
    "profile, phases, peak_speed, peak_accel",
    [
        # max_speed 0.5 < a^2 / J = 1: no constant acceleration, peak sqrt(v J)
        (SCurveProfile(10.0, 500.0, 0.5, 1.0, 1.0), 5, 0.5, np.sqrt(0.5)),
        # travel 50 m < 2 x 66 m needs v^2 / a + v a / J = d: v = (sqrt(201) - 1) / 2
        (SCurveProfile(10.0, 50.0, 10.0, 1.0, 1.0), 6, (np.sqrt(201.0) - 1.0) / 2.0, 1.0),
        # travel 1 m < 2 a^3 / J^2 = 2 m: v^(3/2) = d sqrt(J) / 2, four jerk phases only
        (SCurveProfile(10.0, 1.0, 10.0, 1.0, 1.0), 4, 0.5 ** (2 / 3), np.sqrt(0.5 ** (2 / 3))),
        # hoisting up, J = 0.5: t_j = 2 s, cruise (400 - 2 x 50) / 10 = 30 s
        (SCurveProfile(500.0, -400.0, 10.0, 1.0, 0.5), 7, 10.0, 1.0),
    ],
)
def test_s_curve_reductions(profile, phases, peak_speed, peak_accel):
    """The short cases drop phases and solve for the peaks (closed forms in the ids); the
    profile still covers the travel, stays continuous and its rates are its derivatives.

    Fails if a reduction picks the wrong branch or its peak speed, or a piece is not the
    derivative of the one before.
    """
    assert len(profile.phases) == phases
    assert profile.peak_speed == pytest.approx(peak_speed, rel=1e-12)
    assert profile.peak_acceleration == pytest.approx(peak_accel, rel=1e-12)
    edges = boundaries(profile)
    k = profile(np.array([0.0, profile.duration]))
    assert k.position[1] - k.position[0] == pytest.approx(profile.travel, rel=1e-12)
    # continuity of l, v and a across every phase boundary
    for side in (profile(edges - 1e-9), profile(edges + 1e-9)):
        mid = profile(edges)
        for a, b in zip(dataclasses.astuple(side), dataclasses.astuple(mid), strict=True):
            np.testing.assert_allclose(a, b, atol=1e-8)
    t = np.linspace(0.0, profile.duration, 2001)
    h = 1e-5
    np.testing.assert_allclose(
        central(lambda x: profile(x).position, t, h), profile(t).velocity, atol=1e-7
    )
    # the acceleration has kinks where the jerk jumps: differences of v straddling one
    # are off by O(J h)
    away = np.all(np.abs(t[:, None] - edges[None, :]) > 2 * h, axis=1)
    np.testing.assert_allclose(
        central(lambda x: profile(x).velocity, t[away], h),
        profile(t[away]).acceleration,
        atol=1e-7,
    )
    np.testing.assert_allclose(
        central(lambda x: profile(x).acceleration, t[away], h),
        profile.jerk_at(t[away]),
        atol=1e-6,
    )
    assert np.abs(profile(t).velocity).max() == pytest.approx(peak_speed, rel=1e-3)


def test_s_curve_tends_to_the_trapezoid_at_first_order_in_one_over_jerk():
    """As J grows the s-curve becomes the trapezoid of the same a and v: it starts t_j / 2
    later (the duration is v / a + a / J + d / v), so the distance is first order in 1/J.

    Fails if the pieces do not reduce to the trapezoid or the duration formula is wrong.
    """
    trapezoid = TrapezoidProfile(1.0, 500.0, 10.0, 1.0)
    jerks = np.array([10.0, 100.0, 1000.0])
    errors = []
    for jerk in jerks:
        s = SCurveProfile(1.0, 500.0, 10.0, 1.0, jerk)
        assert s.duration == pytest.approx(10.0 + 1.0 / jerk + 50.0)
        t = np.linspace(0.0, s.duration, 20001)
        errors.append(np.abs(s(t).position - trapezoid(t).position).max())
    slope = np.polyfit(np.log(jerks), np.log(errors), 1)[0]
    assert slope == pytest.approx(-1.0, abs=0.05)


# --- drive log -----------------------------------------------------------------------


def sampled_log(profile, rate=100.0, quantum=1e-3, start=1000.0):
    """The profile logged at ``rate`` Hz with lengths rounded to ``quantum`` m."""
    t = np.arange(0.0, profile.duration + 0.5 / rate, 1.0 / rate)
    k = profile(t)
    return t + start, np.round(k.position / quantum) * quantum, k.velocity


def test_drive_log_recovers_a_quantised_s_curve():
    """A 200 m s-curve logged at 100 Hz with 1 mm steps: the default 0.1 s smoothing
    gives back the speed within 2 cm/s and the acceleration within 0.1 m/s^2 (the jerk
    corners rounded over about tau), while the interpolating spline (0 s) turns the 1 mm
    steps into accelerations of tens of m/s^2. The log's clock starts at 1000 s.

    Fails if the smoothing does not act, acts on the wrong scale, or the clock shift or
    the held end is wrong.
    """
    profile = SCurveProfile(10.0, 200.0, 8.0, 1.0, 1.0)
    t, length, _ = sampled_log(profile)
    exact = profile(t - 1000.0)
    smooth = DriveLog(None, tuple(t), tuple(length), (), 0.1)
    driven = smooth(t - 1000.0)
    assert smooth.duration == pytest.approx(profile.duration)
    assert np.abs(driven.position - exact.position).max() < 3e-3
    assert np.abs(driven.velocity - exact.velocity).max() < 0.02
    assert np.abs(driven.acceleration - exact.acceleration).max() < 0.1
    raw = DriveLog(None, tuple(t), tuple(length), (), 0.0)
    assert raw.peak_acceleration > 10.0
    summary = smooth.summary()
    assert summary["length_deviation_max_m"] < 3e-3 and summary["log_samples"] == len(t)
    held = smooth(np.array([profile.duration + 5.0]))
    assert float(held.position[0]) == pytest.approx(210.0, abs=3e-3)
    assert float(held.velocity[0]) == 0.0 == float(held.acceleration[0])


@pytest.mark.parametrize("tau", [0.1, 0.3, 0.6])
def test_drive_log_smoothing_gain(tau):
    """The spline passes l = 0.1 sin(omega t) with the gain 1 / (1 + (omega tau)^4) away
    from the log's ends (0.5 Hz, evenly spaced 10 ms samples).

    Fails if ``smoothing`` is not the time scale tau its help text states.
    """
    omega = np.pi
    t = np.arange(0.0, 200.0, 0.01)
    log = DriveLog(None, tuple(t), tuple(100.0 + 0.1 * np.sin(omega * t)), (), tau)
    middle = t[(t > 50.0) & (t < 150.0)]
    gain = np.abs(log(middle).position - 100.0).max() / 0.1
    assert gain == pytest.approx(1.0 / (1.0 + (omega * tau) ** 4), rel=2e-3)


def test_drive_log_with_speed_uses_it():
    """A coarse position encoder (1 cm steps) beside an exact speed log: away from the
    log's ends (2 s) the driven speed follows the speed column within 3 mm/s, less than
    half the error of the lengths alone, and the lengths still set the travel.

    Fails if the speed column is ignored or the start length is not fitted to the lengths.
    """
    profile = SCurveProfile(10.0, 200.0, 8.0, 1.0, 1.0)
    t, length, speed = sampled_log(profile, quantum=0.01)
    exact = profile(t - 1000.0)
    inner = (t - 1000.0 > 2.0) & (t - 1000.0 < profile.duration - 2.0)
    errors = []
    for logged in (tuple(speed), ()):
        log = DriveLog(None, tuple(t), tuple(length), logged, 0.1)
        driven = log(t - 1000.0)
        errors.append(np.abs(driven.velocity - exact.velocity)[inner].max())
        assert np.abs(driven.position - exact.position).max() < 0.01
    assert errors[0] < 3e-3 and errors[0] < 0.5 * errors[1]


# --- sheave excitation ---------------------------------------------------------------


def test_sheave_rates_are_the_derivatives_of_its_pay_out():
    """Two components (orders 1 and 3) on an s-curve travel: de/dt and d2e/dt2 equal
    central differences of e(t) and de/dt; its frequency is order v / (2 pi R).

    Fails on a wrong chain rule (the a / R term of the second derivative) or a wrong angle.
    """
    travel = SCurveProfile(10.0, 300.0, 8.0, 1.0, 1.0)
    sheave = SheaveExcitation(2.0, (0.003, 0.001), (1, 3), (0.2, -1.0), travel)
    t = np.linspace(0.0, travel.duration, 3001)
    h = 1e-5
    k = sheave(t)
    np.testing.assert_allclose(central(lambda x: sheave(x).position, t, h), k.velocity, atol=1e-9)
    np.testing.assert_allclose(
        central(lambda x: sheave(x).velocity, t, h), k.acceleration, atol=1e-7
    )
    theta = (travel(t).position - 10.0) / 2.0
    np.testing.assert_allclose(
        k.position, 0.003 * np.sin(theta + 0.2) + 0.001 * np.sin(3 * theta - 1.0), atol=1e-15
    )
    np.testing.assert_allclose(
        sheave.frequency(t), np.outer(travel(t).velocity, [1, 3]) / (4.0 * np.pi), rtol=1e-14
    )


def write_linear_log(tmp_path, speed=6.0, start=20.0, duration=5.0):
    t = np.arange(0.0, duration + 1e-9, 0.01)
    path = tmp_path / "log.csv"
    path.write_text(
        "t,l\n" + "\n".join(f"{float(a)!r},{float(start + speed * a)!r}" for a in t) + "\n"
    )
    return path


def test_constant_speed_sheave_is_the_sine_of_frequency_v_over_2_pi_r(tmp_path):
    """At a constant 6 m/s (a drive log of l = 20 + 6 t, the interpolating spline exact to
    1e-14 m) the sheave of radius 1.5 m and
    order 2 is the sine of frequency 2 x 6 / (2 pi 1.5) Hz with the same phase; the
    Galerkin model's response to the two agrees to round-off.

    Fails if the sheave angle, the order or the phase enter differently from a sine.
    """
    from hoist.galerkin import simulate

    base = load_scenario("paper-fig6").replace(
        "motion", kind="table", file=write_linear_log(tmp_path), smoothing=0.0
    )
    base = base.replace("galerkin", basis="enriched", damping_model="material")
    sheave = Excitation("sheave", radius=1.5, eccentricity=(0.002,), order=(2,), phase=(0.3,))
    f = 2 * 6.0 / (2 * np.pi * 1.5)
    sine = Excitation("sine", (0.002,), (f,), (0.3,))
    with_sheave = base.replace(None, excitation=(sheave, dataclasses.replace(sheave, index=1)))
    with_sine = base.replace(None, excitation=(sine, dataclasses.replace(sine, index=1)))
    t = with_sheave.times()
    a, b = (s.head_excitation(0, t) for s in (with_sheave, with_sine))
    for x, y in zip(dataclasses.astuple(a), dataclasses.astuple(b), strict=True):
        np.testing.assert_allclose(x, y, rtol=0, atol=1e-10 * np.abs(y).max())
    np.testing.assert_allclose(with_sheave.excitation[0].frequency_curves(t), f, rtol=1e-12)
    ra, rb = simulate(with_sheave), simulate(with_sine)
    for name in ("u1", "u2", "ac", "Ttop1"):
        scale = np.abs(rb[name]).max()
        np.testing.assert_allclose(ra[name], rb[name], rtol=0, atol=1e-9 * scale)


# --- rope safety ---------------------------------------------------------------------


def static_hang():
    """paper-fig6 hanging still at 100 m for 1 s, no excitation, breaking load 3.2 / 3.0 MN."""
    s = load_scenario("paper-fig6").replace("output", t_end=1.0)
    s = s.replace("motion", initial_length=100.0, travel=0.0)
    none = Excitation("none")
    s = s.replace(None, excitation=(none, dataclasses.replace(none, index=1)))
    s = s.replace("rope", breaking_load=(3.2e6, 3.0e6))
    return s.replace("galerkin", basis="enriched", damping_model="material")


@pytest.mark.parametrize(
    "model, dynamic",
    # the whole-segment 1 m chain hangs 101 segments below its sheave bushing at 100 m:
    # one segment's weight (124 N, 3.7e-4) above the continuum
    [
        ("galerkin", 1e-9),
        pytest.param("lumped", 12.6 * 9.81 / 338548.005, marks=pytest.mark.exudyn),
    ],
)
def test_safety_numbers_of_a_static_hang(model, dynamic):
    """Hanging still, each rope carries (M / 2 + rho l) g = (33250.5 + 1260) x 9.81 N =
    338548.0 N at its sheave and (M / 2) g = 326187.4 N at the lever: safety factors
    3.2e6 / 338548.0 = 9.4521 and 3.0e6 / 338548.0 = 8.8614, static and dynamic alike
    (the lumped chain within its own discretisation), dynamic factor 1.

    Fails if the static tension, the breaking load per rope or the slack margin is
    taken from the wrong end or mass.
    """
    from hoist.core.models import model as get_model

    result = get_model(model).simulate(static_hang())
    top = (33250.5 + 12.6 * 100.0) * 9.81
    numbers = result.meta["criteria"]["ropes"]
    for rope, breaking in zip(numbers, (3.2e6, 3.0e6), strict=True):
        assert rope["max_static_tension_N"] == pytest.approx(top, rel=1e-12)
        assert rope["static_safety_factor"] == pytest.approx(breaking / top, rel=1e-12)
        assert rope["safety_factor"] == pytest.approx(breaking / top, rel=1.01 * dynamic)
        assert rope["dynamic_factor"] == pytest.approx(1.0, abs=1.01 * dynamic)
        assert rope["min_tension_N"] == pytest.approx(33250.5 * 9.81, rel=1e-9)
        assert rope["min_tension_where"] == "lever"
    assert result.meta["criteria"]["violations"] == []
    assert result.meta["motion"]["phases"] == []


def test_violated_criteria_are_named():
    """Limits just past the static hang's numbers: each is reported once per rope with its
    key; limits just inside it pass.

    Fails if a criterion compares the wrong way or is checked on the wrong number.
    """
    from hoist.galerkin import simulate

    scenario = static_hang()
    result = simulate(scenario)
    failing = Criteria(min_safety_factor=9.0, max_dynamic_factor=0.999, min_tension=4e5)
    found = rope_safety(scenario.replace(None, criteria=failing), result)["violations"]
    assert len(found) == 2 + 2 + 2  # rope 2 (8.86) is below 9 statically and dynamically
    assert sum("criteria.min_safety_factor" in f for f in found) == 2
    assert all(f.startswith("rope 2") for f in found if "safety" in f)
    assert sum("criteria.max_dynamic_factor" in f for f in found) == 2
    assert sum("criteria.min_tension" in f and "lever" in f for f in found) == 2
    passing = Criteria(min_safety_factor=8.8, max_dynamic_factor=1.001, min_tension=3.2e5)
    outcome = rope_safety(scenario.replace(None, criteria=passing), result)
    assert outcome["violations"] == [] and outcome["limits"]["min_safety_factor"] == 8.8


# --- both models on the new inputs ---------------------------------------------------


@pytest.mark.exudyn
def test_models_agree_on_an_s_curve_with_sheaves():
    """8 m to 40 m on an s-curve (4 m/s, 1 m/s^2, 2 m/s^3) with order-1 and -2 sheaves of
    radius 0.8 m: the converged Galerkin model and the 1 m Exudyn chain agree as on the
    trapezoid CI shafts (rel. L2 of u1, u2 below 3 %, correlation above 0.999).

    Fails if either model takes the new travel or the sheave pay-out differently.
    """
    from hoist.galerkin import simulate as galerkin
    from hoist.lumped import simulate as lumped

    s = load_scenario("paper-fig6").replace(
        "motion", kind="s-curve", initial_length=8.0, travel=32.0, max_speed=4.0, jerk=2.0
    )
    e1 = Excitation("sheave", radius=0.8, eccentricity=(0.002, 0.001), order=(1, 2))
    e2 = Excitation("sheave", radius=0.8, eccentricity=(0.002,), phase=(1.0,), index=1)
    s = s.replace(None, excitation=(e1, e2)).replace(
        "galerkin", basis="enriched", damping_model="material"
    )
    a, b = galerkin(s), lumped(s)
    window = a.t > 1.0
    for name in ("u1", "u2"):
        x, y = a[name][window], b[name][window]
        assert np.linalg.norm(x - y) / np.linalg.norm(x) < 0.03
        assert np.corrcoef(x, y)[0, 1] > 0.999
    assert a.meta["motion"]["kind"] == b.meta["motion"]["kind"] == "s-curve"


# --- every new key's bad values: one line naming the key, exit 2 ---------------------

S_CURVE = """
[motion]
kind = "s-curve"
initial_length = 8.0
travel = 142.0
max_speed = 8.0
acceleration = 1.0
jerk = 1.0
"""
LOG = '\n[motion]\nkind = "table"\nfile = "log.csv"\n'
SHEAVE = """
[[excitation]]
kind = "sheave"
radius = 1.5
eccentricity = [0.002, 0.001]
order = [2, 3]

[[excitation]]
kind = "none"
"""
GOOD_LOG = "t,l\n0,10\n1,10.5\n2,12\n3,13.5\n4,14\n"


def scenario_text(fig6_text, motion=S_CURVE, excitation=SHEAVE, extra=""):
    """paper-fig6 with its [motion] and [[excitation]] tables swapped and ``extra`` added."""
    head = fig6_text[: fig6_text.index("[motion]")]
    tail = fig6_text[fig6_text.index("[galerkin]") :]
    return head + motion + excitation + extra + "\n" + tail


def refused(text, key, reason, tmp_path, capsys):
    """``hoist scenario`` on ``text`` exits 2 with one line naming ``key`` and ``reason``."""
    from hoist.cli import main

    path = tmp_path / "s.toml"
    path.write_text(text)
    assert main(["scenario", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert f"'{key}'" in err and reason in err and len(err.splitlines()) == 1, err


def without(text, line):
    assert line in text
    return text.replace(line + "\n", "")


@pytest.mark.parametrize(
    "edit, log, key, reason",
    [
        (lambda m: m.replace("jerk = 1.0", "jerk = 0.0"), None, "motion.jerk", "positive"),
        (lambda m: m.replace("jerk = 1.0", 'jerk = "fast"'), None, "motion.jerk", "number"),
        (lambda m: without(m, "jerk = 1.0"), None, "motion.jerk", "missing"),
        (lambda m: without(m, "max_speed = 8.0"), None, "motion.max_speed", "missing"),
        (lambda m: m + "smoothing = 0.1\n", None, "motion.smoothing", "unknown key"),
        (lambda m: LOG, None, "motion.file", "file not found"),
        (lambda m: without(LOG, 'file = "log.csv"'), GOOD_LOG, "motion.file", "missing"),
        (lambda m: LOG + "smoothing = -0.1\n", GOOD_LOG, "motion.smoothing", "negative"),
        (lambda m: LOG + "travel = 5.0\n", GOOD_LOG, "motion.travel", "unknown key"),
        (lambda m: LOG, "t,l\n0,10\n1,11\n1,12\n", "motion.file", "line 4: t is not strictly"),
        (lambda m: LOG, "t,l\n0,10\n1,nan\n2,12\n", "motion.file", "line 3: contains non-finite"),
        (lambda m: LOG, "t,l\n0,10\n1,x\n", "motion.file", "line 3"),
        (lambda m: LOG, "t,l\n0,10\n", "motion.file", "two rows of 2 or 3 columns"),
        (lambda m: LOG, "t\n0\n1\n", "motion.file", "two rows of 2 or 3 columns"),
        (lambda m: LOG, GOOD_LOG.replace("0,10", "0,-5"), "motion.file", "positive"),
        (lambda m: LOG, "t,l\n0,10\n1,11\n2,12\n", "motion.file", "at least 5 rows"),
        # issue 28: was "t is not strictly increasing" (0,0;500 read as t = 0, l = 0, v = 500)
        (lambda m: LOG, "t;l\n0,0;500\n0,5;501\n1,0;502\n", "motion.file", "a decimal comma?"),
    ],
)
def test_bad_motion_is_one_line_exit_2(
    edit, log, key, reason, fig6_text, tmp_path, capsys, monkeypatch
):
    """Each bad [motion] value of the new kinds: exit 2, one line naming key and reason."""
    monkeypatch.chdir(tmp_path)
    if log is not None:
        (tmp_path / "log.csv").write_text(log)
    refused(scenario_text(fig6_text, motion=edit(S_CURVE)), key, reason, tmp_path, capsys)


@pytest.mark.parametrize(
    "old, new, key, reason",
    [
        ("radius = 1.5\n", "", "radius", "missing"),
        ("radius = 1.5", "radius = 0.0", "radius", "positive"),
        ("eccentricity = [0.002, 0.001]\n", "", "eccentricity", "missing"),
        ("order = [2, 3]", "order = [2]", "order", "one value per"),
        ("order = [2, 3]", "order = [0, 3]", "order", "positive"),
        ("order = [2, 3]", "order = [1.5, 3]", "order", "integers"),
        ("order = [2, 3]", "order = [2, 3]\nphase = [0.1]", "phase", "one value per"),
        ("radius = 1.5", "radius = 0.003", "eccentricity", "below the radius"),
        ("order = [2, 3]", "order = [2, 3]\nfrequency = 1.0", "frequency", "unknown key"),
        ("order = [2, 3]", "order = [2, 3]\ncolour = 1", "colour", "unknown key"),
        (
            "eccentricity = [0.002, 0.001]\norder = [2, 3]",
            "eccentricity = []\norder = []",
            "eccentricity",
            "needs at least one component",
        ),
    ],
)
def test_bad_sheave_is_one_line_exit_2(old, new, key, reason, fig6_text, tmp_path, capsys):
    """Each bad [[excitation]] "sheave" value: exit 2, one line naming key and reason."""
    assert old in SHEAVE
    text = scenario_text(fig6_text, excitation=SHEAVE.replace(old, new, 1))
    refused(text, f"excitation[0].{key}", reason, tmp_path, capsys)


@pytest.mark.parametrize(
    "extra, key, reason",
    [
        ("[criteria]\nmin_safety_factor = 7.0\n", "criteria.min_safety_factor", "breaking_load"),
        ("[criteria]\nmax_dynamic_factor = -1.0\n", "criteria.max_dynamic_factor", "positive"),
        ('[criteria]\nmin_tension = "some"\n', "criteria.min_tension", "number"),
        ("[criteria]\nsafety = 7.0\n", "criteria.safety", "unknown key"),
        ("[validity]\nmax_acceleration = 0.0\n", "validity.max_acceleration", "positive"),
    ],
)
def test_bad_criteria_are_one_line_exit_2(extra, key, reason, fig6_text, tmp_path, capsys):
    """Each bad [criteria] / [validity] value: exit 2, one line naming key and reason."""
    refused(scenario_text(fig6_text, extra="\n" + extra), key, reason, tmp_path, capsys)


@pytest.mark.parametrize(
    "value, key, reason",
    [
        ("3.0e6", "rope.breaking_load", "two values"),
        ("[3.0e6, -1.0]", "rope.breaking_load[1]", "positive"),
    ],
)
def test_bad_breaking_load_is_one_line_exit_2(value, key, reason, fig6_text, tmp_path, capsys):
    text = scenario_text(fig6_text).replace(
        "[conveyance]", f"breaking_load = {value}\n\n[conveyance]"
    )
    refused(text, key, reason, tmp_path, capsys)


def test_sheave_frequency_beyond_the_step_is_refused(fig6_text, tmp_path, capsys):
    """Order 60 at 8 m/s on a 1.5 m sheave peaks at 50.9 Hz, above 0.1 of the Nyquist
    frequency of the 2 ms lumped step (25 Hz): refused before the run, naming the order."""
    from hoist.cli import main

    path = tmp_path / "s.toml"
    path.write_text(scenario_text(fig6_text, excitation=SHEAVE.replace("[2, 3]", "[2, 60]")))
    out = tmp_path / "r.csv"
    assert main(["run", "lumped", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert "'excitation[0].order'" in err and "50.92" in err and "(value 2)" in err, err


def test_drive_log_scenario_round_trip_and_runs(fig6_text, tmp_path, capsys):
    """A scenario on a drive log reads back from its own resolved TOML, and a Galerkin run
    states the travel driven beside the samples in its metadata."""
    from hoist.cli import main
    from hoist.galerkin import simulate

    profile = SCurveProfile(8.0, 30.0, 4.0, 1.0, 2.0)
    t, length, speed = sampled_log(profile, quantum=1e-3, start=0.0)
    rows = "\n".join(f"{a:.2f},{b:.3f},{c:.4f}" for a, b, c in zip(t, length, speed, strict=True))
    (tmp_path / "log.csv").write_text("t,l,v\n" + rows + "\n")
    path = tmp_path / "s.toml"
    path.write_text(scenario_text(fig6_text, motion=LOG + "smoothing = 0.05\n"))
    scenario = load_scenario(path)
    assert scenario.motion.initial_length == pytest.approx(8.0, abs=2e-3)
    assert scenario.motion.travel == pytest.approx(30.0, abs=2e-3)
    assert main(["scenario", str(path)]) == 0
    (tmp_path / "back.toml").write_text(capsys.readouterr().out)
    assert load_scenario(tmp_path / "back.toml") == scenario
    meta = simulate(scenario.replace("output", t_end=3.0)).meta["motion"]
    assert meta["kind"] == "table" and meta["log_samples"] == len(t)
    assert meta["length_deviation_max_m"] < 2e-3 and meta["speed_deviation_max_m_s"] < 1e-2
    # the log is an input of the run: never overwritten by an output, and trusted by its
    # content in a stored result's record
    assert scenario.input_files() == [(tmp_path / "log.csv").resolve()]
    assert main(["run", "galerkin", str(path), "--out", str(tmp_path / "log.csv")]) == 2
    assert "log.csv" in capsys.readouterr().err


def test_noisy_drive_log_is_a_validity_warning(fig6_text, tmp_path):
    """A 1 mm-quantised 100 Hz log through the interpolating spline (smoothing 0) drives
    accelerations of tens of m/s^2: the result carries a warning naming
    validity.max_acceleration and motion.smoothing; the default smoothing carries none.

    Fails if the driven acceleration is not checked or the check reads the wrong curve.
    """
    from hoist.galerkin import simulate

    profile = SCurveProfile(8.0, 30.0, 4.0, 1.0, 2.0)
    t, length, _ = sampled_log(profile, quantum=1e-3, start=0.0)
    rows = "\n".join(f"{a:.2f},{b:.3f}" for a, b in zip(t, length, strict=True))
    (tmp_path / "log.csv").write_text("t,l\n" + rows + "\n")
    path = tmp_path / "s.toml"
    path.write_text(scenario_text(fig6_text, motion=LOG))
    smooth = load_scenario(path).replace("output", t_end=1.0)
    assert simulate(smooth).meta["warnings"] == []
    (warning,) = simulate(smooth.replace("motion", smoothing=0.0)).meta["warnings"]
    assert "validity.max_acceleration = 2 m/s^2" in warning and "motion.smoothing" in warning


def test_a_drive_log_too_large_is_refused_before_parsing(fig6_text, tmp_path, capsys, monkeypatch):
    """A 113 MB drive log (5e6 rows) took 436 s and 2.5 GB, then was blamed on
    excitation[0]: it is refused at once, naming motion.file (the file's size; a file of
    short rows by its count, here below a lowered limit)."""
    from hoist.core.motion import tables

    monkeypatch.chdir(tmp_path)
    with (tmp_path / "log.csv").open("w") as fh:
        fh.write(GOOD_LOG)
        fh.truncate(113 * 10**6)  # sparse: as large, written at once
    text = scenario_text(fig6_text, motion=LOG)
    refused(
        text, "motion.file", "log.csv is 108 MiB; a table may have at most 64 MiB", tmp_path, capsys
    )
    monkeypatch.setattr(tables, "MAX_TABLE_ROWS", 3)
    (tmp_path / "log.csv").write_text(GOOD_LOG)
    refused(text, "motion.file", "log.csv has 6 rows; at most 3: thin it", tmp_path, capsys)
