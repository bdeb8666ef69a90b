"""The parts of the PyBullet backend, :mod:`hoist.lumped.pybullet_backend` (its scheme).

:mod:`~.bodies` builds the PyBullet world (the hoist multibody and the free segments);
:mod:`~.layout` numbers the dofs and makes the chain's constant matrices for the
hanging segments; :mod:`~.state` reads the bodies as velocities and bushing deflections;
:mod:`~.forces` computes each step's linearly-implicit bushing forces, with the solve in
:mod:`~.solve`; :mod:`~.loads` applies them to the bodies; :mod:`~.switching` releases
and captures segments; :mod:`~.scene` runs the steps and takes the samples.
"""
