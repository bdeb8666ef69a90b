"""The exact top segment: the free span between the top segment and the sheave held with
its true compliance EA / f, against the paper's whole top bushing."""

import dataclasses

import numpy as np
import pytest

from hoist import lumped
from hoist.core.scenario import Excitation
from hoist.lumped.model import build_model

NONE = Excitation(kind="none")


def rel_l2(run, reference):
    return float(np.linalg.norm(run - reference) / np.linalg.norm(reference))


def test_release_splits_the_free_span_without_a_force_jump(up_trip):
    """At a release the new segment goes where its bushing below and the new top span
    carry the same force; with the free span strained by eps before the release, both
    carry EA eps to within the floor's share f_min / dx (the release pre-strains
    nothing, yet nothing jolts)."""
    scenario = up_trip(20.5, 10.0, top_segment="exact")
    chain = build_model(scenario).ropes[0]
    dx = chain.segment_length
    rigidity = chain.axial_stiffness * dx
    strain = chain.static_tension[20] / rigidity  # the span carries 21 segments
    length = 20.0 + 0.004  # segment 21 has just passed the tangent point by 4 mm
    below = (length - 19.0) * (1.0 + strain)  # the strained span below it
    depth, speed = chain.release_state(length, 3.0, 21, below, 3.0 * (1.0 + strain))
    bushing = chain.axial_stiffness * (below - depth - dx)
    top = chain.top_spring(length, 3.0, 21)
    span = float(top.stiffness * (depth - top.anchor - top.rest))
    assert bushing == pytest.approx(span, rel=1e-12)
    assert bushing == pytest.approx(rigidity * strain, rel=2 * chain.free_length_floor / dx)
    assert speed == pytest.approx(3.0 * (1.0 + strain), rel=1e-12)


@pytest.mark.exudyn
def test_static_hang_of_a_part_segment_stays_put(up_trip):
    """20.5 m of rope with 1 m segments: the top span is half a segment. Started in
    static equilibrium, the hang must report zero dynamic displacement and the top
    span the weight it carries."""
    pytest.importorskip("exudyn")
    base = up_trip(20.5, 10.0, excitation=(NONE, NONE), top_segment="exact")
    still = dataclasses.replace(base.motion, travel=0.0)
    scenario = base.replace(motion=still, output=dataclasses.replace(base.output, t_end=1.0))
    result = lumped.simulate(scenario)
    assert np.abs(result["u1"]).max() < 1e-9
    chain = build_model(scenario).ropes[0]
    top = chain.static_tension[int(result["released1"][0]) - 1]
    np.testing.assert_allclose(result["Ttop1"], top, rtol=1e-9)


@pytest.mark.exudyn
def test_order_in_segment_length(up_trip, converged_galerkin):
    """200 m to 20 m at 6 m/s with the 0.8 Hz excitation, against the converged Galerkin
    model, slopes of log(error) on log(dx) fitted by np.polyfit. Whole segments,
    dx = 1, 2, 4 m: first order (measured 0.93 %, 1.81 %, 3.61 %, slope 0.98), from the
    dx / 2 of extra rope the top bushing holds on average. Exact top span, dx = 2, 4,
    8 m: 0.105 %, 0.103 %, 0.104 %, slope -0.005: the error is no longer the segment
    length (what is left is the rope's distributed inertia at the top and the time
    step), so 8 m segments are 9 times closer than 1 m whole ones."""
    pytest.importorskip("exudyn")
    reference = converged_galerkin(up_trip())["u1"]

    def errors(top_segment, lengths):
        runs = [
            lumped.simulate(up_trip(segment_length=dx, top_segment=top_segment)) for dx in lengths
        ]
        return np.array([rel_l2(run["u1"], reference) for run in runs])

    whole_lengths, exact_lengths = np.array([1.0, 2.0, 4.0]), np.array([2.0, 4.0, 8.0])
    whole, exact = errors("whole", whole_lengths), errors("exact", exact_lengths)
    whole_slope = np.polyfit(np.log(whole_lengths), np.log(whole), 1)[0]
    exact_slope = np.polyfit(np.log(exact_lengths), np.log(exact), 1)[0]
    assert abs(whole_slope - 1.0) <= 0.15, (
        f"whole: order actual {whole_slope:.3f}, desired 1, tolerance 0.15 (errors {whole})"
    )
    assert abs(exact_slope) <= 0.2, (
        f"exact: order actual {exact_slope:.3f}, desired 0, tolerance 0.2 (errors {exact})"
    )
    assert exact.max() <= 0.003, f"exact: errors {exact}, tolerance 0.003"


def test_default_step_is_in_the_second_order_range():
    """The exact top segment's default step with Exudyn (5 ms) is where generalized alpha
    is second order: on the CI lowering (10 m to 200 m, 1.5 and 3 Hz, exact 10 m
    segments) u1's errors against a 0.625 ms run at 5, 2.5 and 1.25 ms have slope 2 on
    log h (np.polyfit; measured 2.15), and the 5 ms error (measured 0.175 %) leaves room
    under the 0.5 % bar against Galerkin for the chain's own 0.2 %: at most 0.3 %."""
    pytest.importorskip("exudyn")
    from pathlib import Path

    from hoist.core.scenario import LumpedSettings, load_scenario

    suites = Path(__file__).resolve().parents[2] / "validate" / "suites"
    chain = load_scenario(suites / "ci-short-lowering.toml").replace(
        "lumped", segment_length=10.0, top_segment="exact"
    )
    default = LumpedSettings().exudyn.exact_time_step
    steps = np.array([default, default / 2, default / 4])
    fine = lumped.simulate(chain.replace("lumped", time_step=default / 8))
    after = fine.t > 1.0  # the validation's t_start: the start-up is not compared
    errors = np.array(
        [
            rel_l2(
                lumped.simulate(chain.replace("lumped", time_step=h))["u1"][after],
                fine["u1"][after],
            )
            for h in steps
        ]
    )
    order = np.polyfit(np.log(steps), np.log(errors), 1)[0]
    assert abs(order - 2.0) <= 0.3, f"order actual {order:.3f}, desired 2, tolerance 0.3 ({errors})"
    assert errors[0] <= 0.003, f"5 ms: error actual {errors[0]:.5f}, tolerance 0.003"
