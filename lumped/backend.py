"""What a multibody engine must provide to run the lumped model, and what it returns."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from hoist.core.results import Progress
from hoist.lumped.model import ChainModel

#: simulated seconds between a backend's progress callbacks
PROGRESS_INTERVAL = 0.5


@dataclass
class RunRecord:
    """Raw samples of one run, taken at the model's output times.

    Parameters
    ----------
    end_depth, end_acceleration : list of tuple of float
        (rope 1, rope 2) depth (m) and acceleration (m/s^2) of the rope ends (the lever
        ends), in the fixed frame, one entry per sample.
    released : list of tuple of int
        Released segments per rope at each sample.
    top_tension : list of tuple of float
        Tension of the top bushing of each rope (at the sheave), N.
    lateral : list of tuple of float
        (rope 1, rope 2) lateral displacement along the lever of the top of each rope's
        lowest segment, m; only from backends that model lateral motion (else empty).
    capture_energy, release_energy : list of tuple of float
        Per rope, energy taken out of the hanging rope by the captures made so far and
        brought in by the releases (kinetic energy of the segment and strain energy of
        its bushing below, :meth:`~hoist.lumped.model.RopeChain.segment_energy`), J.
    states : list of tuple of numpy.ndarray
        Only when the backend was asked to keep them: per sample (depths of rope 1,
        speeds of rope 1, depths of rope 2, speeds of rope 2) of the hanging segments,
        fixed frame, m and m/s (for energy balances, see
        :meth:`~hoist.lumped.model.ChainModel.rope_energy`).
    steps : int
        Integration steps completed.
    stop_reason : str
        "completed", "interrupted" or "diverged".
    message : str
        Why the run stopped early (empty when completed).
    """

    end_depth: list[tuple[float, float]] = field(default_factory=list)
    end_acceleration: list[tuple[float, float]] = field(default_factory=list)
    released: list[tuple[int, int]] = field(default_factory=list)
    top_tension: list[tuple[float, float]] = field(default_factory=list)
    lateral: list[tuple[float, float]] = field(default_factory=list)
    capture_energy: list[tuple[float, float]] = field(default_factory=list)
    release_energy: list[tuple[float, float]] = field(default_factory=list)
    states: list[tuple[np.ndarray, ...]] = field(default_factory=list)
    steps: int = 0
    stop_reason: str = "completed"
    message: str = ""

    @property
    def samples(self) -> int:
        return len(self.end_depth)

    def arrays(self) -> dict[str, np.ndarray]:
        """The samples as arrays of shape (samples, 2)."""
        return {
            "end_depth": np.array(self.end_depth, dtype=float).reshape(-1, 2),
            "end_acceleration": np.array(self.end_acceleration, dtype=float).reshape(-1, 2),
            "released": np.array(self.released, dtype=int).reshape(-1, 2),
            "top_tension": np.array(self.top_tension, dtype=float).reshape(-1, 2),
            "lateral": np.array(self.lateral, dtype=float).reshape(-1, 2),
            "capture_energy": np.array(self.capture_energy, dtype=float).reshape(-1, 2),
            "release_energy": np.array(self.release_energy, dtype=float).reshape(-1, 2),
        }


class LumpedBackend(Protocol):
    """A multibody engine that integrates a :class:`~hoist.lumped.model.ChainModel`.

    ``run`` integrates from t = 0 over ``model.step_times`` and fills a
    :class:`RunRecord` at every ``model.output_times`` entry it reaches. It must not
    raise on divergence or Ctrl-C: it stops, sets ``stop_reason`` ("diverged" or
    "interrupted") and ``message``, and returns what it has.
    """

    name: str

    def run(self, model: ChainModel, progress: Progress | None = None) -> RunRecord: ...
