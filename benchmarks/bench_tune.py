"""Equal-budget tuning speed (issue 13): ``zfl.tune`` under a budget of runs.

    python benchmarks/bench_tune.py [--quick] [--json]

The issue's target: tuning one paper controller with a budget of 2,000
closed-loop runs over four training scenarios in <= 2 min on this 2-core
machine. Measured: FL (its two core warps) on line, circle, lemniscate and
B-spline 1, one low-noise seed, budget 2,000 (``--quick``: pure pursuit on
the line, budget 20, no target). Reported: wall and CPU seconds, runs per
second, and the objective default -> tuned. Candidates that move the cores
build different systems, so each is its own lock-step group
(``docs/method.md`` §16): the per-candidate set-up and the per-step Python
of small groups are what this measures.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import result  # noqa: E402

SCHEMA = "zfl-bench-tune/1"
TARGET_S = 120.0
FULL = {"controller": "fl1",
        "scenarios": ("line", "circle", "lemniscate", "bspline1"),
        "budget": 2000}
QUICK = {"controller": "purepursuit", "scenarios": ("line",), "budget": 20}


def measure(quick=False):
    """Tune once; a report with one record (``results``)."""
    import zfl_analysis as zfl

    spec = QUICK if quick else FULL
    t0, c0 = time.perf_counter(), time.process_time()
    res = zfl.tune(spec["controller"], scenarios=spec["scenarios"],
                   budget=spec["budget"], seeds=(0,), noise="low")
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    name = (f"tune {spec['controller']}: {res.runs} runs over "
            f"{len(spec['scenarios'])} scenario(s)")
    r = result(name, "tuning", median=wall, minimum=wall, times=[wall],
               per_call_items=res.runs, unit="runs",
               target=None if quick else {"max_us": TARGET_S * 1e6},
               info={"cpu_s": cpu, "budget": spec["budget"],
                     "population": res.settings["population"],
                     "generations": res.settings["generations"],
                     "objective_default": res.default_objective,
                     "objective_tuned": res.objective,
                     "options": res.options})
    return {"schema": SCHEMA, "quick": quick, "results": [r]}


if __name__ == "__main__":
    import json
    rep = measure(quick="--quick" in sys.argv)
    if "--json" in sys.argv:
        print(json.dumps(rep, indent=2, default=str))
    else:
        for r in rep["results"]:
            print(f"{r['name']}: {r['median_us'] / 1e6:.1f} s wall, "
                  f"{r['info']['cpu_s']:.1f} s CPU; {r['info']}")
