"""Each reader against files the test writes itself, with the values it put in them."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.io import savemat

from hoist.core.errors import MappingError
from hoist.reference import adams_res, load_reference

T = np.round(np.arange(0.0, 1.0001, 0.01), 10)
U1 = 1e-3 * np.sin(2 * np.pi * T)  # m
FORCE = 3.0e5 + 2.0e4 * np.cos(3 * np.pi * T)  # N


def _res(tmp_path, **extra):
    columns = {
        "ROPE1_END.DY": (-U1 * 1e3, "mm"),  # Y up, mm: the Adams convention
        "ROPE1_END.FY": (FORCE / 1e3, "kilonewton"),
        "LEVER.ACCY": (np.zeros_like(T), "meter/sec**2"),
        **extra,
    }
    return adams_res.write(tmp_path / "run.res", T, columns)


def test_adams_res_reads_wrapped_steps_skips_static_and_converts_units(tmp_path, write_mapping):
    path = _res(tmp_path)
    text = path.read_text()
    assert 'xmlns="http://www.mscsoftware.com/:xrf10"' in text and 'type="static"' in text
    assert max(len(line.split()) for line in text.splitlines() if line[:1].isdigit()) == 4
    mapping = write_mapping(
        "run.res",
        [
            {"channel": "u1", "column": "ROPE1_END.DY", "scale": -1.0},  # unit from the file
            {"channel": "T1", "column": "ROPE1_END.FY"},
        ],
        time={"column": "TIME"},
        name="Adams",
    )
    ref = load_reference(mapping)
    np.testing.assert_allclose(ref.t, T, rtol=0, atol=1e-15)
    np.testing.assert_allclose(ref["u1"], U1, rtol=1e-14, atol=1e-18)
    np.testing.assert_allclose(ref["T1"], FORCE, rtol=1e-14)
    assert list(ref.channels) == ["u1", "T1"]  # only what the mapping names
    assert ref.meta["units"] == {"t": "sec", "u1": "mm", "T1": "kilonewton"}
    assert ref.meta["name"] == "Adams" and ref.meta["format"] == "adams-res"
    assert len(ref.meta["source_sha256"]) == 64


def test_adams_res_unknown_component_lists_the_closest(tmp_path, write_mapping):
    _res(tmp_path)
    mapping = write_mapping(
        "run.res", [{"channel": "u1", "column": "ROPE1_END.DZ"}], time={"column": "TIME"}
    )
    with pytest.raises(MappingError) as err:
        load_reference(mapping)
    assert str(err.value).startswith(f"{mapping}: key 'reference.channel[0].column': no column")
    assert "'ROPE1_END.DY'" in str(err.value)


@pytest.mark.parametrize(
    "declaration",
    [
        '<!DOCTYPE Results [<!ENTITY big "xxxxxxxx">]>',
        '<!DOCTYPE Results SYSTEM "http://example.invalid/adams.dtd">',
    ],
)
def test_adams_res_with_a_dtd_or_entities_is_refused(tmp_path, write_mapping, declaration):
    path = _res(tmp_path)
    text = path.read_text().replace("?>\n", "?>\n" + declaration + "\n", 1)
    path.write_text(text.replace('name="run"', 'name="&big;"') if "ENTITY" in text else text)
    mapping = write_mapping(
        "run.res", [{"channel": "u1", "column": "ROPE1_END.DY"}], time={"column": "TIME"}
    )
    with pytest.raises(MappingError, match="reference.file.*DTD or entities; refused"):
        load_reference(mapping)


def test_adams_tab_columns(tmp_path, write_mapping):
    lines = [
        "Adams spreadsheet export",
        "  .hoist.TIME  .hoist.ROPE1_END.DY  .hoist.ROPE1_END.FY",
        *(f" {t:.6f} {-u * 1e3:.12e} {f:.9e}" for t, u, f in zip(T, U1, FORCE, strict=True)),
    ]
    (tmp_path / "run.tab").write_text("\n".join(lines) + "\n")
    mapping = write_mapping(
        "run.tab",
        [
            {"channel": "u1", "column": ".hoist.ROPE1_END.DY", "unit": "mm", "scale": -1.0},
            {"channel": "T1", "column": ".hoist.ROPE1_END.FY", "unit": "N"},
        ],
        time={"column": ".hoist.TIME"},
    )
    ref = load_reference(mapping)
    np.testing.assert_allclose(ref["u1"], U1, rtol=1e-11, atol=1e-16)
    np.testing.assert_allclose(ref["T1"], FORCE, rtol=1e-9)


@pytest.mark.parametrize("sep", [";", "\t", ","])
def test_tables_with_sniffed_delimiters_and_bracketed_names(tmp_path, write_mapping, sep):
    decimal = "," if sep != "," else "."
    rows = [
        f"{t:.2f}{sep}{u * 1e3:.12f}{sep}{f / 1e3:.9f}".replace(".", decimal)
        if sep != ","
        else f"{t:.2f},{u * 1e3:.12f},{f / 1e3:.9f}"
        for t, u, f in zip(T, U1, FORCE, strict=True)
    ]
    header = sep.join(["Time [s]", '"Rope1_disp [mm]"', "Tension1 [kN]"])
    (tmp_path / "rig.csv").write_text("# rig, run 3\n" + header + "\n" + "\n".join(rows) + "\n")
    mapping = write_mapping(
        "rig.csv",
        [
            {"channel": "u1", "column": "Rope1_disp [mm]", "unit": "mm"},
            {"channel": "T1", "column": "Tension1 [kN]", "unit": "kN"},
        ],
        time={"column": "Time [s]"},
    )
    ref = load_reference(mapping)
    np.testing.assert_allclose(ref["u1"], U1, atol=1e-15)
    np.testing.assert_allclose(ref["T1"], FORCE, rtol=0, atol=0.5e-6)  # written to 1e-9 kN


def test_table_unknown_header_names_the_close_ones(tmp_path, write_mapping):
    (tmp_path / "rig.csv").write_text("Time [s],Rope1_disp [mm]\n0,0\n0.1,0\n")
    mapping = write_mapping(
        "rig.csv", [{"channel": "u1", "column": "Rope1_disp"}], time={"column": "Time [s]"}
    )
    with pytest.raises(MappingError, match=r"no column 'Rope1_disp'.*closest: 'Rope1_disp \[mm\]'"):
        load_reference(mapping)


def test_matlab_v5_struct_paths_and_matrix_columns(tmp_path, write_mapping):
    savemat(
        tmp_path / "sim.mat",
        {"sim": {"t": T, "ends": np.column_stack([U1, 2 * U1]), "name": "run 3"}},
    )
    channels = [
        {"channel": "u1", "column": "sim.ends", "index": 0},
        {"channel": "u2", "column": "sim.ends", "index": 1},
    ]
    ref = load_reference(write_mapping("sim.mat", channels, time={"column": "sim.t"}))
    np.testing.assert_array_equal(ref["u2"], 2 * U1)
    bad = [
        ([{"channel": "u1", "column": "sim.ends", "index": 2}], r"channel\[0\].index': 2 is out"),
        ([{"channel": "u1", "column": "sim.ends"}], r"is a 101 x 2 array; give index"),
        ([{"channel": "u1", "column": "sim.name"}], r"'sim.name' is not numeric"),
        ([{"channel": "u1", "column": "sim.endz", "index": 0}], r"no field.*'sim.ends'"),
    ]
    for channels, message in bad:
        with pytest.raises(MappingError, match=message):
            load_reference(write_mapping("sim.mat", channels, time={"column": "sim.t"}))


def test_matlab_v73_is_read_column_major(tmp_path, write_mapping):
    h5py = pytest.importorskip("h5py")
    path = tmp_path / "sim73.mat"
    # MATLAB's layout: a 512-byte user block, structs as groups, N x 2 stored as 2 x N
    with h5py.File(path, "w", userblock_size=512) as fh:
        sim = fh.create_group("sim")
        sim.attrs["MATLAB_class"] = np.bytes_("struct")
        for name, value in {"t": T[None, :], "ends": np.vstack([U1, 2 * U1])}.items():
            sim.create_dataset(name, data=value).attrs["MATLAB_class"] = np.bytes_("double")
        sim.create_dataset("label", data=np.frombuffer(b"run", np.uint8).astype(np.uint16))
        sim["label"].attrs["MATLAB_class"] = np.bytes_("char")
    with path.open("r+b") as fh:
        fh.write(b"MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: test HDF5 schema 1.00 .")
    channels = [{"channel": "u2", "column": "sim.ends", "index": 1}]
    ref = load_reference(write_mapping("sim73.mat", channels, time={"column": "sim.t"}))
    np.testing.assert_array_equal(ref.t, T)
    np.testing.assert_array_equal(ref["u2"], 2 * U1)
    with pytest.raises(MappingError, match="'sim.label' is not numeric \\(a MATLAB char\\)"):
        load_reference(
            write_mapping(
                "sim73.mat", [{"channel": "u1", "column": "sim.label"}], time={"column": "sim.t"}
            )
        )


def test_adams_res_is_streamed(tmp_path, write_mapping):
    """Reading keeps the requested columns only: peak memory far below the file's size."""
    import tracemalloc

    t = np.arange(0.0, 50.0, 0.01)
    noise = {f"PART{k}.X": (np.sin(t + k) * 1e3, "mm") for k in range(40)}
    path = adams_res.write(tmp_path / "big.res", t, {"ROPE1_END.DY": (t, "mm"), **noise})
    mapping = write_mapping(
        "big.res", [{"channel": "u1", "column": "ROPE1_END.DY"}], time={"column": "TIME"}
    )
    load_reference(mapping)  # pint's registry is built once, not counted below
    tracemalloc.start()
    ref = load_reference(mapping)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    np.testing.assert_allclose(ref["u1"], 1e-3 * t)
    assert peak < path.stat().st_size / 10, (peak, path.stat().st_size)


def test_whitespace_table(tmp_path, write_mapping):
    rows = [f"{t:.2f}   {u:.15e}" for t, u in zip(T, U1, strict=True)]
    (tmp_path / "run.txt").write_text("# in-house code, run 7\ntime  u1_m\n" + "\n".join(rows))
    mapping = write_mapping("run.txt", [{"channel": "u1", "column": "u1_m"}], {"column": "time"})
    np.testing.assert_allclose(load_reference(mapping)["u1"], U1, rtol=1e-14, atol=1e-20)


# --- issue 28: a foreign file reads only itself, and only what it may hold -------------


@pytest.mark.parametrize("component_id", ["0", "-3"])
def test_adams_res_component_ids_below_1_are_refused(tmp_path, write_mapping, component_id):
    """id 0 read the step vector from its end (max |u1| 70 m, exit 0)."""
    path = _res(tmp_path)
    text = path.read_text()
    dy = text.index('name="DY"')
    old = text[dy : text.index("/>", dy)]
    path.write_text(
        text.replace(old, old.replace(old.split('id="')[1].split('"')[0], component_id))
    )
    mapping = write_mapping(
        "run.res", [{"channel": "u1", "column": "ROPE1_END.DY"}], time={"column": "TIME"}
    )
    with pytest.raises(MappingError, match=f"component 'DY' has id {component_id}; ids are 1-b"):
        load_reference(mapping)


def _v73(path, build):
    """A MATLAB v7.3 file: HDF5 behind MATLAB's 512-byte user block, ``build(fh, h5py)``
    adding its variables beside a good time vector ``t``."""
    h5py = pytest.importorskip("h5py")
    with h5py.File(path, "w", userblock_size=512) as fh:
        fh.create_dataset("t", data=T[None, :]).attrs["MATLAB_class"] = np.bytes_("double")
        build(fh, h5py)
    return path


def _double(dataset):
    dataset.attrs["MATLAB_class"] = np.bytes_("double")


def _external_storage(fh, h5py, tmp_path):
    secret = tmp_path / "secret.txt"
    secret.write_bytes(b"root:x:0:0:root:/root:/bin/bash\n" * 30)
    _double(fh.create_dataset("u1", (1, T.size), "f8", external=[(str(secret), 0, 8 * T.size)]))


def _external_link(fh, h5py, tmp_path):
    with h5py.File(tmp_path / "other.h5", "w") as other:
        _double(other.create_dataset("u1", data=U1[None, :]))
    fh["u1"] = h5py.ExternalLink(str(tmp_path / "other.h5"), "/u1")


def _virtual(fh, h5py, tmp_path):
    with h5py.File(tmp_path / "other.h5", "w") as other:
        other.create_dataset("u1", data=U1[None, :])
    layout = h5py.VirtualLayout(shape=(1, T.size), dtype="f8")
    layout[:] = h5py.VirtualSource(str(tmp_path / "other.h5"), "u1", shape=(1, T.size))
    _double(fh.create_virtual_dataset("u1", layout))


def _plugin_filter(fh, h5py, tmp_path):
    _double(fh.create_dataset("u1", data=U1[None, :], compression="lzf"))


def _soft_link(fh, h5py, tmp_path):
    _double(fh.create_dataset("data", data=U1[None, :]))
    fh["u1"] = h5py.SoftLink("/data")


@pytest.mark.parametrize(
    ("build", "message"),
    [
        (_external_storage, "'u1' is stored in another file ('"),
        (_external_link, "'u1' is an external link"),
        (_virtual, "'u1' is a virtual dataset"),
        (_plugin_filter, "'u1' is compressed by a user-defined filter (lzf, id 32000)"),
        (_soft_link, "'u1' is a soft link"),
    ],
    ids=["external-storage", "external-link", "virtual", "user-filter", "soft-link"],
)
def test_matlab_v73_reads_only_itself(tmp_path, write_mapping, build, message):
    """A dataset stored externally read the local file named inside it (/etc/passwd into
    u1); an external link to another local file was followed."""
    _v73(tmp_path / "s.mat", lambda fh, h5py: build(fh, h5py, tmp_path))
    mapping = write_mapping("s.mat", [{"channel": "u1", "column": "u1"}], {"column": "t"})
    with pytest.raises(MappingError) as err:
        load_reference(mapping)
    assert "key 'reference.file': 's.mat': " in str(err.value) and message in str(err.value)
    assert "read only from itself" in str(err.value)


def test_a_declared_2_gib_dataset_is_refused_before_reading(tmp_path, write_mapping):
    """A 3 kB v7.3 file declaring a 2 GiB dataset was read to 4.3 GB in 43 s."""
    path = _v73(
        tmp_path / "big.mat",
        lambda fh, h5py: _double(fh.create_dataset("u1", (1, 2**28), "f8", chunks=(1, 2**16))),
    )
    assert path.stat().st_size < 10_000
    mapping = write_mapping("big.mat", [{"channel": "u1", "column": "u1"}], {"column": "t"})
    with pytest.raises(MappingError, match=r"channel\[0\].column': 'u1' declares 268435456 x 1"):
        load_reference(mapping)


def test_a_classic_mat_variable_is_checked_by_its_declared_shape(
    tmp_path, write_mapping, monkeypatch
):
    from hoist.reference import columns

    monkeypatch.setattr(columns, "MAX_VALUES", 50)
    savemat(tmp_path / "sim.mat", {"t": T, "u1": U1})
    mapping = write_mapping("sim.mat", [{"channel": "u1", "column": "u1"}], {"column": "t"})
    with pytest.raises(MappingError, match=r"time.column': 't' declares 1 x 101 = 101 values; at"):
        load_reference(mapping)


def test_a_pickle_named_mat_is_bad_input(tmp_path, write_mapping, capsys):
    """It was an internal error (exit 1, IndexError)."""
    import pickle

    from hoist.cli import main

    (tmp_path / "p.mat").write_bytes(pickle.dumps({"t": [0.0, 0.5, 1.0]}))
    mapping = write_mapping("p.mat", [{"channel": "u1", "column": "y"}], {"column": "t"})
    assert main(["import", str(mapping), "--out", str(tmp_path / "p.csv")]) == 2
    err = capsys.readouterr().err.strip()
    assert "key 'reference.file': 'p.mat' cannot be read as a MATLAB file" in err
    assert "\n" not in err
