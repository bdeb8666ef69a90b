"""Observed order, Richardson estimate, GCI uncertainty and the error budget, on levels
built from a known error expansion u(x) = u* + C x^p w (no solver needed)."""

import numpy as np
import pytest

from hoist.validate.convergence import (
    FAMILIES,
    SAFETY_ASSUMED,
    SAFETY_OBSERVED,
    Budget,
    ConvergenceRow,
    ConvergenceStudy,
    estimate,
    percent,
    segment_tiles,
    uncertainty,
)

T = np.linspace(0.0, 30.0, 3001)
EXACT = {"u1": 0.02 * np.sin(2 * np.pi * 0.5 * T), "u2": 0.03 * np.sin(2 * np.pi * 1.0 * T)}
SHAPE = {"u1": np.cos(2 * np.pi * 0.7 * T), "u2": np.sin(2 * np.pi * 0.3 * T) ** 2}


def level(size, order, c=0.01):
    return {ch: EXACT[ch] + c * size**order * SHAPE[ch] for ch in EXACT}


def distance(a, b):
    joint = [np.concatenate([x[ch] for ch in ("u1", "u2")]) for x in (a, b)]
    return np.linalg.norm(joint[0] - joint[1]) / np.linalg.norm(joint[1])


@pytest.mark.parametrize("family, order", [("lumped-dx", 1.0), ("lumped-dt", 2.0)])
def test_order_and_extrapolation_from_three_levels(family, order):
    """Levels 4, 2, 1 of an error c x^p: the fit returns p, Richardson returns u* exactly,
    and the finest level's uncertainty is 1.25 times its true distance to u*. Fails if
    the fit, the extrapolation formula or the safety factor is wrong."""
    levels = [(x, level(x, order)) for x in (4.0, 2.0, 1.0)]
    est = estimate(FAMILIES[family], levels)
    assert est.observed and est.safety == SAFETY_OBSERVED
    assert est.order == pytest.approx(order, abs=1e-4), (est.order, order)
    for ch in EXACT:
        err = np.max(np.abs(est.extrapolated[ch] - EXACT[ch]))
        assert err < 1e-7, (ch, err, 1e-7)
    fine = levels[-1][1]
    assert uncertainty(est, fine) == pytest.approx(SAFETY_OBSERVED * distance(fine, EXACT), 1e-5)


def test_uneven_levels_and_modes():
    """h = 10, 5, 2 (ratios 2 and 2.5) of an h^2 error, and n = 5, 10, 20 of a 1/n error
    (size 1/n): both fitted orders are right. Fails if the fit assumes a constant ratio."""
    steps = [(h, level(h, 2.0, c=1e-4)) for h in (10.0, 5.0, 2.0)]
    assert estimate(FAMILIES["lumped-dt"], steps).order == pytest.approx(2.0, abs=1e-4)
    modes = [(n, level(1.0 / n, 1.0)) for n in (5, 10, 20)]
    assert estimate(FAMILIES["galerkin-paper"], modes).order == pytest.approx(1.0, abs=1e-4)


def test_two_levels_assume_the_formal_order():
    """With dx = 2 and 1 only, the formal order 1 is assumed with safety factor 3; the
    estimate is then exact for a first-order error."""
    est = estimate(FAMILIES["lumped-dx"], [(2.0, level(2.0, 1.0)), (1.0, level(1.0, 1.0))])
    assert not est.observed and est.order == 1.0 and est.safety == SAFETY_ASSUMED
    assert np.max(np.abs(est.extrapolated["u1"] - EXACT["u1"])) < 1e-12
    assert estimate(FAMILIES["lumped-dx"], [(1.0, level(1.0, 1.0))]) is None


def test_levels_that_do_not_converge_have_no_order():
    """Differences to the finest level that grow with refinement give no order (noise)."""
    rng = np.random.default_rng(1)
    levels = [
        (x, {ch: EXACT[ch] + 1e-4 * rng.standard_normal(T.size) for ch in EXACT})
        for x in (4.0, 2.0, 1.0)
    ]
    levels[1] = (2.0, {ch: EXACT[ch] + 1e-2 * SHAPE[ch] for ch in EXACT})
    est = estimate(FAMILIES["lumped-dx"], levels)
    assert not est.observed and not np.isfinite(est.order) and "no asymptotic range" in est.note


def test_budget_names_the_dominant_term():
    """0.6 % distance against dx 0.9 %, h 0.01 %, modes 1e-5: within, dx dominates; a
    2 % distance exceeds; a missing term leaves the budget unjudged."""
    budget = Budget(0.006, {"modes": 1e-7, "dx": 0.009, "h": 1e-4})
    assert budget.holds and budget.dominant == "dx" and "dx is the largest" in budget.verdict()
    assert not Budget(0.02, budget.terms).holds
    incomplete = Budget(0.02, {"h": 1e-4}, ("dx",))
    assert incomplete.holds and "not judged" in incomplete.verdict()


def test_paper_damping_worsening_is_a_finding(scenario):
    """The sine basis with the paper's strong-form damping getting worse in n is reported
    as a finding, not a violation; with material damping the same rows fail the study."""
    rule = FAMILIES["galerkin-paper"].finding_if
    assert rule(scenario.replace("galerkin", damping_model="paper"))
    assert not rule(scenario.replace("galerkin", damping_model="material"))
    good = {"u1": 0.9999, "u2": 0.9999}
    rows = [
        ConvergenceRow("galerkin-paper", 20, {"u1": 0.012, "u2": 0.012}, good, 1.0),
        ConvergenceRow("galerkin-paper", 40, {"u1": 0.094, "u2": 0.095}, good, 1.0),
    ]
    paper = ConvergenceStudy(rows, 0.005, findings_of=("galerkin-paper",))
    assert paper.converges and len(paper.findings()) == 2
    assert "does not converge in n" in paper.findings()[0]
    material = ConvergenceStudy(rows, 0.005)
    assert not material.converges and "n = 20 -> sine basis n = 40" in material.violations()[0]


def test_segment_tiles(scenario):
    """Whole segments: 0.5 m and 1 m tile the 1 m start, 2 m, 4 m and 0.3 m do not."""
    assert [segment_tiles(scenario, dx) for dx in (0.5, 1.0, 2.0, 4.0, 0.3)] == [
        True,
        True,
        False,
        False,
        False,
    ]


def test_exact_family_limit_gives_the_dx_term():
    """A compared chain that is no level of the exact-top-segment family: its dx term is
    1.25 times its distance to that family's Richardson limit (levels 20, 10, 5 of an
    error c dx^2 around u*), and the budget names the family; a family that holds the
    compared run and has its own estimate (--thorough) takes precedence."""
    from hoist.validate.convergence import _budget

    compared = level(1.0, 1.0, c=0.004)  # a first-order chain
    exact = [(x, level(x, 2.0, c=1e-5)) for x in (20.0, 10.0, 5.0)]
    estimates = {"lumped-dx-exact": estimate(FAMILIES["lumped-dx-exact"], exact)}
    runs = {
        "lumped-dx": [(1.0, compared, 1.0, True)],
        "lumped-dx-exact": [(x, u, 1.0, False) for x, u in exact],
    }
    reference = {"galerkin": EXACT, "lumped": compared}
    budget = _budget(reference, estimates, runs, ("galerkin", "lumped"))
    assert budget.complete and budget.sources == {"dx": "lumped-dx-exact"}
    want = SAFETY_OBSERVED * distance(compared, EXACT)
    assert budget.terms["dx"] == pytest.approx(want, rel=1e-6)
    assert f"dx {percent(want)} from lumped-dx-exact" in budget.verdict()
    # with the whole-segment 0.5 m level (first order, formal order assumed): its own term
    half = level(0.5, 1.0, c=0.004)
    runs["lumped-dx"].append((0.5, half, 2.0, False))
    estimates["lumped-dx"] = estimate(FAMILIES["lumped-dx"], [(1.0, compared), (0.5, half)])
    thorough = _budget(reference, estimates, runs, ("galerkin", "lumped"))
    assert thorough.sources["dx"] == "lumped-dx"
    assert thorough.terms["dx"] == pytest.approx(SAFETY_ASSUMED * distance(compared, EXACT))


def test_whole_chain_plan_uses_the_exact_family(scenario):
    """The paper's whole 1 m chain: the exact-top-segment levels run with top_segment
    "exact" at the compared chain's step (2 ms, not the exact top's own 5 ms default, so
    the family's distances are dx alone), the whole 0.5 m level only when thorough; a
    compared chain with the exact top segment does not run the second family."""
    from hoist.validate.convergence import _lumped_levels

    whole = scenario.replace("lumped", top_segment="whole", segment_length=1.0).replace(
        "validate", convergence_segment_lengths=(0.5,), convergence_exact_segment_lengths=(10, 5)
    )
    step = {"time_step": whole.lumped.time_step}
    assert step == {"time_step": 0.002} != {"time_step": whole.lumped.exudyn.exact_time_step}
    notes = []
    plan = _lumped_levels(whole, None, notes)
    dx = [(f, lv, s) for f, lv, s in plan if f.startswith("lumped-dx")]
    assert dx == [
        ("lumped-dx", 1.0, None),
        ("lumped-dx-exact", 10, {"segment_length": 10, "top_segment": "exact", **step}),
        ("lumped-dx-exact", 5, {"segment_length": 5, "top_segment": "exact", **step}),
    ]
    assert any("--thorough" in n for n in notes)
    thorough = whole.replace("validate", convergence_thorough=True)
    assert ("lumped-dx", 0.5, {"segment_length": 0.5}) in _lumped_levels(thorough, None, [])
    exact = whole.replace("lumped", top_segment="exact")
    assert all(f != "lumped-dx-exact" for f, *_ in _lumped_levels(exact, None, []))


def test_levels_on_worker_processes_give_the_serial_study(scenario):
    """The study's levels run on two worker processes give the same rows, estimates and
    budget as run one after the other here (3 s of the Fig. 6 case, both models)."""
    pytest.importorskip("exudyn")
    from hoist.core.models import MODEL_INFO
    from hoist.validate.convergence import convergence_study
    from hoist.validate.settings import compared_scenario

    short = compared_scenario(scenario.replace("output", t_end=3.0)).replace(
        "validate",
        convergence_paper_modes=(5,),
        convergence_enriched_modes=(5,),
        convergence_time_steps=(0.01,),
        convergence_exact_segment_lengths=(20.0, 10.0, 5.0),
    )
    pair = ("galerkin", "lumped")
    scenarios = dict.fromkeys(pair, short)
    compared = {m: MODEL_INFO[m].run(short) for m in pair}
    grid = short.times()
    serial, parallel = (
        convergence_study(scenarios, compared, grid, pair, workers=w) for w in (0, 2)
    )

    def numbers(study):
        rows = [(r.family, r.level, r.rel_l2, r.correlation, r.uncertainty) for r in study.rows]
        return rows, study.budget.terms, study.budget.sources, study.notes

    np.testing.assert_equal(numbers(parallel), numbers(serial))  # NaN equals NaN here
    assert {r.family for r in serial.rows} >= {"lumped-dx-exact", "lumped-dx-exact-limit"}


def _two_model_study(offset: float):
    """Levels of a chain whose limit is u* + offset w and a Galerkin model whose limit
    is u*: dx errors c dx^2 (exact top segment, 20, 10, 5 m, at the compared step), h
    errors c h^2 of both models (the compared run the finest level), the compared chain
    a whole 1 m chain with its own first-order dx error."""
    from hoist.validate.convergence import _budget

    def chain(dx_error, h):
        return {
            ch: EXACT[ch] + offset * SHAPE[ch] + dx_error[ch] + 20.0 * h**2 * SHAPE[ch]
            for ch in EXACT
        }

    whole = {ch: 0.004 * SHAPE[ch] for ch in EXACT}  # the compared chain's dx error
    h0 = 0.002
    exact = [
        (x, chain({ch: 1e-6 * x**2 * SHAPE[ch] for ch in EXACT}, h0)) for x in (20.0, 10.0, 5.0)
    ]
    steps = [(h, chain(whole, h)) for h in (0.01, 0.005, h0)]
    galerkin = [
        (h, {ch: EXACT[ch] + 5.0 * h**2 * SHAPE[ch] for ch in EXACT}) for h in (0.01, 0.005, h0)
    ]
    runs = {
        "lumped-dx": [(1.0, chain(whole, h0), 1.0, True)],
        "lumped-dx-exact": [(x, u, 1.0, False) for x, u in exact],
        "lumped-dt": [(h, u, 1.0, h == h0) for h, u in steps],
        "galerkin-h": [(h, u, 1.0, h == h0) for h, u in galerkin],
    }
    estimates = {
        name: estimate(FAMILIES[name], [(lv, u) for lv, u, *_ in levels])
        for name, levels in runs.items()
        if len(levels) > 1
    }
    reference = {"galerkin": galerkin[-1][1], "lumped": chain(whole, h0)}
    return _budget(reference, estimates, runs, ("galerkin", "lumped"))


@pytest.mark.parametrize("offset", [0.0, 2e-4, 1e-3])
def test_model_form_recovers_a_difference_put_in_on_purpose(offset):
    """Chain and Galerkin levels built so that the converged chain lies ``offset`` (times
    a known shape) from the converged Galerkin model, beside dx and h errors of both: the
    model-form term recovers that distance within its uncertainty, is significant only
    when it is there, and the compared distance lies within the numerical terms plus it.
    Fails if the chain's h correction is applied to the wrong limit, a limit is taken
    from the wrong family, or the Galerkin step limit is left out."""
    budget = _two_model_study(offset)
    form = budget.model_form
    want = distance({ch: EXACT[ch] + offset * SHAPE[ch] for ch in EXACT}, EXACT)
    assert form.estimated
    assert abs(form.difference - want) <= max(form.uncertainty, 1e-12)
    assert form.significant == (offset > 0.0)
    if offset:
        assert form.uncertainty < want / 2
    assert budget.distance <= budget.total + form.difference
    assert "lumped-dx-exact and lumped-dt" in form.how


def test_model_form_needs_every_family():
    """Without the Galerkin step family the converged difference is not estimated, and
    the budget says which estimate is missing instead of calling it zero."""
    from hoist.validate.convergence import _budget

    runs = {"lumped-dx": [(x, level(x, 1.0), 1.0, x == 1.0) for x in (4.0, 2.0, 1.0)]}
    estimates = {
        "lumped-dx": estimate(FAMILIES["lumped-dx"], [(x, u) for x, u, *_ in runs["lumped-dx"]])
    }
    budget = _budget(
        {"galerkin": EXACT, "lumped": level(1.0, 1.0)}, estimates, runs, ("galerkin", "lumped")
    )
    assert not budget.model_form.estimated
    assert "no estimate of h, galerkin h" in budget.verdict()


def test_quantity_uncertainty_from_the_levels():
    """A scalar quantity that converges as q* + c h^2 over the Galerkin step levels (10,
    5, 2 ms, compared 2 ms) and as q* + c dx over whole-segment levels (4, 2, 1 m): its
    u_num is the root sum of squares of each term's factor of safety times the compared
    run's distance to that family's Richardson limit, here exactly the true error. Fails
    if a term is taken from another family, extrapolated with the wrong order, or the
    terms are summed linearly."""
    from hoist.core.results import TimeHistory
    from hoist.validate.convergence import quantity_uncertainties

    def run(q):
        return TimeHistory(t=T, channels=dict(EXACT), meta={"q": q})

    galerkin = [(h, run(1.0 + 50.0 * h**2), h == 0.002) for h in (0.01, 0.005, 0.002)]
    chain = [(dx, run(1.0 + 0.01 * dx), dx == 1.0) for dx in (4.0, 2.0, 1.0)]
    estimates = {
        "galerkin-h": estimate(FAMILIES["galerkin-h"], [(h, level(h, 2.0)) for h, *_ in galerkin]),
        "lumped-dx": estimate(FAMILIES["lumped-dx"], [(x, level(x, 1.0)) for x, *_ in chain]),
    }
    budget = Budget(
        0.01,
        {"galerkin h": 1e-4, "dx": 1e-2},
        sources={"galerkin h": "galerkin-h", "dx": "lumped-dx"},
    )
    study = ConvergenceStudy(
        [],
        0.005,
        estimates=estimates,
        budget=budget,
        histories={"galerkin-h": galerkin, "lumped-dx": chain},
    )
    compared = {"galerkin": galerkin[-1][1], "lumped": chain[-1][1]}
    # the quantity is the difference of the two models' q, as a V&V 20 statement's E
    runs = dict(compared)

    def evaluate(model, history):
        q = {**{m: h.meta["q"] for m, h in runs.items()}, model: history.meta["q"]}
        return {"E": q["lumped"] - q["galerkin"]}

    found = quantity_uncertainties(study, compared, evaluate)["E"]
    want = np.hypot(SAFETY_OBSERVED * 50.0 * 0.002**2, SAFETY_OBSERVED * 0.01 * 1.0)
    assert found == pytest.approx(want, rel=1e-6)


@pytest.mark.exudyn
def test_budget_of_a_short_case_adds_up_and_galerkin_h_is_second_order():
    """The 200 m CI shaft with the study on, levels derived where its file gives none:
    the Galerkin step family shows the generalized-alpha scheme's order 2 (within 0.1),
    the compared distance lies within the numerical terms plus the converged difference,
    and the model-form term is estimated from the exact top segment's family. Fails if
    the step family is missing, mis-ordered or mis-sized, or the budget cannot add up."""
    import hoist
    from hoist.core.scenario import load_scenario
    from hoist.validate.suite import suite_path

    scenario = load_scenario(suite_path("ci").parent / "ci-short-lowering.toml")
    study = hoist.cross_validate(scenario).convergence
    assert study.estimates["galerkin-h"].order == pytest.approx(2.0, abs=0.1)
    budget = study.budget
    assert budget.complete and budget.sources["galerkin h"] == "galerkin-h"
    form = budget.model_form
    assert form.estimated and "lumped-dx-exact" in form.how
    assert budget.distance <= budget.total + form.difference + form.uncertainty


def test_levels_are_derived_where_the_file_gives_none(scenario):
    """Empty refinement lists: step levels are the smallest steps dividing output.dt at
    least 2 and 5 times the compared one (the presets' own lists for 1 and 2 ms), the
    exact top segment's levels 20, 10, 5 times dx, whole segments 4 and 2 times dx only
    where they tile the start; so every own scenario gets a judgeable budget. Fails if a
    derived level does not divide output.dt or a family is left without levels."""
    from hoist.validate.convergence import _lumped_levels
    from hoist.validate.convergence.levels import _galerkin_levels, coarser_steps

    assert coarser_steps(0.01, 0.002) == (0.01, 0.005)
    assert coarser_steps(0.01, 0.001) == (0.005, 0.002)
    assert coarser_steps(0.01, 0.005) == (0.01,)
    bare = scenario.replace(
        "validate",
        convergence_segment_lengths=(),
        convergence_exact_segment_lengths=(),
        convergence_time_steps=(),
        convergence_galerkin_time_steps=(),
    ).replace("lumped", top_segment="whole", segment_length=1.0, time_step=0.002)
    lumped = _lumped_levels(bare, None, [])
    levels = {f: sorted(lv for fam, lv, _ in lumped if fam == f) for f, *_ in lumped}
    assert levels["lumped-dx-exact"] == [5.0, 10.0, 20.0]
    assert levels["lumped-dt"] == [0.002, 0.005, 0.01]
    assert levels["lumped-dx"] == [1.0]  # 2 m and 4 m do not tile the paper's 1 m start
    galerkin = _galerkin_levels(bare, None, [])
    steps = sorted(lv for fam, lv, _ in galerkin if fam == "galerkin-h")
    assert steps == [bare.galerkin.time_step, 0.005, 0.01]
