"""Bad input that was an internal error, or named the wrong key or file (issue 28, the
minor findings): each is now one line, exit 2, before any model runs, naming the option
the value came from, the key as the file spells it and the case of a suite."""

from __future__ import annotations

import subprocess
import sys

import pytest
import tomli_w

from hoist.cli import main
from hoist.core.scenario import load_scenario


def one_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


@pytest.mark.parametrize("command", ["validate", "uncertainty", "run"])
def test_a_link_loop_as_out_is_refused_before_the_run(short, tmp_path, fake_runs, capsys, command):
    """Was "internal error: RuntimeError: Symlink loop" after the whole validation (exit
    1), or "cannot write" after the nominal run of hoist uncertainty."""
    loop = tmp_path / "loop"
    loop.symlink_to(loop)
    inputs = tmp_path / "inputs.toml"
    inputs.write_text(
        '[uncertainty]\nsamples = 4\n[[uncertainty.input]]\nkey = "rope.damping"\n'
        'distribution = "uniform"\nlow = 0.005\nhigh = 0.015\n'
    )
    args = {
        "validate": ["validate", str(short), "--out", str(loop)],
        "uncertainty": ["uncertainty", str(short), "--uncertainty", str(inputs), "--out"],
        "run": ["run", "galerkin", str(short), "--out", str(loop / "r.csv")],
    }[command]
    if command == "uncertainty":
        args.append(str(loop))
    assert main(args) == 2
    assert one_line(capsys.readouterr().err).endswith(f"'{loop}' is a link that leads nowhere")
    assert fake_runs["ran"] == []


@pytest.mark.parametrize(
    ("section", "changes", "message"),
    [
        (
            "motion",
            {"kind": "s-curve", "jerk": 1e-300},
            "key 'motion': the run lasts 1.433e+101 s (the duration of the motion)",
        ),
        (
            "validate",
            {"lowpass_hz": 1e-300},
            "key 'validate.lowpass_hz': 1e-300 Hz must be at least 1 / t_end = 0.167 Hz",
        ),
    ],
)
def test_extreme_values_are_bad_input(
    short, tmp_path, fake_runs, capsys, section, changes, message
):
    """Were internal errors (ZeroDivisionError in the s-curve's plan, LinAlgError in the
    low-pass design after both runs)."""
    data = load_scenario(short).to_dict()
    if section == "motion":  # the run lasts as long as the motion
        del data["output"]["t_end"]
    data[section].update(changes)
    path = tmp_path / "extreme.toml"
    path.write_text(tomli_w.dumps(data))
    assert main(["validate", str(path), "--no-report", "--out", str(tmp_path / "o")]) == 2
    assert message in one_line(capsys.readouterr().err)
    assert fake_runs["ran"] == []


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["study", "actuator", "paper-fig6", "--laws", "none,foo"], "--laws: must be one of"),
        (["study", "response", "paper-fig6", "--modes", "0"], "--modes: must be a positive"),
        (["uncertainty", "paper-fig6", "--t-end", "-2", "--out", "u"], "--t-end: must be"),
        (["run", "galerkin", "paper-fig6", "--time-step", "-1", "--out", "r.csv"], "--time-step"),
    ],
)
def test_a_value_from_an_option_is_named_by_the_option(
    tmp_path, monkeypatch, capsys, args, message
):
    """--t-end, --time-step and --laws were named as the scenario keys they set
    (output.t_end, galerkin.time_step, actuator.law), which the file does not hold."""
    monkeypatch.chdir(tmp_path)
    assert main(args) == 2
    assert one_line(capsys.readouterr().err).startswith(f"hoist: error: {message}")


def test_a_compared_model_setting_is_named_by_its_validate_key(short, tmp_path, fake_runs, capsys):
    """A run too big for the compared chain was blamed on lumped.segment_length when
    [validate.lumped] (or the old validate.lumped_segment_length) set it."""
    data = load_scenario(short).to_dict()
    data["validate"]["lumped"] = {"segment_length": 1e-6}
    path = tmp_path / "fine.toml"
    path.write_text(tomli_w.dumps(data))
    assert main(["validate", str(path), "--no-report", "--out", str(tmp_path / "o")]) == 2
    err = one_line(capsys.readouterr().err)
    assert err.startswith("hoist: error: scenario key 'validate.lumped.segment_length': 1e-06 m")
    assert fake_runs["ran"] == []


@pytest.mark.parametrize(
    ("case", "message"),
    [
        ('scenario = "nope.toml"\n', "key 'case[1].scenario': 'nope.toml' is neither a file"),
        (
            'scenario = "paper-fig6"\nperturb = ["lumped:rope.stiffness=[1.0, 1.0]"]\n',
            "key 'case[1].perturb': 'rope.stiffness': unknown key",
        ),
        (
            'scenario = "bad.toml"\n',
            "key 'case[1].scenario': {tmp}/bad.toml: key 'validate.lowpass_hz': must be",
        ),
    ],
)
def test_suite_errors_name_the_case(short, tmp_path, fake_runs, capsys, case, message):
    """A bad case's scenario or perturbation was reported without the suite file and
    the case (and a [validate] value only after the earlier cases had run)."""
    bad = load_scenario(short).to_dict()
    bad["validate"]["lowpass_hz"] = -1.0
    (tmp_path / "bad.toml").write_text(tomli_w.dumps(bad))
    suite = tmp_path / "s.toml"
    suite.write_text(f'[[case]]\nname = "a"\nscenario = "{short}"\n\n[[case]]\nname = "b"\n{case}')
    assert main(["suite", "--file", str(suite), "--out", str(tmp_path / "o")]) == 2
    err = one_line(capsys.readouterr().err)
    assert err.startswith(f"hoist: error: {suite}: " + message.format(tmp=tmp_path)), err
    assert fake_runs["ran"] == []


def test_python_warnings_are_one_line_each(tmp_path):
    """numpy's RuntimeWarning came as two raw lines (the warning and the source line);
    a travel of 1e300 m overflows the trapezoid's end phase on a short run."""
    data = load_scenario("paper-fig6").to_dict()  # edited as data: checking it warns
    data["output"]["t_end"], data["motion"]["travel"] = 0.5, 1e300
    path = tmp_path / "far.toml"
    path.write_text(tomli_w.dumps(data))
    done = subprocess.run(
        [sys.executable, "-m", "hoist", "run", "galerkin", str(path), "--out", str(path) + ".csv"],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert done.returncode == 0
    lines = done.stderr.splitlines()
    assert lines and all(line.startswith("hoist: warning: RuntimeWarning: ") for line in lines)
