"""What a run is checked against: result sampling, rope safety criteria, the models'
validity limits, and how ``hoist validate`` compares the models (its gates)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from hoist.core.channels import CHANNEL_CHOICES, METRIC_INFO
from hoist.core.errors import ScenarioError
from hoist.core.models import MODEL_INFO
from hoist.core.scenario.settings import GalerkinSettings, LumpedSettings
from hoist.core.schema import Section, changes_table, setting

#: what an empty list of time steps of the convergence study means
_DERIVED_STEPS = (
    "[]: the smallest steps dividing output.dt at least 2 and 5 times the compared step"
)
#: the changes ``[validate.galerkin]`` makes to ``[galerkin]`` for the comparison
ComparedGalerkin = changes_table(
    GalerkinSettings,
    "ComparedGalerkin",
    "The Galerkin model as compared: each key left out is the converged model's: enriched "
    "basis, n = 10, material damping, and the largest step of at most 2 ms that divides "
    "output.dt (its time error a tenth of the budget's largest term, docs/theory).",
    "left out: the converged model's",
    __name__,
)
#: the changes ``[validate.lumped]`` makes to ``[lumped]`` for the comparison
ComparedLumped = changes_table(
    LumpedSettings,
    "ComparedLumped",
    "The lumped model as compared: each key left out is [lumped]'s.",
    "left out: [lumped]'s",
    __name__,
)


@dataclass(frozen=True)
class Output(Section):
    """Result sampling."""

    dt: float = setting(
        "number", "Sample interval of all results", 0.01, unit="s", bound="positive"
    )
    t_end: float | None = setting(
        "number",
        "End time; at least dt",
        None,
        unit="s",
        bound="positive",
        optional=True,
        placeholder="left out: the end of the motion",
    )
    field_points: int = setting(
        "integer",
        "Points along each rope at which u_i(x, t) is also returned (.npz output only)",
        0,
        bound="non-negative",
        placeholder="0: none",
    )

    def _check(self) -> None:
        if self.t_end is not None and self.t_end < self.dt:
            raise ScenarioError(
                self.key_of("t_end"), f"must be at least one sample interval dt = {self.dt:g} s"
            )


_UNCHECKED = "left out: not checked"


@dataclass(frozen=True)
class Criteria(Section):
    """Rope safety criteria, checked on every model's result (:mod:`hoist.core.criteria`).

    Statutory factors differ by country and rope length (and between winding and friction
    hoists): give your own; none is checked unless given. A violated criterion fails a
    validation case with its own reason, apart from the models' agreement.
    """

    min_safety_factor: float | None = setting(
        "number",
        "Smallest breaking load over the largest sheave tension, both statically (rope "
        "and conveyance hanging still) and with the dynamic response; needs "
        "rope.breaking_load",
        None,
        bound="positive",
        optional=True,
        placeholder=_UNCHECKED,
    )
    max_dynamic_factor: float | None = setting(
        "number",
        "Largest sheave tension over the static one at the same instant",
        None,
        bound="positive",
        optional=True,
        placeholder=_UNCHECKED,
    )
    min_tension: float | None = setting(
        "number",
        "Smallest rope tension at either end (lever or sheave): the margin against slack",
        None,
        unit="N",
        optional=True,
        placeholder=_UNCHECKED,
    )

    @property
    def limits(self) -> dict[str, float]:
        """The criteria given, by key."""
        names = ("min_safety_factor", "max_dynamic_factor", "min_tension")
        return {n: getattr(self, n) for n in names if getattr(self, n) is not None}


#: the comparisons of one validation a gate may name
COMPARED_PAIRS = {
    "models": "the compared Galerkin model against the lumped model",
    "paper-model": "the paper's formulation (sine basis, n = 10, its damping form) against "
    "the compared Galerkin model",
    "reference": "the compared Galerkin model against the reference of --reference (a "
    "foreign result, docs/mapping.md), which normalises",
    "reference-lumped": "the lumped model against the reference",
}
#: the foreign result of ``--reference`` (docs/mapping.md) as a side of the comparison:
#: its name in histories, exports (``reference.csv``) and ``--models``; never run
REFERENCE = "reference"
#: the sides ``--models`` can name
SIDES = (*MODEL_INFO, REFERENCE)
#: the pair each model forms with the reference
REFERENCE_PAIR_OF = {"galerkin": "reference", "lumped": "reference-lumped"}
REFERENCE_PAIRS = tuple(REFERENCE_PAIR_OF.values())


@dataclass(frozen=True)
class Validity(Section):
    """Limits of the models' assumptions, checked on every run.

    Both models assume taut, linearly elastic ropes and an excitation their time step
    resolves. A result past a limit is kept, with a sentence per finding in its
    ``meta["warnings"]``; an unresolved excitation is refused before the run.
    """

    max_strain: float = setting(
        "number",
        "Largest rope strain T / EA a run may reach (steel wire ropes leave their linear "
        "range at about 0.5-1 %)",
        0.01,
        bound="positive",
    )
    nyquist_fraction: float = setting(
        "number",
        "Largest excitation frequency as a fraction of the Nyquist frequency 1 / (2 h) of "
        "each model's time step h (0.1: at least 20 steps per period)",
        0.1,
        bound="positive",
        maximum=1.0,
    )
    max_acceleration: float = setting(
        "number",
        "Largest magnitude of the driven acceleration (mine hoists drive at 0.5-1.5 m/s^2; "
        "a drive log's spline past it usually shows noise the smoothing left in)",
        2.0,
        unit="m/s^2",
        bound="positive",
    )


@dataclass(frozen=True)
class Gate(Section):
    """One gated agreement metric: ``channel``'s ``metric`` must be <= ``max`` or >= ``min``.

    A ``max`` bound applies to the magnitude of the value (``russell_magnitude`` is
    signed, positive when the compared model is the larger), a ``min`` bound to the value
    itself (``correlation``). A value that is not a number never passes. Give exactly one
    of ``max`` and ``min``.
    """

    channel: str = setting("string", "Compared output channel", choices=CHANNEL_CHOICES)
    metric: str = setting(
        "string",
        "Agreement metric",
        choices={
            m.name: f"{m.meaning}" + ("" if m.unit == "-" else f", {m.unit}")
            for m in METRIC_INFO.values()
        },
    )
    pair: str = setting(
        "string",
        "Which comparison the gate applies to",
        "models",
        choices=COMPARED_PAIRS,
    )
    max: float | None = setting(
        "number",
        "Upper bound of the metric's magnitude",
        None,
        unit="as metric",
        optional=True,
    )
    min: float | None = setting(
        "number", "Lower bound of the metric", None, unit="as metric", optional=True
    )
    reason: str = setting(
        "string",
        "Why this tolerance (printed with the verdict)",
        "",
        nonempty="say why this tolerance",
    )
    index: int = 0  # position among the [[validate.gate]] tables, for messages

    def _check(self) -> None:
        if (self.max is None) == (self.min is None):
            raise ScenarioError(self.key_of("max"), "give exactly one of max or min")
        if self.max is not None and not self.max >= 0.0:
            raise ScenarioError(
                self.key_of("max"),
                f"{self.max:g} bounds the metric's magnitude, which is never below 0: "
                "no value could pass",
            )

    @property
    def tolerance(self) -> str:
        """The bound as text, e.g. "<= 0.03" or ">= 0.999"."""
        return f"<= {self.max:g}" if self.max is not None else f">= {self.min:g}"

    def passes(self, value: float) -> bool:
        """True when ``value`` satisfies the bound."""
        if self.max is not None:
            return bool(abs(value) <= self.max)
        return bool(value >= self.min)


@dataclass(frozen=True)
class ValidateSettings(Section):
    """How ``hoist validate`` compares the two models.

    ``[validate.galerkin]`` and ``[validate.lumped]`` set the models as compared, with
    the keys of ``[galerkin]`` and ``[lumped]``. Left out, the Galerkin model is compared
    converged (enriched basis, n = 10, material damping: what a chain of bushings
    represents), whatever ``[galerkin]`` says, and the lumped model with its ``[lumped]``
    settings. ``[galerkin]`` keeps the paper's own settings for reproducing its figures;
    the paper's formulation is run beside the compared pair (``paper_model``). The old
    keys ``galerkin_modes``, ``galerkin_basis``, ``galerkin_damping_model``,
    ``lumped_segment_length`` and ``lumped_time_step`` are still read, with a note.
    """

    _renamed: ClassVar[dict[str, str]] = {
        f"{model}_{key}": f"{model}.{key}"
        for model, keys in (
            ("galerkin", ("modes", "basis", "damping_model")),
            ("lumped", ("segment_length", "time_step")),
        )
        for key in keys
    }

    reference: str = setting(
        "string",
        "Model taken as the reference by asymmetric metrics",
        "galerkin",
        choices={m.name: m.label for m in MODEL_INFO.values()},
    )
    lowpass_hz: float = setting(
        "number",
        "Cut-off of the zero-phase low-pass applied to ac, T1, T2, Ttop1, Ttop2 before comparison "
        "(removes the lumped release ripple)",
        3.0,
        unit="Hz",
        bound="positive",
    )
    t_start: float = setting(
        "number", "Start of the comparison window", 0.0, unit="s", bound="non-negative"
    )
    window_s: float = setting(
        "number",
        "Length of the sliding windows of the dominant-frequency metric",
        10.0,
        unit="s",
        bound="positive",
    )
    galerkin: ComparedGalerkin = setting(
        "table", "The Galerkin model as compared: changes to [galerkin]", table=ComparedGalerkin
    )
    lumped: ComparedLumped = setting(
        "table", "The lumped model as compared: changes to [lumped]", table=ComparedLumped
    )
    paper_model: bool = setting(
        "boolean",
        "Run the paper's own formulation (sine basis, n = 10, its damping form) beside the "
        "compared pair, as a third curve with its distance to the compared Galerkin model",
        True,
    )
    convergence: bool = setting("boolean", "Run the convergence study with the report", True)
    convergence_paper_modes: tuple[int, ...] = setting(
        "integers",
        "Galerkin trial functions per rope of the study, paper basis",
        (5, 10, 20, 40),
        bound="positive",
    )
    convergence_enriched_modes: tuple[int, ...] = setting(
        "integers",
        "Galerkin trial functions per rope of the study, enriched basis",
        (5, 10),
        bound="positive",
    )
    convergence_segment_lengths: tuple[float, ...] = setting(
        "numbers",
        "Coarser lumped segment lengths of the study; each must fit the initial rope length",
        (),
        unit="m",
        bound="positive",
        placeholder="[]: 4 and 2 times the compared segment length, where they fit",
    )
    convergence_exact_segment_lengths: tuple[float, ...] = setting(
        "numbers",
        "Segment lengths of a second dx family of the study, with the exact top segment "
        "(tiles any start); when the compared chain has whole segments, its dx error is its "
        "distance to this family's Richardson limit, and whole-segment levels finer than "
        "the compared run are run only with convergence_thorough",
        (),
        unit="m",
        bound="positive",
        placeholder="[]: 20, 10 and 5 times the compared segment length",
    )
    convergence_thorough: bool = setting(
        "boolean",
        "Also run the whole-segment dx levels finer than the compared run when the "
        "exact-top-segment family gives the dx estimate (`hoist validate --thorough`)",
        False,
    )
    convergence_time_steps: tuple[float, ...] = setting(
        "numbers",
        "Coarser lumped time steps of the study; each must divide output.dt",
        (),
        unit="s",
        bound="positive",
        placeholder=_DERIVED_STEPS,
    )
    convergence_galerkin_time_steps: tuple[float, ...] = setting(
        "numbers",
        "Coarser time steps of the compared Galerkin model in the study (family galerkin-h); "
        "each must divide output.dt",
        (),
        unit="s",
        bound="positive",
        placeholder=_DERIVED_STEPS,
    )
    convergence_slack: float = setting(
        "number",
        "How much a refinement may worsen the relative L2 error of u1 and u2 (absolute) "
        "before the study counts as not converging; models already at their limit differ "
        "only by noise",
        0.005,
        bound="non-negative",
    )
    require_model_form: bool = setting(
        "boolean",
        "Make the budget's model-form term a gate: the check also fails when the converged "
        "models (every refinement extrapolated) differ by more than that difference's own "
        "uncertainty, or when the study cannot estimate it",
        False,
    )
    require_vv20: bool = setting(
        "boolean",
        "Make the V&V 20 statement a gate: with [uncertainty], the check also fails when a "
        "comparison error exceeds twice its validation uncertainty (|E| > 2 u_val)",
        False,
    )
    expect_warnings: bool = setting(
        "boolean",
        "The case is expected to leave the models' validity (see [validity]); otherwise "
        "a run with validity warnings fails the check whatever its agreement",
        False,
    )
    gates: tuple[Gate, ...] = setting(
        "tables",
        "The tolerances; the check fails when any is exceeded",
        (),
        toml="gate",
        table=Gate,
        placeholder="none: the symmetric defaults of validate/suites/default-gates.toml",
    )
