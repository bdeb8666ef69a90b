"""The PyBullet bodies of one run: the hoist multibody and the free rope segments.

In PyBullet's world (z up; depth y = -z): one multibody on a fixed base (the conveyance
on a vertical prismatic guide, the lever on a revolute joint at its midpoint, the lowest
segment of each rope on a spherical joint at its lever end) and every other hanging
segment a free rigid cylinder, created at a release and removed at a capture.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hoist.lumped.model import ChainModel, RopeChain

#: density of the steel that gives the cylinders their radius from the rope's mass per
#: length, kg/m^3 (only the segments' small axial and lateral inertia depend on it)
STEEL_DENSITY = 7850.0
#: a joint or body speed cap far above any physical speed here, m/s or rad/s; PyBullet's
#: default of 100 silently clips an instability instead of showing it
SPEED_LIMIT = 1.0e6


@dataclass(frozen=True)
class Cylinder:
    """The rigid cylinder of one segment (both ropes have the same).

    Parameters
    ----------
    length : float
        Segment length dx, m.
    mass : float
        Mass of a free segment, kg.
    radius : float
        Radius of a steel cylinder of that mass per length, m.
    tilt_inertia : float
        Lateral inertia about its centre, kg m^2.
    end_mass : float
        Mass of the rope end's cylinder, pinned to the lever, kg: half a segment's with
        "exact".
    """

    length: float
    mass: float
    radius: float
    tilt_inertia: float
    end_mass: float

    @classmethod
    def of(cls, chain: RopeChain) -> Cylinder:
        radius = float(np.sqrt(chain.segment_mass / chain.segment_length / np.pi / STEEL_DENSITY))
        mass, dx = chain.segment_mass, chain.segment_length
        tilt_inertia = mass * (3 * radius**2 + dx**2) / 12.0
        return cls(dx, mass, radius, tilt_inertia, chain.end_segment_mass)


class World:
    """The bodies of one run in a connected PyBullet client, in the model's initial state.

    ``hoist`` is the multibody (links: 0 conveyance, 1 lever, 2 and 3 the end segments of
    ropes 1 and 2); ``bodies[i]`` rope i's free segments from the bottom up. ``rope_x``
    is the lever end of each rope, m.
    """

    def __init__(self, pb, client: int, model: ChainModel):
        self.pb, self.client = pb, client
        self.cylinder = cylinder = Cylinder.of(model.ropes[0])
        half = 0.5 * model.lever.length
        self.rope_x = np.array([-half, half])
        pb.setGravity(0, 0, -model.gravity, physicsClientId=client)
        pb.setPhysicsEngineParameter(
            fixedTimeStep=model.time_step,
            numSubSteps=0,
            numSolverIterations=1,
            physicsClientId=client,
        )
        self.shape = pb.createCollisionShape(
            pb.GEOM_CYLINDER, radius=cylinder.radius, height=cylinder.length, physicsClientId=client
        )
        self.hoist = self._build_hoist(model)
        self.bodies: list[list[int]] = [[], []]
        self._initial_state(model)

    @property
    def released(self) -> list[int]:
        """Hanging segments per rope: the end segment and the free ones."""
        return [len(self.bodies[0]) + 1, len(self.bodies[1]) + 1]

    def free_bodies(self) -> list[int]:
        """The free segments' body ids in body-row order: rope 1's, then rope 2's."""
        return self.bodies[0] + self.bodies[1]

    def _free(self, body: int, link: int = -1) -> None:
        """No contacts, no PyBullet damping, no speed cap, no joint motor friction."""
        pb, c = self.pb, self.client
        pb.setCollisionFilterGroupMask(body, link, 0, 0, physicsClientId=c)
        pb.changeDynamics(
            body,
            link,
            linearDamping=0.0,
            angularDamping=0.0,
            jointDamping=0.0,
            maxJointVelocity=SPEED_LIMIT,
            physicsClientId=c,
        )

    def _build_hoist(self, model: ChainModel) -> int:
        """Fixed base; conveyance (prismatic), lever (revolute), two end segments (spherical)."""
        pb, c, lever = self.pb, self.client, model.lever
        dx, end_mass = self.cylinder.length, self.cylinder.end_mass
        box = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[0.5, 0.5, 0.5], physicsClientId=c)
        bar = pb.createCollisionShape(
            pb.GEOM_BOX, halfExtents=[0.5 * lever.length, 0.01, 0.01], physicsClientId=c
        )
        hoist = pb.createMultiBody(
            baseMass=0.0,
            baseCollisionShapeIndex=-1,
            linkMasses=[lever.conveyance_mass, lever.bar_mass, end_mass, end_mass],
            linkCollisionShapeIndices=[box, bar, self.shape, self.shape],
            linkVisualShapeIndices=[-1] * 4,
            linkPositions=[[0, 0, 0], [0, 0, 0], [self.rope_x[0], 0, 0], [self.rope_x[1], 0, 0]],
            linkOrientations=[[0, 0, 0, 1]] * 4,
            linkInertialFramePositions=[[0, 0, 0], [0, 0, 0], [0, 0, dx / 2], [0, 0, dx / 2]],
            linkInertialFrameOrientations=[[0, 0, 0, 1]] * 4,
            linkParentIndices=[0, 1, 2, 2],
            linkJointTypes=[pb.JOINT_PRISMATIC, pb.JOINT_REVOLUTE, pb.JOINT_SPHERICAL]
            + [pb.JOINT_SPHERICAL],
            linkJointAxis=[[0, 0, 1], [0, 1, 0], [0, 0, 1], [0, 0, 1]],
            physicsClientId=c,
        )
        for link in range(-1, 4):
            self._free(hoist, link)
        for joint in (0, 1):
            pb.setJointMotorControl2(
                hoist, joint, pb.VELOCITY_CONTROL, force=0.0, physicsClientId=c
            )
        for joint in (2, 3):
            pb.setJointMotorControlMultiDof(
                hoist,
                joint,
                pb.POSITION_CONTROL,
                targetPosition=[0, 0, 0, 1],
                positionGain=0.0,
                velocityGain=0.0,
                force=[0.0, 0.0, 0.0],
                physicsClientId=c,
            )
        return hoist

    def add_segment(self, rope: int, depth: float, speed: float) -> None:
        """A free segment whose lower end is at ``depth`` (m), moving down at ``speed``."""
        pb, c = self.pb, self.client
        body = pb.createMultiBody(
            baseMass=self.cylinder.mass,
            baseCollisionShapeIndex=self.shape,
            basePosition=[self.rope_x[rope], 0.0, -(depth - 0.5 * self.cylinder.length)],
            physicsClientId=c,
        )
        self._free(body)
        pb.resetBaseVelocity(body, [0.0, 0.0, -speed], [0.0, 0.0, 0.0], physicsClientId=c)
        self.bodies[rope].append(body)

    def remove_segment(self, rope: int) -> None:
        """Remove rope ``rope``'s top free segment from the world (it is wound rope)."""
        self.pb.removeBody(self.bodies[rope].pop(), physicsClientId=self.client)

    def _initial_state(self, model: ChainModel) -> None:
        """The model's initial state, velocities v(0) as the start's half-step velocity.

        The leapfrog starts with v_(-1/2) = v(0) - h a(0) / 2, a(0) the bodies' own
        acceleration at the start: zero, as the chain starts in static equilibrium while
        only the drive accelerates. (Extrapolating v(t) to t = -h/2 instead, as if the
        drive's acceleration had acted before t = 0, starts the drive h / 2 early: a
        transient first order in h, about 0.25 % of u1 at 2 ms on a 100 m up-trip.)
        """
        pb = self.pb
        ends, rates = [], []
        for i in range(2):
            released, depth, speed = model.initial_state(i)
            ends.append(depth[0])
            rates.append(speed)
            for k in range(1, released):
                self.add_segment(i, depth[k], speed)
        # conveyance height and lever angle from the two end depths (rope 1 at -x)
        length = model.lever.length
        tilt = np.arcsin((ends[1] - ends[0]) / length)
        pb.resetJointState(self.hoist, 0, -0.5 * (ends[0] + ends[1]), -0.5 * (rates[0] + rates[1]))
        spin = (rates[1] - rates[0]) / length / np.cos(tilt)
        pb.resetJointState(self.hoist, 1, tilt, spin)
        # the end segments hang still in space: their joints undo the lever's spin
        for joint in (2, 3):
            pb.resetJointStateMultiDof(self.hoist, joint, [0, 0, 0, 1], [0.0, -spin, 0.0])
