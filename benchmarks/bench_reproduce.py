"""Benchmark of ``zfl-analysis reproduce``: the paper grid's wall time.

    python benchmarks/bench_reproduce.py [--quick] [--json]

:func:`measure` runs the full paper grid — 5 scenarios x the paper's four
controllers (zfl, fl1, fl2, flpid; those registered) x noise none (seed 0)
/ low / high (seeds 0..9) = 420 runs — through
:func:`zfl_analysis.paper.reproduce.run_grid`

* on the default local process pool (one worker per available CPU,
  including the pool's start-up), against the target of 60 s;
* in one process (the sequential baseline, and the per-controller cost);

then profiles one run of each controller (cProfile, by function) to say
where the time goes, times the paired statistics of the grid vectorised
against one comparison at a time (same run, same comparisons), and
times **the README's job** (:func:`measure_job`): ``zfl-analysis
reproduce`` -- every controller, scenario and grid, every table and
figure -- in a fresh process writing into a temporary folder, its wall
and CPU time (that process and its workers) against the target of 60 s,
with where they go: start-up (imports), the grid, the runs by controller
(summed over the workers), statistics and claims, figures. CPU seconds
inflate less than wall time on a shared machine, so both are reported.
:func:`nmpc_solvers` measures the grid's NMPC solver (FATROP, the
``"sim"`` preset) against ``zfl.nmpc``'s default IPOPT on the same
lock-step batch (CPU per run, same run).
``quick=True`` (the suite's smoke run) shrinks the paper grid to one
scenario (the line) and two seeds, the NMPC comparison to 2 s of the circle, and
leaves the job out (``"job": None``; it takes minutes).
"""
from __future__ import annotations

import argparse
import cProfile
import json
import os
import platform
import pstats
import sys
import tempfile
import time
from pathlib import Path

TARGET_SECONDS = 60.0


def _cpus():
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


_CATEGORIES = (
    ("controller inference", ("/fuzzy/", "maps.py", "fuzzy_pid.py",
                              "fuzzy_map.py", "classic.py", "nmpc")),
    ("DH block", ("tracking_error.py",)),
    ("plant step", ("unicycle.py", "plants.py", "p3dx.py")),
    ("fused loop", ("simulation.py",)),
    ("python-control", ("/control/",)),
    ("numpy", ("/numpy/",)),
    ("C calls (numpy ufuncs, builtins)", ("~",)),
)


def _category(path):
    for name, keys in _CATEGORIES:
        if any(k in path for k in keys):
            return name
    return "other (set-up, noise, metrics)"


def _profile(controller, scenario, noise="high", seed=1, top=6):
    """Where one run's time goes: own time by category and top functions."""
    import zfl_analysis as zfl

    zfl.run(controller, scenario, noise=noise, seed=seed)     # warm
    prof = cProfile.Profile()
    prof.enable()
    zfl.run(controller, scenario, noise=noise, seed=seed)
    prof.disable()
    st = pstats.Stats(prof)
    total = sum(v[2] for v in st.stats.values()) or 1.0
    shares = {}
    for (path, _, _), v in st.stats.items():
        key = _category(path)
        shares[key] = shares.get(key, 0.0) + v[2] / total
    rows = sorted(st.stats.items(), key=lambda kv: -kv[1][2])[:top]
    functions = [{"function": f"{Path(path).name if path != '~' else ''}:"
                              f"{line}({func})",
                  "share": round(v[2] / total, 3)}
                 for (path, line, func), v in rows]
    return {"by_category": {k: round(v, 3) for k, v in
                            sorted(shares.items(), key=lambda kv: -kv[1])},
            "top_functions": functions}


def measure(quick=False):
    """Time the paper grid; a dict of the numbers (see the module docstring).

    Returns
    -------
    dict
        ``runs``, ``jobs``, ``wall_s`` (parallel, with pool start-up),
        ``runs_per_s``, ``sequential_s``, ``speedup``,
        ``seconds_by_controller`` (sequential, summed over runs),
        ``ms_per_run_by_controller``, ``us_per_step_by_controller``,
        ``profile`` (top functions of one run per controller),
        ``target_s`` and ``met``; unless `quick`, ``reproduce_s`` (grid,
        statistics, figures, total of a full ``reproduce`` of that grid).
    """
    import zfl_analysis as zfl
    from zfl_analysis.paper import catalog, reproduce as rp

    available = zfl.available_controllers()
    controllers = [c for c in catalog.paper_controllers() if c in available]
    # quick (the suite's smoke run): the line, the shortest scenario (141
    # steps); only the report's shape is checked there
    scenarios = ("line",) if quick else zfl.SCENARIOS
    seeds = 2 if quick else 10
    tasks = rp.build_tasks(controllers, scenarios, seeds, "sim",
                           keep=lambda task: False)
    jobs = _cpus()
    load = os.getloadavg() if hasattr(os, "getloadavg") else None

    t0 = time.perf_counter()
    parallel = rp.run_grid(tasks, jobs=jobs)
    wall = time.perf_counter() - t0

    t0 = time.perf_counter()
    sequential = rp.run_grid(tasks, jobs=1)
    seq = time.perf_counter() - t0
    same = all(a.metrics == b.metrics for a, b in zip(parallel, sequential))

    by_controller, steps = {}, {}
    for r in sequential:
        c = r.task.controller
        by_controller[c] = by_controller.get(c, 0.0) + r.seconds
        steps[c] = steps.get(c, 0) + zfl.scenario(r.task.scenario).H
    runs_per = {c: sum(1 for t in tasks if t.controller == c)
                for c in controllers}
    profile = {c: _profile(c, scenarios[0] if quick else "circle")
               for c in controllers}
    stats_bench = _statistics_speedup(rp.rows_of(sequential), controllers)
    result = {
        "name": "reproduce_grid",
        "quick": quick,
        "grid": f"{len(scenarios)} scenarios x {len(controllers)} "
                f"controllers ({', '.join(controllers)}) x none/low/high, "
                f"{seeds} seeds",
        "runs": len(tasks),
        "jobs": jobs,
        "wall_s": round(wall, 3),
        "runs_per_s": round(len(tasks) / wall, 2),
        "sequential_s": round(seq, 3),
        "speedup": round(seq / wall, 2),
        "parallel_equals_sequential": same,
        "seconds_by_controller": {c: round(v, 3)
                                  for c, v in by_controller.items()},
        "ms_per_run_by_controller": {
            c: round(1e3 * by_controller[c] / runs_per[c], 2)
            for c in by_controller},
        "us_per_step_by_controller": {
            c: round(1e6 * by_controller[c] / steps[c], 1)
            for c in by_controller},
        "profile": profile,
        "statistics": stats_bench,
        "target_s": TARGET_SECONDS,
        "met": wall <= TARGET_SECONDS,
        "machine": {"cpus": jobs, "loadavg_before": load,
                    "python": platform.python_version(),
                    "platform": platform.platform()},
    }
    result["nmpc_solvers"] = nmpc_solvers(quick)
    result["job"] = None if quick else measure_job()
    return result


# The README's job in a fresh interpreter: the start-up (imports) is part
# of it. Prints one JSON line.
_JOB = """
import json, sys, time
t0, c0 = time.perf_counter(), time.process_time()
from zfl_analysis.paper.reproduce import reproduce
start = {"wall": time.perf_counter() - t0, "cpu": time.process_time() - c0}
s = reproduce(sys.argv[1], quick=sys.argv[2] == "quick", progress=False)
print(json.dumps({"start": start, "seconds": s["seconds"],
                  "cpu_seconds": s["cpu_seconds"], "runs": s["runs"],
                  "jobs": s["jobs"],
                  "run_seconds_by_controller": s["run_seconds_by_controller"],
                  "run_cpu_seconds_by_controller":
                      s["run_cpu_seconds_by_controller"]}))
"""


def measure_job(quick=False):
    """Time ``zfl-analysis reproduce`` (``--quick`` if `quick`) in a fresh
    process writing into a temporary folder.

    Returns
    -------
    dict
        ``wall_s`` and ``cpu_s`` of the whole process (its workers
        included), ``target_s``, ``met``; ``parts_wall_s`` and
        ``parts_cpu_s``: ``start_up`` (imports), ``grid``, ``statistics``
        (with the claims), ``figures``, ``other`` (writing the tables,
        the pool start-up, the index: the rest); ``run_cpu_s_by_controller``
        and ``run_wall_s_by_controller`` (summed over the runs), ``runs``,
        ``jobs``, ``loadavg`` before and after.
    """
    import resource
    import subprocess

    load = os.getloadavg() if hasattr(os, "getloadavg") else None
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        proc = subprocess.run(
            [sys.executable, "-c", _JOB, str(Path(tmp) / "out"),
             "quick" if quick else "full"],
            capture_output=True, text=True, check=True)
        wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime
           + after.ru_stime - before.ru_stime)
    rep = json.loads(proc.stdout.strip().splitlines()[-1])
    sec, csec = rep["seconds"], rep["cpu_seconds"]
    parts_wall = {"start_up": rep["start"]["wall"], "grid": sec["grid"],
                  "statistics": sec["statistics"], "figures": sec["figures"]}
    parts_wall["other"] = wall - sum(parts_wall.values())
    parts_cpu = {"start_up": rep["start"]["cpu"], "grid": csec["grid"],
                 "statistics": csec["statistics"],
                 "figures": csec["figures"]}
    parts_cpu["other"] = cpu - sum(parts_cpu.values())
    return {"command": "zfl-analysis reproduce" + (" --quick" if quick
                                                    else ""),
            "runs": rep["runs"], "jobs": rep["jobs"],
            "wall_s": round(wall, 2), "cpu_s": round(cpu, 2),
            "target_s": TARGET_SECONDS, "met": wall <= TARGET_SECONDS,
            "parts_wall_s": {k: round(v, 2) for k, v in parts_wall.items()},
            "parts_cpu_s": {k: round(v, 2) for k, v in parts_cpu.items()},
            "run_wall_s_by_controller": {
                k: round(v, 2) for k, v in
                rep["run_seconds_by_controller"].items()},
            "run_cpu_s_by_controller": {
                k: round(v, 2) for k, v in
                rep["run_cpu_seconds_by_controller"].items()},
            "loadavg": {"before": load, "after": os.getloadavg()
                        if hasattr(os, "getloadavg") else None}}


def nmpc_solvers(quick=False):
    """CPU seconds per NMPC run, FATROP (the grid's, the ``"sim"``
    preset) against IPOPT (``zfl.nmpc``'s default), on the same lock-step
    batch of the high-noise circle (seeds 0-2; ``quick``: 2 s of it, seeds
    0-1), one after the other in this process.

    Returns
    -------
    dict
        ``cpu_s_per_run`` per solver, ``ipopt_over_fatrop`` and the largest
        relative difference of IAE_D between the two.
    """
    import zfl_analysis as zfl

    seeds = [0, 1] if quick else [0, 1, 2]
    kw = {"T": 2.0} if quick else {}
    sc = zfl.scenario("circle", **kw)
    cpu, iae = {}, {}
    for solver in ("fatrop", "ipopt"):
        c0 = time.process_time()
        res = zfl.run_batch("nmpc", sc, seeds=seeds, noise="high",
                            options={"solver": solver})
        cpu[solver] = (time.process_time() - c0) / len(seeds)
        iae[solver] = res.metrics["IAE_D"].to_numpy()
    rel = float(max(abs(a / b - 1) for a, b in zip(iae["fatrop"],
                                                   iae["ipopt"])))
    return {"scenario": f"circle{' (2 s)' if quick else ''}, high noise, "
                        f"seeds {seeds}",
            "cpu_s_per_run": {k: round(v, 3) for k, v in cpu.items()},
            "ipopt_over_fatrop": round(cpu["ipopt"] / cpu["fatrop"], 2),
            "IAE_D_max_rel_diff": rel}


def _statistics_speedup(rows, controllers):
    """The paired statistics of `rows` (Z-FL against the other
    controllers): the vectorised ``compare`` against the code before it,
    one comparison at a time with ``scipy.stats.wilcoxon`` and
    ``scipy.stats.bootstrap`` (BCa, same resamples), on the same
    comparisons in this run. ``equal``: same p-values, intervals within
    1e-3 of their width (docs/method.md §15)."""
    import warnings

    import numpy as np
    from scipy import stats

    from zfl_analysis import statistics as zst

    rivals = [c for c in controllers if c != "zfl"]
    t0 = time.perf_counter()
    batch = zst.compare(rows, "zfl", rivals)
    t_batch = time.perf_counter() - t0
    table = zst._index(rows)
    t0 = time.perf_counter()
    equal = True
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for c in batch:
            if c["n"] < 2:
                continue
            mine = table[c["scenario"], "zfl", c["noise"], c["metric"]]
            theirs = table[c["scenario"], c["b"], c["noise"], c["metric"]]
            d = np.array([mine[k] - theirs[k] for k in sorted(mine)])
            if np.any(d):
                p = float(stats.wilcoxon(d).pvalue)
                equal &= p == c["p"] or not np.isfinite(p)
            if np.ptp(d) > 0:
                ci = stats.bootstrap((d,), np.mean, method="BCa",
                                     n_resamples=zst.BOOTSTRAP_RESAMPLES,
                                     rng=np.random.default_rng(
                                         zst.BOOTSTRAP_SEED),
                                     vectorized=True).confidence_interval
                width = ci.high - ci.low
                if np.isfinite(width):
                    equal &= (abs(ci.low - c["ci_low"]) <= 1e-3 * width
                              and abs(ci.high - c["ci_high"]) <= 1e-3 * width)
    t_single = time.perf_counter() - t0
    return {"comparisons": len(batch), "vectorised_s": round(t_batch, 3),
            "per_pair_scipy_s": round(t_single, 3),
            "speedup": round(t_single / t_batch, 2) if t_batch else None,
            "equal": bool(equal)}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    res = measure(quick=args.quick)
    if args.json:
        print(json.dumps(res, indent=2))
        return 0
    print(f"{res['grid']}: {res['runs']} runs")
    print(f"  {res['jobs']} processes: {res['wall_s']:.1f} s "
          f"({res['runs_per_s']:.1f} runs/s; target <= {res['target_s']:.0f}"
          f" s: {'met' if res['met'] else 'MISSED'})")
    print(f"  1 process:   {res['sequential_s']:.1f} s (speed-up "
          f"{res['speedup']:.2f}x; identical results: "
          f"{res['parallel_equals_sequential']})")
    for c, ms in res["ms_per_run_by_controller"].items():
        print(f"  {c:<8} {ms:7.1f} ms/run  "
              f"{res['us_per_step_by_controller'][c]:6.1f} us/step  "
              f"{res['seconds_by_controller'][c]:6.2f} s total")
    st = res["statistics"]
    print(f"  statistics: {st['comparisons']} paired comparisons in "
          f"{st['vectorised_s']:.2f} s vectorised, "
          f"{st['per_pair_scipy_s']:.2f} s one by one with scipy "
          f"({st['speedup']}x; equal: {st['equal']})")
    ns = res["nmpc_solvers"]
    print(f"  NMPC, {ns['scenario']}: CPU per run " + ", ".join(
        f"{k} {v:.2f} s" for k, v in ns["cpu_s_per_run"].items())
        + f" (IPOPT / FATROP {ns['ipopt_over_fatrop']}x; IAE_D within "
        f"{ns['IAE_D_max_rel_diff']:.1e})")
    job = res["job"] or {}
    if not job:
        return 0
    print(f"  {job['command']} ({sum(job['runs'].values())} runs, "
          f"{job['jobs']} processes): {job['wall_s']:.1f} s wall "
          f"(target <= {job['target_s']:.0f} s: "
          f"{'met' if job['met'] else 'MISSED'}), {job['cpu_s']:.1f} s CPU; "
          f"load {job['loadavg']['before']}")
    print("    wall: " + ", ".join(f"{k} {v:.1f} s" for k, v in
                                   job["parts_wall_s"].items()))
    print("    CPU:  " + ", ".join(f"{k} {v:.1f} s" for k, v in
                                   job["parts_cpu_s"].items()))
    print("    runs' CPU by controller: " + ", ".join(
        f"{k} {v:.1f} s" for k, v in sorted(
            job["run_cpu_s_by_controller"].items(), key=lambda kv: -kv[1])))
    for c, prof in res["profile"].items():
        print(f"  where {c}'s time goes: " + ", ".join(
            f"{k} {100 * v:.0f} %" for k, v in prof["by_category"].items()
            if v >= 0.02))
    return 0


if __name__ == "__main__":
    sys.exit(main())
