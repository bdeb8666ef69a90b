"""Time step of the compared Galerkin model: its error at each step against a fine one.

The Galerkin model as ``hoist validate`` compares it (enriched basis, n = 10, material
damping) on the paper presets and the CI cases of ``validate/suites/ci.toml``: relative L2
of u1 against the same model at :data:`FINE_STEP`, as the validation compares
(t > 1 s). The compared step (``hoist.core.overrides.CONVERGED_STEP``) must keep this
error at most a tenth of the largest term of the validation's error budget, so that the
budget's galerkin h term never shapes the verdict (:data:`BOUND`); ``hoist validate``
reports the term itself on every run. ``[galerkin]``'s own 5 ms default is measured
beside it.

    python benchmarks/bench_galerkin_step.py            # every case
    python benchmarks/bench_galerkin_step.py --quick    # two short cases
"""

from __future__ import annotations

from bench_lumped import agreement
from common import measure, presets_and_ci_cases, print_rows, row

from hoist import galerkin
from hoist.core.overrides import CONVERGED_STEP, compared_settings
from hoist.core.scenario import GalerkinSettings

#: the steps measured, s (each divides the 10 ms output interval)
STEPS = (0.005, 0.0025, CONVERGED_STEP, 0.001)
#: the step of the reference run, s: second order, so 0.25 ms is about 400 times more
#: accurate than 5 ms
FINE_STEP = 0.00025
#: the bound the compared step must hold: a tenth of the smallest largest term of the
#: budgets of the paper presets and the CI cases with a study (the dx term, 0.948 % on
#: paper-fig6; 1-2.5 % on the 200 m CI shafts)
BOUND = 0.0009


def cases(quick: bool) -> dict:
    """Name -> the compared scenario (the Galerkin settings ``hoist validate`` runs)."""
    chosen = presets_and_ci_cases(quick)
    return {name: compared_settings(s) for name, s in chosen.items()}


def study(quick: bool) -> dict[float, list[tuple[str, float, float, float]]]:
    """Per time step: (case, u1 rel L2 against the fine step, wall s, CPU s)."""
    out: dict[float, list] = {h: [] for h in STEPS}
    for name, scenario in cases(quick).items():
        reference = galerkin.simulate(scenario.replace("galerkin", time_step=FINE_STEP))
        for h in STEPS:
            case = scenario.replace("galerkin", time_step=h)
            history, wall, cpu = measure(lambda c=case: galerkin.simulate(c))
            error = agreement(case, history, reference)["u1"][0]
            out[h].append((name, error, wall, cpu))
            print(f"  {name}, h = {1e3 * h:g} ms: u1 {100 * error:.4f} %, CPU {cpu:.2f} s")
    return out


def run(quick: bool) -> list[dict]:
    """One row per time step: every case's u1 error, the total time of the runs."""
    own = GalerkinSettings().time_step
    rows = []
    for h, results in study(quick).items():
        worst = max(results, key=lambda r: r[1])
        listed = ", ".join(f"{name} {100 * e:.4f} %" for name, e, _, _ in results)
        bounded = h == CONVERGED_STEP
        which = " (the compared step)" if bounded else " ([galerkin]'s default)" if h == own else ""
        rows.append(
            row(
                f"Galerkin as compared, h = {1e3 * h:g} ms{which}: {len(results)} cases, total",
                "python benchmarks/run.py --only galerkin_step" + (" --quick" if quick else ""),
                sum(r[2] for r in results),
                sum(r[3] for r in results),
                accuracy=f"u1 rel L2 vs h = {1e3 * FINE_STEP:g} ms, worst "
                f"{100 * worst[1]:.4f} % ({worst[0]}): {listed}",
                target=f"every case <= {100 * BOUND:g} %" if bounded else "",
                met=(worst[1] <= BOUND) if bounded else None,
                reason="" if not bounded or worst[1] <= BOUND else f"worst {worst[0]}",
            )
        )
    return rows


if __name__ == "__main__":
    print_rows(run, __doc__)
