"""Robustness-grid speed (issue 14): a slice measured, the full grid
extrapolated.

    python benchmarks/bench_robustness.py [--quick] [--json]

The issue's target: the full grid (7 controllers x 5 perturbation kinds x
4 levels x 5 scenarios x 20 seeds, plus the 7 x 5 x 20 unperturbed runs:
14,700 runs) in <= 5 min on this 2-core machine. Measured: for every
controller, one task of the grid as ``zfl-analysis robustness`` runs it
(the circle, pose noise at its first level, 20 seeds: one lock-step group
of 20 runs at the full T = 25 s), CPU seconds per run; the full grid's
CPU is extrapolated as 2,100 runs per controller x that cost x (mean T of
the five scenarios / 25 s), and its wall as that CPU over the 2 cores
(the grid's tasks spread over ``--jobs`` processes). A ratio in the same
run: FL's 20 seeds as one lock-step batch vs 20 ``zfl.run`` calls.

``--quick``: FL and Z-FL, 2 seeds, the circle cut to 4 s, no target.
"""
from __future__ import annotations

import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import result  # noqa: E402

SCHEMA = "zfl-bench-robustness/1"
TARGET_S = 300.0
CORES = 2


def _load():
    return ([round(x, 2) for x in os.getloadavg()]
            if hasattr(os, "getloadavg") else None)


def _slice(controllers, seeds, T):
    from zfl_analysis.paper.robustness import RobustnessDesign, RobustnessTask
    from zfl_analysis.scenarios import scenario

    full = RobustnessDesign()
    mean_T = sum(scenario(s).T for s in full.scenarios) / len(full.scenarios)
    d = RobustnessDesign(controllers=controllers, scenarios=("circle",),
                         kinds=("pose_noise",), seeds=seeds, levels=1, T=T)
    T_slice = d.scenario("circle").T
    per_controller = full.n_runs // len(full.controllers)
    out = {}
    for c in controllers:
        task = RobustnessTask(d, c, "circle", "pose_noise")
        t0 = time.perf_counter()
        rows, cpu = task()
        wall = time.perf_counter() - t0
        out[c] = {"runs": len(rows), "cpu_s": cpu, "wall_s": wall,
                  "cpu_s_per_run": cpu / len(rows),
                  "full_grid_cpu_s": per_controller * cpu / len(rows)
                  * mean_T / T_slice}
    return out, full.n_runs


def _ratio(seeds=20):
    import zfl_analysis as zfl
    from zfl_analysis import perturbations as zp

    pert = [zp.MeasurementNoise(sigma=(0.01, 0.01, 0.02))]
    t0, c0 = time.perf_counter(), time.process_time()
    zfl.run_batch("fl1", "circle", seeds=range(seeds), noise="low",
                  perturbations=pert, keep="metrics")
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    t1, c1 = time.perf_counter(), time.process_time()
    for s in range(seeds):
        zfl.run("fl1", "circle", noise="low", seed=s, perturbations=pert)
    base, base_cpu = time.perf_counter() - t1, time.process_time() - c1
    base_name = f"zfl.run per seed: FL, pose noise, circle, {seeds} seeds"
    b = result(base_name, "robustness", median=base, minimum=base,
               times=[base], per_call_items=seeds, unit="runs",
               info={"cpu_s": base_cpu})
    r = result(f"FL, pose noise, circle, {seeds} seeds: one lock-step batch",
               "robustness", median=wall, minimum=wall, times=[wall],
               per_call_items=seeds, unit="runs", baseline=base_name,
               info={"cpu_s": cpu, "baseline_cpu_s": base_cpu,
                     "cpu_ratio": base_cpu / cpu if cpu else None,
                     "loadavg": _load()})
    return [b, r]


def measure(quick=False):
    """The slice, the extrapolation and the ratio; a report."""
    load = _load()
    if quick:
        per, n = _slice(("fl1", "zfl"), 2, 4.0)
    else:
        from zfl_analysis.paper.robustness.grid import _all_controllers
        per, n = _slice(_all_controllers(), 20, None)
    cpu = sum(v["full_grid_cpu_s"] for v in per.values())
    wall = cpu / CORES
    records = [result(
        f"robustness grid ({n} runs): extrapolated from one task per "
        f"controller" + (" (quick slice)" if quick else ""), "robustness",
        median=wall, minimum=wall, times=[wall], per_call_items=n,
        unit="runs", target=None if quick else {"max_us": TARGET_S * 1e6},
        info={"full_grid_cpu_s": cpu, "cores": CORES, "by_controller": per,
              "loadavg_before": load, "loadavg_after": _load()})]
    if not quick:
        records += _ratio()
    return {"schema": SCHEMA, "quick": quick, "results": records}


if __name__ == "__main__":
    from _common import run_as_script
    run_as_script(measure)
