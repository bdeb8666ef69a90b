"""Hoisting up and the exact top segment in the lumped model (Exudyn backend).

``run(quick)`` (for ``benchmarks/run.py``) times the 600 m trip up and the same trip down,
alternately, with whole 1 m segments and the exact top span at 10 m: the up-trip must
cost no more per simulated second than the down-trip. The command line runs the parts:

    python benchmarks/bench_hoisting.py                 # all three parts, 3 timed runs
    python benchmarks/bench_hoisting.py --part trip --repeats 1

Parts:

* ``trip``: the 600 m up-trip of issue 11 (601 m to 1 m at 6 m/s, 40 t, e = 0.01
  sin(2 pi 0.8 t) on both ropes) with whole segments at dx = 1 m and the exact top
  segment at 1 m and 10 m, and the same trip down (1 m to 601 m): agreement with the
  converged Galerkin model, energy removed at captures, wall and CPU time.
* ``order``: the order in dx of both top segments on a 600 m up-trip that whole
  segments of 1, 2, 4, 8 m tile (640 m to 40 m, otherwise as ``trip``), slopes of
  log(error) on log(dx) by np.polyfit (one run each: accuracy only).
* ``paper``: the full paper Fig. 6 case (1 m to 1501 m in 160 s) with the exact top
  segment at dx = 10 m (2 ms and 5 ms steps, timed ``--repeats`` times) and both top
  segments at 1 m (timed once).

Agreement is relative L2 (||a - b|| / ||b||, b the Galerkin result: enriched basis,
material damping, 1 ms step) and correlation of u1, u2 and the dynamic part of ac, as
in ``bench_lumped.py``. Times are medians of ``--repeats`` runs (the machine is shared:
CPU time, from time.process_time, is the steadier figure).
"""

from __future__ import annotations

import argparse
import statistics

import numpy as np
from bench_lumped import agreement, describe
from common import converged_galerkin, measure, row

from hoist import lumped
from hoist.core.scenario import Excitation, load_scenario
from hoist.lumped.exudyn_backend import ExudynBackend

#: issue 11's up-trip excitation, on both ropes
WOBBLE = tuple(
    Excitation(kind="sine", amplitude=(0.01,), frequency=(0.8,), phase=(0.0,), index=i)
    for i in range(2)
)


def trip(initial_length: float, travel: float):
    """Issue 11's trip: the paper's ropes, 40 t, 6 m/s, the 0.8 Hz excitation."""
    scenario = load_scenario("paper-fig6").replace(
        "motion", initial_length=initial_length, travel=travel, max_speed=6.0
    )
    return scenario.replace("conveyance", mass=40000.0).replace(excitation=WOBBLE)


reference = converged_galerkin


def timed(scenario, repeats: int):
    """The lumped run of ``scenario`` and its median wall and CPU times, s."""
    return measure(lambda: lumped.simulate(scenario, backend=ExudynBackend()), repeats)


#: slowest up-trip accepted, per simulated second, against the down-trip (medians of
#: alternating runs on a shared machine differ by a few per cent between equal runs)
UP_DOWN_TOLERANCE = 1.05


def run(quick: bool) -> list[dict]:
    """Rows for ``benchmarks/run.py``: up-trip against down-trip, whole and exact top.

    ``quick``: a 200 m trip, one run each; else issue 11's 600 m trip, alternating runs
    (2 of the whole chain, 5 of the exact top, whose runs take a few seconds and so vary
    more with the load).
    """
    travel = 200.0 if quick else 600.0
    up, down = trip(1.0 + travel, -travel), trip(1.0, travel)
    references = {"up": reference(up), "down": reference(down)}
    rows = []
    for label, changes, repeats in (
        ("whole 1 m", {}, 2),
        ("exact 10 m", {"segment_length": 10.0, "top_segment": "exact"}, 5),
    ):
        repeats = 1 if quick else repeats
        runs = {"up": up.replace("lumped", **changes), "down": down.replace("lumped", **changes)}
        times = {"up": [], "down": []}
        histories = {}
        for _ in range(repeats):
            for way, scenario in runs.items():
                histories[way], wall, cpu = timed(scenario, 1)
                times[way].append((wall, cpu))
        cpu = {way: statistics.median(c for _, c in t) for way, t in times.items()}
        wall = statistics.median(w for w, _ in times["up"])
        seconds = float(histories["up"].t[-1])
        error = {w: agreement(runs[w], histories[w], references[w])["u1"][0] for w in runs}
        ratio = cpu["up"] / cpu["down"]
        # how much equal runs differ here: the largest over the smallest CPU time of a way
        spread = max(max(c for _, c in t) / min(c for _, c in t) for t in times.values())
        rows.append(
            row(
                f"Exudyn {travel:g} m up-trip against the same trip down, {label}",
                "python benchmarks/run.py --only hoisting" + (" --quick" if quick else ""),
                wall,
                cpu["up"],
                accuracy=f"CPU per simulated s: up {cpu['up'] / seconds:.3f}, down "
                f"{cpu['down'] / seconds:.3f} (ratio {ratio:.3f}); u1 rel L2 vs converged "
                f"Galerkin: up {100 * error['up']:.3f} %, down {100 * error['down']:.3f} %",
                target=f"up / down CPU <= {UP_DOWN_TOLERANCE:g}",
                met=ratio <= UP_DOWN_TOLERANCE,
                repeats=repeats,
                reason=f"the up-trip took {ratio:.3f} times the down-trip's CPU in the medians "
                f"of {repeats} alternating runs; equal runs of one way differed by up to "
                f"{spread:.3f} times in the same measurement",
            )
        )
    return rows


def run_case(label, scenario, galerkin_result, repeats):
    history, wall, cpu = timed(scenario, repeats)
    meta = history.meta
    print(
        f"[{label}] dx = {scenario.lumped.segment_length:g} m, top {scenario.lumped.top_segment}, "
        f"h = {scenario.lumped.time_step * 1e3:g} ms: wall {wall:.1f} s, CPU {cpu:.1f} s "
        f"(medians of {repeats}), {meta['steps'] / wall:.0f} steps/s"
    )
    print("   " + describe("vs Galerkin", agreement(scenario, history, galerkin_result)))
    if any(meta["captures"]):
        energy = ", ".join(
            f"rope {i + 1}: {n} captures, {e / 1e3:.1f} kJ"
            for i, (n, e) in enumerate(zip(meta["captures"], meta["capture_energy_J"], strict=True))
        )
        print(f"   removed at captures: {energy}")
    return history


def part_trip(repeats: int) -> None:
    up, down = trip(601.0, -600.0), trip(1.0, 600.0)
    up_reference, down_reference = reference(up), reference(down)
    for dx, top in ((1.0, "whole"), (1.0, "exact"), (10.0, "exact")):
        case = up.replace("lumped", segment_length=dx, top_segment=top)
        run_case("600 m up", case, up_reference, repeats)
    run_case("600 m down", down, down_reference, repeats)


def part_order(repeats: int) -> None:
    up = trip(640.0, -600.0)
    up_reference = reference(up)
    for top, lengths in (("whole", (1.0, 2.0, 4.0, 8.0)), ("exact", (2.0, 4.0, 8.0, 10.0))):
        errors = []
        for dx in lengths:
            case = up.replace("lumped", segment_length=dx, top_segment=top)
            history = run_case("640 m to 40 m", case, up_reference, 1)
            errors.append(agreement(case, history, up_reference)["u1"][0])
        slope = np.polyfit(np.log(lengths), np.log(errors), 1)[0]
        listed = ", ".join(f"{100 * e:.3f} %" for e in errors)
        print(f"order in dx, {top}: u1 errors {listed} at dx = {lengths} m: slope {slope:.2f}")


def part_paper(repeats: int) -> None:
    paper = load_scenario("paper-fig6")
    paper_reference = reference(paper)
    for h in (0.002, 0.005):
        case = paper.replace("lumped", segment_length=10.0, top_segment="exact", time_step=h)
        run_case("paper Fig. 6", case, paper_reference, repeats)
    # the 1 m runs take minutes each: timed once (bench_lumped.py times the whole one)
    for top in ("whole", "exact"):
        run_case("paper Fig. 6", paper.replace("lumped", top_segment=top), paper_reference, 1)


PARTS = {"trip": part_trip, "order": part_order, "paper": part_paper}


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--part", choices=tuple(PARTS), action="append", help="default: all")
    parser.add_argument("--repeats", type=int, default=3, help="timed runs per setting")
    args = parser.parse_args(argv)
    for name in args.part or PARTS:
        PARTS[name](args.repeats)


if __name__ == "__main__":
    main()
