"""The sheaves' releases and captures of segments, on the model's schedule."""

from __future__ import annotations

import numpy as np

from hoist.core.errors import HoistError
from hoist.lumped.model import ChainModel
from hoist.lumped.pybullet.bodies import World
from hoist.lumped.pybullet.layout import Layout
from hoist.lumped.pybullet.state import Geometry


def _lower_end(
    layout: Layout, rope: int, c: int, v: np.ndarray, geometry: Geometry
) -> tuple[float, float]:
    """Depth (m) and axial speed (m/s) of the lower end of segment c (0-based).

    ``v`` and ``geometry`` read in ``layout``.
    """
    if c == 0:
        return float(-geometry.end_point[rope, 2]), float(v[rope])
    # body rows: the two end segments, rope 1's free segments, rope 2's
    row = 2 + (len(layout.index[0][1]) if rope == 1 else 0) + c - 1
    return float(-geometry.bottom[row, 2]), float(v[layout.index[rope][1][c - 1, 0]])


class Sheave:
    """Releases and captures the segments of both ropes, and keeps their energy book.

    ``captured`` and ``released_energy``: per rope, the energy of the segments captured
    and released so far, J.
    """

    def __init__(self, model: ChainModel, world: World):
        self.model, self.world = model, world
        self.schedule = model.released.tolist()
        self.captured = [0.0, 0.0]
        self.released_energy = [0.0, 0.0]

    def switch_due(self, k: int, layout: Layout, v: np.ndarray, geometry: Geometry) -> bool:
        """Release or capture segments until each rope hangs the schedule's count of t_k.

        ``v`` and ``geometry`` are the state at t_k before any switch, read in
        ``layout``. A released segment starts where
        :meth:`~lumped.model.RopeChain.release_state` puts it; a captured one is removed
        from the world (it is wound rope, nothing acts on it). Both add
        :meth:`~lumped.model.RopeChain.segment_energy` to the energy book. Returns
        whether any segment switched (the layout is then out of date).
        """
        model, world, h = self.model, self.world, self.model.time_step
        changed = False
        for i in range(2):
            chain, target = model.ropes[i], self.schedule[i][k]
            if world.released[i] == target:
                continue
            changed = True
            below = _lower_end(layout, i, world.released[i] - 1, v, geometry)
            while world.released[i] < target:
                c = world.released[i]
                if c >= chain.segments - 1:
                    raise HoistError(f"rope {i + 1}: ran out of modelled segments at t = {k * h} s")
                depth, speed = chain.release_state(
                    model.pay_out[i, k], model.pay_out_rate[i, k], c + 1, *below
                )
                self.released_energy[i] += chain.segment_energy(below[0], depth, speed)
                world.add_segment(i, depth, speed)
                below = (depth, speed)
            while world.released[i] > target:
                c = world.released[i] - 1
                if c < 1:
                    raise HoistError(
                        f"rope {i + 1}: the rope end reached the sheave at t = {k * h} s"
                    )
                depth, speed = _lower_end(layout, i, c, v, geometry)
                below_depth, _ = _lower_end(layout, i, c - 1, v, geometry)
                self.captured[i] += chain.segment_energy(below_depth, depth, speed)
                world.remove_segment(i)
        return changed
