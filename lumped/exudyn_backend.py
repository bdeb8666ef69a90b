"""Exudyn backend: the chain model as blocks of 1D coordinates with constant matrices.

Four choices make it fast (on the full paper run, 2 x 1502 segments):

* Blocks, not one item per segment. A rope's segments come in blocks of
  ``BLOCK_SEGMENTS``: all but the last of a block are the coordinates of one
  NodeGenericODE2, the last is a Node1D of its own. One ObjectGenericODE2 per block,
  over the segment below (the rope end or the last of the block below: one shared
  coordinate, not a whole node), the block's node and its last segment, carries the
  block's masses and the bushings that hang its segments from the one below:
  constant sparse K and D and the rest lengths in the force vector, a
  K q + D dq/dt - f that Exudyn evaluates without the marker data and Jacobians it
  builds for every CoordinateSpringDamper at every evaluation (their force
  evaluation was most of the solver's time), and no Mass1D per segment. Given a
  Jacobian function that adds nothing, Exudyn adds K + factor D itself (sparse);
  without one it differentiates the object numerically, a dense block per refresh.
* No constraints. A wound segment does nothing until its release, so it is not held
  at all: a free, unloaded, unconnected coordinate at rest, a trivial diagonal entry
  of the Newton matrix. The sheave acts only through the top spring of
  :mod:`lumped.model` (to the first wound segment, or the exact free span to the
  tangent point), a spring-damper from ground whose position and velocity offsets (and,
  for the exact span, stiffness and damping) are set before every step. There is one
  per node; the top segment's node has it on, its marker on the top segment.
  At a release the segment gets the state of :meth:`~lumped.model.RopeChain.release_state`,
  its block's matrices get one bushing more, and the top spring moves up one segment
  (its marker's coordinate, or the next node's spring). A capture is the reverse
  without touching the state: the top segment's bushing leaves its block's matrices
  (so it is a free unconnected coordinate again) and the top spring moves down.
* No loads. The model is integrated in a freely falling frame, y' = y - g t^2 / 2, in
  which uniform gravity vanishes for every body (exact); the anchor offsets carry the
  frame's motion instead, and wound segments need no gravity switched on at release.
  (A fixed frame with gravity in the block force vectors moved the reference runs by
  up to 2e-4, far more than rounding: not used.)
* A constant Jacobian between releases and captures, so the modified Newton method of
  Exudyn's generalized-alpha solver factorizes only there (about 20 per second); with
  the exact span, whose stiffness changes every step, also when that stiffness has
  drifted by ``JACOBIAN_DRIFT`` (left to Exudyn's contractivity test, 7 Newton
  iterations a step; refreshed every step, a factorization a step: both slower).
  Exudyn evaluates the residual twice a step even as a linear solve
  (``newton.active = False`` with the matrix refreshed at every switch): that saves only
  the extra iterations at switches and moves the results by the Newton tolerance there,
  so it is not used.

The bushing forces of a block are K q - f, a difference of terms of the size of k y'
(k about 5e8 N/m, y' up to 126 km after 160 s): they carry about 0.01 N of rounding
where a spring-damper's k (y'_c - y'_(c+1) - dx) carries almost none, so the results
differ from the spring-damper chain's by rounding, a few 1e-10 relative on the short
reference runs (``tests/lumped/test_exudyn_reference.py``) and up to 5e-9 (ac; u1
1.4e-9) on the full paper run. The top spring stays a spring-damper: in the block, with
its anchor in f, its rounding grows with EA / f on the exact span (2e-9 on the
reference runs).

Python runs once a step only to set the top spring's offsets (precomputed tables; no
Exudyn item reads a table by itself, and a symbolic user function cannot index one with
the time). Releases, captures and matrix refreshes are scheduled before the run, since
the pay-out is prescribed, and act only at their steps, like the samples. Measured
figures: ``docs/performance.md`` (``python benchmarks/run.py``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hoist.core import interrupt
from hoist.core.errors import HoistError
from hoist.core.results import Progress
from hoist.lumped.backend import PROGRESS_INTERVAL, RunRecord
from hoist.lumped.model import ChainModel

#: Newton relative tolerance; 1e-8 stalls with bushing stiffness near 5e8 N/m
NEWTON_TOLERANCE = 1e-6
#: generalized-alpha spectral radius: damps the chain's kHz modes, keeps the slow ones
SPECTRAL_RADIUS = 0.8
#: relative change of the exact span's stiffness EA / f after which the Newton matrix is
#: refreshed (see _StepControl._drive)
JACOBIAN_DRIFT = 0.05
#: segments per block object (see the module docstring): small blocks cost
#: more per segment in the residual, large ones in the Jacobian of the top spring (a
#: connector to a node has that node's square block); 32 to 128 run alike
BLOCK_SEGMENTS = 64


def import_exudyn():
    """Import exudyn, or explain how to install it."""
    try:
        import exudyn
        import exudyn.itemInterface
    except ImportError:
        raise HoistError(
            "the lumped model's Exudyn backend needs exudyn: pip install 'hoist-xval[exudyn]'"
        ) from None
    return exudyn


@dataclass
class _Block:
    """One block object: the bushings that hang segments ``first`` .. ``first + size - 1``.

    ``item`` is its ObjectGenericODE2, whose local coordinate 0 is the segment below and
    j the block's segment ``first + j - 1``; ``stiffness`` k and ``damping`` d are a
    bushing's, N/m and N s/m, and ``rest_force`` is k dx, N. Masses are constant, so
    each block object carries its segments' masses from the start, wound or hanging.
    """

    item: int
    first: int
    size: int
    stiffness: float
    damping: float
    rest_force: float

    @classmethod
    def of(cls, chain, first: int, size: int) -> _Block:
        """The block of ``chain``'s segments ``first`` .. ``first + size - 1`` (0-based)."""
        k = chain.axial_stiffness
        return cls(-1, first, size, k, chain.bushing_damping, k * chain.segment_length)

    def mass_matrix(self, exu, segment_mass: float):
        """The (sparse, diagonal) mass matrix: the block's segments; the one below is
        its own block's (or the lever's)."""
        local = np.arange(1, self.size + 1)
        mass = exu.MatrixContainer()
        triplets = np.column_stack([local, local, np.full(self.size, segment_mass)])
        mass.SetWithSparseMatrix(triplets, self.size + 1, self.size + 1, False)
        return mass

    def matrices(self, exu, released: int):
        """Stiffness, damping and force vector with ``released`` hanging segments.

        The first h = released - first bushings (0 to size) act, on local coordinates
        0 to h. A bushing joining segment c to the hanging segment c + 1 above it
        (depths y_c > y_(c+1)) has the force k (y_c - y_(c+1) - dx) +
        d (dy_c/dt - dy_(c+1)/dt), as the CoordinateSpringDamper it replaces: K q +
        D dq/dt - f with tridiagonal K and D (sparse triplets, one per entry) and the
        rest length in f, k dx on the lowest coordinate of the chain and -k dx on its
        top (on the segments between, the two bushings' terms cancel).
        """
        hanging = min(max(released - self.first, 0), self.size)
        size = self.size + 1
        stiffness, damping = exu.MatrixContainer(), exu.MatrixContainer()
        force = [0.0] * size
        if hanging:
            rows = np.arange(hanging + 1)
            diagonal = np.full(hanging + 1, 2.0)
            diagonal[[0, -1]] = 1.0
            lower, upper = rows[:-1], rows[1:]
            shape = np.concatenate([diagonal, -np.ones(2 * hanging)])
            index = np.concatenate([rows, lower, upper]), np.concatenate([rows, upper, lower])
            for matrix, value in ((stiffness, self.stiffness), (damping, self.damping)):
                matrix.SetWithSparseMatrix(np.column_stack([*index, value * shape]), size, size)
            force[0] = self.rest_force
            force[hanging] = -self.rest_force
        else:
            for matrix in (stiffness, damping):
                matrix.Initialize(size, size, False)
        return stiffness, damping, force


@dataclass
class _RopeItems:
    """Exudyn item numbers of one rope, and its release state.

    ``places[c]`` is the (node, coordinate) of segment c (0-based), ``blocks[b]``
    carries the bushings below the segments of block b, ``top_springs[node]`` is the
    (spring, marker) that joins the node's top segment to the sheave;
    ``coordinate[c]`` is the ODE2 index of segment c. ``captured`` and
    ``released_energy`` add up :meth:`~lumped.model.RopeChain.segment_energy` of the
    captures and releases so far, J.
    """

    places: list[tuple[int, int]]
    blocks: list[_Block]
    top_springs: dict[int, tuple[int, int]]
    released: int
    coordinate: list[int] | None = None
    captured: float = 0.0
    released_energy: float = 0.0

    def block_of(self, segment: int) -> _Block:
        """The block whose object holds the bushing from ``segment - 1`` up to ``segment``."""
        # every block but the last is full
        return self.blocks[(segment - 1) // self.blocks[0].size]

    def spring_of(self, segment: int) -> tuple[int, int]:
        """The (spring, marker) that can hold ``segment`` as the top segment."""
        return self.top_springs[self.places[segment][0]]


class ExudynBackend:
    """Runs a :class:`~lumped.model.ChainModel` with Exudyn's generalized-alpha solver.

    Parameters
    ----------
    threads : int
        Exudyn worker threads (1 is fastest here: the per-step work is too small to
        split).
    show_timers : bool
        Print Exudyn's solver statistics and CPU-time breakdown after the run.
    keep_states : bool
        Keep the state of every hanging segment at each sample in ``RunRecord.states``
        (for energy balances; costs memory and time on long runs).
    block_segments : int
        Segments per block (see the module docstring); the results do not depend on it
        beyond rounding.
    """

    name = "exudyn"

    def __init__(
        self,
        threads: int = 1,
        show_timers: bool = False,
        keep_states: bool = False,
        block_segments: int = BLOCK_SEGMENTS,
    ):
        self.threads = threads
        self.show_timers = show_timers
        self.keep_states = keep_states
        self.block_segments = block_segments

    def run(self, model: ChainModel, progress: Progress | None = None) -> RunRecord:
        exu = import_exudyn()
        system = exu.SystemContainer()
        mbs = system.AddSystem()
        ropes = self._build(exu.itemInterface, exu, mbs, model)
        mbs.Assemble()
        for rope in ropes:
            rope.coordinate = [mbs.GetNodeODE2Index(node) + j for node, j in rope.places]
        record = RunRecord()
        # a stop signal becomes a flag the step callback polls: raised inside Exudyn's
        # C++ loop it would abort the solve and lose the samples
        with interrupt.deferred() as stop:
            step = _StepControl(mbs, exu, model, ropes, record, progress, stop, self.keep_states)
            mbs.SetPreStepUserFunction(step)
            try:
                ok = mbs.SolveDynamic(self._settings(exu, model))
            except (RuntimeError, SystemError, ValueError) as exc:
                ok = False
                record.stop_reason = "diverged"
                record.message = f"Exudyn stopped near t = {step.time:.3f} s: {exc}"
            if step.error is not None:
                raise step.error
            step.finish(ok)
        return record

    def _build(self, items, exu, mbs, model: ChainModel) -> list[_RopeItems]:
        ground = mbs.AddNode(items.NodePointGround())
        ground_marker = mbs.AddMarker(items.MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))
        initial = [model.initial_state(i) for i in range(2)]
        ends = [
            mbs.AddNode(
                items.Node1D(
                    referenceCoordinates=[0.0],
                    initialCoordinates=[depth[0]],
                    initialVelocities=[speed],
                )
            )
            for _, depth, speed in initial
        ]
        # segment 1 of each rope is pinned to its lever end: one body with the lever
        end_mass = model.lever.mass_matrix + np.diag([c.end_segment_mass for c in model.ropes])
        mbs.AddObject(
            items.ObjectGenericODE2(
                nodeNumbers=ends, massMatrix=exu.MatrixContainer(end_mass), forceVector=[0.0, 0.0]
            )
        )
        # the block objects' Jacobian is K + factor D, added by Exudyn itself once a
        # Jacobian function is given (without one it differentiates numerically)
        no_extra = exu.MatrixContainer()
        no_extra.Initialize(0, 0, False)

        def bushing_jacobian(mbs, t, item, q, q_t, factor, factor_t):
            return no_extra

        ropes = []
        for i, chain in enumerate(model.ropes):
            released, depth, speed = initial[i]
            start = -chain.wound_offset
            start[:released] = depth[:released]
            velocity = np.zeros(chain.segments)
            velocity[:released] = speed
            # (node, coordinate) of every segment; segment 1 is the rope end
            places = [(ends[i], 0)]
            blocks = []
            for first in range(1, chain.segments, self.block_segments):
                size = min(self.block_segments, chain.segments - first)
                # a block's last segment is a Node1D of its own, so the block above
                # shares one coordinate with it, not a whole node
                last = first + size - 1
                nodes = [places[-1][0]]
                if size > 1:
                    nodes.append(
                        mbs.AddNode(
                            items.NodeGenericODE2(
                                numberOfODE2Coordinates=size - 1,
                                referenceCoordinates=[0.0] * (size - 1),
                                initialCoordinates=start[first:last].tolist(),
                                initialCoordinates_t=velocity[first:last].tolist(),
                            )
                        )
                    )
                    places += [(nodes[-1], j) for j in range(size - 1)]
                nodes.append(
                    mbs.AddNode(
                        items.Node1D(
                            referenceCoordinates=[0.0],
                            initialCoordinates=[start[last]],
                            initialVelocities=[velocity[last]],
                        )
                    )
                )
                places.append((nodes[-1], 0))
                block = _Block.of(chain, first, size)
                stiffness, damping, force = block.matrices(exu, released)
                block.item = mbs.AddObject(
                    items.ObjectGenericODE2(
                        nodeNumbers=nodes,
                        massMatrix=block.mass_matrix(exu, chain.segment_mass),
                        stiffnessMatrix=stiffness,
                        dampingMatrix=damping,
                        forceVector=force,
                        jacobianUserFunction=bushing_jacobian,
                    )
                )
                blocks.append(block)
            rope = _RopeItems(places, blocks, {}, released)
            top_node, top_coordinate = places[released - 1]
            # one top spring per node; its marker's coordinate follows the top segment
            # within the node
            for node in dict.fromkeys(node for node, _ in places):
                marker = mbs.AddMarker(
                    items.MarkerNodeCoordinate(
                        nodeNumber=node, coordinate=top_coordinate if node == top_node else 0
                    )
                )
                # the Ext variant has a velocity offset: the anchor moves with the sheave
                spring = mbs.AddObject(
                    items.CoordinateSpringDamperExt(
                        markerNumbers=[ground_marker, marker],
                        stiffness=chain.axial_stiffness,
                        damping=chain.bushing_damping,
                        activeConnector=node == top_node,
                    )
                )
                rope.top_springs[node] = (spring, marker)
            ropes.append(rope)
        return ropes

    def _settings(self, exu, model: ChainModel):
        settings = exu.SimulationSettings()
        settings.solution.file.write = False
        settings.solution.sensors.active = False
        ti = settings.timeIntegration
        ti.numberOfSteps = model.steps
        ti.endTime = float(model.step_times[-1])
        ti.verboseMode = 1 if self.show_timers else 0
        ti.adaptiveStep = False
        ti.newton.useModifiedNewton = True
        ti.newton.relativeTolerance = NEWTON_TOLERANCE
        ti.generalizedAlpha.spectralRadius = SPECTRAL_RADIUS
        ti.generalizedAlpha.computeInitialAccelerations = True
        settings.linearSolver.solverType = exu.LinearSolverType.EigenSparse
        settings.parallel.numberOfThreads = self.threads
        settings.show.statistics = self.show_timers
        settings.show.computationTime = self.show_timers
        return settings


class _StepControl:
    """Pre-step callback: samples outputs, releases and captures segments, drives the top.

    Exudyn calls it with t = t_(k+1), the end of the step about to be taken, while the
    system state is still that of t_k. The sample comes first: a release or capture due
    at t_k only sets up the start of the step to t_(k+1). Sampled after it, the top
    bushing would be the new one, whose stretch was just set to its static value (its
    tension read exactly the pre-strain, or 0 without pre-strain, at every sample on a
    release), and the released count would not be that of the chain that produced the
    rest of the sample.

    Everything but the drive is scheduled before the run (the pay-out is prescribed):
    ``actions[k]`` says whether step k samples, switches or refreshes the Newton matrix,
    and on every other step the callback only sets the top spring's precomputed offsets.
    """

    def __init__(self, mbs, exu, model: ChainModel, ropes, record, progress, stop, keep_states):
        self.mbs, self.exu, self.model, self.ropes = mbs, exu, model, ropes
        self.record, self.progress, self.stop = record, progress, stop
        self.keep_states = keep_states
        self.h = model.time_step
        self.time = 0.0
        self.error: Exception | None = None
        self.next_progress = 0.0
        self.ends = [rope.coordinate[0] for rope in ropes]
        # ODE2 index -> (depth, speed) in the falling frame of the segments released at
        # this step, until they are written
        self.released_states: dict[int, tuple[float, float]] = {}
        # after 160 s the frame has fallen 126 km; doubles still resolve 3e-11 m there,
        # far below the millimetre stretch of a bushing
        self.fall = 0.5 * model.gravity * model.step_times**2
        self.fall_rate = model.gravity * model.step_times
        # plain Python lists: this callback runs every step, and per-element access to
        # numpy arrays costs several times more
        top = model.top
        self.schedule = model.released.tolist()
        self.top_offset = (top.anchor + top.rest - self.fall).tolist()
        self.top_speed = (top.rate - self.fall_rate).tolist()
        self.actions = self._actions(model)
        # the whole segment's spring keeps its stiffness; the exact span's changes
        self.top_stiffness = top.stiffness.tolist() if model.top_segment == "exact" else None
        self.top_damping = top.damping.tolist()
        self.springs = [rope.spring_of(rope.released - 1)[0] for rope in ropes]
        # the solver evaluates initial accelerations before the first callback
        for i in range(2):
            self._drive(i, 0)

    def _actions(self, model: ChainModel) -> list[bool]:
        """Per step k: does the callback at t_(k+1) sample, switch or refresh the matrix?"""
        steps = model.steps + 1
        due = np.zeros(steps, dtype=bool)
        due[:: model.output_stride] = True
        due[1:] |= np.any(np.diff(model.released, axis=1) != 0, axis=0)
        # Newton matrix refreshed before the step from t_k where the exact span's
        # stiffness drifted (at a switch of whole segments the modified Newton method
        # finds the old matrix too slow by itself and refreshes it)
        self.refresh = np.zeros(steps, dtype=bool)
        if model.top_segment == "exact":
            self.refresh[:-1] = _refresh_steps(model.top.stiffness)[1:]
        due |= self.refresh
        return due.tolist()

    def __call__(self, mbs, t: float) -> bool:
        k = int(round(t / self.h)) - 1
        if not self.actions[k]:
            self._drive(0, k + 1)
            self._drive(1, k + 1)
            return True
        self.time = k * self.h
        try:
            if k % self.model.output_stride == 0 and not self._sample(k):
                return False
            for i in range(2):
                self._switch_due(i, k)
            if self.released_states:
                self._set_released_states()
            for i in range(2):
                self._drive(i, k + 1)
            if self.refresh[k]:
                mbs.solverSignalJacobianUpdate = True
            self.record.steps = k
            if self.progress is not None and t >= self.next_progress:
                self.progress(self.time)
                self.next_progress = t + PROGRESS_INTERVAL
        except KeyboardInterrupt:
            self.stop.set()
        except Exception as exc:
            # Exudyn would wrap it in a generic solver failure; stop and re-raise it as is
            self.error = exc
            return False
        if self.stop.is_set:
            self.record.stop_reason = "interrupted"
            self.record.message = f"interrupted at t = {self.time:.3f} s"
            return False
        return True

    def finish(self, ok: bool) -> None:
        """Take the last sample after a completed solve, or note why it stopped."""
        if self.record.stop_reason != "completed":
            return
        if not ok:
            self.record.stop_reason = "diverged"
            self.record.message = f"Exudyn's Newton iteration failed near t = {self.time:.3f} s"
            return
        k = self.model.steps
        self.record.steps = k
        if self._sample(k) and self.progress is not None:
            self.progress(float(self.model.step_times[k]))

    def _sample(self, k: int) -> bool:
        """Record the state the solver reached at t_k, in the fixed frame.

        Taken before the switches due at t_k, so every channel describes the same
        solved state: the end depths and accelerations, the released count of the
        chain that produced them, and the top spring that the step to t_k integrated.
        Returns False if the state is not finite.
        """
        data = self.mbs.systemData
        q = data.GetODE2Coordinates()
        v = data.GetODE2Coordinates_t()
        a = data.GetODE2Coordinates_tt()
        e1, e2 = self.ends
        fall, g = self.fall[k], self.model.gravity
        depth = (float(q[e1] + fall), float(q[e2] + fall))
        accel = (float(a[e1] + g), float(a[e2] + g))
        # one sum is not finite if any entry is not
        if not math.isfinite(float(q.sum() + v.sum() + a.sum())):
            self.record.stop_reason = "diverged"
            self.record.message = f"the state became non-finite by t = {self.time:.3f} s"
            return False
        rec, ropes = self.record, self.ropes
        rec.end_depth.append(depth)
        rec.end_acceleration.append(accel)
        rec.released.append((ropes[0].released, ropes[1].released))
        tension = []
        for i, rope in enumerate(ropes):
            top = rope.coordinate[rope.released - 1]
            speed = float(v[top] + self.fall_rate[k])
            tension.append(self.model.top_tension(i, k, float(q[top] + fall), speed))
        rec.top_tension.append(tuple(tension))
        rec.capture_energy.append((ropes[0].captured, ropes[1].captured))
        rec.release_energy.append((ropes[0].released_energy, ropes[1].released_energy))
        if self.keep_states:
            state = []
            for rope in ropes:
                index = rope.coordinate[: rope.released]
                state += [np.asarray(q)[index] + fall, np.asarray(v)[index] + self.fall_rate[k]]
            rec.states.append(tuple(state))
        return True

    def _switch_due(self, i: int, k: int) -> None:
        """Release or capture segments of rope i until it hangs the schedule's count of t_k."""
        rope = self.ropes[i]
        while rope.released < self.schedule[i][k]:
            self._release(i, k)
        while rope.released > self.schedule[i][k]:
            self._capture(i, k)

    def _fixed_state(self, i: int, c: int, k: int) -> tuple[float, float]:
        """Depth and speed of segment c (0-based) of rope i at t_k, fixed frame."""
        data, index = self.mbs.systemData, self.ropes[i].coordinate[c]
        if index in self.released_states:
            depth, speed = self.released_states[index]
            return depth + self.fall[k], speed + self.fall_rate[k]
        return (
            float(data.GetODE2Coordinates()[index] + self.fall[k]),
            float(data.GetODE2Coordinates_t()[index] + self.fall_rate[k]),
        )

    def _release(self, i: int, k: int) -> None:
        """Segment ``released`` (0-based) leaves the sheave at t_k (see ``release_state``)."""
        rope, chain = self.ropes[i], self.model.ropes[i]
        c = rope.released
        if c >= len(rope.coordinate) - 1:
            raise HoistError(f"rope {i + 1}: ran out of modelled segments at t = {self.time} s")
        below_depth, below_speed = self._fixed_state(i, c - 1, k)
        depth, speed = chain.release_state(
            self.model.pay_out[i, k], self.model.pay_out_rate[i, k], c + 1, below_depth, below_speed
        )
        rope.released_energy += chain.segment_energy(below_depth, depth, speed)
        self.released_states[rope.coordinate[c]] = (depth - self.fall[k], speed - self.fall_rate[k])
        self._move_top(i, c - 1, c)
        rope.released = c + 1
        self._set_bushings(rope.block_of(c), rope.released)

    def _capture(self, i: int, k: int) -> None:
        """The top segment reaches the sheave at t_k and leaves the hanging rope.

        Its state is left alone: unconnected, nothing acts on it until a release sets
        it again. What it takes out of the hanging rope is added to ``captured``.
        """
        rope = self.ropes[i]
        c = rope.released - 1
        if c < 1:
            raise HoistError(f"rope {i + 1}: the rope end reached the sheave at t = {self.time} s")
        depth, speed = self._fixed_state(i, c, k)
        below_depth, _ = self._fixed_state(i, c - 1, k)
        rope.captured += self.model.ropes[i].segment_energy(below_depth, depth, speed)
        self._move_top(i, c, c - 1)
        rope.released = c
        self._set_bushings(rope.block_of(c), rope.released)

    def _set_released_states(self) -> None:
        """Write the states of the segments released at this step (of both ropes at once:
        Exudyn sets only whole state vectors)."""
        data = self.mbs.systemData
        q, v = data.GetODE2Coordinates(), data.GetODE2Coordinates_t()
        for index, (depth, speed) in self.released_states.items():
            q[index], v[index] = depth, speed
        self.released_states.clear()
        # the step starts from StartOfStep: setting only Current makes the modified
        # Newton method converge to a wrong state (a 28 m/s^2 spike at each release)
        # (plain lists: Exudyn converts them three times faster than numpy arrays)
        q, v = q.tolist(), v.tolist()
        types = self.exu.ConfigurationType
        for configuration in (types.Current, types.StartOfStep):
            data.SetODE2Coordinates(q, configuration)
            data.SetODE2Coordinates_t(v, configuration)

    def _move_top(self, i: int, old: int, new: int) -> None:
        """Move rope i's top spring from segment ``old`` to ``new``: its marker within a
        node, or the spring of the next node."""
        mbs, rope = self.mbs, self.ropes[i]
        spring, marker = rope.spring_of(new)
        mbs.SetMarkerParameter(marker, "coordinate", rope.places[new][1])
        if spring != self.springs[i]:
            mbs.SetObjectParameter(self.springs[i], "activeConnector", False)
            mbs.SetObjectParameter(spring, "activeConnector", True)
        self.springs[i] = spring

    def _set_bushings(self, block: _Block, released: int) -> None:
        """Give ``block`` the bushings of a rope with ``released`` hanging segments."""
        stiffness, damping, force = block.matrices(self.exu, released)
        self.mbs.SetObjectParameter(block.item, "stiffnessMatrix", stiffness)
        self.mbs.SetObjectParameter(block.item, "dampingMatrix", damping)
        self.mbs.SetObjectParameter(block.item, "forceVector", force)

    def _drive(self, i: int, k: int) -> None:
        """Set the top spring of rope i to the model's values over the step ending at t_k."""
        spring, mbs = self.springs[i], self.mbs
        mbs.SetObjectParameter(spring, "offset", self.top_offset[i][k])
        mbs.SetObjectParameter(spring, "velocityOffset", self.top_speed[i][k])
        if self.top_stiffness is not None:
            self._drive_stiffness(i, k)

    def _drive_stiffness(self, i: int, k: int) -> None:
        """Set the exact span's stiffness and damping over the step ending at t_k."""
        spring, mbs = self.springs[i], self.mbs
        mbs.SetObjectParameter(spring, "stiffness", self.top_stiffness[i][k])
        mbs.SetObjectParameter(spring, "damping", self.top_damping[i][k])


def _refresh_steps(stiffness: np.ndarray) -> np.ndarray:
    """Steps k whose stiffness (of either rope, shape (2, K + 1)) asks for a new Newton matrix.

    The system is linear: with a current Newton matrix one iteration solves a step. EA / f
    grows 1000-fold as f goes to its floor; a matrix factorized at a stiffness off by a
    ratio r contracts the error only by about r per iteration (7 iterations a step when
    left to Exudyn's contractivity test), and one refreshed every step costs a
    factorization per step. So it is refreshed when the stiffness has drifted by
    ``JACOBIAN_DRIFT`` from the one it was factorized at (the first entry counts as a
    drift from 0).
    """
    refresh = np.zeros(stiffness.shape[1], dtype=bool)
    for rope in stiffness.tolist():
        factorized = 0.0
        for k, value in enumerate(rope):
            if abs(value - factorized) > JACOBIAN_DRIFT * value:
                refresh[k] = True
                factorized = value
    return refresh
