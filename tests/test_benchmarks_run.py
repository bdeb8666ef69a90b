"""The performance table generator of benchmarks/run.py, on fake rows (nothing is timed)."""

import importlib.util
import json
from pathlib import Path

import pytest

RUN_PY = Path(__file__).resolve().parents[1] / "benchmarks" / "run.py"


@pytest.fixture(scope="module")
def bench_run():
    spec = importlib.util.spec_from_file_location("benchmarks_run", RUN_PY)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


MACHINE = {
    "cores": 2,
    "cpu": "Fake CPU",
    "load_start": 1.5,
    "load_end": 2.5,
    "python": "3.11",
    "omp_num_threads": "1",
}


def fake_row(name, module, wall, cpu, met=None, **extra):
    return {
        "name": name,
        "command": f"python benchmarks/bench_{module}.py --case {name}",
        "wall_s": wall,
        "cpu_s": cpu,
        "accuracy": "u1 0.1 % | 0.2 %",
        "target": "<= 25 s" if met is not None else "",
        "met": met,
        "repeats": 3,
        "module": module,
        "commit": "abc1234",
        "date": "2026-12-18 06:00 UTC",
        **extra,
    }


def table(rows, commit="def5678"):
    return {"commit": commit, "date": "2026-12-18 07:00 UTC", "quick": False,
            "machine": MACHINE, "rows": rows}  # fmt: skip


def table_rows(text):
    """The table's body rows as lists of cells (escaped pipes kept inside their cell)."""
    body = [line for line in text.splitlines() if line.startswith("| ") and "---" not in line][1:]
    return [[c.strip() for c in line.replace("\\|", "\0").strip("|").split("|")] for line in body]


def test_ratio_is_new_over_previous_per_row(bench_run):
    previous = table([fake_row("a", "x", 10.0, 8.0), fake_row("b", "x", 4.0, 4.0)], "abc1234")
    new = table([fake_row("a", "x", 5.0, 6.0, met=True), fake_row("c", "x", 1.0, 1.0)])
    rows = table_rows(bench_run.render(new, previous))
    assert [r[0] for r in rows] == ["a", "c"]
    assert rows[0][5] == "0.50 / 0.75"  # 5 / 10 wall, 6 / 8 CPU
    assert rows[1][5] == "-"  # no previous row of that name
    assert rows[0][8] == "yes" and rows[1][8] == ""
    # the pipe inside the accuracy text stays in its cell
    assert rows[0][6].replace("\0", "|") == "u1 0.1 % | 0.2 %"


def test_header_names_commit_machine_and_previous(bench_run):
    missed = fake_row("a", "x", 1.0, 1.0, met=False, reason="force evaluation 75 %")
    text = bench_run.render(table([missed]), table([], "abc1234"))
    assert "commit `def5678`" in text
    assert "2 cores, Fake CPU" in text and "1.50 before, 2.50 after" in text
    assert "previous one (commit `abc1234`" in text
    assert table_rows(text)[0][8] == "**no**"
    assert "previous one" not in bench_run.render(table([]), None)
    # a missed target is listed with its measured reason
    assert "## Targets not met" in text and "- **a** (<= 25 s): force evaluation 75 %" in text
    assert "Targets not met" not in bench_run.render(table([fake_row("b", "x", 1, 1, True)]))


def test_only_carries_rows_of_modules_not_run(bench_run):
    previous = table([fake_row("a", "x", 10.0, 8.0), fake_row("b", "y", 4.0, 4.0)], "abc1234")
    new = table([fake_row("a2", "x", 1.0, 1.0)])
    merged = bench_run.merge(new, previous, ran=["x"])
    assert [(r["name"], r.get("carried", False)) for r in merged["rows"]] == [
        ("a2", False),
        ("b", True),
    ]
    rows = table_rows(bench_run.render(merged, previous))
    assert rows[1][0] == "b (from `abc1234`)" and rows[1][5] == "(kept)"
    json.dumps(merged)  # what run.py writes beside the Markdown file


def test_rows_are_checked_and_a_failing_module_becomes_a_row(bench_run, tmp_path, monkeypatch):
    with pytest.raises(ValueError, match="lacks key 'cpu_s'"):
        bench_run.check_row("x", {"name": "a", "command": "c", "wall_s": 1.0})
    with pytest.raises(ValueError, match="met = 'yes' has wrong type"):
        bench_run.check_row("x", fake_row("a", "x", 1.0, 1.0) | {"met": "yes"})
    with pytest.raises(ValueError, match="misses its target and gives no reason"):
        bench_run.check_row("x", fake_row("a", "x", 1.0, 1.0, met=False))
    (tmp_path / "bench_broken.py").write_text("def run(quick):\n    raise RuntimeError('boom')\n")
    monkeypatch.setattr(bench_run, "HERE", tmp_path)
    assert bench_run.discover() == ["broken"]
    (row,) = bench_run.run_module("broken", quick=True)
    assert row["name"] == "broken (failed)" and row["met"] is False
    assert "RuntimeError: boom" in row["accuracy"] and "RuntimeError: boom" in row["reason"]
