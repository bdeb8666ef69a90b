"""The reference mapping file: how a foreign result (Adams, MATLAB, a table) becomes channels.

A mapping is a small TOML file with one ``[reference]`` table naming the file, its
format, its time column and one ``[[reference.channel]]`` table per channel it holds.
Its keys are declared here once, like the scenario's (:mod:`hoist.core.schema`): the
strict reader, the checks and ``docs/mapping.md`` follow from them. The readers
themselves are in :mod:`hoist.reference`, one module per format of :data:`FORMAT_INFO`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hoist.core import schema
from hoist.core.channels import CHANNEL_CHOICES, COMPARED_CHANNEL_INFO
from hoist.core.errors import MappingError, ScenarioError
from hoist.core.schema import Section, bind, setting


@dataclass(frozen=True)
class Format:
    """One file format a reference can be read from.

    Attributes
    ----------
    name : str
        Value of ``reference.format``.
    suffixes : tuple of str
        File name endings (lower case) that select it when ``format`` is left out.
    module : str
        Import path of the reader, whose ``read(path, requests)`` returns the columns.
    column : str
        What ``column`` means for this format, for the reference page.
    """

    name: str
    suffixes: tuple[str, ...]
    module: str
    column: str


#: the readers, in the order of the reference page; ``.txt`` is a plain table
FORMAT_INFO: dict[str, Format] = {
    f.name: f
    for f in (
        Format(
            "adams-res",
            (".res",),
            "hoist.reference.adams_res",
            "Adams XML results: `ENTITY.COMPONENT` of the StepMap (TIME is `time.TIME`)",
        ),
        Format(
            "adams-tab",
            (".tab",),
            "hoist.reference.adams_tab",
            "Adams spreadsheet export: the column name `model.request.component`",
        ),
        Format(
            "table",
            (".csv", ".tsv", ".txt"),
            "hoist.reference.table",
            "delimited text (comma, semicolon, tab or spaces): the header text exactly",
        ),
        Format(
            "matlab",
            (".mat",),
            "hoist.reference.matlab",
            "MATLAB .mat (v4 to v7.3): the variable, structs as a dotted path",
        ),
    )
}

BASELINES = {
    "none": "the file holds the dynamic quantity itself (for T and ac: the total, as every "
    "model writes them)",
    "initial": "subtract the first sample at t >= 0",
    "quasi-static": "the file holds absolute end positions (u1, u2, uc only): subtract the "
    "prescribed pay-out l_i(t) and the static stretch g (M l_i / 2 + rho l_i^2 / 2) / EA_i "
    "of the scenario, and the file's origin, taken from its first sample at t >= 0 (where "
    "u = 0: every model starts in static equilibrium)",
}


#: the channels whose quasi-static part a "quasi-static" baseline removes
QUASI_STATIC_CHANNELS = ("u1", "u2", "uc")


def format_of(path: Path) -> str | None:
    """The format a file name's suffix selects, or None."""
    suffix = path.suffix.lower()
    return next((f.name for f in FORMAT_INFO.values() if suffix in f.suffixes), None)


@dataclass(frozen=True)
class TimeColumn(Section):
    """The time column: t = value in seconds + ``shift``."""

    column: str = setting(
        "string", "Column holding the time, named as a channel's `column`", nonempty="name it"
    )
    unit: str = setting(
        "string",
        "Unit of the time column",
        "",
        placeholder='"": the file\'s own unit (adams-res), else s',
    )
    shift: float = setting(
        "number",
        "Added to the time after the unit conversion, so that the scenario's t = 0 is the "
        "start of the motion",
        0.0,
        unit="s",
    )


def _uncertainty_class():
    # one optional key per compared channel, from the channel registry
    fields = [
        (
            c.name,
            float | None,
            setting(
                "number",
                f"Standard uncertainty of {c.name} ({c.meaning})",
                None,
                unit=c.unit,
                bound="non-negative",
                optional=True,
                placeholder="left out: 0, said so in the study",
            ),
        )
        for c in COMPARED_CHANNEL_INFO.values()
    ]
    cls = dataclasses.make_dataclass(
        "Uncertainty", fields, bases=(Section,), frozen=True, namespace={"__module__": __name__}
    )
    cls.__doc__ = (
        "Standard uncertainty of the data per channel, in the channel's SI unit: the "
        "convergence study and the error budget treat the reference as data with this "
        "uncertainty, and it is u_D of the V&V 20 statement (with [uncertainty])."
    )
    return cls


Uncertainty = _uncertainty_class()


@dataclass(frozen=True)
class ChannelMap(Section):
    """One channel of the reference: channel = (value in ``unit``, as SI) * scale + offset."""

    channel: str = setting(
        "string", "Channel of the registry this column holds", choices=CHANNEL_CHOICES
    )
    column: str = setting(
        "string",
        "Where the values are: see the formats' column rules above",
        nonempty="name the column",
    )
    column_index: int | None = setting(
        "integer",
        "0-based column of a 2-D MATLAB array (matlab only)",
        None,
        bound="non-negative",
        optional=True,
        toml="index",
        placeholder="left out: the array must be a vector",
    )
    unit: str = setting(
        "string",
        "Unit of the values in the file (pint spelling; Adams spellings such as "
        "meter/sec**2, newton-meter, kilonewton are understood)",
        "",
        placeholder="\"\": the file's own unit (adams-res), else the channel's SI unit",
    )
    scale: float = setting(
        "number",
        "Factor applied after the unit conversion (-1: a sign flip, Y up in the file)",
        1.0,
    )
    offset: float = setting("number", "Added after the scale", 0.0, unit="channel unit (SI)")
    baseline: str = setting("string", "What the file holds", "none", choices=BASELINES)
    index: int = 0  # position among the [[reference.channel]] tables, for messages

    def _check(self) -> None:
        if self.baseline == "quasi-static" and self.channel not in QUASI_STATIC_CHANNELS:
            raise ScenarioError(
                self.key_of("baseline"),
                f'"quasi-static" applies to {", ".join(QUASI_STATIC_CHANNELS)}; channel '
                f'{self.channel} is a total quantity in every model (baseline "none")',
            )


@dataclass(frozen=True, kw_only=True)
class Reference(Section):
    """A result of another model or a measurement, compared like a model.

    A relative ``file`` is relative to the mapping file. Channels the mapping does not
    name are "not in the reference": listed as such, never filled in.
    """

    file: Path = setting("path", "The result file", required=True)
    format: str = setting(
        "string",
        "Reader",
        "",
        choices={"": "from the suffix", **{f.name: f.column for f in FORMAT_INFO.values()}},
    )
    name: str = setting(
        "string",
        "Label in legends, tables, JUnit and JSON",
        "reference",
    )
    time: TimeColumn = setting("table", "The time column", table=TimeColumn, required=True)
    uncertainty: Any = setting("table", "Uncertainty of the data", table=Uncertainty)
    channels: tuple[ChannelMap, ...] = setting(
        "tables", "The mapped channels", toml="channel", table=ChannelMap, required=True
    )

    def _check(self) -> None:
        if self.format == "" and format_of(self.file) is None:
            raise ScenarioError(
                self.key_of("format"),
                f"cannot tell the format of '{self.file.name}' from its suffix; give one of "
                + ", ".join(FORMAT_INFO),
            )
        if not self.channels:
            raise ScenarioError(self.key_of("channel"), "missing: map at least one channel")
        seen: dict[str, int] = {}
        for c in self.channels:
            if c.channel in seen:
                raise ScenarioError(
                    c.key_of("channel"),
                    f"channel {c.channel} is mapped twice (also reference.channel"
                    f"[{seen[c.channel]}])",
                )
            seen[c.channel] = c.index
            if c.column_index is not None and self.reader.name != "matlab":
                raise ScenarioError(c.key_of("index"), "only format matlab reads an index")
        for name in COMPARED_CHANNEL_INFO:
            if getattr(self.uncertainty, name) is not None and name not in seen:
                raise ScenarioError(
                    f"{self.key_of('uncertainty')}.{name}", f"channel {name} is not mapped"
                )

    @property
    def reader(self) -> Format:
        """The format the file is read with."""
        return FORMAT_INFO[self.format or format_of(self.file)]

    def uncertainties(self) -> dict[str, float]:
        """Standard uncertainty of each mapped channel, SI (0 where none is given)."""
        return {c.channel: getattr(self.uncertainty, c.channel) or 0.0 for c in self.channels}


@dataclass(frozen=True, kw_only=True)
class Mapping(Section):
    """A reference mapping file: one ``[reference]`` table."""

    reference: Reference = setting("table", "The reference result", table=Reference, required=True)
    source: Path | None = None  # the mapping file read (None: built in Python)
    given: dict = dataclasses.field(default_factory=dict)  # as written, for provenance


bind(Mapping)


def _as_mapping_error(exc: ScenarioError) -> MappingError:
    if isinstance(exc, MappingError):
        return exc
    return MappingError(exc.key, exc.reason, exc.file)


def mapping_from_dict(data: dict[str, Any], base: Path = Path(".")) -> Mapping:
    """Build a :class:`Mapping` from parsed TOML data; relative paths against ``base``.

    Raises
    ------
    MappingError
        Naming the key, for anything the declarations refuse.
    """
    try:
        mapping = schema.read_section(Mapping, data, "", base)
    except ScenarioError as exc:
        raise _as_mapping_error(exc) from None
    return dataclasses.replace(mapping, given=data)


def load_mapping(path: str | Path) -> Mapping:
    """Read a mapping TOML file.

    Raises
    ------
    MappingError
        If the file is missing or not TOML, or any key is bad (one line naming it).
    """
    path = Path(path)
    try:
        mapping, data = schema.read_toml(path, Mapping, "mapping")
    except ScenarioError as exc:
        raise _as_mapping_error(exc) from None
    return dataclasses.replace(mapping, source=path, given=data)


#: what docs/mapping.md says before the tables (see hoist.cli.reference.INPUT_FILES)
REFERENCE_INTRO = (
    "Every key of a reference mapping file, which makes a result of another code (Adams, "
    "MATLAB, a table from an in-house code or a rig) a side of the comparison: `hoist "
    "import MAPPING --out FILE`, `hoist validate SCENARIO --reference MAPPING` and "
    "`hoist.load_reference(mapping)`. Nothing is guessed: every column is named as written "
    "in the file, units are converted with pint and checked against the channel (length "
    "for u1, u2, uc, force for the tensions, acceleration for ac), and a bad value is "
    "refused with one line naming the mapping key.\n\n"
    "The time after `shift` must be strictly increasing; samples outside the scenario's "
    "0 to t_end are dropped (counted in a note); a gap longer than ten of the file's "
    "median output steps is refused. The reference is compared like a model's result: "
    "linearly interpolated onto the common grid of the pair (their overlap at the coarser "
    "median step).\n\nFormats and what `column` means in each:\n\n"
    + "\n\n".join(
        f"- `{f.name}` ({', '.join(f.suffixes)}): {f.column}" for f in FORMAT_INFO.values()
    )
    + "\n"
)
