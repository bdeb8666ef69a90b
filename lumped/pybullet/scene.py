"""One run of the PyBullet backend: the step loop and its samples."""

from __future__ import annotations

import numpy as np

from hoist.core import interrupt
from hoist.core.results import Progress
from hoist.lumped.backend import PROGRESS_INTERVAL, RunRecord
from hoist.lumped.model import ChainModel
from hoist.lumped.pybullet.bodies import World
from hoist.lumped.pybullet.forces import ImplicitForces, TopSprings
from hoist.lumped.pybullet.layout import Layout
from hoist.lumped.pybullet.loads import BodyLoads
from hoist.lumped.pybullet.state import BodyTable, Geometry
from hoist.lumped.pybullet.switching import Sheave


class Scene:
    """The PyBullet bodies of one run and the per-step bushing computation."""

    def __init__(self, pb, client: int, model: ChainModel):
        self.model = model
        self.springs = TopSprings(model)
        # the top springs' force over the last step, N (the static tension at the start)
        self.top_force = [
            float(model.ropes[i].static_tension[model.released[i, 0] - 1]) for i in range(2)
        ]
        self.world = World(pb, client, model)
        self.sheave = Sheave(model, self.world)

    def _relayout(self) -> None:
        """The layout of the segments hanging now and what is made from it."""
        world, h = self.world, self.model.time_step
        self.layout = Layout(self.model, world.cylinder, world.released, h)
        self.table = BodyTable(world, self.layout)
        self.forces = ImplicitForces(self.layout, self.table, self.springs, h)
        self.loads = BodyLoads(world, self.table)

    def integrate(self, record: RunRecord, progress: Progress | None, stop: interrupt.StopFlag):
        """Run the model's steps into ``record`` until the end, a divergence or ``stop``."""
        model, h = self.model, self.model.time_step
        self._relayout()
        next_progress = 0.0
        previous_rate, waiting = None, False
        for k in range(model.steps + 1):
            try:
                v, s, geometry = self.table.read(self.springs.point[k])
                end_rate = v[:2]
                if waiting:
                    # the sample of t_(k-1): its acceleration is that of the step from it
                    accel = (end_rate - previous_rate) / h
                    record.end_acceleration[-1] = (float(accel[0]), float(accel[1]))
                    waiting = False
                sampled = k % model.output_stride == 0
                if sampled:
                    if not np.all(np.isfinite(s)) or not np.all(np.isfinite(v)):
                        record.stop_reason = "diverged"
                        record.message = f"the state became non-finite by t = {k * h:.3f} s"
                        return
                    self._sample(record, v, geometry, previous_rate)
                if k == model.steps:
                    break
                if self.sheave.switch_due(k, self.layout, v, geometry):
                    self._relayout()
                    v, s, geometry = self.table.read(self.springs.point[k])
                previous_rate = end_rate.copy()
                forces, correction = self.forces.step(k, v, s, geometry.axis)
                self.top_force = forces[self.layout.top_row].tolist()
                self.loads.apply(forces, correction, geometry)
                if sampled:
                    record.top_tension[-1] = (self.top_force[0], self.top_force[1])
                    waiting = True
                self.world.pb.stepSimulation(physicsClientId=self.world.client)
            except KeyboardInterrupt:
                stop.set()
            record.steps = k + 1
            t = float(model.step_times[k + 1])
            if progress is not None and t >= next_progress:
                progress(t)
                next_progress = t + PROGRESS_INTERVAL
            if stop.is_set:
                record.stop_reason = "interrupted"
                record.message = f"interrupted at t = {t:.3f} s"
                return

    def _sample(self, record: RunRecord, v, geometry: Geometry, previous_rate) -> None:
        """Record the state at t_k, before the switches due at t_k (as the Exudyn backend).

        The leapfrog's acceleration and forces of t_k are those of the step from t_k:
        the acceleration (v_(k+1/2) - v_(k-1/2)) / h is filled in at the next step and
        the top tension once the step's forces are known (the spring after the
        switches due at t_k). Until then, and for the last sample, they hold the
        previous step's (v_(k-1/2) - v_(k-3/2)) / h and force.
        """
        h, world, sheave = self.model.time_step, self.world, self.sheave
        end_point, top = geometry.end_point, geometry.top
        record.end_depth.append((float(-end_point[0, 2]), float(-end_point[1, 2])))
        if previous_rate is None:
            accel = (np.array(self.springs.rate[1]) - np.array(self.springs.rate[0])) / h
        else:
            accel = (v[:2] - previous_rate) / h
        record.end_acceleration.append((float(accel[0]), float(accel[1])))
        released = world.released
        record.released.append((released[0], released[1]))
        record.top_tension.append((float(self.top_force[0]), float(self.top_force[1])))
        record.lateral.append(tuple(float(top[i, 0] - world.rope_x[i]) for i in range(2)))
        record.capture_energy.append((sheave.captured[0], sheave.captured[1]))
        record.release_energy.append((sheave.released_energy[0], sheave.released_energy[1]))
