"""Backend-neutral description of the lumped-mass model (the ADAMS model of Sec. 4.1).

Coordinates are depths y (m, downward positive) along the unwound rope path, measured
from the head-sheave tangent point; segments still wound on the sheave have y < 0.

Rope i is a chain of rigid segments ("cylinders") c = 1, 2, ... of length dx and mass
rho dx. Segment 1 is pinned to lever end i, so it moves with it. Bushing c joins segment
c to segment c + 1 with stiffness EA_i / dx and damping mu EA_i / dx on the relative
velocity (Kelvin-Voigt on the material strain rate).

The prescribed pay-out l_i(t) = l(t) + e_i(t) is the length of rope (unstretched
material, as in the small-strain continuum model) that has passed the tangent point.
Segment c hangs while l_i(t) >= (c - 1) dx: the paper's rule, the sheave has turned by
the arc of the c - 1 segments below it. It is *released* when l_i rises through
(c - 1) dx (lowering) and *captured* when l_i falls below it again (hoisting up), so
the number of hanging segments is always ``released_count(l_i)``: the schedule
``ChainModel.released`` is a function of the pay-out alone, both ways.

The top segment (``lumped.top_segment``) is how the rope between the top hanging
segment n and the sheave is represented; both are a spring-damper from the top
segment up to a point A(t) with rest length R(t), stiffness K(t), damping C(t) and
velocity offset V(t), force K (y_n - A - R) + C (dy_n/dt - V):

* "whole" (the paper's strategy): the first wound segment n + 1 is the anchor,
  riding the sheave at y = S(l_i) - P_(n+1); A = S - P_(n+1), R = dx, K = EA / dx,
  C = mu EA / dx, V = dS/dt. P_c is segment c's arc offset above segment 1 on the
  wound rope and S(l) that of the material point at the tangent point. The top
  bushing holds on average dx / 2 more rope than the true free length, which makes the
  chain's error first order in dx.
* "exact": the free span itself, f = l_i - (n - 1) dx in [0, dx), hangs from the
  tangent point: A = 0, R = f, K = EA / max(f, f_min), C = mu K (bounded as f -> 0 by
  the floor f_min = ``FREE_LENGTH_FLOOR`` dx), V = (1 + eps_n) v_i (the material rate
  of the strained span; v_i below the floor, where the span's length no longer
  follows f). A release splits the free span: the new segment is placed where its
  bushing below and the new top span carry the same force, so nothing jolts and no
  pre-strain is needed. A capture merges the top bushing into the free span.

Pre-strain ("whole" only): wound segments are spaced by dx (1 + eps_c), eps_c the
static strain that bushing c carries once hanging, so the quasi-static chain is a
rigid translation of the wound and released segments along the rope path and a
release or capture changes no force. Without pre-strain, P_c = (c - 1) dx and each
newly released bushing starts slack.

At a capture the top segment leaves the hanging rope: it is fixed to the sheave (a
backend may simply stop connecting it: nothing acts on it until a later release
resets its state), the bushing below it is switched off and the top spring moves
down one segment. Its kinetic energy and its bushing's strain energy leave the
hanging rope (:meth:`RopeChain.segment_energy`, the discrete counterpart of the rope
carried onto the sheave); a release brings the same terms in.

API for a backend (all depths and speeds in the fixed frame, index c - 1 for
segment c, ropes 0 and 1):

* ``ChainModel.initial_state(i)``: hanging count, depths and speeds at t = 0 (static
  equilibrium of the discrete chain, rigid motion at v_i(0) = v(0) + de_i/dt(0)).
* ``ChainModel.released[i, k]``: hanging count once the switches due at t_k are made;
  releases where it rises, captures where it falls (``ChainModel.switches(i)``).
* ``ChainModel.top`` (a :class:`TopSpring` of arrays of shape (2, K + 1): ``anchor``,
  ``rest``, ``stiffness``, ``damping``, ``rate``): the top spring A, R, K, C, V in force
  over the step that ends at t_k (hanging count ``released[:, k - 1]``, geometry of
  t_k), so a backend sets entry k + 1 before integrating from t_k and reads entry k for
  the tension of the state sampled at t_k (``ChainModel.top_tension``).
* ``RopeChain.release_state(length, rate, released, below_depth, below_speed)``:
  where a released segment starts; ``RopeChain.segment_energy`` the energy a switch
  moves; ``ChainModel.rope_energy`` the mechanical energy and powers of a state;
  ``RopeChain.end_segment_mass`` the rope mass the lever end carries (half a segment
  with "exact").
* ``check_rope_length(scenario, pay_out, minimum, why)``: refuse, before the run, a
  rope shorter than the model (``minimum_rope_length``, called by ``build_model``) or
  the backend can hold.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import NamedTuple

import numpy as np

from hoist.core.errors import ScenarioError
from hoist.core.scenario import Scenario, whole_multiple

#: relative tolerance when checking that the time step divides the output interval
_GRID_TOLERANCE = 1e-6
#: f_min / dx for the "exact" top span. The span is stiffened to EA / f_min below it;
#: the extra compliance (f_min - f) / EA it leaves near a release or capture moves the
#: rope end by at most eps f_min (1e-5 m at dx = 10 m and the paper's top strain 1e-3)
#: for the f_min / v it lasts; 1e-3 keeps the Newton matrix well conditioned (a floor of
#: 0.1 dx costs 0.34 % on a 200 m up-trip at dx = 1 m, 1e-3 dx 0.12 %).
FREE_LENGTH_FLOOR = 1e-3
#: segments one rope's chain may have (an engine builds a body for each before the
#: first step): about fifteen times the finest convergence level of the paper's shaft
MAX_SEGMENTS = 50_000
#: segments x integrator steps of a run (the engines' cost is about proportional): a
#: about forty times the finest convergence level of the full paper case
MAX_SEGMENT_STEPS = 2e10
#: memory of the step tables of :func:`build_model` per integrator step (pay-out, rate,
#: released counts and top springs of both ropes, and the temporaries building them)
MODEL_BYTES_PER_STEP = 300
#: memory those tables may take
MAX_MODEL_BYTES = 2**31


class TopSpring(NamedTuple):
    """The spring-damper from the top hanging segment to the sheave (see the module doc).

    Each field is a float or an array: anchor A (m), rest length R (m), stiffness K
    (N/m), damping C (N s/m), velocity offset V (m/s).
    """

    anchor: np.ndarray
    rest: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    rate: np.ndarray


@dataclass(frozen=True)
class RopeChain:
    """One rope as a chain of segments.

    Parameters
    ----------
    segment_length : float
        dx, m.
    segment_mass : float
        rho dx, kg.
    axial_stiffness : float
        Bushing stiffness EA_i / dx, N/m.
    bushing_damping : float
        Bushing damping mu EA_i / dx, N s/m.
    static_tension : numpy.ndarray
        Static tension T_c of bushing c (index c - 1), N: it carries half the suspended
        mass and segments 1..c.
    wound_offset : numpy.ndarray
        P_c (index c - 1), m: arc offset of segment c above segment 1 while wound.
    static_offset : numpy.ndarray
        Q_c (index c - 1), m: the same offset in the statically stretched hanging chain.
    lateral_stiffness : float
        Bushing shear stiffness kGA / dx, N/m (used by 3D backends only).
    bending_stiffness : float
        Bushing bending stiffness EI / dx, N m/rad (used by 3D backends only).
    top_segment : str
        "whole" or "exact" (see the module docstring).
    """

    segment_length: float
    segment_mass: float
    axial_stiffness: float
    bushing_damping: float
    static_tension: np.ndarray
    wound_offset: np.ndarray
    static_offset: np.ndarray
    lateral_stiffness: float = 0.0
    bending_stiffness: float = 0.0
    top_segment: str = "whole"

    @property
    def segments(self) -> int:
        """Number of segments modelled (enough for the longest rope, plus the anchor)."""
        return len(self.wound_offset)

    @property
    def end_segment_mass(self) -> float:
        """Rope mass carried by the rope end (with the lever), kg.

        "whole": a whole segment, as the paper's first cylinder. "exact": half of one,
        the consistent lumping of the rope between segments 1 and 2, so the chain
        holds the rope's mass to second order in dx as it holds its compliance.
        """
        return self.segment_mass if self.top_segment == "whole" else 0.5 * self.segment_mass

    @property
    def free_length_floor(self) -> float:
        """f_min, m: the "exact" top span is no stiffer than EA / f_min."""
        return FREE_LENGTH_FLOOR * self.segment_length

    @cached_property
    def release_length(self) -> np.ndarray:
        """Pay-out at which segment c (index c - 1) reaches the tangent point, (c - 1) dx, m."""
        return self.segment_length * np.arange(self.segments)

    def released_count(self, length) -> np.ndarray:
        """Number of hanging segments when the pay-out is ``length`` (m), either way."""
        return np.searchsorted(self.release_length, np.asarray(length), side="right")

    def sheave_position(self, length, rate=0.0) -> tuple[np.ndarray, np.ndarray]:
        """Arc offset S of the tangent point on the wound rope (m) and its rate (m/s).

        ``length`` and ``rate`` are the pay-out l_i and v_i. A wound segment c sits at
        y_c = S - P_c and moves at dS/dt: with pre-strain the stretched rope runs over
        the sheave (1 + eps) times faster than the material pays out.
        """
        length = np.asarray(length, dtype=float)
        position = np.interp(length, self.release_length, self.wound_offset)
        index = np.clip(self.released_count(length) - 1, 0, self.segments - 2)
        stretch = (self.wound_offset[index + 1] - self.wound_offset[index]) / self.segment_length
        return position, stretch * np.asarray(rate, dtype=float)

    def top_spring(self, length, rate, released) -> TopSpring:
        """The top spring when ``released`` segments hang and the pay-out is ``length``.

        ``length``, ``rate`` (m, m/s) and ``released`` may be arrays of one shape;
        ``released`` need not be ``released_count(length)`` (a backend integrates the
        step to t_k with the count of t_(k-1)).
        """
        length = np.asarray(length, dtype=float)
        rate = np.asarray(rate, dtype=float)
        released = np.asarray(released)
        dx = self.segment_length
        if self.top_segment == "whole":
            sheave, sheave_rate = self.sheave_position(length, rate)
            return TopSpring(
                anchor=sheave - self.wound_offset[released],
                rest=np.full(length.shape, dx),
                stiffness=np.full(length.shape, self.axial_stiffness),
                damping=np.full(length.shape, self.bushing_damping),
                rate=sheave_rate,
            )
        rigidity = self.axial_stiffness * dx
        free = length - (released - 1) * dx
        floor = self.free_length_floor
        stiffness = rigidity / np.maximum(free, floor)
        strain = self.static_tension[released - 1] / rigidity
        return TopSpring(
            anchor=np.zeros(length.shape),
            rest=free,
            stiffness=stiffness,
            damping=self.bushing_damping / self.axial_stiffness * stiffness,
            rate=rate * (1.0 + np.where(free > floor, strain, 0.0)),
        )

    def reference_end(self, length, released) -> np.ndarray:
        """Quasi-static depth of the rope end (segment 1) of this discrete chain, m.

        The top spring carries the static tension of the ``released`` hanging segments
        and the lever share; the bushings below it carry theirs.
        """
        released = np.asarray(released)
        top = self.top_spring(length, 0.0, released)
        tension = self.static_tension[released - 1]
        return top.anchor + top.rest + tension / top.stiffness + self.static_offset[released - 1]

    def release_state(
        self, length: float, rate: float, released: int, below_depth: float, below_speed: float
    ) -> tuple[float, float]:
        """Depth (m) and speed (m/s) a segment starts with when it is released.

        Parameters
        ----------
        length, rate : float
            Pay-out l_i and v_i at the release, m and m/s.
        released : int
            Hanging count once it is released (the new segment is index released - 1).
        below_depth, below_speed : float
            State of the segment below it, m and m/s.

        Returns
        -------
        tuple of float
            "whole": the sheave's state of the segment, S - P and dS/dt. "exact": the
            point of the strained free span where the new bushing below and the new top
            span carry the same elastic and the same damping force (their stiffnesses
            weigh the two ends), so the rope's tension does not jump.
        """
        if self.top_segment == "whole":
            sheave, sheave_rate = self.sheave_position(length, rate)
            return float(sheave - self.wound_offset[released - 1]), float(sheave_rate)
        top = self.top_spring(length, rate, released)
        weight = float(top.stiffness) / (float(top.stiffness) + self.axial_stiffness)
        depth = weight * float(top.anchor + top.rest) + (1.0 - weight) * (
            below_depth - self.segment_length
        )
        return depth, weight * float(top.rate) + (1.0 - weight) * below_speed

    def segment_energy(self, below_depth: float, depth: float, speed: float) -> float:
        """Kinetic energy of a segment and strain energy of its bushing below, J.

        What a capture takes out of the hanging rope (and a release brings in), for a
        segment at ``depth`` moving at ``speed`` above one at ``below_depth`` (m, m/s,
        fixed frame).
        """
        stretch = below_depth - depth - self.segment_length
        return 0.5 * (self.segment_mass * speed**2 + self.axial_stiffness * stretch**2)

    def release_times(self, times: np.ndarray, length: np.ndarray) -> np.ndarray:
        """First release time of every segment on a time grid, s (NaN: never released).

        A segment is released at the first grid time at which l_i(t) >= (c - 1) dx;
        segments hanging at t = 0 get 0. A release at t_k sets up the step from t_k,
        so it first shows in the state (and the samples) of t_k + h.
        """
        ever = np.maximum.accumulate(length)
        index = np.searchsorted(ever, self.release_length, side="left")
        out = np.full(self.segments, np.nan)
        ok = index < len(times)
        out[ok] = times[index[ok]]
        return out


@dataclass(frozen=True)
class LeverModel:
    """Balance lever (uniform bar) with the conveyance at its midpoint.

    Its generalized coordinates are the depths of its two ends, y_1 and y_2 (the rope
    ends), so the conveyance depth is (y_1 + y_2) / 2 and the lever angle
    asin((y_2 - y_1) / L). Using end depths is exact for positions; it neglects only
    cos(angle) in the rotary inertia of the 1 kg lever and the sideways swing of its
    ends (about 2 mm at 0.03 rad), which a 1D rope model cannot carry anyway.

    Parameters
    ----------
    length : float
        Distance between the rope attachments, m.
    mass_matrix : numpy.ndarray
        2 x 2 mass matrix of lever plus conveyance in (y_1, y_2), kg.
    weight : numpy.ndarray
        Gravity generalized force on (y_1, y_2), N.
    """

    length: float
    mass_matrix: np.ndarray
    weight: np.ndarray

    @property
    def bar_mass(self) -> float:
        """Mass of the lever bar, kg (from the uniform-bar part of the mass matrix)."""
        return float(6.0 * (self.mass_matrix[0, 0] - self.mass_matrix[0, 1]))

    @property
    def conveyance_mass(self) -> float:
        """Mass of the conveyance at the lever midpoint, kg."""
        return float(4.0 * self.mass_matrix[0, 1] - 2.0 * self.bar_mass / 3.0)

    def rope_forces(self, end_acceleration: np.ndarray) -> np.ndarray:
        """Tension the two ropes exert on the lever, N, from the end accelerations.

        From the lever's equation of motion M a = W - F, so ``end_acceleration`` of
        shape (..., 2) gives F of the same shape.
        """
        return self.weight - end_acceleration @ self.mass_matrix.T


@dataclass(frozen=True)
class ChainModel:
    """The whole discrete model and its schedule, independent of the engine.

    Parameters
    ----------
    ropes : tuple of RopeChain
        Rope 1 and rope 2.
    lever : LeverModel
        Lever with conveyance.
    gravity : float
        m/s^2.
    time_step : float
        Integrator step h, s.
    step_times : numpy.ndarray
        t_k = k h for k = 0..K, s.
    pay_out, pay_out_rate : numpy.ndarray
        l_i(t_k) and v_i(t_k), shape (2, K + 1), m and m/s.
    released : numpy.ndarray
        Hanging segments of each rope once the releases and captures due at t_k are
        made, shape (2, K + 1), int.
    top : TopSpring
        Arrays of shape (2, K + 1): the top spring in force over the step that ends at
        t_k (hanging count ``released[:, k - 1]``, ``released[:, 0]`` for k = 0, at the
        pay-out of t_k).
    output_stride : int
        Steps per output sample.
    prestrain : bool
        Whether wound segments are pre-strained ("whole" top segment only).
    top_segment : str
        "whole" or "exact".
    """

    ropes: tuple[RopeChain, RopeChain]
    lever: LeverModel
    gravity: float
    time_step: float
    step_times: np.ndarray
    pay_out: np.ndarray
    pay_out_rate: np.ndarray
    released: np.ndarray
    top: TopSpring
    output_stride: int
    prestrain: bool
    top_segment: str = "whole"

    @property
    def steps(self) -> int:
        """Number of integration steps K."""
        return len(self.step_times) - 1

    @property
    def output_times(self) -> np.ndarray:
        """Times of the output samples, s."""
        return self.step_times[:: self.output_stride]

    @property
    def stepping_count(self) -> np.ndarray:
        """Hanging segments during the step that ends at t_k, shape (2, K + 1).

        What a sample at t_k, taken before the switches due at t_k, reports.
        """
        return _stepping_count(self.released)

    def switches(self, rope: int) -> tuple[np.ndarray, np.ndarray]:
        """Steps k at which rope ``rope`` releases or captures, and the count change there.

        A positive change is that many releases, a negative one captures; they are made
        at t_k and first show in the state of t_(k+1).
        """
        change = np.diff(self.released[rope])
        steps = np.flatnonzero(change) + 1
        return steps, change[steps - 1]

    def initial_state(self, rope: int) -> tuple[int, np.ndarray, float]:
        """Hanging count, depths of the hanging segments (m) and their speed (m/s) at t = 0.

        The hanging chain is in the static equilibrium of the discrete model (the strain
        it assumes: the Galerkin model's u = 0) and in rigid motion at the top spring's
        rate, v_i(0) = v(0) + de_i/dt(0) of its rope times the stretch of the rope
        paying out (the Galerkin model's du/dt = 0), so the run starts without a
        transient.
        """
        chain = self.ropes[rope]
        released = int(self.released[rope, 0])
        end = float(chain.reference_end(self.pay_out[rope, 0], released))
        depth = end - chain.static_offset[:released]
        return released, depth, float(self.top.rate[rope, 0])

    def top_tension(self, rope: int, k: int, depth: float, speed: float) -> float:
        """Tension of the top spring over the step that ends at t_k, N.

        ``depth``, ``speed``: state of the top hanging segment at t_k (m, m/s, fixed
        frame).
        """
        top = self.top
        stretch = depth - top.anchor[rope, k] - top.rest[rope, k]
        return float(
            top.stiffness[rope, k] * stretch + top.damping[rope, k] * (speed - top.rate[rope, k])
        )

    def rope_energy(self, k: int, depths, speeds) -> dict[str, float]:
        """Mechanical energy of the hanging system at t_k and the powers acting on it.

        Parameters
        ----------
        k : int
            Step index of the state.
        depths, speeds : sequence of numpy.ndarray
            Per rope, depth (m) and speed (m/s) of each hanging segment in the fixed
            frame, index 0 the rope end.

        Returns
        -------
        dict
            "energy": kinetic energy of the lever, conveyance and hanging segments plus
            the strain energy of the bushings between hanging segments, J. The top
            spring counts as the drive: "drive_power" is the power of its tension on
            the top segment, "gravity_power" that of gravity, "damping_power" the rate
            of dissipation in the bushings (positive), W. Between switches
            d(energy)/dt = drive_power + gravity_power - damping_power; a capture takes
            ``RopeChain.segment_energy`` out, a release brings it in.
        """
        ends = np.array([speeds[0][0], speeds[1][0]])
        energy = 0.5 * ends @ self.lever.mass_matrix @ ends
        gravity = float(self.lever.weight @ ends)
        damping = drive = 0.0
        for i, chain in enumerate(self.ropes):
            y, v = np.asarray(depths[i]), np.asarray(speeds[i])
            stretch = y[:-1] - y[1:] - chain.segment_length
            rate = v[:-1] - v[1:]
            mass = np.full(len(v), chain.segment_mass)
            mass[0] = chain.end_segment_mass
            energy += 0.5 * (mass @ v**2 + chain.axial_stiffness * stretch @ stretch)
            gravity += self.gravity * mass @ v
            damping += chain.bushing_damping * rate @ rate
            drive -= self.top_tension(i, k, y[-1], v[-1]) * v[-1]
        return {
            "energy": float(energy),
            "drive_power": drive,
            "gravity_power": gravity,
            "damping_power": float(damping),
        }


def _stepping_count(released: np.ndarray) -> np.ndarray:
    """``released`` one step late: the count of t_(k-1) (of t_0 for k = 0)."""
    return np.concatenate((released[:, :1], released[:, :-1]), axis=1)


def minimum_rope_length(segment_length: float, top_segment: str) -> float:
    """Shortest rope the chain represents, m.

    "whole": half a segment; shorter, the one bushing left would hold more than twice
    the rope's compliance. "exact": the floor f_min of the free span, below which its
    stiffness is bounded.
    """
    if top_segment == "whole":
        return 0.5 * segment_length
    return FREE_LENGTH_FLOOR * segment_length


def check_rope_length(scenario: Scenario, pay_out: np.ndarray, minimum: float, why: str) -> None:
    """Refuse a run on which a rope gets shorter than ``minimum`` (m), before it starts.

    Parameters
    ----------
    scenario : Scenario
        The run (names the key: ``motion.travel`` when the travel alone ends too short,
        else the excitation of the rope).
    pay_out : numpy.ndarray
        l_i(t_k), shape (2, K + 1), m.
    minimum : float
        Shortest length held, m (:func:`minimum_rope_length`, or a backend's own).
    why : str
        What cannot hold it, for the message.
    """
    end = scenario.motion.initial_length + scenario.motion.travel
    if end < minimum:
        raise ScenarioError(
            "motion.travel",
            f"the rope would shorten to {end:g} m, below the {minimum:g} m that {why} can hold",
        )
    for i, length in enumerate(pay_out):
        shortest = float(length.min())
        if shortest < minimum:
            raise ScenarioError(
                f"excitation[{i}]",
                f"rope {i + 1} shortens to {shortest:.4g} m, below the {minimum:g} m that "
                f"{why} can hold",
            )


def _check_settings(scenario: Scenario) -> None:
    settings = scenario.lumped
    dx, h, dt = settings.segment_length, settings.time_step, scenario.output.dt
    shortest = scenario.motion.initial_length
    # a default step depends on the backend and the top segment: say it was not the file's
    origin = (
        "" if "time_step" in settings.given else " (the default for this backend and top segment)"
    )
    step = f"{h:g} s{origin}"
    if settings.top_segment == "whole" and whole_multiple(shortest, dx) is None:
        raise ScenarioError(
            "lumped.segment_length",
            f"{dx:g} m must divide the initial rope length {shortest:g} m a whole number of "
            "times, so the rope hanging at t = 0 is made of whole segments (or use "
            'lumped.top_segment = "exact")',
        )
    if h > dt * (1.0 + _GRID_TOLERANCE):
        raise ScenarioError(
            "lumped.time_step",
            f"{step} is larger than the output interval output.dt = {dt:g} s",
        )
    if whole_multiple(dt, h) is None:
        raise ScenarioError(
            "lumped.time_step",
            f"{step} must divide the output interval output.dt = {dt:g} s a whole number "
            "of times, so every output sample falls on a step",
        )


def check_size(scenario: Scenario) -> None:
    """Refuse a chain too big to build or run: its segments, segments x steps, memory.

    Checked before anything is allocated (the step tables of :func:`build_model` hold
    :data:`MODEL_BYTES_PER_STEP` per step, an engine builds one body per segment).

    Raises
    ------
    ScenarioError
        Naming ``lumped.segment_length`` or ``lumped.time_step`` and the numbers.
    """
    dx, h = scenario.lumped.segment_length, scenario.lumped.time_step
    times = scenario.times()
    longest = max(float(np.max(scenario.rope_kinematics(i, times).position)) for i in range(2))
    segments = int(np.ceil(longest * 1.01 / dx)) + 2  # as build_model counts them
    if segments > MAX_SEGMENTS:
        raise ScenarioError(
            "lumped.segment_length",
            f"{dx:g} m cuts the {longest:.4g} m rope into {segments:.3g} segments; at most "
            f"{MAX_SEGMENTS} (lengthen the segments)",
        )
    steps = scenario.t_end / h
    work = 2 * segments * steps
    if work > MAX_SEGMENT_STEPS:
        raise ScenarioError(
            "lumped.segment_length",
            f"{2 * segments} segments over {steps:.3g} steps of {h:g} s are {work:.3g} "
            f"segment steps; at most {MAX_SEGMENT_STEPS:.0e} (lengthen lumped.segment_length "
            "or lumped.time_step, or shorten the run)",
        )
    size = steps * MODEL_BYTES_PER_STEP
    if size > MAX_MODEL_BYTES:
        raise ScenarioError(
            "lumped.time_step",
            f"{h:g} s over the {scenario.t_end:.6g} s run is {steps:.3g} steps, whose tables "
            f"take {size / 2**30:.3g} GiB; at most {MAX_MODEL_BYTES / 2**30:g} GiB (lengthen "
            "the step or shorten the run)",
        )


def build_model(scenario: Scenario) -> ChainModel:
    """Discretize ``scenario`` into the lumped chain model.

    Raises
    ------
    ScenarioError
        If the segment length or the time step do not fit the scenario, or a rope gets
        shorter than the chain can represent.
    """
    _check_settings(scenario)
    settings = scenario.lumped
    dx = settings.segment_length
    stride = int(round(scenario.output.dt / settings.time_step))
    h = scenario.output.dt / stride
    out_times = scenario.times()
    step_times = np.arange((len(out_times) - 1) * stride + 1) * h
    kin = [scenario.rope_kinematics(i, step_times) for i in range(2)]
    pay_out = np.array([k.position for k in kin])
    rate = np.array([k.velocity for k in kin])
    check_rope_length(
        scenario,
        pay_out,
        minimum_rope_length(dx, settings.top_segment),
        f'the lumped chain (dx = {dx:g} m, top segment "{settings.top_segment}")',
    )
    g = scenario.gravity
    mass = scenario.rope.density * dx
    half_load = 0.5 * scenario.suspended_mass
    prestrain = settings.prestrain and settings.top_segment == "whole"
    ropes = []
    for i, ea in enumerate(scenario.rope.axial_stiffness):
        # the anchor (first wound segment) of the longest rope, plus one spare
        count = int(np.ceil(pay_out[i].max() * (1.0 + 0.01) / dx)) + 2
        c = np.arange(1, count + 1)
        # bushing c carries the lever share, the rope end and segments 2..c
        end = mass if settings.top_segment == "whole" else 0.5 * mass
        tension = (half_load + end + (c - 1) * mass) * g
        strain = tension / ea
        static = np.concatenate(([0.0], np.cumsum(dx * (1.0 + strain))[:-1]))
        wound = static if prestrain else (c - 1) * dx
        ropes.append(
            RopeChain(
                segment_length=dx,
                segment_mass=mass,
                axial_stiffness=ea / dx,
                bushing_damping=scenario.rope.damping * ea / dx,
                static_tension=tension,
                wound_offset=np.asarray(wound, dtype=float),
                static_offset=static,
                lateral_stiffness=settings.lateral_stiffness / dx,
                bending_stiffness=settings.bending_stiffness / dx,
                top_segment=settings.top_segment,
            )
        )
    conveyance, bar = scenario.conveyance.mass, scenario.lever.mass
    mass_matrix = 0.25 * conveyance * np.ones((2, 2)) + bar / 6.0 * np.array(
        [[2.0, 1.0], [1.0, 2.0]]
    )
    lever = LeverModel(
        length=scenario.lever.length,
        mass_matrix=mass_matrix,
        weight=np.full(2, half_load * g),
    )
    released = np.array([ropes[i].released_count(pay_out[i]) for i in range(2)])
    stepping = _stepping_count(released)
    tops = [ropes[i].top_spring(pay_out[i], rate[i], stepping[i]) for i in range(2)]
    return ChainModel(
        ropes=(ropes[0], ropes[1]),
        lever=lever,
        gravity=g,
        time_step=h,
        step_times=step_times,
        pay_out=pay_out,
        pay_out_rate=rate,
        released=released,
        top=TopSpring(*(np.array(field) for field in zip(*tops, strict=True))),
        output_stride=stride,
        prestrain=prestrain,
        top_segment=settings.top_segment,
    )
