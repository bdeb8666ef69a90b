"""hoist.core.results: TimeHistory files."""

import json
from pathlib import Path

import numpy as np
import pytest

from hoist.core.errors import HoistError
from hoist.core.results import CHANNEL_INFO, REQUIRED, TimeHistory


@pytest.fixture
def history() -> TimeHistory:
    return sample()


def sample() -> TimeHistory:
    """A small history with all channels, an extra one, nested meta and a 2-D field."""
    t = np.arange(101) * 0.01
    channels = {
        "u1": 1e-3 * np.sin(2 * np.pi * t),
        "u2": -1e-3 * np.cos(np.pi * t),
        "uc": 1e-4 * t,
        "ac": 9.81 + 0.1 * np.sin(3 * t),
        "T1": 3.3e5 + 1234.5678 * t,
        "T2": 3.2e5 - 17.25 * t**2,
        "extra": np.linspace(-1.0, 1.0, t.size),
    }
    meta = {
        "model": "galerkin",
        "scenario": "paper-fig6",
        "settings": {"modes": 10, "basis": "paper"},
        "wall_time": 1.25,
        "partial": True,
        "notes": ["a", "b"],
    }
    field = np.outer(np.linspace(0.0, 1.0, 5), np.sin(t))
    return TimeHistory(t=t, channels=channels, meta=meta, fields={"u1_x": field})


def assert_same(a: TimeHistory, b: TimeHistory, rtol: float) -> None:
    np.testing.assert_allclose(a.t, b.t, rtol=rtol, atol=1e-12)
    assert list(a.channels) == list(b.channels)
    for name in a.channels:
        np.testing.assert_allclose(
            a[name], b[name], rtol=rtol, atol=1e-12 * (1 + abs(a[name]).max())
        )
    assert a.meta == b.meta


@pytest.mark.parametrize("suffix", [".csv", ".tsv"])
def test_text_roundtrip(tmp_path, history, suffix):
    """CSV/TSV keep t, every channel (in order) to ~10 digits, and meta in the sidecar.

    Fails if the header or delimiter written differs from the one read, or the
    <file>.json sidecar is not written / read.
    """
    path = history.save(tmp_path / f"run{suffix}")
    assert path.is_file() and (tmp_path / f"run{suffix}.json").is_file()
    back = TimeHistory.load(path)
    assert_same(history, back, rtol=1e-9)
    assert back.fields == {}
    assert back.partial


def test_tsv_is_tab_separated(tmp_path, history):
    """.tsv really uses tabs (a spreadsheet opens it in columns)."""
    path = history.save(tmp_path / "run.tsv")
    header = path.read_text().splitlines()[0]
    assert header.split("\t") == ["t", *history.channels]


def test_npz_roundtrip(tmp_path, history):
    """NPZ keeps arrays exactly, meta, and the extra fields (stored as field:<name>).

    Fails if fields leak into channels, or meta is lost.
    """
    path = history.save(tmp_path / "run.npz")
    back = TimeHistory.load(path)
    np.testing.assert_array_equal(back.t, history.t)
    assert list(back.channels) == list(history.channels)
    for name in history.channels:
        np.testing.assert_array_equal(back[name], history[name])
    assert back.meta == history.meta
    assert set(back.fields) == {"u1_x"}
    np.testing.assert_array_equal(back.fields["u1_x"], history.fields["u1_x"])


@pytest.mark.parametrize("name", ["run.NPZ", "run.Csv"])
def test_upper_case_suffix(tmp_path, history, name):
    """save() returns the path it wrote even with an upper-case suffix.

    numpy appended ".npz" to "run.NPZ" (writing run.NPZ.npz), so load(save(p)) failed.
    """
    path = history.save(tmp_path / name)
    assert path == tmp_path / name and path.is_file()
    assert not (tmp_path / f"{name}.npz").exists()
    assert_same(history, TimeHistory.load(path), rtol=1e-9)


def test_save_creates_folder(tmp_path, history):
    """save() creates missing parent folders."""
    path = history.save(tmp_path / "a" / "b" / "run.npz")
    assert path.is_file()


def test_empty_meta_without_sidecar(tmp_path, history):
    """A CSV without its .json sidecar loads with empty meta (partial False)."""
    path = history.save(tmp_path / "run.csv")
    (tmp_path / "run.csv.json").unlink()
    back = TimeHistory.load(path)
    assert back.meta == {} and not back.partial


def test_foreign_csv_with_spaces(tmp_path):
    """A hand-written CSV with spaces after the commas is read ("any CSV with the columns")."""
    path = tmp_path / "other.csv"
    path.write_text(
        "t, u1, u2, uc, ac, T1, T2\n0, 0, 0, 0, 9.81, 1, 2\n0.1, 1, 2, 1.5, 9.8, 3, 4\n"
    )
    back = TimeHistory.load(path)
    np.testing.assert_allclose(back["T2"], [2.0, 4.0])
    np.testing.assert_allclose(back.t, [0.0, 0.1])


def test_single_row_csv(tmp_path):
    """A one-sample CSV still gives 1-D columns (loadtxt would squeeze it to a row)."""
    path = tmp_path / "one.csv"
    path.write_text(",".join(REQUIRED) + "\n" + ",".join(["1"] * len(REQUIRED)) + "\n")
    back = TimeHistory.load(path)
    assert back.t.shape == (1,) and back["T1"].shape == (1,)


@pytest.mark.parametrize("missing", ["T2", "uc", "t"])
def test_missing_column(tmp_path, history, missing):
    """A CSV without a required column is refused by a HoistError that names the column."""
    names = [n for n in REQUIRED if n != missing]
    path = tmp_path / "short.csv"
    rows = np.column_stack([history[n] for n in names])
    np.savetxt(path, rows, delimiter=",", header=",".join(names), comments="")
    with pytest.raises(HoistError, match=f"missing columns {missing}"):
        TimeHistory.load(path)


def test_missing_column_npz(tmp_path, history):
    """The same check applies to NPZ files."""
    channels = {k: v for k, v in history.channels.items() if k != "ac"}
    path = TimeHistory(history.t, channels).save(tmp_path / "short.npz")
    with pytest.raises(HoistError, match="ac"):
        TimeHistory.load(path)


def test_bad_suffix_and_missing_file(tmp_path, history):
    """Unknown suffixes and missing files are HoistErrors (reported without a traceback)."""
    with pytest.raises(HoistError, match=r"\.csv, \.tsv or \.npz"):
        history.save(tmp_path / "run.txt")
    (tmp_path / "run.txt").write_text("x")
    with pytest.raises(HoistError, match=r"\.csv, \.tsv or \.npz"):
        TimeHistory.load(tmp_path / "run.txt")
    with pytest.raises(HoistError, match="not found"):
        TimeHistory.load(tmp_path / "absent.npz")


def test_channel_info_is_the_required_set():
    """Every model returns t plus the six documented channels."""
    assert REQUIRED == ("t", "u1", "u2", "uc", "ac", "T1", "T2")
    assert all(c.unit and c.meaning for c in CHANNEL_INFO.values())


# --- files a kill or a user may have damaged (issue: a verdict you can trust) ---------


@pytest.mark.parametrize("suffix", [".csv", ".npz"])
def test_failed_save_leaves_the_earlier_result(tmp_path, monkeypatch, suffix):
    path = tmp_path / f"r{suffix}"
    good = sample()
    good.meta["partial"] = False
    good.save(path)
    before = path.read_bytes()

    def full_disk(*args, **kwargs):
        raise OSError(28, "No space left on device")

    if suffix == ".csv":
        monkeypatch.setattr(Path, "write_bytes", full_disk)
    else:
        monkeypatch.setattr(np, "savez_compressed", full_disk)
    with pytest.raises(HoistError, match="No space left"):
        good.save(path)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        [path.name] + ([f"{path.name}.json"] if suffix == ".csv" else [])
    )


def test_partial_result_goes_beside_a_complete_one(tmp_path):
    path = tmp_path / "r.csv"
    complete = sample()
    complete.meta["partial"] = False
    complete.save(path)
    written = sample().save(path)  # partial
    assert written == tmp_path / "r.partial.csv"
    assert TimeHistory.load(path).partial is False
    assert TimeHistory.load(written).partial is True


def test_truncated_npz_is_one_line(tmp_path):
    path = sample().save(tmp_path / "r.npz")
    path.write_bytes(path.read_bytes()[:200])
    with pytest.raises(HoistError, match="r.npz': cannot be read"):
        TimeHistory.load(path)


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda rows: [rows[0], rows[2], rows[1], *rows[3:]], r"data row 3 \(line 4\) has t"),
        (lambda rows: [rows[0], rows[1], rows[1], *rows[2:]], r"data row 3 \(line 4\) has t"),
    ],
    ids=["swapped", "duplicated"],
)
def test_time_column_must_increase(tmp_path, edit, message):
    path = sample().save(tmp_path / "r.csv")
    header, *rows = path.read_text().splitlines()
    path.write_text("\n".join([header, *edit(rows)]) + "\n")
    sidecar = Path(f"{path}.json")
    sidecar.unlink()  # a hand-edited table without its sidecar
    with pytest.raises(HoistError, match=message):
        TimeHistory.load(path)


def test_sidecar_must_be_an_object_of_this_table(tmp_path):
    path = sample().save(tmp_path / "r.csv")
    sidecar = Path(f"{path}.json")
    own = json.loads(sidecar.read_text())
    other = sample()
    other.channels["u1"] = other.channels["u1"] + 1.0
    other.save(tmp_path / "o.csv")
    sidecar.write_text(Path(f"{tmp_path / 'o.csv'}.json").read_text())
    with pytest.raises(HoistError, match="written for other data"):
        TimeHistory.load(path)
    sidecar.write_text("[1, 2]")
    with pytest.raises(HoistError, match="not a JSON object"):
        TimeHistory.load(path)
    sidecar.write_text(json.dumps({**own, "partial": "false"}))
    with pytest.raises(HoistError, match="'partial' must be true or false"):
        TimeHistory.load(path)
