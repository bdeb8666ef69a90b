"""The bodies' state read from PyBullet as the chain's velocities and bushing deflections."""

from __future__ import annotations

from itertools import chain
from typing import NamedTuple

import numpy as np

from hoist.lumped.pybullet.bodies import World
from hoist.lumped.pybullet.layout import COMPONENTS, Layout

#: flattens one level of nesting (the per-body state tuples into one float stream)
_flat = chain.from_iterable
#: the sheave's direction for the top springs (the anchors' "axis"), one row per rope
_VERTICAL = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 1.0]])


def _axis(orientation: np.ndarray) -> np.ndarray:
    """World direction of each body's local z axis from quaternions (x, y, z, w), (n, 3)."""
    x, y, z, w = orientation[:, 0], orientation[:, 1], orientation[:, 2], orientation[:, 3]
    axis = np.empty((len(orientation), 3))
    axis[:, 0] = 2 * (x * z + w * y)
    axis[:, 1] = 2 * (y * z - w * x)
    axis[:, 2] = 1 - 2 * (x * x + y * y)
    return axis


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise a x b of (n, 3) arrays (np.cross costs tens of microseconds per call)."""
    out = np.empty(a.shape)
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out


class Geometry(NamedTuple):
    """Where the bodies are at t_k, world frame; one row per body (see :class:`BodyTable`).

    end_point, end_rate : (2, 3) position (m) and velocity (m/s) of the lever ends.
    pos : (bodies, 3) the segments' centres (an end segment's link position is its
        centre of mass), m.
    axis : (bodies, 3) the segments' axes (their local z, upwards at rest).
    top, bottom : (bodies, 3) the segments' end points, m.
    """

    end_point: np.ndarray
    end_rate: np.ndarray
    pos: np.ndarray
    axis: np.ndarray
    top: np.ndarray
    bottom: np.ndarray


class BodyTable:
    """Index arrays from the per-body state table to dofs and bushings, and back.

    Body rows: the two end segments, then rope 1's free segments, rope 2's; rows
    ``count`` and ``count + 1`` of the extended tables are the two anchors. Bushing b
    joins body ``lower[b]`` to the row ``upper[b]`` above it; ``top_of`` is each body's
    bushing above, ``bottom_of`` each free segment's bushing below.
    """

    def __init__(self, world: World, layout: Layout):
        self.world, self.dofs = world, layout.dofs
        self.body_ids = world.free_bodies()
        count = 2 + len(self.body_ids)
        gather, lower, upper, tilts = [], [], [], [[0, 0], [0, 0]]
        first = 2
        for i in range(2):
            tilt0, free = layout.index[i]
            rows = first + np.arange(layout.released[i] - 1)
            # v[2:] per rope: the end segment's tilts, then each free segment's five dofs,
            # from the rows (-v_z, v_x, v_y, tilt rate x, tilt rate y) of the table
            gather += [COMPONENTS * i + 3, COMPONENTS * i + 4]
            gather += (COMPONENTS * rows[:, None] + np.arange(COMPONENTS)).ravel().tolist()
            lower += [i, *rows]
            upper += [*rows, count + i]
            tilts[i] = tilt0.tolist()
            tilts += free[:, 3:].tolist()
            first += len(rows)
        self.gather, self.lower, self.upper = np.array(gather), np.array(lower), np.array(upper)
        self.tilt_dofs = np.array(tilts, dtype=int).reshape(-1, 2)
        self.bushings = len(lower)
        bushings = np.arange(self.bushings)
        self.top_of = np.empty(count, dtype=int)
        self.top_of[self.lower] = bushings
        inner = self.upper < count
        self.bottom_of = np.empty(count, dtype=int)
        self.bottom_of[self.upper[inner]] = bushings[inner]
        self.bottom_of = self.bottom_of[2:]
        dx = world.cylinder.length
        self.pendulum_arm = np.full(count, 0.5 * dx)
        self.pendulum_arm[:2] = dx

    def read(self, top_point) -> tuple[np.ndarray, np.ndarray, Geometry]:
        """Generalized velocities, deflections and the body geometry of the current state.

        ``top_point`` (m, per rope) is A + R of the top spring: its axial deflection is
        y_n - A - R, y_n = the top end's depth + dx (the segment's depth is its lower
        end's). Deflections come from the actual end points, so the rest lengths are
        exact; their rates from the linearized map B, as in the implicit solve.
        """
        world = self.world
        pb, c, dx, rope_x = world.pb, world.client, world.cylinder.length, world.rope_x
        links = pb.getLinkStates(world.hoist, [1, 2, 3], 1, 1, c)
        lever = links[0]
        rot = pb.getMatrixFromQuaternion(lever[1])
        arms = np.outer(rope_x, rot[0::3])
        end_point = np.add(lever[0], arms)
        end_rate = np.add(lever[6], cross(np.array([lever[7]] * 2), arms))
        # one row of (position, orientation, velocity, angular velocity) per body
        count = len(self.body_ids) + 2
        get_pose, get_rate = pb.getBasePositionAndOrientation, pb.getBaseVelocity
        frames = [(link[0], link[1], link[6], link[7]) for link in links[1:]]
        frames += [get_pose(body, c) + get_rate(body, c) for body in self.body_ids]
        table = np.fromiter(_flat(_flat(frames)), float, 13 * count).reshape(count, 13)
        pos, vel, omega = table[:, :3], table[:, 7:10], table[:, 10:]
        axis = _axis(table[:, 3:7])
        rates = np.empty((count, COMPONENTS))
        rates[:, 0] = -vel[:, 2]
        rates[:, 1:3] = vel[:, :2]
        # tilt rates: the x, y components of omega x axis
        rates[:, 3] = omega[:, 1] * axis[:, 2] - omega[:, 2] * axis[:, 1]
        rates[:, 4] = omega[:, 2] * axis[:, 0] - omega[:, 0] * axis[:, 2]
        v = np.empty(self.dofs)
        v[:2] = -end_rate[:, 2]
        v[2:] = rates.ravel()[self.gather]
        top = pos + 0.5 * dx * axis
        bottom = pos - 0.5 * dx * axis
        anchors = [[rope_x[i], 0.0, dx - top_point[i]] for i in range(2)]
        gap = top[self.lower] - np.concatenate((bottom, anchors))[self.upper]
        tilt = axis[self.lower] - np.concatenate((axis, _VERTICAL))[self.upper]
        s = np.empty((len(gap), COMPONENTS))
        s[:, 0] = -gap[:, 2]
        s[:, 1:3] = gap[:, :2]
        s[:, 3:] = tilt[:, :2]
        return v, s.ravel(), Geometry(end_point, end_rate, pos, axis, top, bottom)
