"""Time step of the exact top span (Exudyn backend): accuracy at 2 ms and 5 ms.

The exact top span (``lumped.top_segment = "exact"``) at dx = 10 m on the paper presets
and the CI cases of ``validate/suites/ci.toml``: relative L2 of u1 against the converged
Galerkin model (enriched basis, material damping, 1 ms), as the validation compares
(t > 1 s). The larger step is the exact top's default
(``lumped.exudyn.exact_time_step``, 5 ms), which must hold 0.5 % on every case; the
smaller is the default of whole segments (``lumped.time_step``), the exact top's before.

    python benchmarks/bench_exact_step.py            # every case, 2 and 5 ms
    python benchmarks/bench_exact_step.py --quick    # two short cases
"""

from __future__ import annotations

from bench_lumped import agreement
from common import converged_galerkin, measure, presets_and_ci_cases, print_rows, row

from hoist import lumped
from hoist.core.scenario import LumpedSettings

#: the time steps compared, s: the defaults of whole segments and of the exact top
STEPS = (LumpedSettings().time_step, LumpedSettings().exudyn.exact_time_step)
#: the bound the exact top's default step must hold
BOUND = 0.005
SEGMENT_LENGTH = 10.0


def cases(quick: bool) -> dict:
    """Name -> scenario with the exact top span at :data:`SEGMENT_LENGTH`."""
    chosen = presets_and_ci_cases(quick)
    return {
        name: s.replace(
            "lumped", backend="exudyn", segment_length=SEGMENT_LENGTH, top_segment="exact"
        )
        for name, s in chosen.items()
    }


def study(quick: bool) -> dict[float, list[tuple[str, float, float, float]]]:
    """Per time step: (case, u1 rel L2, wall s, CPU s) of every case."""
    out: dict[float, list] = {h: [] for h in STEPS}
    for name, scenario in cases(quick).items():
        reference = converged_galerkin(scenario)
        for h in STEPS:
            case = scenario.replace("lumped", time_step=h)
            history, wall, cpu = measure(lambda c=case: lumped.simulate(c))
            error = agreement(case, history, reference)["u1"][0]
            out[h].append((name, error, wall, cpu))
            print(f"  {name}, h = {1e3 * h:g} ms: u1 {100 * error:.3f} %, CPU {cpu:.1f} s")
    return out


def run(quick: bool) -> list[dict]:
    """One row per time step: every case's u1 error, the total time of the runs."""
    rows = []
    for h, results in study(quick).items():
        worst = max(results, key=lambda r: r[1])
        listed = ", ".join(f"{name} {100 * e:.3f} %" for name, e, _, _ in results)
        bounded = h == STEPS[1]
        default = "the default" if bounded else "the default of whole segments"
        rows.append(
            row(
                f"Exudyn exact top, dx = {SEGMENT_LENGTH:g} m, h = {1e3 * h:g} ms ({default}): "
                f"{len(results)} cases, total",
                "python benchmarks/run.py --only exact_step" + (" --quick" if quick else ""),
                sum(r[2] for r in results),
                sum(r[3] for r in results),
                accuracy=f"u1 rel L2 vs converged Galerkin, worst {100 * worst[1]:.3f} % "
                f"({worst[0]}): {listed}",
                target=f"every case <= {100 * BOUND:g} %" if bounded else "",
                met=(worst[1] <= BOUND) if bounded else None,
            )
        )
    return rows


if __name__ == "__main__":
    print_rows(run, __doc__)
