"""Equal-budget tuning speed (issue 13): ``zfl.tune`` under a budget of runs.

    python benchmarks/bench_tune.py [--quick] [--json]

The issue's target: tuning one paper controller with a budget of 2,000
closed-loop runs over four training scenarios in <= 2 min on this 2-core
machine. Measured (full): FL (its two core warps), Z-FL (``p`` and the
two warps) and Kanayama (three gains) on line, circle, lemniscate and
B-spline 1, one low-noise seed, budget 2,000 each; wall and CPU seconds
(the machine is shared: CPU-s and the load average say how much of the
wall was ours), runs per second, the objective default -> tuned. Each
generation is one lock-step batch per scenario (docs/method.md §16); a
ratio in the same run: one FL population (20 candidates with different
core warps) on the circle as one batch vs the per-run fused path over the
same candidates. NMPC is not population-batched (its weights build
different solvers): the cost of one NMPC run per training scenario is
measured and a 2,000-run tuning extrapolated (``info``).

The tuned study's two costliest tunings before their populations were
vectorised (docs/method.md §18), pure pursuit and FL-PID: one study fold
each (``paper.tuned.TuneTask``, fold "line": four paths x two start
poses, budget 2,000, the study's own settings; six folds are the study's
share, ``info``), and one population of each on B-spline 1 as one batch
vs ``zfl.run`` per candidate (the ratio, in the same run).

``--quick``: pure pursuit and FL on the line, budget 20, no target.

Measured (docs/method.md §16; load average 10-13 on the 2 cores, so CPU
is the comparable number): FL 2,000 runs 124 s wall / 38.5 CPU-s
(before the population batch: 608 s), Z-FL 1,920 runs 167 s / 67 CPU-s,
Kanayama 1,920 runs 88 s / 31 CPU-s (fl2, outside the bench: 1,920 runs 79
CPU-s); the FL population on the circle
2.7x the per-run path; NMPC about 3.5 CPU-s a run, a 2,000-run tuning
about 7,000 CPU-s. The study records (load 8-11, 18 Dec 2026): pure
pursuit's fold 29.8 CPU-s (188 s wall), FL-PID's 37.2 CPU-s (90 s); a
pure pursuit population of 10 on B-spline 1 0.31 CPU-s as one batch vs
3.15 per candidate (10.3x), FL-PID's 40 1.31 vs 6.18 (4.7x).
"""
from __future__ import annotations

import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import result  # noqa: E402

SCHEMA = "zfl-bench-tune/2"
TARGET_S = 120.0
SCENARIOS = ("line", "circle", "lemniscate", "bspline1")
FULL = [{"controller": c, "scenarios": SCENARIOS, "budget": 2000,
         "target": c == "fl1"} for c in ("fl1", "zfl", "kanayama")]
QUICK = [{"controller": c, "scenarios": ("line",), "budget": 20,
          "target": False} for c in ("purepursuit", "fl1")]


def _load():
    return ([round(x, 2) for x in os.getloadavg()]
            if hasattr(os, "getloadavg") else None)


def _tune_record(spec):
    import zfl_analysis as zfl

    load = _load()
    t0, c0 = time.perf_counter(), time.process_time()
    res = zfl.tune(spec["controller"], scenarios=spec["scenarios"],
                   budget=spec["budget"], seeds=(0,), noise="low")
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    name = (f"tune {spec['controller']}: {res.runs} runs over "
            f"{len(spec['scenarios'])} scenario(s)")
    return result(name, "tuning", median=wall, minimum=wall, times=[wall],
                  per_call_items=res.runs, unit="runs",
                  target={"max_us": TARGET_S * 1e6} if spec["target"]
                  else None,
                  info={"cpu_s": cpu, "loadavg_before": load,
                        "loadavg_after": _load(), "budget": spec["budget"],
                        "population": res.settings["population"],
                        "generations": res.settings["generations"],
                        "objective_default": res.default_objective,
                        "objective_tuned": res.objective,
                        "options": res.options})


def _population_ratio(n=20):
    """One FL population of `n` core warps on the circle: one batch vs the
    per-run path (:func:`_generation_ratio`)."""
    import numpy as np

    gammas = np.geomspace(0.5, 2.0, n)
    cands = [{"core_warp": {"D": float(g), "phi_e": float(1.0 / g)}}
             for g in gammas]
    return _generation_ratio("fl1", cands, scenario="circle")


def _study_fold_record(controller, budget):
    """One fold of the tuned study (``paper.tuned.TuneTask``, fold "line"):
    the study's training set (four scenarios x two start poses, one noise
    seed) at `budget` runs."""
    from zfl_analysis.paper.tuned.design import TunedDesign, folds
    from zfl_analysis.paper.tuned.study import TuneTask

    design = TunedDesign(budget=budget)
    fold, training = folds(design)[0]
    load = _load()
    t0, c0 = time.perf_counter(), time.process_time()
    res, _ = TuneTask(design, controller, fold, training)()
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    return result(f"tuned study fold {fold!r}: tune {controller}, {res.runs} "
                  "runs (4 scenarios x 2 start poses)", "tuning",
                  median=wall, minimum=wall, times=[wall],
                  per_call_items=res.runs, unit="runs",
                  info={"cpu_s": cpu, "loadavg_before": load,
                        "loadavg_after": _load(), "budget": budget,
                        "population": res.settings["population"],
                        "generations": res.settings["generations"],
                        "study_cpu_s_estimate_6_folds": 6 * cpu,
                        "objective_tuned": res.objective})


def _generation_ratio(controller, cands, scenario="bspline1"):
    """One population of `controller` on `scenario` as one lock-step batch
    (what ``zfl.tune`` runs) vs ``zfl.run`` per candidate."""
    import zfl_analysis as zfl
    from zfl_analysis.systems.controllers import controller_spec

    spec = controller_spec(controller)
    sc = zfl.scenario(scenario)
    extra = {"scenario": sc, "dt": sc.h} if spec.needs_scenario else {}
    ctrl = spec.build(**extra)
    n = len(cands)
    t0, c0 = time.perf_counter(), time.process_time()
    zfl.run_batch(ctrl, scenario, noise="low", params=cands, keep="metrics")
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    t1, c1 = time.perf_counter(), time.process_time()
    for c in cands:
        zfl.run(controller, scenario, noise="low", **c)
    base, base_cpu = time.perf_counter() - t1, time.process_time() - c1
    base_name = f"zfl.run per candidate: {controller}, {n} candidates, {scenario}"
    b = result(base_name, "tuning", median=base, minimum=base, times=[base],
               per_call_items=n, unit="runs", info={"cpu_s": base_cpu})
    r = result(f"{controller} population of {n}, {scenario}: one lock-step "
               "batch", "tuning", median=wall, minimum=wall, times=[wall],
               per_call_items=n, unit="runs", baseline=base_name,
               info={"cpu_s": cpu, "baseline_cpu_s": base_cpu,
                     "cpu_ratio": base_cpu / cpu if cpu else None,
                     "loadavg": _load()})
    return [b, r]


def _study_records():
    """Pure pursuit and FL-PID, the study's two costliest tunings before
    their populations were vectorised (docs/method.md §18): one study fold
    each at the study's budget, and one generation vs the per-run path."""
    import numpy as np

    pp = [{"lookahead_time": float(t)} for t in np.geomspace(0.2, 4.0, 10)]
    rng = np.random.default_rng(0)
    flpid = [dict(zip(("e_scale_v", "de_scale_v", "e_scale_omega",
                       "de_scale_omega"), map(float, g)))
             for g in np.exp(rng.uniform(-1.5, 1.5, (40, 4)))]
    out = [_study_fold_record(c, 2000) for c in ("purepursuit", "flpid")]
    return out + _generation_ratio("purepursuit", pp) + _generation_ratio(
        "flpid", flpid)


def _nmpc_record():
    """One NMPC run per training scenario; a 2,000-run tuning's cost."""
    import zfl_analysis as zfl

    per = {}
    c0 = time.process_time()
    t0 = time.perf_counter()
    for s in SCENARIOS:
        t = time.perf_counter()
        zfl.run("nmpc", s, noise="low")
        per[s] = time.perf_counter() - t
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    mean = wall / len(SCENARIOS)
    return result("nmpc: one run per training scenario (not batched)",
                  "tuning", median=mean, minimum=min(per.values()),
                  times=list(per.values()), per_call_items=1, unit="runs",
                  info={"wall_s_by_scenario": per, "cpu_s": cpu,
                        "tuning_2000_runs_s_estimate": 2000 * mean,
                        "tuning_2000_runs_cpu_s_estimate":
                            2000 * cpu / len(SCENARIOS),
                        "loadavg": _load()})


def measure(quick=False):
    """Tune each controller once; a report with its records."""
    records = [_tune_record(spec) for spec in (QUICK if quick else FULL)]
    if not quick:
        records += _population_ratio()
        records += _study_records()
        records.append(_nmpc_record())
    return {"schema": SCHEMA, "quick": quick, "results": records}


if __name__ == "__main__":
    from _common import run_as_script
    run_as_script(measure)
