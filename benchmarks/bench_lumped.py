"""Speed and accuracy of the lumped model (Exudyn backend) on a full paper scenario.

``run(quick)`` (for ``benchmarks/run.py``) times the paper's Fig. 6 case with whole 1 m
segments (target 25 s) and with the exact top span at 10 m (target 8 s), at 2 ms and
5 ms, and gives each run's distance from the converged Galerkin model. The command line
studies one setting in detail:

    python benchmarks/bench_lumped.py                      # timing, 3 runs, defaults
    python benchmarks/bench_lumped.py --repeats 1 --timers # Exudyn's CPU-time breakdown
    python benchmarks/bench_lumped.py --time-steps 0.0005,0.001,0.002,0.005,0.01
    python benchmarks/bench_lumped.py --variant prestrain=false --variant segment_length=0.5

Every run is compared with the converged Galerkin solution (enriched basis, material
damping, 1 ms step) by relative L2 (||a - b|| / ||b||, b the Galerkin result) and
correlation of u1, u2 and the dynamic part of ac (minus the rigid-body (a1 + a2) / 2,
3 Hz zero-phase low-pass), all from t = 1 s on, by the validation's own comparison, and
with the run at the finest time step. Results are written as NPZ files to ``--out`` if given.
"""

from __future__ import annotations

import argparse
import statistics
from pathlib import Path

import numpy as np
from common import converged_galerkin, measure, row
from scipy.signal import butter, filtfilt

from hoist import lumped
from hoist.core.scenario import load_scenario
from hoist.lumped.exudyn_backend import ExudynBackend
from hoist.validate.metrics import compare_pair, rel_l2

#: low-pass cut-off for the dynamic acceleration, Hz (release ripple is v / dx = 10 Hz)
LOWPASS_HZ = 3.0


def agreement(scenario, run, reference) -> dict[str, tuple[float, float]]:
    """(relative L2, correlation) of u1, u2 and dynamic ac of ``run`` against ``reference``,
    as the validation computes them (t > 1 s, ac low-passed at :data:`LOWPASS_HZ`)."""
    against = scenario.replace("validate", t_start=1.0, lowpass_hz=LOWPASS_HZ)
    channels = ("u1", "u2", "ac")
    c = compare_pair(reference, run, against, channels=channels)
    return {ch: (c.value(ch, "rel_l2"), c.value(ch, "correlation")) for ch in channels}


def release_jolt(scenario, history) -> str:
    """Top-bushing tension range and the > 5 Hz ripple of u1 and T1 during the cruise."""
    t = history.t
    cruise = np.isclose(scenario.motion.profile(t).velocity, scenario.motion.max_speed)
    b, a = butter(4, 5.0 / (0.5 / (t[1] - t[0])), btype="high")
    ripple_u = np.std(filtfilt(b, a, history["u1"])[cruise])
    ripple_t = np.std(filtfilt(b, a, history["T1"])[cruise])
    top = history["Ttop1"][cruise]
    return (
        f"cruise: top tension {top.min() / 1e3:.1f} to {top.max() / 1e3:.1f} kN, "
        f"ripple > 5 Hz: u1 {ripple_u:.2e} m rms, T1 {ripple_t:.0f} N rms"
    )


def describe(label, values) -> str:
    return f"{label}: " + "  ".join(
        f"{k} {100 * rl2:.3f} % / {cor:.6f}" for k, (rl2, cor) in values.items()
    )


def parse_variant(text: str) -> dict:
    key, _, value = text.partition("=")
    if value.lower() in ("true", "false"):
        return {key: value.lower() == "true"}
    return {key: float(value)}


EXACT = {"segment_length": 10.0, "top_segment": "exact"}
#: (label, lumped settings, target CPU time of the full case in s or None, full-case runs)
CASES = (
    ("whole 1 m, 2 ms", {"time_step": 0.002}, 25.0, 3),
    ("whole 1 m, 5 ms", {"time_step": 0.005}, None, 1),
    ("exact 10 m, 2 ms", {**EXACT, "time_step": 0.002}, None, 3),
    ("exact 10 m, 5 ms", {**EXACT, "time_step": 0.005}, 8.0, 3),
)
#: what the time of a case goes to, measured with ``--timers`` and a profile of the step
#: callback (the reason a row gives if it misses its target)
WHERE_THE_TIME_GOES = {
    "whole 1 m, 2 ms": "Exudyn's own step, with bushings and masses already in block objects: "
    "the residual of all 3004 coordinates (wound ones too) 42 % of the solver time, the "
    "sparse Newton solves 27 %, factorizations at the 2180 switch steps 8 %, the per-step "
    "Python callback (top-spring offsets, release states, samples) 16 %",
    "exact 10 m, 5 ms": "Exudyn's step and the per-step Python callback that sets the exact "
    "span's stiffness, damping and offsets",
}


def run(quick: bool) -> list[dict]:
    """Rows for ``benchmarks/run.py``: the cases of :data:`CASES` on paper-fig6 (the first
    20 s and one run each with ``quick``, else the full 160 s, medians of the runs
    :data:`CASES` gives)."""
    paper = load_scenario("paper-fig6")
    if quick:
        paper = paper.replace("output", t_end=20.0)
    reference = converged_galerkin(paper)
    rows = []
    for label, changes, target, full_repeats in CASES:
        repeats = 1 if quick else full_repeats
        scenario = paper.replace("lumped", **changes)
        history, wall, cpu = measure(
            lambda s=scenario: lumped.simulate(s, backend=ExudynBackend()), repeats
        )
        u = agreement(scenario, history, reference)
        met = None if quick or target is None else cpu <= target
        rows.append(
            row(
                f"Exudyn {label}, paper-fig6" + (" to 20 s" if quick else ""),
                "python benchmarks/run.py --only lumped" + (" --quick" if quick else ""),
                wall,
                cpu,
                accuracy=f"u1 {100 * u['u1'][0]:.3f} %, u2 {100 * u['u2'][0]:.3f} % rel L2 "
                f"vs converged Galerkin; {history.meta['steps'] / wall:.0f} steps/s",
                target="" if quick or target is None else f"CPU <= {target:g} s",
                met=met,
                repeats=repeats,
                reason="" if met is not False else f"{WHERE_THE_TIME_GOES[label]}; {cpu:.1f} s",
            )
        )
    return rows


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="paper-fig6")
    parser.add_argument("--repeats", type=int, default=3, help="timed runs per setting")
    parser.add_argument("--time-steps", default="", help="comma-separated h values, s")
    parser.add_argument("--variant", action="append", default=[], help="lumped key=value")
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--timers", action="store_true", help="Exudyn CPU-time breakdown")
    parser.add_argument("--out", type=Path, default=None, help="folder for NPZ results")
    args = parser.parse_args(argv)

    base = load_scenario(args.scenario)
    galerkin_reference = converged_galerkin(base)

    settings = [{}]
    if args.time_steps:
        settings = [{"time_step": float(h)} for h in args.time_steps.split(",")]
    settings += [parse_variant(v) for v in args.variant]
    backend = ExudynBackend(threads=args.threads, show_timers=args.timers)

    results = []
    for changes in settings:
        scenario = base.replace("lumped", **changes)
        walls, history = [], None
        for _ in range(args.repeats):
            history = lumped.simulate(scenario, backend=backend)
            walls.append(history.meta["wall_time_s"])
        wall = statistics.median(walls)
        steps = history.meta["steps"]
        label = ", ".join(f"{k}={v}" for k, v in changes.items()) or "defaults"
        lumped_settings = scenario.lumped
        print(
            f"[{label}] h = {lumped_settings.time_step:g} s, dx = "
            f"{lumped_settings.segment_length:g} m, prestrain = {lumped_settings.prestrain}: "
            f"wall {wall:.1f} s (median of {len(walls)}: "
            f"{', '.join(f'{w:.1f}' for w in walls)}), {steps / wall:.0f} steps/s"
        )
        print("   " + release_jolt(scenario, history))
        print("   " + describe("vs Galerkin", agreement(scenario, history, galerkin_reference)))
        results.append((label, scenario, history))
        if args.out is not None:
            args.out.mkdir(parents=True, exist_ok=True)
            history.save(args.out / f"lumped_{label.replace('=', '_').replace(', ', '_')}.npz")

    if args.time_steps:
        step_runs = results[: len(settings) - len(args.variant)]
        _, _, finest = min(step_runs, key=lambda r: r[1].lumped.time_step)
        print(f"step convergence against h = {finest.meta['time_step']:g} s:")
        for label, scenario, history in step_runs:
            if history is finest:
                continue
            raw = rel_l2(finest["ac"], history["ac"])
            line = describe(label, agreement(scenario, history, finest))
            print(f"   {line}  raw ac {100 * raw:.2f} %")


if __name__ == "__main__":
    main()
