"""hoist.core.schema: what follows from the declarations (reference page, writer, nesting)."""

from __future__ import annotations

import dataclasses
import os
import re
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

from hoist.cli.reference import INPUT_FILES, REFERENCE_COMMAND, reference_markdown
from hoist.core import schema
from hoist.core.errors import ScenarioError
from hoist.core.scenario import (
    Rope,
    Scenario,
    load_scenario,
)
from hoist.core.schema import Section, read_toml, reader, setting

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("name", INPUT_FILES)
def test_reference_page_is_up_to_date(name):
    """docs/scenario.md, docs/suite.md and docs/sweep.md are what the declarations
    generate (fails after a key is changed)."""
    page = ROOT / INPUT_FILES[name].page
    assert page.is_file(), f"{page} missing; write it with: {REFERENCE_COMMAND}"
    assert page.read_text(encoding="utf-8") == reference_markdown(name), (
        f"{page} is out of date; regenerate it with: {REFERENCE_COMMAND}"
    )


@pytest.mark.parametrize("name", INPUT_FILES)
@pytest.mark.parametrize(
    "content, reason",
    [
        (b"a = [\n", "not valid TOML"),
        (b'description = "caf\xe9"\n', "not valid TOML"),
        (b"a = " + b"[" * 5000 + b"]" * 5000 + b"\n", "too deeply"),
        (b"x" + b".a" * 8000 + b" = 1\n", "line 1: a dotted key of 8001 parts; at most 100"),
        (b"[t]\n" + b'"a".a . ' * 50 + b"b = 1\n", "line 2: a dotted key of 101 parts"),
        (b"#" * 2**20 + b"\n", "holds 1048577 bytes; an input file holds at most 1048576"),
    ],
)
def test_every_input_file_has_one_error_handling(name, content, reason, tmp_path):
    """Syntax errors, bad encodings, too-deep nesting, keys of too many dotted parts and
    files too large of any input file are one ScenarioError naming the file (the sweep
    reader used to miss RecursionError; tomllib took 3.3 s on 8,000 parts)."""
    path = tmp_path / "in.toml"
    path.write_bytes(content)
    with pytest.raises(ScenarioError, match=f"in.toml: .*{reason}"):
        read_toml(path, INPUT_FILES[name].root, name)


@pytest.mark.parametrize("name", INPUT_FILES)
def test_unreadable_and_missing_input_files(name, tmp_path, monkeypatch):
    path = tmp_path / "in.toml"
    with pytest.raises(ScenarioError, match=f"'{name}': {name} file not found"):
        read_toml(path, INPUT_FILES[name].root, name)
    path.write_text("")

    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(reader.os, "open", refuse)  # root reads any file: fake a refusal
    with pytest.raises(ScenarioError, match="in.toml: cannot be read \\(Permission denied\\)"):
        read_toml(path, INPUT_FILES[name].root, name)


def test_input_files_that_hung_are_refused_at_once(tmp_path):
    """Issue 28, item 15: a key of 100,000 dotted parts (tomllib never finished) and a
    scenario that is a named pipe (a read waits for a writer for ever) are one line and
    exit 2 within seconds (the timeout)."""
    deep = tmp_path / "deep.toml"
    deep.write_text("x" + ".a" * 100_000 + " = 1\n")
    pipe = tmp_path / "pipe.toml"
    os.mkfifo(pipe)
    for path, reason in (
        (deep, "line 1: a dotted key of 100001 parts; at most 100"),
        (pipe, "is a named pipe (FIFO), not a regular file"),
    ):
        done = subprocess.run(
            [sys.executable, "-m", "hoist", "scenario", str(path)],
            capture_output=True,
            text=True,
            timeout=15,
            check=False,
        )
        assert (done.returncode, done.stderr) == (2, f"hoist: error: {path}: {reason}\n")


def test_a_table_file_must_be_a_regular_file(tmp_path, fig6_text):
    """A drive log that is a named pipe or a folder is named as such, not "not found"."""
    pipe, folder = tmp_path / "log.csv", tmp_path / "logs"
    os.mkfifo(pipe)
    folder.mkdir()
    start, end = fig6_text.index("[motion]"), fig6_text.index("\n[", fig6_text.index("[motion]"))
    for path, what in ((pipe, "a named pipe (FIFO)"), (folder, "a folder")):
        scenario = tmp_path / "s.toml"
        motion = f'[motion]\nkind = "table"\nfile = "{path.name}"\n'
        scenario.write_text(fig6_text[:start] + motion + fig6_text[end:])
        with pytest.raises(ScenarioError, match=f"'motion.file': {path} is {re.escape(what)}, "):
            load_scenario(scenario)


def test_a_value_in_an_old_spelling_is_named_as_the_file_spells_it(tmp_path, fig6_text):
    """[validate] galerkin_modes = -3 was reported as validate.galerkin.modes (before the
    table [validate.galerkin], as galerkin.modes)."""
    start = fig6_text.index("[validate.galerkin]")
    text = fig6_text[:start] + fig6_text[fig6_text.index("[[validate.gate]]") :]
    path = tmp_path / "old.toml"
    path.write_text(text.replace("[validate]\n", "[validate]\ngalerkin_modes = -3\n"))
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert str(info.value) == (
        f"{path}: key 'validate.galerkin_modes': must be a positive integer (got -3)"
    )


@pytest.mark.parametrize("name", INPUT_FILES)
def test_key_errors_name_the_file_and_the_key(name, tmp_path):
    """An unknown top-level key of any input file: one line with file, key and hint."""
    path = tmp_path / "in.toml"
    path.write_text("nmae = 1\n")
    with pytest.raises(ScenarioError) as info:
        read_toml(path, INPUT_FILES[name].root, name)
    assert str(info.value).startswith(f"{path}: key 'nmae': unknown key")


def test_reference_page_lists_every_table_and_key():
    """Every table under Scenario has a heading and every declared key a row."""
    page = reference_markdown()
    for cls, key, _ in schema.walk(Scenario):
        plain = key.replace("[{index}]", "")
        if plain:
            assert re.search(rf"^## \[\[?{re.escape(plain)}\]\]?$", page, re.M), plain
        for f, s in schema.declared(cls):
            assert f"| `{schema.toml_key(f, s)}`" in page or f"`[{plain}." in page, (plain, f.name)
    assert "left out: [lumped]'s" in page  # placeholders are explained


def test_written_scenario_has_every_declared_key():
    """to_dict writes every declared key that holds a value, so `hoist scenario` is complete.

    Fails if a declared key is left out of the written TOML (the old hand-written
    writer had to be kept in step with each field).
    """
    s = load_scenario("paper-fig6")
    data = s.to_dict()

    def walk(obj, table, key):
        for f, d in schema.declared(type(obj)):
            value = getattr(obj, f.name)
            skipped = value is None or (not d.write_default and value == f.default)
            if not d.applies(getattr(obj, "kind", None)) or skipped:
                continue
            name = schema.toml_key(f, d)
            assert name in table, f"{key}.{name} not written"
            if d.kind == "table":
                walk(value, table[name], f"{key}.{name}")
            elif d.kind == "tables":
                for i, item in enumerate(value):
                    walk(item, table[name][i], f"{key}.{name}[{i}]")

    walk(s, data, "")


def test_direct_construction_is_normalised():
    """Values set in Python are checked and normalised like values read from a file."""
    rope = Rope(12, 0.01, [4.894e8, 4.894e8])
    assert isinstance(rope.density, float) and rope.axial_stiffness == (4.894e8, 4.894e8)
    assert isinstance(rope.axial_stiffness, tuple)
    with pytest.raises(ScenarioError, match=r"'rope.axial_stiffness\[1\]'.*positive"):
        Rope(12.6, 0.01, (4.894e8, -1.0))


def test_checks_survive_python_O(tmp_path):
    """No input check is an assert: under python -O a bad value is still refused."""
    code = (
        "from hoist.core.scenario import load_scenario\n"
        "s = load_scenario('paper-fig6')\n"
        "try:\n"
        "    s.replace('conveyance', mass=-1.0)\n"
        "except Exception as e:\n"
        "    print(type(e).__name__, e)\n"
    )
    out = subprocess.run(
        [sys.executable, "-O", "-c", code], capture_output=True, text=True, check=True
    ).stdout
    assert out.startswith("ScenarioError scenario key 'conveyance.mass'"), out


# --- a nested sub-table, as a [lumped.pybullet] table of its own would be -----------------


@dataclass(frozen=True)
class Engine(Section):
    """Settings of one engine."""

    segment_length: float = setting("number", "Segment length", 0.5, unit="m", bound="positive")
    time_step: float = setting("number", "Step", 0.001, unit="s", bound="positive")


@dataclass(frozen=True)
class Model(Section):
    """A model with an engine sub-table."""

    top_segment: str = setting("string", "Top segment", "exact", choices={"exact": "", "whole": ""})
    engine: Engine = setting("table", "Engine settings", table=Engine)


@dataclass(frozen=True, kw_only=True)
class Root(Section):
    """A toy scenario."""

    name: str = setting("string", "Name")
    model: Model = setting("table", "The model", table=Model)


schema.bind(Root)


def read(data):
    return schema.read_section(Root, data, "", Path("."))


def test_nested_table_defaults_and_round_trip():
    """A sub-table left out takes its defaults; written data reads back equal."""
    root = read({"name": "x"})
    assert root.model.engine == Engine(0.5, 0.001)
    changed = read({"name": "x", "model": {"engine": {"time_step": 0.002}}})
    assert changed.model.engine.time_step == 0.002
    assert schema.to_plain(changed) == {
        "name": "x",
        "model": {"top_segment": "exact", "engine": {"segment_length": 0.5, "time_step": 0.002}},
    }
    assert read(schema.to_plain(changed)) == changed


@pytest.mark.parametrize(
    "data, key, reason",
    [
        ({"model": {"engine": {"time_step": 0.0}}}, "model.engine.time_step", "positive"),
        ({"model": {"engine": {"time_stp": 1.0}}}, "model.engine.time_stp", "did you mean"),
        ({"model": {"engine": 3}}, "model.engine", "must be a table"),
        ({"model": {"top_segment": "half"}}, "model.top_segment", "one of exact, whole"),
        ({"model": {"engin": {}}}, "model.engin", "did you mean 'engine'"),
    ],
)
def test_nested_table_errors_name_the_dotted_key(data, key, reason):
    """Errors in a sub-table name its full dotted key, from a file and from Python."""
    with pytest.raises(ScenarioError, match=f"'{re.escape(key)}'.*{reason}"):
        read({"name": "x", **data})


def test_nested_table_direct_construction_names_the_key():
    """A sub-table built in Python knows its key, so replace() errors name it too."""
    root = read({"name": "x"})
    with pytest.raises(ScenarioError, match=r"'model.engine.segment_length'.*positive"):
        dataclasses.replace(root.model.engine, segment_length=-1.0)
    page = schema.reference_markdown(Root, "Toy", "A toy.")
    assert "## [model.engine]" in page and "| `segment_length` | number | m | `0.5` |" in page


def test_a_bad_declaration_fails_at_import():
    """A typo in a declaration is a TypeError when the module loads, not a silent pass."""
    with pytest.raises(TypeError, match="unknown setting kind"):
        setting("nubmer", "x")
    with pytest.raises(TypeError, match="unknown bound"):
        setting("number", "x", bound="postive")


def test_scenario_pickles_for_worker_processes():
    """A scenario crosses to worker processes (convergence levels, sweeps) by pickle,
    generated tables such as [validate.galerkin] included. Fails if a generated class
    cannot be found again by its module and name."""
    import pickle

    scenario = load_scenario("paper-fig6")
    assert pickle.loads(pickle.dumps(scenario)) == scenario
