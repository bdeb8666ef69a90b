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

The parts, one module each of :mod:`hoist.lumped.pybullet`: the bodies, the layout of
the hanging chain, reading the state, the forces and their solve, applying them, the
sheaves' switching, and the run's step loop.
"""

from __future__ import annotations

from hoist.core import interrupt
from hoist.core.errors import HoistError
from hoist.core.results import Progress
from hoist.lumped.backend import RunRecord
from hoist.lumped.model import ChainModel
from hoist.lumped.pybullet.scene import Scene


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
            scene = Scene(pb, client, model)
            with interrupt.deferred() as stop:
                scene.integrate(record, progress, stop)
        finally:
            pb.disconnect(client)
        return record
