"""Accuracy of the Galerkin solver: frequencies against the closed form, time histories
against the converged one on the paper's Fig. 6 case.

    python benchmarks/accuracy_galerkin.py
"""

from __future__ import annotations

import numpy as np

from hoist.core.analytic import rope_frequencies
from hoist.core.scenario import load_scenario
from hoist.galerkin import natural_frequencies, simulate
from hoist.validate.metrics import rel_l2


def main() -> None:
    paper = load_scenario("paper-fig6")
    massless = paper.replace("lever", mass=0.0)
    print("first natural frequency of one rope carrying m/2, relative error vs the root of")
    print("beta l tan(beta l) = rho l / (m/2):")
    print(
        f"{'length m':>9} {'exact Hz':>10} "
        + " ".join(
            f"{c:>13}" for c in ("paper n=10", "paper n=40", "enriched n=10", "enriched n=40")
        )
    )
    for length in (1.0, 51.0, 500.0, 1501.0):
        exact = rope_frequencies(12.6, 4.894e8, massless.suspended_mass / 2, length)[0]
        errors = [
            natural_frequencies(massless, length, modes=n, basis=b).rope_hz[0][0] / exact - 1
            for b, n in (("paper", 10), ("paper", 40), ("enriched", 10), ("enriched", 40))
        ]
        print(f"{length:9.0f} {exact:10.5f} " + " ".join(f"{e:13.2e}" for e in errors))

    converged = simulate(
        paper.replace(
            "galerkin", basis="enriched", damping_model="material", modes=10, time_step=0.00125
        )
    )
    print("\nFig. 6 case, 160 s: relative L2 distance from the converged history")
    print("(enriched basis, material damping, n = 10, h = 1.25 ms)")
    print(f"{'model':>36} {'u1':>9} {'u2':>9} {'ac':>9} {'max|u1|':>9} {'max|u2|':>9}")
    cases = [
        ("paper basis n=10, paper damping", dict(basis="paper", damping_model="paper", modes=10)),
        ("paper basis n=20, paper damping", dict(basis="paper", damping_model="paper", modes=20)),
        ("paper basis n=40, paper damping", dict(basis="paper", damping_model="paper", modes=40)),
        ("paper basis n=10, material", dict(basis="paper", damping_model="material", modes=10)),
        ("enriched n=10, paper damping", dict(basis="enriched", damping_model="paper", modes=10)),
        ("enriched n=5, material", dict(basis="enriched", damping_model="material", modes=5)),
        ("enriched n=10, material (5 ms)", dict(basis="enriched", damping_model="material")),
    ]
    for label, settings in cases:
        result = simulate(paper.replace("galerkin", **settings))
        errs = [rel_l2(converged[c], result[c]) for c in ("u1", "u2", "ac")]
        peaks = [np.abs(result[c]).max() for c in ("u1", "u2")]
        print(
            f"{label:>36} "
            + " ".join(f"{e:9.2e}" for e in errs)
            + " ".join(f"{p:9.4f}" for p in peaks)
        )
    peaks = [np.abs(converged[c]).max() for c in ("u1", "u2")]
    print(f"{'converged':>36} {'':>29}" + " ".join(f"{p:9.4f}" for p in peaks))


if __name__ == "__main__":
    main()
