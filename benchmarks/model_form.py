"""The converged difference of the two models (the budget's model-form term) under changes
that would move it if it came from one suspected cause (docs/theory/comparison.md).

Each line runs ``hoist.cross_validate`` (both models and the convergence study) on a
variant of one case and prints the model-form term with its uncertainty:

- the ropes' EA times 2, 4, 8 at the same loads: a term of the order of the static
  strain T / EA would halve with each doubling;
- the rope damping mu;
- the lever mass;
- the exact top span's stiffness floor (``FREE_LENGTH_FLOOR`` of ``hoist.lumped.model``);
- the acceleration of the quasi-static stretch, (a T_top + rho g v^2) / EA per rope,
  which the Galerkin model leaves out and the chain keeps: put into the Galerkin model as
  a load, and the distance of the chain's limit to it.

    python benchmarks/model_form.py                      # ci-short-lowering, every variant
    python benchmarks/model_form.py --case paper-fig6 --only ea
    python benchmarks/model_form.py --no-excitation --only ea   # the drive alone
"""

from __future__ import annotations

import argparse

import numpy as np
from common import SUITES

import hoist
import hoist.lumped.model as chain_model
from hoist import galerkin
from hoist.core.overrides import compared_settings
from hoist.core.scenario import Excitation
from hoist.galerkin.model import end_mass_matrix
from hoist.validate.convergence import STUDIED
from hoist.validate.convergence.numerics import _distance


def model_form(scenario):
    """The validation of ``scenario`` and its budget's model-form term."""
    check = hoist.cross_validate(scenario)
    return check, check.convergence.budget.model_form


def stretch_acceleration_load(scenario):
    """The Galerkin applied load of the quasi-static stretch's acceleration (uniform along
    each rope, on the end masses too): -rho alpha_i per metre, -E alpha at the ends."""
    ends = end_mass_matrix(scenario.suspended_mass, scenario.lever.mass)
    rho, g = scenario.rope.density, scenario.gravity

    def alpha(t):
        out = []
        for i in range(2):
            k = scenario.rope_kinematics(i, t)
            top = (scenario.suspended_mass / 2.0 + rho * k.position) * g
            ea = scenario.rope.axial_stiffness[i]
            out.append((k.acceleration * top + rho * g * k.velocity**2) / ea)
        return np.array(out)

    def load(t, x):
        a = alpha(t)
        return -rho * a[:, :, None] * np.ones_like(x), -(ends @ a)

    return load


def line(label, form) -> str:
    return f"{label}: model form {100 * form.difference:.4f} % +- {100 * form.uncertainty:.4f} %"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", default="ci-short-lowering", help="preset or CI case name")
    parser.add_argument(
        "--no-excitation", action="store_true", help="the case without its head excitations"
    )
    parser.add_argument(
        "--only", choices=("ea", "damping", "lever", "floor", "stretch"), action="append"
    )
    args = parser.parse_args()
    path = SUITES / f"{args.case}.toml"
    base = hoist.load_scenario(path if path.is_file() else args.case)
    if args.no_excitation:
        base = base.replace(excitation=tuple(Excitation(kind="none", index=i) for i in range(2)))
    only = set(args.only or ("ea", "damping", "lever", "floor", "stretch"))
    if "ea" in only:
        for factor in (1.0, 2.0, 4.0, 8.0):
            stiffer = tuple(factor * ea for ea in base.rope.axial_stiffness)
            _, form = model_form(base.replace("rope", axial_stiffness=stiffer))
            print(line(f"EA x {factor:g}", form), flush=True)
    if "damping" in only:
        for mu in (0.01, 0.03):
            print(line(f"mu = {mu:g} s", model_form(base.replace("rope", damping=mu))[1]))
    if "lever" in only:
        print(line("lever 1000 kg", model_form(base.replace("lever", mass=1000.0))[1]))
    if "floor" in only:
        kept = chain_model.FREE_LENGTH_FLOOR
        for floor in (1e-2, 1e-3, 1e-4):
            chain_model.FREE_LENGTH_FLOOR = floor
            print(line(f"top span floor {floor:g} dx", model_form(base)[1]), flush=True)
        chain_model.FREE_LENGTH_FLOOR = kept
    if "stretch" in only:
        check, form = model_form(base)
        grid, limit = check.comparison.t, form.limits["lumped"]
        compared = compared_settings(check.scenario)
        fine = compared.replace("galerkin", time_step=compared.galerkin.time_step / 4.0)
        for label, load in (("without", None), ("with", stretch_acceleration_load(fine))):
            history = galerkin.simulate(fine, applied_load=load)
            on_grid = {ch: np.interp(grid, history.t, history[ch]) for ch in STUDIED}
            print(
                f"chain limit against the Galerkin model at h / 4 {label} the stretch's "
                f"acceleration: {100 * _distance(limit, on_grid):.4f} %"
            )


if __name__ == "__main__":
    main()
