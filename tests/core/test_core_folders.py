"""Output folders: held by one run, replaced as a whole only when a run wrote everything
in them, and cleared of what a killed run left (issue 28, items 1-3 and 12)."""

from __future__ import annotations

import json
import os
import signal

import pytest

from hoist.core.errors import HoistError
from hoist.core.files import (
    FOLDER_MARK,
    check_replaceable_folder,
    hold_folder,
    record_outputs,
    staged_folder,
)


def test_a_folder_another_process_holds_is_refused_naming_it(tmp_path, held_elsewhere):
    out = tmp_path / "o"
    with held_elsewhere(out) as holder:
        with pytest.raises(HoistError) as refused, hold_folder(out, "--out"):
            pass
        assert f"--out '{out}': in use by another hoist run (process {holder.pid}" in str(
            refused.value
        )
    with hold_folder(out, "--out"):  # free again once the holder ended
        assert (tmp_path / ".o.lock").read_text() == f"{os.getpid()}\n"
    assert not (tmp_path / ".o.lock").exists()


def test_the_lock_of_a_killed_run_is_taken_over(tmp_path, held_elsewhere):
    """SIGKILL leaves the lock file with the dead process's id: the next run takes it."""
    out = tmp_path / "o"
    with held_elsewhere(out) as holder:
        holder.send_signal(signal.SIGKILL)
        holder.wait(timeout=30)
    assert (tmp_path / ".o.lock").read_text() == f"{holder.pid}\n"  # left behind
    with hold_folder(out, "--out"):
        assert (tmp_path / ".o.lock").read_text() == f"{os.getpid()}\n"


def test_what_a_killed_run_left_beside_the_folder_is_cleared(tmp_path):
    """SIGKILL during a swap leaves hidden staged folders beside the output; a kill
    between the two renames of a swap without renameat2 left the earlier folder as .old."""
    out = tmp_path / "o"
    out.mkdir()
    stage = tmp_path / ".o.0123abcd.staging"
    stage.mkdir()
    (stage / "galerkin.csv").write_text("half")
    other = tmp_path / ".other.0123abcd.staging"  # another folder's: not this run's
    other.mkdir()
    with hold_folder(out, "--out"):
        assert not stage.exists() and other.is_dir()
    out.rename(tmp_path / ".o.89abcdef.old")
    with hold_folder(out, "--out"):
        assert out.is_dir() and not (tmp_path / ".o.89abcdef.old").exists()


def test_a_staged_folder_records_what_it_holds_and_nothing_else_is_replaced(tmp_path):
    out = tmp_path / "o"
    with staged_folder(out) as stage:
        (stage / "pages").mkdir()
        (stage / "pages" / "a.png").write_text("page")
        (stage / "galerkin.csv").write_text("run")
    record = json.loads((out / FOLDER_MARK).read_text())
    assert record["entries"] == ["galerkin.csv", "pages", "pages/a.png"]
    assert check_replaceable_folder(out, "--out") == out
    (out / "pages" / "mine.txt").write_text("notes")
    with pytest.raises(HoistError, match="holds 'pages/mine.txt', which no run wrote"):
        check_replaceable_folder(out, "--out")
    record_outputs(out, [out / "pages" / "mine.txt"])  # as a partial result is recorded
    assert check_replaceable_folder(out, "--out") == out


def test_an_entry_put_in_the_folder_during_the_run_is_kept(tmp_path):
    """The swap checks the folder again: a file a user saved into it while the run ran
    is not deleted with the earlier folder; the new outputs are kept beside it."""
    out = tmp_path / "o"
    out.mkdir()
    with pytest.raises(HoistError, match="'analysis.ipynb' was put in it during the run"):
        with staged_folder(out) as stage:
            (stage / "galerkin.csv").write_text("run")
            (out / "analysis.ipynb").write_text("{}")
    assert [p.name for p in out.iterdir()] == ["analysis.ipynb"]
    (kept,) = tmp_path.glob("o.new-*")
    assert (kept / "galerkin.csv").read_text() == "run"


def test_a_report_folder_of_an_earlier_version_is_refused_saying_so(tmp_path):
    """Its mark listed nothing: a file the user added to it cannot be told from a run's."""
    out = tmp_path / "o"
    out.mkdir()
    (out / FOLDER_MARK).write_text("outputs of one hoist run, replaced by the next\n")
    (out / "galerkin.csv").write_text("t,u1\n")
    with pytest.raises(HoistError, match="is an older hoist's, which lists nothing"):
        check_replaceable_folder(out, "--out")
