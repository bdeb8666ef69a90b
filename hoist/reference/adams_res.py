"""Adams XML results (``.res``), streamed.

The ``<StepMap>`` lists each ``<Entity>`` and its ``<Component name unitsValue id>``;
``id`` is the 1-based position of the component in every step vector (TIME is id 1).
Each ``<Step type="dynamic">`` is one whitespace-separated vector, wrapped over lines;
steps of other types (static, input) come first and are not time history. The file is
read with ``iterparse`` and each step dropped once its requested values are kept, so a
file of gigabytes needs memory only for the requested columns. A DTD or entity
declaration is refused (defusedxml): nothing is expanded or fetched.
"""

from __future__ import annotations

from array import array
from pathlib import Path

import defusedxml
import defusedxml.ElementTree as SafeET
import numpy as np

from hoist.core.errors import MappingError
from hoist.reference.columns import Column, Request, bad_file, unknown_column


def _tag(elem) -> str:
    """Tag without its namespace (``{http://www.mscsoftware.com/:xrf10}Step`` -> ``Step``)."""
    return elem.tag.rsplit("}", 1)[-1]


def _resolve(requests: list[Request], components: dict[str, tuple[int, str | None]]):
    """Position (0-based) and unit of each request in the step vectors."""
    out = []
    for r in requests:
        if r.column not in components:
            raise unknown_column(r, components)
        out.append(components[r.column])
    return out


def read(path: Path, requests: list[Request]) -> list[Column]:
    """The requested ``ENTITY.COMPONENT`` columns of the dynamic steps of ``path``.

    Raises
    ------
    MappingError
        For an unknown column (with the closest names), a file that is not Adams XML
        results, a DTD or entity declaration, a component id below 1, or a step shorter
        than a requested id.
    """
    components: dict[str, tuple[int, str | None]] = {}
    entity: list[str] = []
    resolved = None
    kept = array("d")  # the requested values of every dynamic step, row after row
    rows = 0
    data = None
    try:
        for event, elem in SafeET.iterparse(str(path), events=("start", "end"), forbid_dtd=True):
            tag = _tag(elem)
            if event == "start":
                if tag == "Entity":
                    entity = [n for n in (elem.get("name"), elem.get("entity")) if n]
                elif tag == "Data":
                    data = elem
                continue
            if tag == "Component":
                position = int(elem.get("id")) - 1
                if position < 0:
                    # numpy would read a step vector from its end
                    raise bad_file(
                        path,
                        f"Adams results (component '{elem.get('name')}' has id "
                        f"{elem.get('id')}; ids are 1-based)",
                    )
                unit = elem.get("unitsValue")
                for name in entity:
                    components.setdefault(f"{name}.{elem.get('name')}", (position, unit))
                if position == 0:
                    components.setdefault(elem.get("name"), (0, unit))  # "TIME" alone
            elif tag == "StepMap":
                resolved = _resolve(requests, components)
            elif tag == "Step":
                if elem.get("type") == "dynamic":
                    kept.extend(_values(elem.text or "", resolved, rows, path))
                    rows += 1
                if data is not None:
                    data.remove(elem)  # the step is kept as its requested values only
    except MappingError:
        raise
    except defusedxml.DefusedXmlException:
        raise MappingError(
            "reference.file",
            f"'{path.name}' declares a DTD or entities; refused (an Adams results file "
            "has none, and none is expanded)",
        ) from None
    except SafeET.ParseError as exc:
        raise bad_file(path, f"XML ({exc})") from None
    except (TypeError, ValueError) as exc:
        raise bad_file(path, f"Adams results ({exc})") from None
    if resolved is None:
        raise bad_file(path, "Adams results (no <StepMap>)")
    if not rows:
        raise bad_file(path, 'Adams results (no <Step type="dynamic">)')
    table = np.frombuffer(kept, dtype=float).reshape(rows, len(resolved))
    return [Column(table[:, i], unit) for i, (_, unit) in enumerate(resolved)]


def _values(text: str, resolved, row: int, path: Path) -> np.ndarray:
    """The requested entries of one step vector."""
    if resolved is None:
        raise bad_file(path, "Adams results (a step before the <StepMap>)")
    vector = np.array(text.split(), dtype=float)
    positions = [p for p, _ in resolved]
    if vector.size <= max(positions):
        raise bad_file(
            path,
            f"Adams results (dynamic step {row + 1} holds {vector.size} values, the "
            f"StepMap needs {max(positions) + 1})",
        )
    return vector[positions]


def write(path: Path, t: np.ndarray, columns: dict[str, tuple[np.ndarray, str]]) -> Path:
    """Write an Adams-style XML results file (for tests and the worked example).

    The layout an Adams solver writes: the xrf10 namespace, ``<Units>``, a
    ``<StepMap>`` whose ids leave gaps (as Adams' do), one static step (the initial
    conditions, which a reader must skip) and one ``<Step type="dynamic">`` per sample,
    its vector wrapped four values to a line.

    Parameters
    ----------
    path : Path
        Where to write.
    t : numpy.ndarray
        Sample times, s.
    columns : dict of str to (numpy.ndarray, str)
        ``"ENTITY.COMPONENT"`` to its values and Adams unit spelling.
    """
    entities: dict[str, list[tuple[str, str]]] = {}
    for name, (_, unit) in columns.items():
        entity, component = name.rsplit(".", 1)
        entities.setdefault(entity, []).append((component, unit))
    # ids with gaps: each entity's components start at the next multiple of 10
    ids, position, lines = {}, 1, []
    for entity, components in entities.items():
        position = (position // 10 + 1) * 10
        lines.append(f'<Entity name="{entity}" entity="{entity}" entType="Request">')
        for component, unit in components:
            position += 1
            ids[f"{entity}.{component}"] = position
            lines.append(f'<Component name="{component}" unitsValue="{unit}" id="{position}" />')
        lines.append("</Entity>")
    table = np.zeros((len(t), position))
    table[:, 0] = t
    for name, (values, _) in columns.items():
        table[:, ids[name] - 1] = values

    def step(kind: str, vector: np.ndarray) -> str:
        numbers = [f"{v:.17g}" for v in vector]
        wrapped = "\n".join(" ".join(numbers[i : i + 4]) for i in range(0, len(numbers), 4))
        return f'<Step type="{kind}">\n{wrapped}\n</Step>\n'

    with Path(path).open("w", encoding="utf-8") as fh:
        fh.write('<?xml version="1.0" encoding="UTF-8"?>\n')
        fh.write('<Results xmlns="http://www.mscsoftware.com/:xrf10">\n<Analysis name="run">\n')
        fh.write('<Units angle="deg" length="mm" mass="kg" time="sec" force="newton" />\n')
        fh.write('<StepMap name="map_001">\n<Entity name="time">\n')
        fh.write('<Component name="TIME" unitsValue="sec" id="1" />\n</Entity>\n')
        fh.write("\n".join(lines) + "\n</StepMap>\n")
        fh.write('<Data name="initialConditions_001" id="1">\n')
        fh.write(step("static", np.full(position, 7.0)) + "</Data>\n")
        fh.write('<Data name="dynamic_001" id="2">\n')
        for row in table:
            fh.write(step("dynamic", row))
        fh.write("</Data>\n</Analysis>\n</Results>\n")
    return Path(path)
