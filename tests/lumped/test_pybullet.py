"""The PyBullet backend against closed forms, the chain's eigen-solution, Exudyn and Galerkin.

Short shafts and 1-2 m segments keep each run to a few seconds.
"""

import dataclasses

import numpy as np
import pytest
from scipy.linalg import eigh

from hoist import lumped
from hoist.core import interrupt
from hoist.core.scenario import Excitation, load_scenario
from hoist.lumped.backend import RunRecord
from hoist.lumped.model import build_model

pytestmark = pytest.mark.pybullet
pb = pytest.importorskip("pybullet")

NONE = Excitation(kind="none")


def rel_l2(actual, desired):
    return float(np.linalg.norm(actual - desired) / np.linalg.norm(desired))


def hang(length=10.0, t_end=0.5, excitation=(NONE, NONE), **lumped_settings):
    """A rope pair hanging from fixed sheaves, on the PyBullet backend."""
    base = load_scenario("paper-fig6")
    scenario = base.replace(
        motion=dataclasses.replace(base.motion, initial_length=length, travel=0.0),
        output=dataclasses.replace(base.output, t_end=t_end),
        excitation=excitation,
    )
    settings = {"backend": "pybullet", "segment_length": 1.0, "time_step": 0.002}
    return scenario.replace("lumped", **(settings | lumped_settings))


def short_trip(excitation=None, travel=20.0, backend="pybullet"):
    """The paper's start (1 m of rope) over a short shaft, 1 m segments, h = 2 ms."""
    scenario = load_scenario("paper-fig6").replace("motion", initial_length=1.0, travel=travel)
    if excitation is not None:
        scenario = scenario.replace(excitation=excitation)
    return scenario.replace("lumped", backend=backend, segment_length=1.0, time_step=0.002)


def kicked(scenario, kick):
    """The model and run record of ``scenario`` after ``kick(scene, client)`` at t = 0."""
    from hoist.lumped.pybullet.scene import Scene

    model = build_model(scenario)
    client = pb.connect(pb.DIRECT)
    try:
        scene = Scene(pb, client, model)
        kick(scene, client)
        record = RunRecord()
        scene.integrate(record, None, interrupt.StopFlag())
    finally:
        pb.disconnect(client)
    return model, record


def free_vibration(scenario, kick=0.01):
    """End depths of the chain after the conveyance is given ``kick`` m/s, shape (n, 2)."""

    def push(scene, client):
        position, speed = pb.getJointState(scene.world.hoist, 0, physicsClientId=client)[:2]
        pb.resetJointState(scene.world.hoist, 0, position, speed - kick, physicsClientId=client)

    model, record = kicked(scenario, push)
    return model, np.array(record.end_depth)


def chain_frequency(model):
    """Lowest in-phase frequency of the hanging chain from its own M and K, Hz."""
    chain = model.ropes[0]
    n = int(chain.released_count(model.pay_out[0, 0]))
    # rope 1 alone carrying half the lever block: in-phase mode of the symmetric pair
    mass = np.full(n, chain.segment_mass)
    mass[0] += model.lever.mass_matrix.sum(axis=1)[0]
    k = chain.axial_stiffness
    stiffness = 2 * k * np.eye(n) - k * (np.eye(n, k=1) + np.eye(n, k=-1))
    stiffness[0, 0] = k
    return float(np.sqrt(eigh(stiffness, np.diag(mass), eigvals_only=True)[0]) / (2 * np.pi))


def measured_frequency(t, signal):
    """Frequency from the mean spacing of upward zero crossings, Hz."""
    s = signal - signal.mean()
    up = np.where((s[:-1] < 0) & (s[1:] >= 0))[0]
    crossings = t[up] - s[up] * (t[up + 1] - t[up]) / (s[up + 1] - s[up])
    return float(1.0 / np.mean(np.diff(crossings)))


def test_free_vibration_frequency_matches_the_chain_eigen_solution():
    scenario = hang(length=20.0, t_end=2.0, time_step=0.001)
    model, depth = free_vibration(scenario.replace("rope", damping=0.0))
    actual = measured_frequency(model.output_times, depth[:, 0])
    desired = chain_frequency(model)
    error = abs(actual / desired - 1)
    assert error < 2e-3, (
        f"actual {actual:.5f} Hz, desired {desired:.5f} Hz, error {error:.2e}, tol 2e-3"
    )


def test_undamped_chain_keeps_its_energy_at_a_large_step():
    """The linearly-implicit stiffness conserves energy at any step: h = 10 ms is far
    beyond the explicit limit (about 1 ms here without damping, 1.3 us with it)."""
    model, depth = free_vibration(
        hang(length=20.0, t_end=4.0, time_step=0.01).replace("rope", damping=0.0)
    )
    swing = depth[:, 0] - depth[:, 0].mean()
    first, last = np.abs(swing[: len(swing) // 4]).max(), np.abs(swing[-len(swing) // 4 :]).max()
    change = abs(last / first - 1)
    assert change < 0.01, f"amplitude {first:.4e} -> {last:.4e} m, change {change:.2e}, tol 0.01"


def test_short_segments_stay_stable_at_a_large_step():
    """2 m segments at 5 ms under the conveyance's tension, every free segment given a
    tilt rate of 0.01 rad/s (alternating). PyBullet applies the axial forces at the
    tilted end points, a pendulum torque -T dx/2 per end; the implicit solve predicts it.
    Without it the solve computed the stiff bushing forces for a motion PyBullet did not
    make: the tilts grew 1.19 times per step, alternating in sign, and the run blew up
    (the threshold is the tension: 12 m of 2 m segments were stable below a conveyance
    of about 61 t at 5 ms, 97 t at 4 ms, 410 t at 2 ms, M h^2 nearly constant; the
    paper's 66.5 t lowering at 1 m/s^2 carries 10 % less, so it diverged only once it
    stopped accelerating)."""
    scenario = hang(length=12.0, t_end=1.0, time_step=0.005, segment_length=2.0)

    def tilt(scene, client):
        for j, body in enumerate(scene.world.free_bodies()):
            spin = [0.0, 0.01 * (-1) ** j, 0.0]
            pb.resetBaseVelocity(body, [0.0, 0.0, 0.0], spin, physicsClientId=client)

    _, record = kicked(scenario, tilt)
    lateral = np.abs(np.array(record.lateral))
    assert np.all(np.isfinite(lateral)), "the lateral motion became non-finite"
    early, late = lateral[: len(lateral) // 4].max(), lateral[-len(lateral) // 4 :].max()
    assert late < 0.5 * early < 1e-4, (
        f"lateral peak {early:.2e} m in the first quarter, {late:.2e} m in the last: "
        "desired decaying, below 1e-4 m"
    )


def test_damped_chain_decays_at_the_kelvin_voigt_rate():
    """Modal damping ratio mu omega / 2 of the first mode, not the scheme's."""
    scenario = hang(length=20.0, t_end=3.0, time_step=0.002).replace("rope", damping=0.005)
    model, depth = free_vibration(scenario)
    swing = depth[:, 0] - depth[0, 0]
    t = model.output_times
    omega = 2 * np.pi * chain_frequency(model)
    peaks = [
        i
        for i in range(1, len(swing) - 1)
        if swing[i - 1] < swing[i] > swing[i + 1] and swing[i] > 0.05 * swing.max()
    ]
    rate = -np.polyfit(t[peaks], np.log(swing[peaks]), 1)[0]
    # the first mode is nearly a rigid end mass on a uniform spring, damped mu omega^2 / 2
    desired = 0.005 * omega**2 / 2
    error = abs(rate / desired - 1)
    assert error < 0.05, (
        f"actual {rate:.4f} 1/s, desired {desired:.4f} 1/s, error {error:.3f}, tol 0.05"
    )


def test_static_hang_is_the_discrete_static_stretch():
    result = lumped.simulate(hang(length=10.0, t_end=0.2))
    model = build_model(hang(length=10.0, t_end=0.2))
    for channel in ("u1", "u2", "lever_angle", "w1", "w2"):
        worst = np.abs(result.channels[channel]).max()
        assert worst < 1e-9, f"{channel}: actual {worst:.2e}, desired 0, tol 1e-9"
    chain = model.ropes[0]
    desired = chain.static_tension[int(chain.released_count(10.0)) - 1]
    error = np.abs(result.channels["Ttop1"] / desired - 1).max()
    assert error < 1e-9, f"Ttop1 relative error {error:.2e}, tol 1e-9"


@pytest.fixture(scope="module")
def fig6_start():
    """The paper's Fig. 6 start (1 m to 21 m) on both backends."""
    return {b: lumped.simulate(short_trip(backend=b)) for b in ("exudyn", "pybullet")}


@pytest.mark.exudyn
def test_short_trip_follows_exudyn(fig6_start):
    """Same chain, two engines: the difference is the integrators at the 19 Hz start
    (Exudyn's generalized alpha against average acceleration); measured 1.1 % on u."""
    exu, pyb = fig6_start["exudyn"].channels, fig6_start["pybullet"].channels
    for channel, tol in (("u1", 0.02), ("u2", 0.02), ("lever_angle", 2e-3)):
        error = rel_l2(pyb[channel], exu[channel])
        assert error < tol, f"{channel}: rel L2 {error:.3e} against Exudyn, tol {tol}"


@pytest.mark.exudyn
def test_lever_turns_when_the_excitations_differ(fig6_start):
    angle = fig6_start["pybullet"].channels["lever_angle"]
    assert np.abs(angle).max() > 1e-3, (
        f"lever angle peak {np.abs(angle).max():.2e} rad, expected > 1e-3"
    )


@pytest.mark.exudyn
def test_short_trip_against_galerkin(fig6_start):
    from hoist import galerkin

    scenario = short_trip().replace("galerkin", basis="enriched", damping_model="material")
    reference = galerkin.simulate(scenario).channels
    for channel in ("u1", "u2"):
        error = rel_l2(fig6_start["pybullet"].channels[channel], reference[channel])
        chain_error = rel_l2(fig6_start["exudyn"].channels[channel], reference[channel])
        # the chain's own (first-order, whole-segment) error, which Exudyn shares
        print(channel, error, chain_error)
        assert abs(error - chain_error) < 0.01, (
            f"{channel}: rel L2 {error:.3e} against Galerkin, Exudyn's {chain_error:.3e}, "
            "tol 0.01 apart"
        )


def test_equal_excitations_keep_the_lever_level_and_the_ropes_straight():
    sine = Excitation(kind="sine", amplitude=(0.01,), frequency=(1.0,), phase=(0.0,))
    result = lumped.simulate(
        short_trip(excitation=(sine, dataclasses.replace(sine, index=1)), travel=10.0)
    ).channels
    for channel in ("lever_angle", "w1", "w2"):
        worst = np.abs(result[channel]).max()
        assert worst < 1e-9, f"{channel}: actual {worst:.2e}, desired 0, tol 1e-9"
    difference = np.abs(result["u1"] - result["u2"]).max()
    assert difference < 1e-9, f"|u1 - u2| {difference:.2e} m, desired 0, tol 1e-9"


def test_pybullet_table_sets_the_backend_defaults_and_explicit_keys_win():
    import tomllib

    from hoist.core.errors import ScenarioError
    from hoist.core.scenario import scenario_from_dict

    data = tomllib.loads(load_scenario("paper-fig6").to_toml())
    data["lumped"] |= {"backend": "pybullet", "pybullet": {"segment_length": 0.5}}
    del data["lumped"]["segment_length"]
    settings = scenario_from_dict(data).lumped
    assert (settings.segment_length, settings.time_step) == (0.5, 0.002), settings
    data["lumped"]["segment_length"] = 0.25
    assert scenario_from_dict(data).lumped.segment_length == 0.25
    data["lumped"]["pybullet"]["segment_lenght"] = 1.0
    with pytest.raises(ScenarioError, match="lumped.pybullet.segment_lenght"):
        scenario_from_dict(data)


# --- hoisting up and the exact top segment (the chain API of lumped.model) -------------


@pytest.fixture(scope="module")
def short_up_trip(up_trip):
    """The paper's ropes hoisted from 32 m to 8 m at 6 m/s with the 0.8 Hz wobble."""

    def scenario(top_segment, segment_length, backend="pybullet"):
        return up_trip(
            initial_length=32.0,
            travel=-24.0,
            backend=backend,
            segment_length=segment_length,
            time_step=0.002,
            top_segment=top_segment,
        )

    return scenario


@pytest.fixture(scope="module")
def up_trips(short_up_trip, converged_galerkin):
    """Whole and exact chains on both backends, and the Galerkin reference."""
    runs = {
        (top, dx, backend): lumped.simulate(short_up_trip(top, dx, backend))
        for top in ("whole", "exact")
        for dx in (2.0, 4.0, 8.0)
        for backend in ("exudyn", "pybullet")
    }
    return runs, converged_galerkin(short_up_trip("whole", 2.0))


@pytest.mark.exudyn
@pytest.mark.parametrize("top_segment", ["whole", "exact"])
def test_up_trip_follows_exudyn_and_galerkin(up_trips, top_segment):
    """Same chain, two engines, hauling in: the difference is the engines' time steps
    (both second order in h; PyBullet's was first order, 0.26 % at 2 ms on a 100 m
    up-trip, before its forces were centred at t_k)."""
    runs, reference = up_trips
    pyb, exu = runs[(top_segment, 4.0, "pybullet")], runs[(top_segment, 4.0, "exudyn")]
    for channel in ("u1", "u2"):
        error = rel_l2(pyb[channel], exu[channel])
        assert error < 0.006, f"{channel}: rel L2 {error:.3e} against Exudyn, tol 0.006"
        chain_error = rel_l2(exu[channel], reference[channel])
        own_error = rel_l2(pyb[channel], reference[channel])
        assert abs(own_error - chain_error) < 0.004, (
            f"{channel}: rel L2 {own_error:.3e} against Galerkin, Exudyn's {chain_error:.3e}, "
            "tol 0.004 apart"
        )
    for channel in ("T1", "Ttop1"):
        error = rel_l2(pyb[channel], exu[channel])
        assert error < 0.01, f"{channel}: rel L2 {error:.3e} against Exudyn, tol 0.01"


@pytest.mark.exudyn
def test_order_in_segment_length_against_galerkin(up_trips):
    """Slopes of log(error) on log(dx), dx = 2, 4, 8 m, fitted by np.polyfit: the whole
    top bushing is first order (the chain's own: the slope Exudyn gives), the exact
    span's error no longer depends on dx."""
    runs, reference = up_trips
    lengths = np.array([2.0, 4.0, 8.0])

    def slope(top, backend):
        errors = [rel_l2(runs[(top, dx, backend)]["u1"], reference["u1"]) for dx in lengths]
        return np.polyfit(np.log(lengths), np.log(errors), 1)[0], errors

    whole, whole_errors = slope("whole", "pybullet")
    exudyn_whole, _ = slope("whole", "exudyn")
    exact, exact_errors = slope("exact", "pybullet")
    assert whole > 0.7 and abs(whole - exudyn_whole) < 0.05, (
        f"whole: order actual {whole:.3f}, Exudyn's {exudyn_whole:.3f}, tol 0.05 "
        f"(errors {whole_errors})"
    )
    assert abs(exact) <= 0.2, (
        f"exact: order actual {exact:.3f}, desired 0, tol 0.2 (errors {exact_errors})"
    )
    assert max(exact_errors) < 0.2 * min(whole_errors), (
        f"exact errors {exact_errors} against whole {whole_errors}: desired 5 times smaller"
    )


@pytest.mark.exudyn
@pytest.mark.parametrize("top_segment", ["whole", "exact"])
def test_captures_on_schedule_and_their_energy(up_trips, short_up_trip, top_segment):
    """Every sample reports the chain the schedule hangs (the count before the switches
    at t_k), and the energy the captures carried out matches Exudyn's book."""
    runs, _ = up_trips
    pyb, exu = runs[(top_segment, 4.0, "pybullet")], runs[(top_segment, 4.0, "exudyn")]
    model = build_model(short_up_trip(top_segment, 4.0))
    schedule = model.stepping_count[:, :: model.output_stride]
    for i in range(2):
        np.testing.assert_array_equal(pyb[f"released{i + 1}"], schedule[i])
    hauled = [int(np.maximum(-np.diff(model.released[i]), 0).sum()) for i in range(2)]
    assert min(hauled) >= 6 and pyb.meta["captures"] == exu.meta["captures"] == hauled, (
        f"captures actual {pyb.meta['captures']}, Exudyn {exu.meta['captures']}, schedule {hauled}"
    )
    actual, desired = pyb.meta["capture_energy_J"], exu.meta["capture_energy_J"]
    np.testing.assert_allclose(actual, desired, rtol=1e-3, err_msg="capture energy, J")


def test_exact_static_hang_of_a_part_segment():
    """10.5 m of rope on 1 m segments with "exact": the top span is half a segment, the
    rope end carries half a segment's mass; started in the discrete static equilibrium
    it stays there and the top span carries the weight below it."""
    scenario = hang(length=10.5, t_end=0.2, top_segment="exact")
    result = lumped.simulate(scenario)
    for channel in ("u1", "u2", "lever_angle", "w1", "w2"):
        worst = np.abs(result.channels[channel]).max()
        assert worst < 1e-9, f"{channel}: actual {worst:.2e}, desired 0, tol 1e-9"
    chain = build_model(scenario).ropes[0]
    desired = chain.static_tension[int(chain.released_count(10.5)) - 1]
    error = np.abs(result.channels["Ttop1"] / desired - 1).max()
    assert error < 1e-9, f"Ttop1 relative error {error:.2e}, tol 1e-9"


@pytest.mark.exudyn
def test_time_error_is_second_order_in_the_step():
    """PyBullet's update is a leapfrog; with the forces centred at t_k (the exact span's
    stiffness of t_k, the damping moved from t_(k+1/2) to t_k, the start at v(0)) its
    error is second order in h. Lowering 20 m -> 28 m from rest with the Fig. 6
    excitations, exact 2 m segments, against Exudyn on the same chain at h = 0.25 ms
    (generalized alpha, second order): slopes of log error on log h by np.polyfit.
    Measured u1 1.7e-3, 4.3e-4, 1.1e-4 at 4, 2, 1 ms (order 1.98; first order before,
    5.0e-3 at 2 ms); the acceleration sampled at t_k is that of the step from t_k
    (0.07 % at 2 ms; the step before it, a shift of h, gave 3 %)."""
    scenario = load_scenario("paper-fig6").replace("motion", initial_length=20.0, travel=8.0)
    chain = scenario.replace("output", dt=0.004).replace(
        "lumped", segment_length=2.0, top_segment="exact"
    )
    reference = lumped.simulate(chain.replace("lumped", time_step=0.00025)).channels
    steps = np.array([0.004, 0.002, 0.001])
    runs = [
        lumped.simulate(chain.replace("lumped", backend="pybullet", time_step=h)).channels
        for h in steps
    ]
    for channel in ("u1", "u2"):
        errors = [rel_l2(run[channel], reference[channel]) for run in runs]
        order = np.polyfit(np.log(steps), np.log(errors), 1)[0]
        assert order > 1.8, f"{channel}: order in h {order:.2f}, desired 2 (errors {errors})"
    error = rel_l2(runs[1]["ac"], reference["ac"])
    assert error < 2e-3, f"ac at h = 2 ms: rel L2 {error:.2e} against Exudyn, tol 2e-3"
