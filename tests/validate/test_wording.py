"""The wording a new user tripped on (issue 17): each text says what is true of the run."""

import dataclasses
import inspect

import pytest

import hoist
from hoist.validate.convergence import Budget, ConvergenceRow, ConvergenceStudy
from hoist.validate.outputs.report import _lever_inertia
from hoist.validate.outputs.terminal import terminal_lines
from hoist.validate.runner import validate_scenario

SKIPPED = "lumped-dx: 4 m skipped: whole segments of 4 m do not tile the 1 m rope"


def modes_only(errors=(0.02, 0.0101, 0.0100)):
    """A study of only Galerkin modes, with a skipped level and an incomplete budget."""
    rows = [
        ConvergenceRow("galerkin-enriched", n, {"u1": e, "u2": e}, {"u1": 1.0, "u2": 1.0}, 0.1)
        for n, e in zip((5, 10, 20), errors, strict=True)
    ]
    budget = Budget(0.01, {"galerkin modes": 1e-5}, missing=("lumped dx", "lumped h"))
    return ConvergenceStudy(rows, slack=0.005, budget=budget, notes=[SKIPPED])


@pytest.fixture
def validation(scenario, pair):
    return dataclasses.replace(
        validate_scenario(scenario, histories=pair), convergence=modes_only()
    )


def test_a_modes_only_study_claims_no_improved_agreement(validation):
    """The title page said "refinement improves agreement" while the budget said "not
    judged"; the headline now says only what the study shows."""
    study = validation.convergence
    assert "not judged" in study.budget.verdict()
    assert "improves" not in study.headline()
    assert study.headline() == "no refinement worsens the agreement by more than 0.005"
    assert "  no refinement worsens the agreement by more than 0.005" in terminal_lines(validation)


def test_skipped_levels_are_notes_on_the_terminal_and_the_title_page(validation):
    """They were "Warnings" on the title page and notes on the terminal: notes on both."""
    assert SKIPPED not in "".join(validation.warnings())
    assert validation.notes() == [SKIPPED]
    lines = terminal_lines(validation)
    assert f"  note: {SKIPPED}" in lines
    assert not any(line.strip() == SKIPPED for line in lines)


@pytest.mark.parametrize(
    ("mass", "text"), [(0.0, "the lever is massless"), (1500.0, "its 1500 kg")]
)
def test_filtered_tension_footnote_uses_the_levers_mass(mass, text):
    """The footnote said "up to its 1 kg inertia" whatever the lever weighed."""
    assert text in _lever_inertia(mass) and "1 kg" not in _lever_inertia(mass)


def test_cross_validate_shows_its_real_signature_and_the_cli_default():
    """help(hoist.cross_validate) showed (*args, **kwargs), and the API skipped the
    convergence study that the command runs by default: both follow [validate]."""
    parameters = inspect.signature(hoist.cross_validate).parameters
    assert "scenario" in parameters and "args" not in parameters
    assert parameters["convergence"].default is None
    assert "hoist validate" in hoist.cross_validate.__doc__


def test_studies_run_the_converged_model_by_default_and_name_it():
    """``hoist study actuator`` ran the preset's paper basis while validate compares the
    converged model, and no table said which: the default is now validate's, named."""
    from hoist.core.scenario import load_scenario
    from hoist.studies.response import study_scenario

    preset = load_scenario("paper-fig6")
    assert preset.galerkin.basis == "paper"
    scenario, label = study_scenario(preset, "galerkin", {})
    assert (scenario.galerkin.basis, scenario.galerkin.damping_model) == ("enriched", "material")
    assert "enriched" in label and "n = 10" in label
    scenario, label = study_scenario(preset, "galerkin", {"basis": "paper", "modes": 20})
    assert scenario.galerkin.basis == "paper" and "n = 20" in label


def test_readme_lists_the_default_gates_as_shipped():
    """The docs gave the default gates only roughly: the gates page's table is the file's."""
    import tomllib
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    gates = tomllib.loads((root / "validate/suites/default-gates.toml").read_text())["gate"]
    readme = (root / "docs/reference/gates.md").read_text()
    for g in gates:
        bound = f"min {g['min']:g}" if "min" in g else f"max {g['max']:g}"
        assert f"| {g['channel']} | {g['metric']} | {bound} |" in readme


def test_docs_state_the_table_rule_and_the_dynamic_displacement():
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    reference = (root / "docs/scenario.md").read_text()
    assert "natural cubic spline" in reference and "must cover the run" in reference
    outputs = (root / "docs/reference/outputs.md").read_text()
    assert "static state of the same rope at that instant" in outputs
    for page in (root / "README.md", root / "docs/index.md", root / "docs/howto/validate.md"):
        assert "about 4 minutes" not in page.read_text()
    assert "four cases" not in (root / "docs/ci.md").read_text()


def test_preset_convergence_levels_can_all_run():
    """The paper presets asked for 4 m and 2 m levels, which whole segments cannot tile
    on the 1 m start: every level they list now runs."""
    from hoist.core.scenario import load_scenario
    from hoist.validate.convergence import segment_tiles

    for name in ("paper-fig6", "paper-fig7", "paper-fig9", "paper-fig13", "paper-fig14"):
        scenario = load_scenario(name)
        for dx in scenario.validate.convergence_segment_lengths:
            assert segment_tiles(scenario, dx), (name, dx)


def test_heat_map_axes_carry_units_and_round_ticks():
    from hoist.studies.sweep.heatmap import axis_label, tick_text

    assert axis_label("conveyance.mass") == "conveyance.mass (kg)"
    assert axis_label("excitation[1].frequency") == "excitation[1].frequency (Hz)"
    assert axis_label("galerkin.modes") == "galerkin.modes"
    assert (
        tick_text(0.1 + 0.2) == "0.3" and tick_text([4.894e8, 2.447e8]) == "[4.894e+08, 2.447e+08]"
    )
