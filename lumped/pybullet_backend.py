"""PyBullet backend: the paper's 3D ADAMS scene, with bushing forces computed in numpy.

The scene (paper Sec. 4.1, Figs. 4-5), in PyBullet's world (z up; depth y = -z):

* one multibody on a fixed base: the conveyance on a vertical prismatic guide, the
  balance lever on a revolute joint at its midpoint (axis normal to the lever plane x-z),
  and the lowest segment of each rope on a spherical joint at its lever end;
* every other released rope segment a free rigid cylinder (its own body, 6 DOF) of the
  segment's length and mass, created when the sheave releases it (at
  ``RopeChain.release_state``) and removed when it captures it. Wound segments are not
  bodies: the top spring of :mod:`lumped.model` ("whole" or "exact": anchor, rest
  length, stiffness, damping and rate set every step) ties the top hanging segment to
  the sheave. With "exact" the rope end's cylinder carries half a segment's mass.

No native PyBullet element gives a stiff bushing (see the notes), so the bushings are
forces computed here and applied with ``applyExternalForce``/``applyExternalTorque``;
PyBullet integrates the bodies, joints and gravity. Its update, v_(k+1) = v_k + h F / m
and x_(k+1) = x_k + h v_(k+1), is a leapfrog: positions at t_k, velocities at the half
steps, and the force F_k applied over the step from t_k acts at t_k. The forces are
linearly implicit: each step solves the linearized chain for the end-of-step velocity v1
and applies, on the bushing deflections s (axial, two lateral, two bending) with rates
r0, r1 of the steps to and from t_k,

    f = K (s + h (r1 - r0) / 4) + C r1 - C_axial (r0 - r_prev) / 2

with K, C and the top spring's anchor, rest length and rates V all of t_k (of its half
steps for V). The stiffness term is Newmark's average acceleration (energy-conserving
at any step, frequency error (omega h)^2 / 12); the damping is backward Euler in r1,
which damps the chain's kHz modes, and its explicit correction on the axial rows (r_prev
the rate of the step before) moves it from t_(k+1/2) to t_k: without it the damping
lags by h / 2, an added mass C h / 2 and a frequency error mu omega^2 h / 4, first order
in h (the lateral rows keep plain backward Euler, first order: with the correction
there too, the paper's 1 m start diverged in the lateral motion within 1.3 s). So the
axial motion is second order in h. The lever end segments are linearized about
their pivots. The tension's pendulum (geometric) stiffness acts through the axial forces
applied at the segments' tilted end points; the solve includes that torque, with the
tension of the step before, and PyBullet is made to apply exactly it (the torque of the
rest of the forces is taken off), plus its Newmark correction with the static tension.
A solve that leaves it out computes the stiff bushing forces for a motion PyBullet does
not make: the tilts then grow step by step, alternating in sign, once the tension
exceeds a limit that falls as 1 / h^2 (2 m segments at 5 ms under the paper's
conveyance, or any seed of lateral motion at 10 ms undamped).
"""

from __future__ import annotations

from collections import deque
from itertools import chain

import numpy as np
import scipy.sparse as sp
from scipy.linalg import cholesky_banded
from scipy.linalg.lapack import dpbtrs
from scipy.sparse.csgraph import reverse_cuthill_mckee

from hoist.core import interrupt
from hoist.core.errors import HoistError
from hoist.core.results import Progress
from hoist.lumped.backend import RunRecord
from hoist.lumped.exudyn_backend import PROGRESS_INTERVAL
from hoist.lumped.model import ChainModel

#: density of the steel that gives the cylinders their radius from the rope's mass per
#: length, kg/m^3 (only the segments' small axial and lateral inertia depend on it)
STEEL_DENSITY = 7850.0
#: a joint or body speed cap far above any physical speed here, m/s or rad/s; PyBullet's
#: default of 100 silently clips an instability instead of showing it
SPEED_LIMIT = 1.0e6
#: weights of the linearly-implicit force: stiffness on the step-mean rate, damping on v1
STIFFNESS_WEIGHT = 0.25
#: deflection components of one bushing: axial, lateral x, lateral y, bending x, bending y
COMPONENTS = 5
#: flattens one level of nesting (the per-body state tuples into one float stream)
_flat = chain.from_iterable
#: runs an iterator of engine calls for their effect (a loop without Python frames)
_consume = deque(maxlen=0).extend
#: the sheave's direction for the top springs (the anchors' "axis"), one row per rope
_VERTICAL = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 1.0]])


def import_pybullet():
    """Import pybullet, or explain how to install it."""
    try:
        import pybullet
    except ImportError:
        raise HoistError(
            "the lumped model's PyBullet backend needs pybullet: pip install 'hoist-xval[pybullet]'"
        ) from None
    return pybullet


class PyBulletBackend:
    """Runs a :class:`~lumped.model.ChainModel` in PyBullet (DIRECT mode, no contacts)."""

    name = "pybullet"

    def run(self, model: ChainModel, progress: Progress | None = None) -> RunRecord:
        pb = import_pybullet()
        client = pb.connect(pb.DIRECT)
        record = RunRecord()
        try:
            scene = _Scene(pb, client, model)
            with interrupt.deferred() as stop:
                scene.integrate(record, progress, stop)
        finally:
            pb.disconnect(client)
        return record


def _axis(orientation: np.ndarray) -> np.ndarray:
    """World direction of each body's local z axis from quaternions (x, y, z, w), (n, 3)."""
    x, y, z, w = orientation[:, 0], orientation[:, 1], orientation[:, 2], orientation[:, 3]
    axis = np.empty((len(orientation), 3))
    axis[:, 0] = 2 * (x * z + w * y)
    axis[:, 1] = 2 * (y * z - w * x)
    axis[:, 2] = 1 - 2 * (x * x + y * y)
    return axis


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise a x b of (n, 3) arrays (np.cross costs tens of microseconds per call)."""
    out = np.empty(a.shape)
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out


class _BandedCholesky:
    """Solves with a sparse symmetric positive definite matrix by banded Cholesky.

    The chain's matrix is banded once its dofs are renumbered by reverse Cuthill-McKee
    (the two ropes hang from the lever as one path of segments), so LAPACK's band
    solve (dpbtrs, about 4 n kd flops) replaces a general sparse LU solve.
    """

    def __init__(self, A: sp.spmatrix):
        A = sp.csr_matrix(A)
        self.order = reverse_cuthill_mckee(A, symmetric_mode=True)
        P = A[self.order][:, self.order].tocoo()
        upper = P.row <= P.col
        rows, cols, vals = P.row[upper], P.col[upper], P.data[upper]
        width = int((cols - rows).max())
        band = np.zeros((width + 1, A.shape[0]))
        band[width + rows - cols, cols] = vals
        self.band = cholesky_banded(band, lower=False)

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        x = dpbtrs(self.band, rhs[self.order], lower=0)[0]
        out = np.empty_like(x)
        out[self.order] = x
        return out


class _Scene:
    """The PyBullet bodies of one run and the per-step bushing computation."""

    def __init__(self, pb, client: int, model: ChainModel):
        self.pb, self.client, self.model = pb, client, model
        self.h = model.time_step
        chain = model.ropes[0]
        self.dx = chain.segment_length
        self.mass = chain.segment_mass
        self.radius = float(
            np.sqrt(chain.segment_mass / chain.segment_length / np.pi / STEEL_DENSITY)
        )
        # lateral inertia of a cylinder about its centre, kg m^2
        self.tilt_inertia = self.mass * (3 * self.radius**2 + self.dx**2) / 12.0
        # the rope end's cylinder, pinned to the lever: half a segment's mass with "exact"
        self.end_mass = chain.end_segment_mass
        # plain lists, read every step. PyBullet's update x_(k+1) = x_k + h v_(k+1) is a
        # leapfrog: positions at t_k, velocities at the half steps t_(k+1/2), and the
        # force applied over the step from t_k acts at t_k. So the top spring of that
        # step is the one after the switches due at t_k, with its anchor, rest length,
        # stiffness and damping of t_k (``now``); ``model.top`` (the spring of the step
        # ending at t_(k+1), at t_(k+1), as an implicit solver wants it) would shift the
        # exact span's stiffness EA / f by one step, an error first order in h.
        now = [
            model.ropes[i].top_spring(model.pay_out[i], model.pay_out_rate[i], model.released[i])
            for i in range(2)
        ]
        self.now_point = np.array([spring.anchor + spring.rest for spring in now]).T.tolist()
        self.top_stiffness = np.array([spring.stiffness for spring in now]).T.tolist()
        self.top_damping = np.array([spring.damping for spring in now]).T.tolist()
        # the rates V at the half steps, where the velocities are: entry k is that of
        # t_(k-1/2); entry 0 that of the start (see ``_initial_state``)
        rates = np.array([spring.rate for spring in now])
        step_rate = 0.5 * (rates[:, :-1] + model.top.rate[:, 1:])
        self.step_rate = np.concatenate((rates[:, :1], step_rate), axis=1).T.tolist()
        # the top springs' force over the last step, N (the static tension at the start)
        self.top_force = [
            float(model.ropes[i].static_tension[model.released[i, 0] - 1]) for i in range(2)
        ]
        self.schedule = model.released.tolist()
        self.captured = [0.0, 0.0]
        self.released_energy = [0.0, 0.0]
        half = 0.5 * model.lever.length
        self.rope_x = np.array([-half, half])
        pb.setGravity(0, 0, -model.gravity, physicsClientId=client)
        pb.setPhysicsEngineParameter(
            fixedTimeStep=self.h, numSubSteps=0, numSolverIterations=1, physicsClientId=client
        )
        self.shape = pb.createCollisionShape(
            pb.GEOM_CYLINDER, radius=self.radius, height=self.dx, physicsClientId=client
        )
        self._build_hoist()
        self.bodies: list[list[int]] = [[], []]
        self.released = [0, 0]
        self._initial_state()
        self.factor = None
        self.previous_rate = None

    # --- building -------------------------------------------------------------------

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

    def _build_hoist(self) -> None:
        """Fixed base; conveyance (prismatic), lever (revolute), two end segments (spherical)."""
        pb, c, lever, dx = self.pb, self.client, self.model.lever, self.dx
        box = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[0.5, 0.5, 0.5], physicsClientId=c)
        bar = pb.createCollisionShape(
            pb.GEOM_BOX, halfExtents=[0.5 * lever.length, 0.01, 0.01], physicsClientId=c
        )
        self.hoist = pb.createMultiBody(
            baseMass=0.0,
            baseCollisionShapeIndex=-1,
            linkMasses=[lever.conveyance_mass, lever.bar_mass, self.end_mass, self.end_mass],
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
            self._free(self.hoist, link)
        for joint in (0, 1):
            pb.setJointMotorControl2(
                self.hoist, joint, pb.VELOCITY_CONTROL, force=0.0, physicsClientId=c
            )
        for joint in (2, 3):
            pb.setJointMotorControlMultiDof(
                self.hoist,
                joint,
                pb.POSITION_CONTROL,
                targetPosition=[0, 0, 0, 1],
                positionGain=0.0,
                velocityGain=0.0,
                force=[0.0, 0.0, 0.0],
                physicsClientId=c,
            )

    def _add_segment(self, rope: int, depth: float, speed: float) -> None:
        """A free segment whose lower end is at ``depth`` (m), moving down at ``speed``."""
        pb, c = self.pb, self.client
        body = pb.createMultiBody(
            baseMass=self.mass,
            baseCollisionShapeIndex=self.shape,
            basePosition=[self.rope_x[rope], 0.0, -(depth - 0.5 * self.dx)],
            physicsClientId=c,
        )
        self._free(body)
        pb.resetBaseVelocity(body, [0.0, 0.0, -speed], [0.0, 0.0, 0.0], physicsClientId=c)
        self.bodies[rope].append(body)

    def _initial_state(self) -> None:
        """The model's initial state, velocities v(0) as the start's half-step velocity.

        The leapfrog starts with v_(-1/2) = v(0) - h a(0) / 2, a(0) the bodies' own
        acceleration at the start: zero, as the chain starts in static equilibrium while
        only the drive accelerates. (Extrapolating v(t) to t = -h/2 instead, as if the
        drive's acceleration had acted before t = 0, starts the drive h / 2 early: a
        transient first order in h, about 0.25 % of u1 at 2 ms on a 100 m up-trip.)
        """
        pb, model = self.pb, self.model
        ends, rates = [], []
        for i in range(2):
            released, depth, speed = model.initial_state(i)
            self.released[i] = released
            ends.append(depth[0])
            rates.append(speed)
            for k in range(1, released):
                self._add_segment(i, depth[k], speed)
        # conveyance height and lever angle from the two end depths (rope 1 at -x)
        length = model.lever.length
        tilt = np.arcsin((ends[1] - ends[0]) / length)
        pb.resetJointState(self.hoist, 0, -0.5 * (ends[0] + ends[1]), -0.5 * (rates[0] + rates[1]))
        spin = (rates[1] - rates[0]) / length / np.cos(tilt)
        pb.resetJointState(self.hoist, 1, tilt, spin)
        # the end segments hang still in space: their joints undo the lever's spin
        for joint in (2, 3):
            pb.resetJointStateMultiDof(self.hoist, joint, [0, 0, 0, 1], [0.0, -spin, 0.0])

    # --- the step -------------------------------------------------------------------

    def _layout(self):
        """Degree-of-freedom numbering and the constant matrices of the released chain.

        Per rope: the lever end depth (shared lever block), the end segment's two tilts
        about its pivot, then per free segment its lower-end depth, centre lateral x, y
        and tilts x, y. Deflections: COMPONENTS per bushing, the top one to the anchor.
        """
        # the damping's rate correction needs two steps of one layout
        self.previous_rate = None
        chain = [self.model.ropes[i] for i in range(2)]
        dof = 2  # the two lever end depths
        rows, cols, vals = [], [], []
        mass = [self.model.lever.mass_matrix + np.diag([self.end_mass, self.end_mass])]
        masses = []
        index = []
        for i in range(2):
            n = self.released[i]
            tilt0 = dof + np.arange(2)
            dof += 2
            free = dof + np.arange(5 * (n - 1)).reshape(-1, 5)
            dof += 5 * (n - 1)
            index.append((tilt0, free))
            # PyBullet gives the end cylinder the inertia of its shape at its own mass
            pivot = self.end_mass * (self.tilt_inertia / self.mass + self.dx**2 / 4)
            masses += [pivot, pivot]
            masses += [self.mass, self.mass, self.mass, self.tilt_inertia, self.tilt_inertia] * (
                n - 1
            )
        strain = 0
        gains_k, gains_c = [], []
        self.top_row, self.top_dof = [], []
        self.bushing_rows, self.lower_body, self.upper_body = [], [], []
        first = 2  # body rows: the two end segments, then rope 1's free ones, rope 2's
        half = 0.5 * self.dx
        for i in range(2):
            tilt0, free = index[i]
            n = self.released[i]
            ch = chain[i]
            k = [ch.axial_stiffness, ch.lateral_stiffness, ch.lateral_stiffness]
            k += [ch.bending_stiffness, ch.bending_stiffness]
            damping = ch.bushing_damping / ch.axial_stiffness
            self.bushing_rows.append(strain // COMPONENTS + np.arange(n))
            self.top_row.append(strain + COMPONENTS * (n - 1))
            self.top_dof.append(i if n == 1 else int(free[n - 2, 0]))
            self.lower_body.append(np.concatenate(([i], first + np.arange(n - 1))))
            self.upper_body.append(first + np.arange(n - 1))
            first += n - 1
            for j in range(n):
                # lower segment j (0: on the lever), upper j + 1 (n: the anchor, no dofs)
                lower_axial = i if j == 0 else free[j - 1, 0]
                rows.append(strain)
                cols.append(lower_axial)
                vals.append(1.0)
                if j + 1 < n:
                    rows.append(strain)
                    cols.append(free[j, 0])
                    vals.append(-1.0)
                for d in range(2):
                    lat, bend = strain + 1 + d, strain + 3 + d
                    if j == 0:
                        # top end of the pivoted segment: dx * tilt
                        rows += [lat, bend]
                        cols += [tilt0[d], tilt0[d]]
                        vals += [self.dx, 1.0]
                    else:
                        rows += [lat, lat, bend]
                        cols += [free[j - 1, 1 + d], free[j - 1, 3 + d], free[j - 1, 3 + d]]
                        vals += [1.0, half, 1.0]
                    if j + 1 < n:
                        rows += [lat, lat, bend]
                        cols += [free[j, 1 + d], free[j, 3 + d], free[j, 3 + d]]
                        vals += [-1.0, half, -1.0]
                gains_k += k
                gains_c += [damping * g for g in k]
                strain += COMPONENTS
        B = sp.csr_matrix((vals, (rows, cols)), shape=(strain, dof))
        # the tension's pendulum stiffness on the tilts (static tension times the lever arm
        # of each end); PyBullet applies it explicitly, this makes it implicit like the rest
        geometric = np.zeros(dof)
        for i in range(2):
            tilt0, free = index[i]
            tension = self.model.ropes[i].static_tension[: self.released[i]]
            geometric[tilt0] += tension[0] * self.dx
            if len(free):
                geometric[free[:, 3]] += (tension[:-1] + tension[1:]) * half
                geometric[free[:, 4]] += (tension[:-1] + tension[1:]) * half
        # its Newmark correction's gain h / 4 G, per dof
        self.geometric_step = self.h * STIFFNESS_WEIGHT * geometric
        # the pendulum's tension until a step has computed the forces: the static one
        self.tension = np.concatenate(
            [self.model.ropes[i].static_tension[: self.released[i]] for i in range(2)]
        )
        M = sp.block_diag([mass[0], sp.diags(masses)], format="csr")
        stiffness, damping = np.array(gains_k), np.array(gains_c)
        gain = self.h * STIFFNESS_WEIGHT * stiffness + damping
        A = M + self.h * B.T @ sp.diags(gain) @ B
        A = (A + sp.diags(self.h**2 * STIFFNESS_WEIGHT * geometric)).tocsc()
        self.B, self.M = B, M
        # M v by its diagonal and the lever block's one coupling (a sparse product costs
        # more in call overhead than the arithmetic)
        self.mass_diagonal, self.lever_coupling = M.diagonal(), mass[0][0, 1]
        self.stiffness, self.damping, self.gain = stiffness, damping, gain
        self.index = index
        self.factor = _BandedCholesky(A)
        # The top span's axial gain changes every step with "exact": its row of B is the
        # unit vector of the top segment's axial dof, so the change is a diagonal term
        # h (gain - base) there, one per rope, solved by the Woodbury identity with the
        # two columns of A^-1 below instead of a factorization per step.
        self.top_row = np.array(self.top_row)
        self.base_gain = self.gain[self.top_row].copy()
        unit = np.zeros((dof, 2))
        unit[self.top_dof, [0, 1]] = 1.0
        self.top_columns = self.factor.solve(unit)
        self.top_block = self.top_columns[self.top_dof]
        gravity = np.zeros(dof)
        gravity[:2] = self.model.lever.weight + self.end_mass * self.model.gravity
        for i in range(2):
            gravity[index[i][1][:, 0]] = self.mass * self.model.gravity
        self.gravity = gravity
        self.transpose = B.T.tocsr()
        self._plan_gathers()

    def _plan_gathers(self) -> None:
        """Index arrays from the per-body state table to dofs and bushings, and back.

        Body rows: the two end segments, then rope 1's free segments, rope 2's; rows
        ``count`` and ``count + 1`` of the extended tables are the two anchors.
        """
        count = 2 + len(self.bodies[0]) + len(self.bodies[1])
        gather, lower, upper, tilts = [], [], [], [[0, 0], [0, 0]]
        first = 2
        for i in range(2):
            tilt0, free = self.index[i]
            rows = first + np.arange(self.released[i] - 1)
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
        bushings = np.arange(len(lower))
        self.top_of = np.empty(count, dtype=int)
        self.top_of[self.lower] = bushings
        inner = self.upper < count
        self.bottom_of = np.empty(count, dtype=int)
        self.bottom_of[self.upper[inner]] = bushings[inner]
        self.bottom_of = self.bottom_of[2:]
        self.body_ids = self.bodies[0] + self.bodies[1]
        self._plan_spread(len(lower), self.M.shape[0])
        self.pendulum_arm = np.full(count, 0.5 * self.dx)
        self.pendulum_arm[:2] = self.dx

    def _state(self, top_point):
        """Generalized velocities, deflections and the body geometry of the current state.

        ``top_point`` (m, per rope) is A + R of the top spring: its axial deflection is
        y_n - A - R, y_n = the top end's depth + dx (the segment's depth is its lower
        end's). Deflections come from the actual end points, so the rest lengths are
        exact; their rates from the linearized map B, as in the implicit solve.
        """
        pb, c, dx = self.pb, self.client, self.dx
        links = pb.getLinkStates(self.hoist, [1, 2, 3], 1, 1, c)
        lever = links[0]
        rot = pb.getMatrixFromQuaternion(lever[1])
        arms = np.outer(self.rope_x, rot[0::3])
        end_point = np.add(lever[0], arms)
        end_rate = np.add(lever[6], _cross(np.array([lever[7]] * 2), arms))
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
        v = np.empty(self.M.shape[0])
        v[:2] = -end_rate[:, 2]
        v[2:] = rates.ravel()[self.gather]
        top = pos + 0.5 * dx * axis
        bottom = pos - 0.5 * dx * axis
        anchors = [[self.rope_x[i], 0.0, dx - top_point[i]] for i in range(2)]
        gap = top[self.lower] - np.concatenate((bottom, anchors))[self.upper]
        tilt = axis[self.lower] - np.concatenate((axis, _VERTICAL))[self.upper]
        s = np.empty((len(gap), COMPONENTS))
        s[:, 0] = -gap[:, 2]
        s[:, 1:3] = gap[:, :2]
        s[:, 3:] = tilt[:, :2]
        geometry = (end_point, end_rate, pos, axis, top, bottom)
        return v, s.ravel(), geometry

    def _bushing_forces(
        self, k: int, v0: np.ndarray, s0: np.ndarray, axis: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Linearly-implicit bushing forces over the step t_k -> t_(k+1), per deflection.

        Centred at t_k: the stiffness on (s_(k-1) + 2 s_k + s_(k+1)) / 4, the damping on
        the rate of t_k, r_(k+1/2) - (r_(k-1/2) - r_(k-3/2)) / 2 (implicit in v1, the
        correction from the last two steps' rates). Damping on r_(k+1/2) alone lags
        by h / 2: an added mass C h / 2, a first-order frequency error mu omega^2 h / 4.
        """
        h, B, K, C, gain = self.h, self.B, self.stiffness, self.damping, self.gain
        top = self.top_row
        K[top] = self.top_stiffness[k]
        C[top] = self.top_damping[k]
        gain[top] = h * STIFFNESS_WEIGHT * K[top] + C[top]
        # v0 is the mean velocity of the step to t_k, v1 that of the step from it; the
        # top springs' rates V enter the top rows only (rate = B v - V)
        rate0 = B @ v0
        rate0[top] -= self.step_rate[k]
        known = K * (s0 - h * STIFFNESS_WEIGHT * rate0)
        known[top] -= gain[top] * self.step_rate[k + 1]
        axial = rate0[::COMPONENTS]
        if self.previous_rate is not None:
            known[::COMPONENTS] -= 0.5 * C[::COMPONENTS] * (axial - self.previous_rate)
        self.previous_rate = axial
        geometric = self.geometric_step
        momentum = self.mass_diagonal * v0
        momentum[:2] += self.lever_coupling * v0[1::-1]
        rhs = momentum + h * (self.gravity - self.transpose @ known + geometric * v0)
        # the pendulum torques PyBullet will apply through the axial forces at the end
        # points, with the axial forces of the step before: without them the implicit
        # forces are computed for a motion PyBullet does not make (see _pendulum)
        rhs[self.tilt_dofs] += h * self._pendulum(self.tension, axis)
        v1 = self._solve(rhs, h * (gain[top] - self.base_gain))
        forces = known + gain * (B @ v1)
        self.top_force = forces[top].tolist()
        correction = -geometric * (v1 - v0)
        # PyBullet's pendulum torques from the forces at the end points, made those of
        # the tension the solve assumed (the rest of the forces' torque removed)
        tension = forces[::COMPONENTS]
        correction[self.tilt_dofs] += self._pendulum(self.tension - tension, axis)
        self.tension = tension
        return forces, correction

    def _pendulum(self, tension: np.ndarray, axis: np.ndarray) -> np.ndarray:
        """Generalized tilt torques of the bushings' axial forces, N m, (bodies, 2).

        PyBullet applies the axial forces (vertical) at the segments' tilted end points:
        a torque -(arm * tension) * axis_xy on each body's tilts (arm dx about an end
        segment's pivot, dx / 2 about a free segment's centre from either end).
        """
        load = tension[self.top_of]
        load[2:] += tension[self.bottom_of]
        return -(self.pendulum_arm * load)[:, None] * axis[:, :2]

    def _solve(self, rhs: np.ndarray, change: np.ndarray) -> np.ndarray:
        """(A + sum_i change_i e_i e_i^T)^-1 rhs, e_i the top segments' axial dofs."""
        z = self.factor.solve(rhs)
        if not change.any():
            return z
        # the 2 x 2 capacitance system I + diag(change) A^-1[top, top], by Cramer's rule
        (a, b), (c, d) = change[:, None] * self.top_block
        a, d = a + 1.0, d + 1.0
        y0, y1 = change * z[self.top_dof]
        det = a * d - b * c
        return z - self.top_columns @ np.array([(d * y0 - b * y1) / det, (a * y1 - c * y0) / det])

    def _apply(self, forces: np.ndarray, correction: np.ndarray, geometry) -> None:
        """Apply the bushing forces and moments to the bodies.

        ``forces`` per deflection, ``correction`` the implicit pendulum torques per dof;
        :meth:`_plan_spread` maps them to the forces on each body's top and bottom end
        and its torque. An end segment gets its force at its top end point; a free
        segment the sum of its two end forces at its centre and, in its torque, their
        moments about the centre, summed in the order PyBullet sums the loads applied at
        the end points (top, bottom, torque), which is the same to the last bit.
        """
        pb, c = self.pb, self.client
        _, _, pos, _, top, bottom = geometry
        count = len(self.top_of)
        loads = (self.spread @ np.concatenate((forces, correction))).reshape(-1, 3)
        force_top, force_bottom, torque = loads[:count], loads[count:-count], loads[-count:]
        frame = pb.WORLD_FRAME
        for i in range(2):
            pb.applyExternalForce(
                self.hoist, 2 + i, force_top[i].tolist(), top[i].tolist(), frame, c
            )
            pb.applyExternalTorque(self.hoist, 2 + i, torque[i].tolist(), frame, c)
        centre = pos[2:]
        upper, lower = force_top[2:], force_bottom
        moment = _cross(top[2:] - centre, upper) + _cross(bottom[2:] - centre, lower)
        body, link, frames, clients = self.body_ids, self.links, self.frames, self.clients
        force, centre = (upper + lower).tolist(), centre.tolist()
        _consume(map(pb.applyExternalForce, body, link, force, centre, frames, clients))
        torque = (moment + torque[2:]).tolist()
        _consume(map(pb.applyExternalTorque, body, link, torque, frames, clients))

    def _plan_spread(self, bushings: int, dofs: int) -> None:
        """The map from (forces per deflection, pendulum torques per dof) to the loads.

        Rows, three per body: the force on each body's top end (the bushing above it
        acting on its lower segment), on each free segment's bottom end (the opposite
        of the bushing below), and each body's torque (the bending moments of the
        bushings above and below and the implicit pendulum torque: generalized forces
        on tilt x -> torque y, on tilt y -> torque -x). All entries are +-1 and a row sums
        at most three terms: exact sign changes and the additions of a term-by-term sum.
        """
        count = len(self.top_of)
        rows, cols, vals = [], [], []

        def add(row, col, val):
            rows.extend(row)
            cols.extend(col)
            vals.extend(np.broadcast_to(val, len(row)))

        body = np.arange(count)
        top, bottom = COMPONENTS * self.top_of, COMPONENTS * self.bottom_of
        free = np.arange(count - 2)
        block_bottom, block_torque = 3 * count, 3 * (2 * count - 2)
        # force on the top end: (-lateral x, -lateral y, axial)
        for axis, (component, sign) in enumerate(((1, -1.0), (2, -1.0), (0, 1.0))):
            add(3 * body + axis, top + component, sign)
            add(block_bottom + 3 * free + axis, bottom + component, -sign)
        # torque x: bending y above, minus bending y below, minus the tilt-y correction
        add(block_torque + 3 * body, top + 4, 1.0)
        add(block_torque + 3 * (free + 2), bottom + 4, -1.0)
        add(block_torque + 3 * body, COMPONENTS * bushings + self.tilt_dofs[:, 1], -1.0)
        # torque y: minus bending x above, plus bending x below, plus the tilt-x correction
        add(block_torque + 3 * body + 1, top + 3, -1.0)
        add(block_torque + 3 * (free + 2) + 1, bottom + 3, 1.0)
        add(block_torque + 3 * body + 1, COMPONENTS * bushings + self.tilt_dofs[:, 0], 1.0)
        shape = (block_torque + 3 * count, COMPONENTS * bushings + dofs)
        self.spread = sp.csr_matrix((vals, (rows, cols)), shape=shape)
        others = count - 2
        self.links, self.frames = [-1] * others, [self.pb.WORLD_FRAME] * others
        self.clients = [self.client] * others

    def _lower_end(self, rope: int, c: int, v: np.ndarray, geometry) -> tuple[float, float]:
        """Depth (m) and axial speed (m/s) of the lower end of segment c (0-based).

        ``v`` and ``geometry`` from :meth:`_state` of the current layout.
        """
        end_point, _, _, _, _, bottom = geometry
        if c == 0:
            return float(-end_point[rope, 2]), float(v[rope])
        # body rows: the two end segments, rope 1's free segments, rope 2's
        row = 2 + (len(self.index[0][1]) if rope == 1 else 0) + c - 1
        return float(-bottom[row, 2]), float(v[self.index[rope][1][c - 1, 0]])

    def _switch_due(self, k: int, v: np.ndarray, geometry) -> bool:
        """Release or capture segments until each rope hangs the schedule's count of t_k.

        ``v`` and ``geometry`` are the state at t_k before any switch. A released
        segment starts where :meth:`~lumped.model.RopeChain.release_state` puts it; a
        captured one is removed from the world (it is wound rope, nothing acts on it).
        Both add :meth:`~lumped.model.RopeChain.segment_energy` to the energy book.
        """
        changed = False
        for i in range(2):
            chain, target = self.model.ropes[i], self.schedule[i][k]
            if self.released[i] == target:
                continue
            changed = True
            below = self._lower_end(i, self.released[i] - 1, v, geometry)
            while self.released[i] < target:
                c = self.released[i]
                if c >= chain.segments - 1:
                    raise HoistError(
                        f"rope {i + 1}: ran out of modelled segments at t = {k * self.h} s"
                    )
                depth, speed = chain.release_state(
                    self.model.pay_out[i, k], self.model.pay_out_rate[i, k], c + 1, *below
                )
                self.released_energy[i] += chain.segment_energy(below[0], depth, speed)
                self._add_segment(i, depth, speed)
                self.released[i] = c + 1
                below = (depth, speed)
            while self.released[i] > target:
                c = self.released[i] - 1
                if c < 1:
                    raise HoistError(
                        f"rope {i + 1}: the rope end reached the sheave at t = {k * self.h} s"
                    )
                depth, speed = self._lower_end(i, c, v, geometry)
                below_depth, _ = self._lower_end(i, c - 1, v, geometry)
                self.captured[i] += chain.segment_energy(below_depth, depth, speed)
                self.pb.removeBody(self.bodies[i].pop(), physicsClientId=self.client)
                self.released[i] = c
        return changed

    def integrate(self, record: RunRecord, progress, stop: interrupt.StopFlag) -> None:
        model, h = self.model, self.h
        self._layout()
        next_progress = 0.0
        previous_rate, waiting = None, False
        for k in range(model.steps + 1):
            try:
                v, s, geometry = self._state(self.now_point[k])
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
                if self._switch_due(k, v, geometry):
                    self._layout()
                    v, s, geometry = self._state(self.now_point[k])
                previous_rate = end_rate.copy()
                self._apply(*self._bushing_forces(k, v, s, geometry[3]), geometry)
                if sampled:
                    record.top_tension[-1] = (self.top_force[0], self.top_force[1])
                    waiting = True
                self.pb.stepSimulation(physicsClientId=self.client)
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

    def _sample(self, record: RunRecord, v, geometry, previous_rate) -> None:
        """Record the state at t_k, before the switches due at t_k (as the Exudyn backend).

        The leapfrog's acceleration and forces of t_k are those of the step from t_k:
        the acceleration (v_(k+1/2) - v_(k-1/2)) / h is filled in at the next step and
        the top tension once the step's forces are known (the spring after the
        switches due at t_k). Until then, and for the last sample, they hold the
        previous step's (v_(k-1/2) - v_(k-3/2)) / h and force.
        """
        end_point, _, _, _, top, _ = geometry
        record.end_depth.append((float(-end_point[0, 2]), float(-end_point[1, 2])))
        if previous_rate is None:
            accel = (np.array(self.step_rate[1]) - np.array(self.step_rate[0])) / self.h
        else:
            accel = (v[:2] - previous_rate) / self.h
        record.end_acceleration.append((float(accel[0]), float(accel[1])))
        record.released.append((self.released[0], self.released[1]))
        record.top_tension.append((float(self.top_force[0]), float(self.top_force[1])))
        record.lateral.append(tuple(float(top[i, 0] - self.rope_x[i]) for i in range(2)))
        record.capture_energy.append((self.captured[0], self.captured[1]))
        record.release_energy.append((self.released_energy[0], self.released_energy[1]))
