"""The models and the lumped model's multibody engines, each declared once.

A model or engine plugs in with one entry here: the command line, the validation and
the lumped model's backend choice all read these tables. Nothing is imported until a
run needs it, so listing the models costs no solver (and no Exudyn) import.

The scenario's schema reads these tables (the models' names and sections, the backends'
labels), so this module names the scenario and the backend protocol only in its
docstrings: a ``scenario`` here is a :class:`~hoist.core.scenario.Scenario`, and a
backend a :class:`~hoist.lumped.backend.LumpedBackend`.
"""

from __future__ import annotations

import importlib
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from hoist.core import interrupt
from hoist.core.errors import HoistError, SimulationError
from hoist.core.results import Progress, TimeHistory


@dataclass(frozen=True)
class Model:
    """One model of the hoist.

    Attributes
    ----------
    name : str
        Name on the command line, in ``[validate] reference``, ``--perturb`` and in a
        result's ``meta["model"]``.
    section : str
        Scenario section holding its settings (with at least ``time_step``, s).
    label : str
        One line for help texts and reports.
    module : str
        Import path of the package whose ``simulate(scenario, progress=None)`` runs it.
    describe : callable
        Its settings (its scenario section) in one line naming the model, for the
        headers, legends and tables of a validation.
    describe_brief : callable
        The same without the model's name, for the convergence study's tables.
    """

    name: str
    section: str
    label: str
    module: str
    describe: Callable[[Any], str]
    describe_brief: Callable[[Any], str]

    def settings(self, scenario: Any) -> Any:
        """The model's section of ``scenario``."""
        return getattr(scenario, self.section)

    def settings_line(self, scenario: Any, brief: bool = False) -> str:
        """The model's settings in ``scenario`` in one line (see :attr:`describe`)."""
        settings = self.settings(scenario)
        return self.describe_brief(settings) if brief else self.describe(settings)

    def time_step(self, scenario: Any) -> float:
        """The model's integrator step in ``scenario``, s."""
        return self.settings(scenario).time_step

    def with_settings(self, scenario: Any, **changes) -> Any:
        """``scenario`` with the model's section changed."""
        return scenario.replace(self.section, **changes)

    def simulate(self, scenario: Any, progress: Progress | None = None) -> TimeHistory:
        """Run the model on ``scenario`` (see the ``simulate`` of :attr:`module`)."""
        return importlib.import_module(self.module).simulate(scenario, progress=progress)

    def check(self, scenario: Any) -> None:
        """Refuse, before any model runs, a run of this model it cannot do (too big, an
        excitation its step cannot resolve): the ``check(scenario)`` of :attr:`module`,
        which its ``simulate`` also calls; a module without one checks nothing early."""
        check = getattr(importlib.import_module(self.module), "check", None)
        if check is not None:
            check(scenario)

    def run(self, scenario: Any, label: str = "") -> TimeHistory:
        """Run the model on ``scenario`` behind a progress bar named ``label``, timing it.

        The wall time is stored as ``meta["wall_time_s"]`` and the model name as
        ``meta["model"]`` when the model did not store them.

        Raises
        ------
        SimulationError
            If the model failed, or raised anything else than a HoistError (its type
            and message kept; the original exception is its ``__cause__``).
        hoist.core.interrupt.Interrupted
            If a stop signal arrived during the run; its ``partial`` attribute holds what
            the model computed (marked partial by the model), or None.
        """
        from hoist.core.progress import progress_bar

        start = time.perf_counter()
        with progress_bar(scenario.t_end, label or self.name, self.time_step(scenario)) as update:
            try:
                history = self.simulate(scenario, progress=update)
            except HoistError:
                raise
            except Exception as exc:
                # a solver that breaks down (a singular matrix at an absurd mass) is this
                # run's failure, not the command's: the caller marks the case an error
                raise SimulationError(
                    f"the {self.name} run crashed: {type(exc).__name__}: {exc}"
                ) from exc
        history.meta.setdefault("wall_time_s", time.perf_counter() - start)
        history.meta.setdefault("model", self.name)
        try:
            # a run stopped by a signal comes back partial: it must not reach a verdict
            interrupt.check()
        except interrupt.Interrupted as stop:
            stop.partial = history
            raise
        return history


@dataclass(frozen=True)
class Backend:
    """One multibody engine of the lumped model.

    Attributes
    ----------
    name : str
        Value of ``lumped.backend`` and ``--backend``.
    label : str
        Engine name as its makers spell it, for messages.
    module : str
        Import path of the module holding the :class:`~hoist.lumped.backend.LumpedBackend`.
    class_name : str
        The backend class in :attr:`module`; constructed without arguments by default.
    engine : str
        Import name of the third-party engine package.
    extra : str
        The ``hoist-xval`` optional dependency that installs it.
    """

    name: str
    label: str
    module: str
    class_name: str
    engine: str
    extra: str

    def backend_class(self) -> Callable[..., Any]:
        """The backend class (its module imports the engine only when a run starts)."""
        return getattr(importlib.import_module(self.module), self.class_name)

    def create(self, **options) -> Any:
        """A backend instance, ``options`` passed to its class.

        Raises
        ------
        HoistError
            If the engine is not installed (naming the install command) or does not load.
        """
        cls = self.backend_class()
        try:
            importlib.import_module(self.engine)
        except ImportError:
            raise HoistError(
                f"the lumped model's {self.label} backend needs {self.engine}: "
                f"pip install 'hoist-xval[{self.extra}]'"
            ) from None
        except OSError as exc:
            # installed but broken (a missing shared library, a damaged wheel)
            raise HoistError(
                f"the lumped model's {self.label} backend: {self.engine} is installed but "
                f"does not load ({exc}); reinstall it: pip install --force-reinstall "
                f"'hoist-xval[{self.extra}]'"
            ) from None
        return cls(**options)


def _galerkin_brief(g) -> str:
    return f"{g.basis} basis n = {g.modes}, {g.damping_model} damping"


def _galerkin_line(g) -> str:
    return (
        f"Galerkin, {g.basis} n = {g.modes}, {g.damping_model} damping, "
        f"h = {g.time_step * 1e3:g} ms"
    )


def _lumped_brief(lump) -> str:
    return f"chain dx = {lump.segment_length:g} m, h = {lump.time_step * 1e3:g} ms"


def _lumped_line(lump) -> str:
    engine = BACKEND_INFO[lump.backend].label
    return f"{engine} chain, dx = {lump.segment_length:g} m, h = {lump.time_step * 1e3:g} ms"


#: the models, in the order they run and are reported
MODEL_INFO: dict[str, Model] = {
    m.name: m
    for m in (
        Model(
            "galerkin",
            "galerkin",
            "the paper's moving-domain Galerkin model",
            "hoist.galerkin",
            describe=_galerkin_line,
            describe_brief=_galerkin_brief,
        ),
        Model(
            "lumped",
            "lumped",
            "the lumped-mass multibody model (ADAMS replacement)",
            "hoist.lumped",
            describe=_lumped_line,
            describe_brief=_lumped_brief,
        ),
    )
}
MODELS = tuple(MODEL_INFO)

#: the lumped model's engines
BACKEND_INFO: dict[str, Backend] = {
    b.name: b
    for b in (
        Backend(
            "exudyn", "Exudyn", "hoist.lumped.exudyn_backend", "ExudynBackend", "exudyn", "exudyn"
        ),
        Backend(
            "pybullet",
            "PyBullet",
            "hoist.lumped.pybullet_backend",
            "PyBulletBackend",
            "pybullet",
            "pybullet",
        ),
    )
}
BACKENDS = tuple(BACKEND_INFO)


def model(name: str) -> Model:
    """The model called ``name``.

    Raises
    ------
    HoistError
        If there is none.
    """
    if name not in MODEL_INFO:
        raise HoistError(f"unknown model {name!r} (choose {', '.join(MODELS)})")
    return MODEL_INFO[name]


def backend(name: str) -> Backend:
    """The lumped backend called ``name``.

    Raises
    ------
    HoistError
        If there is none.
    """
    if name not in BACKEND_INFO:
        raise HoistError(f"unknown lumped backend {name!r} (choose {', '.join(BACKENDS)})")
    return BACKEND_INFO[name]
