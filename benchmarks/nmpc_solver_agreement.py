"""Would another NMPC solver change the published results?

    python benchmarks/nmpc_solver_agreement.py [--seeds 3] [--solvers fatrop,sqp-rti] [--out FILE]

Runs ``zfl.run("nmpc", scenario, noise, seed, solver=...)`` over the five
scenarios x noise levels ("none" seed 0; "low", "high" seeds 0..S-1) for
each solver and compares every metric with the committed
``paper_figures/metrics.csv`` (IPOPT, the default), reporting the largest
absolute and relative difference per metric and solver, and the process
CPU time per run. docs/method.md §14, "Would a faster solver change the
results?", quotes the output.
"""
import argparse
import csv
import json
import os
import sys
import time
import warnings
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = ("line", "circle", "lemniscate", "bspline1", "bspline2")


def committed(path=ROOT / "paper_figures" / "metrics.csv"):
    table = {}
    with open(path) as f:
        for row in csv.DictReader(f):
            if row["controller"] == "nmpc":
                key = (row["scenario"], row["noise"], int(row["seed"]))
                table.setdefault(key, {})[row["metric"]] = float(row["value"])
    return table


def main(argv=None):
    import zfl_analysis as zfl
    from zfl_analysis.paper.reproduce.transient import (ground_speed_metrics,
                                                        transient_metrics)

    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--solvers", default="ipopt,fatrop,sqp-rti")
    ap.add_argument("--out", default=None)
    a = ap.parse_args(argv)
    ref = committed()
    cases = [(s, "none", 0) for s in SCENARIOS] + [
        (s, n, k) for s in SCENARIOS for n in ("low", "high")
        for k in range(a.seeds)]
    rows = []
    for solver in a.solvers.split(","):
        for sc, noise, seed in cases:
            t0 = time.process_time()
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                r = zfl.run("nmpc", sc, noise, seed, solver=solver)
            cpu = time.process_time() - t0
            m = {k: float(v) for k, v in r.metrics.items()}
            # the metrics the paper's grid adds (paper/reproduce/runner.py)
            t = r.response.time
            m.update(transient_metrics(t, r.signal("xr_out") - r.signal("x"),
                                       r.signal("yr_out") - r.signal("y")))
            m.update(ground_speed_metrics(t, r.signal("x"), r.signal("y")))
            rows.append({"solver": solver, "scenario": sc, "noise": noise,
                         "seed": seed, "cpu_s": cpu, "metrics": m})
            print(f"{solver:8s} {sc:10s} {noise:5s} {seed} cpu {cpu:6.2f} s "
                  f"IAE_D {m['IAE_D']:.6f} (committed "
                  f"{ref[(sc, noise, seed)]['IAE_D']:.6f}) failures "
                  f"{m.get('solver_failures')}", flush=True)
            if a.out:
                Path(a.out).write_text(json.dumps(rows, indent=1))
    summary = defaultdict(dict)
    for r in rows:
        base = ref[(r["scenario"], r["noise"], r["seed"])]
        s = summary[r["solver"]]
        s.setdefault("cpu_s", []).append(r["cpu_s"])
        for k, v in base.items():
            d = abs(r["metrics"][k] - v)
            rel = d / abs(v) if v else (0.0 if d == 0 else float("inf"))
            old = s.setdefault(k, (0.0, 0.0))
            s[k] = (max(old[0], d), max(old[1], rel))
    for solver, s in summary.items():
        cpu = s.pop("cpu_s")
        print(f"\n{solver}: CPU per run median {sorted(cpu)[len(cpu)//2]:.2f} s,"
              f" total {sum(cpu):.1f} s over {len(cpu)} runs; load "
              f"{os.getloadavg()[0]:.2f}")
        for k, (d, rel) in sorted(s.items()):
            print(f"  {k:14s} max |diff| {d:.3g}  max rel {rel:.3g}")


if __name__ == "__main__":
    sys.exit(main())
