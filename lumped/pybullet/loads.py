"""The bushing forces and the implicit pendulum torques applied to the PyBullet bodies."""

from __future__ import annotations

from collections import deque

import numpy as np
import scipy.sparse as sp

from hoist.lumped.pybullet.bodies import World
from hoist.lumped.pybullet.layout import COMPONENTS
from hoist.lumped.pybullet.state import BodyTable, Geometry, cross

#: runs an iterator of engine calls for their effect (a loop without Python frames)
_consume = deque(maxlen=0).extend


class BodyLoads:
    """Applies each step's forces to the bodies of one layout.

    ``spread`` maps (forces per deflection, pendulum torques per dof) to the loads.
    Rows, three per body: the force on each body's top end (the bushing above it acting
    on its lower segment), on each free segment's bottom end (the opposite of the
    bushing below), and each body's torque (the bending moments of the bushings above
    and below and the implicit pendulum torque: generalized forces on tilt x -> torque
    y, on tilt y -> torque -x). All entries are +-1 and a row sums at most three terms:
    exact sign changes and the additions of a term-by-term sum.
    """

    def __init__(self, world: World, table: BodyTable):
        self.world, self.table = world, table
        self.spread = _spread(table)
        others = len(table.body_ids)
        self.links, self.frames = [-1] * others, [world.pb.WORLD_FRAME] * others
        self.clients = [world.client] * others

    def apply(self, forces: np.ndarray, correction: np.ndarray, geometry: Geometry) -> None:
        """Apply the bushing forces and moments to the bodies.

        ``forces`` per deflection, ``correction`` the implicit pendulum torques per dof.
        An end segment gets its force at its top end point; a free segment the sum of its
        two end forces at its centre and, in its torque, their moments about the centre,
        summed in the order PyBullet sums the loads applied at the end points (top,
        bottom, torque), which is the same to the last bit.
        """
        world = self.world
        pb, c, hoist = world.pb, world.client, world.hoist
        pos, top, bottom = geometry.pos, geometry.top, geometry.bottom
        count = len(self.table.top_of)
        loads = (self.spread @ np.concatenate((forces, correction))).reshape(-1, 3)
        force_top, force_bottom, torque = loads[:count], loads[count:-count], loads[-count:]
        frame = pb.WORLD_FRAME
        for i in range(2):
            pb.applyExternalForce(hoist, 2 + i, force_top[i].tolist(), top[i].tolist(), frame, c)
            pb.applyExternalTorque(hoist, 2 + i, torque[i].tolist(), frame, c)
        centre = pos[2:]
        upper, lower = force_top[2:], force_bottom
        moment = cross(top[2:] - centre, upper) + cross(bottom[2:] - centre, lower)
        body, link, frames, clients = self.table.body_ids, self.links, self.frames, self.clients
        force, centre = (upper + lower).tolist(), centre.tolist()
        _consume(map(pb.applyExternalForce, body, link, force, centre, frames, clients))
        torque = (moment + torque[2:]).tolist()
        _consume(map(pb.applyExternalTorque, body, link, torque, frames, clients))


def _spread(table: BodyTable) -> sp.csr_matrix:
    """The loads from (forces per deflection, pendulum torques per dof), see :class:`BodyLoads`."""
    count = len(table.top_of)
    bushings = table.bushings
    rows, cols, vals = [], [], []

    def add(row, col, val):
        rows.extend(row)
        cols.extend(col)
        vals.extend(np.broadcast_to(val, len(row)))

    body = np.arange(count)
    top, bottom = COMPONENTS * table.top_of, COMPONENTS * table.bottom_of
    free = np.arange(count - 2)
    block_bottom, block_torque = 3 * count, 3 * (2 * count - 2)
    # force on the top end: (-lateral x, -lateral y, axial)
    for axis, (component, sign) in enumerate(((1, -1.0), (2, -1.0), (0, 1.0))):
        add(3 * body + axis, top + component, sign)
        add(block_bottom + 3 * free + axis, bottom + component, -sign)
    # torque x: bending y above, minus bending y below, minus the tilt-y correction
    add(block_torque + 3 * body, top + 4, 1.0)
    add(block_torque + 3 * (free + 2), bottom + 4, -1.0)
    add(block_torque + 3 * body, COMPONENTS * bushings + table.tilt_dofs[:, 1], -1.0)
    # torque y: minus bending x above, plus bending x below, plus the tilt-x correction
    add(block_torque + 3 * body + 1, top + 3, -1.0)
    add(block_torque + 3 * (free + 2) + 1, bottom + 3, 1.0)
    add(block_torque + 3 * body + 1, COMPONENTS * bushings + table.tilt_dofs[:, 0], 1.0)
    shape = (block_torque + 3 * count, COMPONENTS * bushings + table.dofs)
    return sp.csr_matrix((vals, (rows, cols)), shape=shape)
