"""The lumped-mass chain model: its description, its Exudyn run, and its API contract.

Short shafts and few segments keep every Exudyn run to about a second.
"""

import dataclasses
import os
import signal
import sys

import numpy as np
import pytest
from scipy.linalg import eigh

from hoist import lumped
from hoist.core.errors import HoistError, ScenarioError, SimulationError
from hoist.core.scenario import Excitation, load_scenario
from hoist.galerkin import simulate as galerkin_simulate
from hoist.galerkin.model import end_mass_matrix
from hoist.lumped.backend import RunRecord
from hoist.lumped.model import build_model

NONE = Excitation(kind="none")


def hang(length=20.0, t_end=1.0, **lumped_settings):
    """A rope pair hanging still from fixed sheaves: no travel, no excitation."""
    base = load_scenario("paper-fig6")
    scenario = base.replace(
        motion=dataclasses.replace(base.motion, initial_length=length, travel=0.0),
        output=dataclasses.replace(base.output, t_end=t_end),
        excitation=(NONE, NONE),
    )
    return scenario.replace("lumped", **lumped_settings) if lumped_settings else scenario


def short_trip(initial_length=1.0, travel=50.0, **lumped_settings):
    """The paper's start (1 m of rope, Fig. 6 excitations) over a short shaft."""
    scenario = load_scenario("paper-fig6").replace(
        "motion", initial_length=initial_length, travel=travel
    )
    return scenario.replace("lumped", **lumped_settings) if lumped_settings else scenario


def closed_form_stretch(scenario, released):
    """Static stretch of ``released`` bushings of rope 1 under their own chain, m.

    Bushing j carries half the suspended mass plus segments 1..j, so the stretch is
    sum_j (M/2 + j m) g dx / EA = (n M/2 + m n (n + 1) / 2) g dx / EA.
    """
    dx = scenario.lumped.segment_length
    m = scenario.rope.density * dx
    n = released
    load = n * scenario.suspended_mass / 2 + m * n * (n + 1) / 2
    return load * scenario.gravity * dx / scenario.rope.axial_stiffness[0]


# --- the description (no engine needed) ------------------------------------------------


@pytest.mark.parametrize("prestrain", [True, False])
def test_static_reference_matches_closed_form(prestrain):
    """The quasi-static rope end of the discrete chain hangs the closed-form stretch of
    its released bushings below their unstretched length. Wrong bushing tensions
    (forgetting the lever mass or the segment at the lever end) would move every
    dynamic displacement by millimetres, the size of the early responses."""
    scenario = hang(length=20.0, prestrain=prestrain)
    chain = build_model(scenario).ropes[0]
    n = int(chain.released_count(20.0))
    assert n == 21  # segment 21 is exactly at the tangent point
    end = chain.reference_end(20.0, n)
    anchor = chain.sheave_position(20.0)[0] - chain.wound_offset[n]
    unstretched = n * scenario.lumped.segment_length
    assert end - anchor - unstretched == pytest.approx(closed_form_stretch(scenario, n), rel=1e-12)
    # pre-strained, the bushing from the tangent point up to the first wound segment
    # already carries its static strain; unstrained, it is slack while wound
    hanging = n - 1 if prestrain else n
    assert end == pytest.approx(20.0 + closed_form_stretch(scenario, hanging), abs=1e-12)


@pytest.mark.parametrize(
    ("conveyance", "lever"), [(66500.0, 0.0), (66500.0, 1.0), (1000.0, 400.0), (10.0, 5000.0)]
)
def test_lever_mass_matrix_agrees_with_galerkin(conveyance, lever):
    """The lever's 2 x 2 mass matrix in the rope-end coordinates is derived twice on
    purpose: here from the kinetic energy of the bar and the conveyance at its midpoint,
    (m_c / 4) [1 1; 1 1] + (m_L / 6) [2 1; 1 2], in the Galerkin model from the midpoint
    translation and the bar's rotation, (M / 4) [1 1; 1 1] + (m_L / 12) [1 -1; -1 1]
    with M = m_c + m_L. They must agree for any masses, to rounding; a lost lever share
    or rotary inertia shows at m_L / 12 relative to the lever terms."""
    scenario = hang().replace("conveyance", mass=conveyance).replace("lever", mass=lever)
    chain = build_model(scenario).lever.mass_matrix
    continuum = end_mass_matrix(scenario.suspended_mass, scenario.lever.mass)
    np.testing.assert_allclose(chain, continuum, rtol=1e-14, atol=1e-12 * conveyance)


def test_release_rule_is_the_sheave_turn():
    """Segment c leaves the sheave when the pay-out reaches its wound offset P_c (the
    paper's (c - 1) theta). Off by one, the hanging mass and stiffness lag one segment."""
    model = build_model(short_trip(prestrain=False))
    chain = model.ropes[0]
    np.testing.assert_allclose(chain.wound_offset[:5], [0.0, 1.0, 2.0, 3.0, 4.0])
    assert chain.released_count(1.0) == 2  # segment 2 reaches the tangent point at t = 0
    assert chain.released_count(2.5) == 3


@pytest.mark.parametrize(
    ("section", "changes", "key"),
    [
        ("lumped", {"segment_length": 2.0}, "lumped.segment_length"),
        ("lumped", {"segment_length": 0.3}, "lumped.segment_length"),
        ("motion", {"travel": -0.6}, "motion.travel"),
        ("lumped", {"time_step": 0.02}, "lumped.time_step"),
        ("lumped", {"time_step": 0.003}, "lumped.time_step"),
    ],
)
def test_bad_settings_name_the_key(section, changes, key):
    """A segment longer than the hanging rope or not dividing it (the t = 0 rope would
    not be whole segments: wrong mass and compliance), hoisting up to less than half a
    segment (the one bushing left would hold more than twice the rope's compliance), a
    step longer than the output interval, or one that does not divide it (samples
    between steps) must be refused before anything runs."""
    scenario = short_trip().replace(section, **changes)
    with pytest.raises(ScenarioError) as info:
        lumped.simulate(scenario)
    assert info.value.key == key


def test_a_default_step_that_misses_the_samples_says_it_was_the_default():
    """The exact top's 5 ms default against 2 ms samples: the file never set the step, so
    the message must say where 0.005 s came from."""
    scenario = short_trip().replace("lumped", top_segment="exact").replace("output", dt=0.002)
    with pytest.raises(ScenarioError, match=r"0.005 s \(the default for this backend") as info:
        lumped.simulate(scenario)
    assert info.value.key == "lumped.time_step"


def test_rope_hauled_in_below_half_a_segment_is_refused():
    """An excitation that hauls a 1 m rope in to 0.2 m: captures would leave only the
    rope end on a bushing five times too compliant, so it is refused before the run,
    under the excitation's key (the travel alone is fine)."""
    wobble = Excitation(kind="sine", amplitude=(0.8,), frequency=(1.0,), phase=(np.pi,))
    scenario = short_trip().replace(excitation=(wobble, NONE))
    with pytest.raises(ScenarioError, match="below the 0.5 m") as info:
        lumped.simulate(scenario)
    assert info.value.key == "excitation[0]"


def test_non_positive_step_is_refused():
    """Checked where the scenario is built, so no solver ever sees it."""
    with pytest.raises(ScenarioError) as info:
        short_trip(time_step=0.0)
    assert info.value.key == "lumped.time_step"


def test_missing_pybullet_tells_how_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "pybullet", None)
    with pytest.raises(HoistError, match=r"pip install 'hoist-xval\[pybullet\]'"):
        lumped.simulate(short_trip(backend="pybullet"))


def test_missing_exudyn_tells_how_to_install(monkeypatch):
    """The core installs without exudyn; the user must get the install command."""
    monkeypatch.setitem(sys.modules, "exudyn", None)
    with pytest.raises(HoistError, match=r"pip install 'hoist-xval\[exudyn\]'"):
        lumped.simulate(short_trip())


def test_divergence_raises_with_partial_history(monkeypatch):
    """A backend that reports divergence must surface as SimulationError naming the
    time, carrying the samples computed so far."""

    class Diverging:
        name = "fake"

        def run(self, model, progress=None):
            record = RunRecord(steps=2)
            for _ in range(2):
                record.end_depth.append((1.0, 1.0))
                record.end_acceleration.append((0.0, 0.0))
                record.released.append((1, 1))
                record.top_tension.append((3.3e5, 3.3e5))
            record.stop_reason, record.message = "diverged", "non-finite by t = 0.010 s"
            return record

    monkeypatch.setattr(lumped, "get_backend", lambda name: Diverging())
    with pytest.raises(SimulationError, match="t = 0.010 s") as info:
        lumped.simulate(short_trip())
    partial = info.value.partial
    assert partial.partial and len(partial.t) == 2
    assert set(partial.channels) >= {"u1", "u2", "uc", "ac", "T1", "T2", "lever_angle"}


# --- Exudyn runs ------------------------------------------------------------------------


@pytest.mark.exudyn
@pytest.mark.parametrize("prestrain", [True, False])
def test_static_hang_stays_put(prestrain):
    """Started in static equilibrium, a still hang must report zero dynamic displacement
    and the closed-form end tension (M/2) g. A sign error in the bushings, a wrong
    freely-falling-frame offset or a wrong initial state would set it oscillating."""
    scenario = hang(prestrain=prestrain)
    result = lumped.simulate(scenario)
    for name in ("u1", "u2", "uc"):
        assert np.abs(result[name]).max() < 1e-9, name
    weight = scenario.suspended_mass * scenario.gravity / 2
    for name in ("T1", "T2"):
        np.testing.assert_allclose(result[name], weight, rtol=1e-9)
    assert np.abs(result["ac"]).max() < 1e-6
    # the top bushing carries the lever share and every hanging segment
    top = build_model(scenario).ropes[0].static_tension[int(result["released1"][0]) - 1]
    np.testing.assert_allclose(result["Ttop1"], top, rtol=1e-9)
    meta = result.meta
    assert meta["model"] == "lumped" and meta["backend"] == "exudyn" and not result.partial
    assert meta["prestrain"] is prestrain and meta["steps"] == 500
    assert {"segment_length", "time_step", "wall_time_s"} <= set(meta)


def _bump_excitation(path, t_end, rope):
    """e(t): a 1 mm raised-cosine step over 10 ms, then held, as a CSV table."""
    t = np.arange(0.0, t_end + 1e-9, 0.0005)
    e = 0.001 * np.where(t < 0.01, 0.5 * (1 - np.cos(np.pi * t / 0.01)), 1.0)
    np.savetxt(path, np.column_stack([t, e]), delimiter=",")
    return Excitation(kind="table", file=path, index=rope)


def _chain_eigenfrequencies(model):
    """Undamped frequencies (Hz) and mode shapes of the frozen discrete chain, by numpy.

    Coordinates: the two lever ends (each with its segment 1), then the other released
    segments of rope 1 and rope 2; the anchors are fixed.
    """
    ropes = model.ropes
    counts = [int(r.released_count(model.pay_out[i, 0])) for i, r in enumerate(ropes)]
    size = sum(counts)
    mass, stiffness = np.zeros((size, size)), np.zeros((size, size))
    mass[:2, :2] = model.lever.mass_matrix + np.diag([r.segment_mass for r in ropes])
    start = 2
    for i, (rope, n) in enumerate(zip(ropes, counts, strict=True)):
        index = [i] + list(range(start, start + n - 1))
        start += n - 1
        for a in index[1:]:
            mass[a, a] = rope.segment_mass
        k = rope.axial_stiffness
        for a, b in zip(index[:-1], index[1:], strict=True):
            stiffness[np.ix_([a, b], [a, b])] += k * np.array([[1.0, -1.0], [-1.0, 1.0]])
        stiffness[index[-1], index[-1]] += k  # top bushing to the fixed anchor
    values, shapes = eigh(stiffness, mass)
    return np.sqrt(values) / (2 * np.pi), shapes


def _peak_frequency(t, x, guess):
    """Frequency of the spectral peak within 25 % of ``guess``, Hz (Hann, zero-padded)."""
    x = (x - x.mean()) * np.hanning(len(x))
    n = 64 * len(x)
    spectrum = np.abs(np.fft.rfft(x, n))
    f = np.fft.rfftfreq(n, t[1] - t[0])
    band = (f > 0.75 * guess) & (f < 1.25 * guess)
    return f[band][np.argmax(spectrum[band])]


@pytest.mark.exudyn
def test_free_vibration_frequencies_match_eigen_solution(tmp_path):
    """Frozen 20 m ropes, undamped, kicked by a 1 mm pay-out step on rope 1: the in-phase
    (conveyance) mode, near 4.3 Hz, and the differential (lever-rocking) mode, near
    78 Hz, measured from the run's spectrum must match the numpy eigen-solution of the
    same chain. A wrong mass at the lever ends, a wrong bushing stiffness or a wrong
    lever inertia moves them; the generalized-alpha period error at h = 0.2 ms is
    below 1e-3 for both."""
    t_end = 8.0
    scenario = hang(length=20.0, t_end=t_end, time_step=0.0002)
    scenario = scenario.replace("rope", damping=0.0).replace("output", dt=0.001)
    kick = _bump_excitation(tmp_path / "bump.csv", t_end, 0)
    scenario = scenario.replace(excitation=(kick, NONE))
    result = lumped.simulate(scenario)
    freqs, shapes = _chain_eigenfrequencies(build_model(scenario))
    in_phase = next(f for f, s in zip(freqs, shapes.T, strict=True) if s[0] * s[1] > 0)
    differential = next(f for f, s in zip(freqs, shapes.T, strict=True) if s[0] * s[1] < 0)
    late = result.t > 0.05
    t = result.t[late]
    measured_in = _peak_frequency(t, (result["u1"] + result["u2"])[late], in_phase)
    measured_diff = _peak_frequency(t, (result["u1"] - result["u2"])[late], differential)
    assert measured_in == pytest.approx(in_phase, rel=2e-3)
    assert measured_diff == pytest.approx(differential, rel=2e-3)


@pytest.mark.exudyn
def test_releases_follow_the_schedule():
    """With one sample per step, each release must happen at the step the schedule
    names. A sample is the state solved at t_k, before the releases due at t_k, so the
    count it reports is the schedule's count one step earlier and a segment released at
    t_k first counts at t_(k+1). Late or early releases change the hanging mass and
    stiffness and add tension steps."""
    scenario = short_trip(initial_length=10.0, travel=20.0, time_step=0.002)
    scenario = scenario.replace("output", dt=0.002)
    result = lumped.simulate(scenario)
    model = build_model(scenario)
    h = model.time_step
    for i, name in enumerate(("released1", "released2")):
        chain = model.ropes[i]
        reached = np.maximum.accumulate(model.pay_out[i])
        before = np.concatenate((reached[:1], reached[:-1]))
        expected = chain.released_count(before)
        np.testing.assert_array_equal(result[name], expected)
        schedule = chain.release_times(model.step_times, model.pay_out[i])
        first = expected[0]
        for c in range(first, int(expected[-1])):
            seen = result.t[np.argmax(result[name] > c)]
            assert seen - h == pytest.approx(schedule[c], abs=1e-12), f"segment {c + 1}"


@pytest.mark.exudyn
def test_top_tension_is_smooth_across_releases():
    """Ttop minus the hanging weight (M/2 + m released) g, during a 5 m/s cruise: at
    each output sample on which a release falls, it must lie within
    0.25 |mean of its two neighbours| + m g of that mean.

    Sampled after the release, the new top bushing read exactly its pre-strain (the
    difference was 0 while its neighbours carried the dynamic tension D of a few kN):
    a spike of 100 % of D at every release on a sample. Physically, the release sample
    itself is the state solved with the old top bushing; only its later neighbour feels
    the release. Pre-strain balances the static part, so the new top segment is kicked
    by D alone, and the Kelvin-Voigt bushing pair takes it up at once by half and the
    rest with the time constant mu = 10 ms: one 10 ms sample later it lacks at most
    about D e^(-1) / 2 = 0.18 D (one segment; the chain shares it), 0.09 D on the
    mean. The curvature of the dynamic tension, dominated by the conveyance mode
    (about 4 Hz on 20 to 45 m of rope), adds (omega dt)^2 / 2 = 0.03 D. Measured:
    at most 0.12 |mean|, 164 N. The m g floor (one segment weight, 124 N, the step
    of the hanging weight at a release) covers samples where D passes through zero.
    """
    speed = 5.0
    scenario = short_trip(travel=45.0).replace("motion", max_speed=speed, acceleration=1.0)
    scenario = scenario.replace("output", t_end=scenario.motion.travel / speed)
    result = lumped.simulate(scenario)
    model = build_model(scenario)
    stride = model.output_stride
    cruise = np.isclose(scenario.motion.profile(result.t).velocity, speed)
    cruise &= result.t >= result.t[cruise][0] + 0.5  # after the jolt of the ramp's end
    g = scenario.gravity
    for i, chain in enumerate(model.ropes):
        released = result[f"released{i + 1}"]
        hanging = (0.5 * scenario.suspended_mass + chain.segment_mass * released) * g
        dynamic = result[f"Ttop{i + 1}"] - hanging
        schedule = chain.release_times(model.step_times, model.pay_out[i])
        steps = np.round(schedule[np.isfinite(schedule)] / model.time_step).astype(int)
        samples = steps[steps % stride == 0] // stride
        samples = samples[(samples > 0) & (samples < len(result.t) - 1)]
        samples = samples[cruise[samples]]
        mean = 0.5 * (dynamic[samples - 1] + dynamic[samples + 1])
        assert len(samples) >= 5 and np.abs(mean).max() > 1e3  # the test has teeth
        spike = np.abs(dynamic[samples] - mean)
        limit = 0.25 * np.abs(mean) + chain.segment_mass * g
        bad = spike > limit
        assert not bad.any(), (
            f"rope {i + 1}: Ttop at releases t = {result.t[samples][bad]} s off its "
            f"neighbours by {spike[bad]} N (limit {limit[bad]} N)"
        )


@pytest.mark.exudyn
def test_short_trip_agrees_with_galerkin():
    """50 m of travel from the paper's 1 m start with the Fig. 6 excitations, against the
    converged Galerkin model with the damping the bushings represent (enriched basis,
    Kelvin-Voigt on the material strain rate). Measured: 2.0 % relative L2, correlation
    0.99986. Tolerance 5 % and 0.999: the rope is short here (1 to 51 m), so the chain's
    discretization errors are at their largest (the top bushing spans on average dx / 2
    of extra rope, the hanging mass is quantized to whole segments: errors of order
    dx / l), against 0.5 % over the full 1501 m run. A wrong sign of the pay-out drive,
    of the damping or of the reference gives errors of order 100 %."""
    scenario = short_trip(time_step=0.002)
    lump = lumped.simulate(scenario)
    reference = galerkin_simulate(
        scenario.replace("galerkin", basis="enriched", damping_model="material")
    )
    for name in ("u1", "u2"):
        a, b = lump[name], reference[name]
        rel_l2 = np.linalg.norm(a - b) / np.linalg.norm(b)
        assert rel_l2 < 0.05, f"{name}: relative L2 {rel_l2:.3f}"
        assert np.corrcoef(a, b)[0, 1] > 0.999, name


@pytest.mark.exudyn
def test_chain_converges_to_galerkin_at_first_order_in_segment_length():
    """40 m of travel from a 4 m start with the Fig. 6 excitations (12.6 s), at dx = 4,
    2, 1 m, against the converged Galerkin model (enriched basis, material damping, 1 ms
    step: its own error is below 1e-4). The chain's error is first order in dx (the top
    bushing spans on average dx / 2 of extra rope; physics notes, "Order in dx"):
    measured 10.1 %, 5.1 %, 2.5 % relative L2 of u1 and u2, fitted slope 1.01. Desired
    slope between 0.7 and 1.5; a chain converging to another continuum (a wrong bushing
    stiffness, a wrong segment mass) stalls at that difference, slope towards 0."""
    scenario = short_trip(initial_length=4.0, travel=40.0, time_step=0.002)
    reference = galerkin_simulate(
        scenario.replace("galerkin", basis="enriched", damping_model="material", time_step=0.001)
    )
    lengths = np.array([4.0, 2.0, 1.0])
    chains = [lumped.simulate(scenario.replace("lumped", segment_length=dx)) for dx in lengths]
    for name in ("u1", "u2"):
        errors = np.array([np.linalg.norm(c[name] - reference[name]) for c in chains])
        errors /= np.linalg.norm(reference[name])
        slope = np.polyfit(np.log(lengths), np.log(errors), 1)[0]
        assert 0.7 < slope < 1.5, (
            f"{name}: errors {errors} at dx = {lengths} m, fitted order {slope:.3f}, "
            "desired between 0.7 and 1.5"
        )


@pytest.mark.exudyn
def test_ctrl_c_returns_partial_history():
    """Ctrl-C must stop between steps and hand back the samples so far, not a traceback
    (a KeyboardInterrupt inside Exudyn's C++ loop would lose them)."""
    scenario = short_trip(time_step=0.002)

    def interrupt(t):
        if t > 2.0:
            os.kill(os.getpid(), signal.SIGINT)

    result = lumped.simulate(scenario, progress=interrupt)
    assert result.partial and result.meta["stop_reason"] == "interrupted"
    assert 2.0 < result.t[-1] < 4.0
    assert len(result["u1"]) == len(result.t)
