"""The value every kinematic object returns: :class:`Kinematics`, position, velocity and
acceleration sampled at an array of times, in m, m/s and m/s^2."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

ArrayLike = float | np.ndarray


@dataclass(frozen=True)
class Kinematics:
    """Position, velocity and acceleration sampled at times ``t``."""

    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray

    def __add__(self, other: Kinematics) -> Kinematics:
        return Kinematics(
            self.position + other.position,
            self.velocity + other.velocity,
            self.acceleration + other.acceleration,
        )

    def scaled(self, factor: float) -> Kinematics:
        """Position, velocity and acceleration each multiplied by ``factor``."""
        return Kinematics(
            factor * self.position, factor * self.velocity, factor * self.acceleration
        )
