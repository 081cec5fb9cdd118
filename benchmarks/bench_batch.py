"""Lock-step batch benchmark: ``zfl.run_batch`` against the per-run paths.

    python benchmarks/bench_batch.py [--quick] [--json]

Measured in one process, one after the other (the machine is shared: the
load average is reported):

* a Monte Carlo of Z-FL on the circle at high noise, N = 1,000 seeds
  (``--quick``: 50), ``run_batch`` wall time (target <= 1 s for 1,000);
* the same N runs on the per-run fused path (``zfl.run`` per seed): a
  subset of the seeds is timed and scaled to N (stated in the record),
  target ratio >= 20x;
* python-control's own ``input_output_response`` on an interconnect of a
  trivial controller and a simple unicycle (the baseline of
  ``benchmarks/run.py``), one 501-step run timed and scaled to N, target
  ratio >= 500x;
* what bounds the ratio to python-control: the Z-FL controller's own
  arithmetic for the N loops (``FuzzyMap.rows`` on ``(N, 2)``
  observations plus the DH block, per step, times the steps), timed
  alone: the lock-step run cannot be faster than that, and neither can
  the ratio exceed (baseline time) / (that floor);
* lock-step throughput, closed-loop steps per second, of every
  controller (NMPC through the row-by-row fallback, on a short line);
* peak traced memory (``tracemalloc``: NumPy registers its buffers) of
  ``run_batch`` for 1,000 and 10,000 runs, with ``keep="all"`` and
  ``keep="metrics"``.

``measure(quick=False)`` returns ``{"schema", "quick", "results",
"info"}`` with records of the schema of ``benchmarks/run.py``.
"""
from __future__ import annotations

import dataclasses
import gc
import importlib
import os
import sys
import time
import tracemalloc
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import finish, result, script_main  # noqa: E402

SCHEMA = "zfl-bench-batch/1"
CONTROLLERS = ("zfl", "fl1", "fl2", "flpid", "kanayama", "purepursuit")


def _log(msg):
    print(f"bench_batch: {msg}", file=sys.stderr, flush=True)


def _wall(fn, repeat, cpu=None):
    """Median, minimum and all wall times of `repeat` calls; the process
    CPU times of the calls are appended to the list `cpu` if given."""
    times = []
    for _ in range(repeat):
        gc.collect()
        c0, t0 = time.process_time(), time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
        if cpu is not None:
            cpu.append(time.process_time() - c0)
    return sorted(times)[len(times) // 2], min(times), times


def _controller_floor(zfl, np, sc, n, repeat):
    """Seconds per run of `sc` of the Z-FL controller's arithmetic alone
    for `n` loops: the DH block and ``FuzzyMap.rows`` on ``(n, 5)``
    inputs, once per step (the inputs of a real 1,000-seed run's step
    100 -- quick: the middle step --, so the weights and exact-match paths are the real ones)."""
    from zfl_analysis.maps import fuzzy_map
    from zfl_analysis.systems.tracking_error import _error_rows

    res = zfl.run_batch("zfl", sc, seeds=range(n), noise="high")
    k = min(100, len(sc.timepts) // 2)
    U = np.column_stack([res.signal(s)[:, k] for s in
                         ("xr_out", "yr_out", "x", "y", "theta")])
    fmap = fuzzy_map("zfl")
    cols = [np.ascontiguousarray(U[:, j]) for j in range(5)]

    def step():
        D, phi = _error_rows(*cols)
        return fmap.rows(np.column_stack([D, phi]))

    per_step = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(50):
            step()
        per_step.append((time.perf_counter() - t0) / 50)
    return sorted(per_step)[len(per_step) // 2] * len(sc.timepts)


def _peak(fn):
    gc.collect()
    tracemalloc.start()
    try:
        fn()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def measure(quick=False):
    import numpy as np
    import zfl_analysis as zfl

    n = 20 if quick else 1000
    subset = 2 if quick else 20
    repeat = 1 if quick else 3
    # quick (the suite's smoke run): 2 s of the circle; only the report's
    # shape is checked there
    sc = zfl.scenario("circle", T=2.0) if quick else zfl.scenario("circle")
    steps = len(sc.timepts)
    seeds = list(range(n))
    results = []

    def batch():
        return zfl.run_batch("zfl", sc, seeds=seeds, noise="high")

    _log(f"{n}-seed Monte Carlo ...")
    batch()                                          # warm-up (map build)
    cpu = []
    med, mn, ts = _wall(batch, repeat, cpu)
    per_run = f"per-run fused zfl.run x {n} (timed {subset}, scaled)"
    results.append(result(
        f"run_batch zfl circle high, {n} seeds", "lockstep", median=med,
        minimum=mn, times=ts, per_call_items=n * steps, unit="steps",
        baseline=per_run,
        target={"min_ratio": 20.0} if quick else {"max_us": 1e6,
                                                   "min_ratio": 20.0},
        info={"cpu_s": [round(c, 3) for c in cpu],
              "loadavg": [round(x, 2) for x in os.getloadavg()]}))
    t_runs = [_wall(lambda s=s: zfl.run("zfl", sc, noise="high", seed=s),
                    1)[0] for s in range(subset)]
    scale = n / subset
    scaled = [t * n for t in t_runs]
    results.append(result(
        per_run, "lockstep", median=float(np.median(t_runs)) * n,
        minimum=min(t_runs) * n, times=scaled, per_call_items=n * steps,
        unit="steps", info={"timed_runs": subset, "scale": scale}))

    base = importlib.import_module("run").baseline_loop()
    base()
    b_med, b_min, b_ts = _wall(base, repeat)
    trivial = (f"python-control interconnect, trivial ctrl, x {n} "
               "(timed 1 run, scaled)")
    # the same horizon (501 steps of 50 ms, the circle's), one run timed
    # `repeat` times and scaled by n: its runs are independent and
    # identical in cost, so n runs take n times one
    results.append(result(trivial, "lockstep", median=b_med * n,
                          minimum=b_min * n, times=[t * n for t in b_ts],
                          per_call_items=n * steps, unit="steps",
                          info={"steps_per_run": steps, "timed_runs": 1,
                                "repeats": repeat, "scale": n}))
    results.append(result(
        f"run_batch zfl circle high, {n} seeds (vs interconnect)", "lockstep",
        median=med, minimum=mn, times=ts, per_call_items=n * steps,
        unit="steps", baseline=trivial, target={"min_ratio": 500.0}))
    # the fixed cost of a lock-step step: one loop, so every NumPy call of
    # the step is paid once and the arithmetic is nil
    one = lambda: zfl.run_batch("zfl", sc, seeds=[0], noise="high")  # noqa: E731
    one()
    o_med, o_min, o_ts = _wall(one, repeat)
    results.append(result(
        f"run_batch zfl circle high, 1 seed (the per-step floor of NumPy "
        f"calls x {steps} steps)", "lockstep", median=o_med, minimum=o_min,
        times=o_ts, per_call_items=steps, unit="steps",
        info={"us_per_step": round(o_med / steps * 1e6, 1)}))
    floor = _controller_floor(zfl, np, sc, n, repeat)
    results.append(result(
        f"Z-FL controller arithmetic alone, {n} loops x {steps} steps "
        "(DH + map.rows; the floor of the lock-step run)", "lockstep",
        median=floor, minimum=floor, times=[floor],
        per_call_items=n * steps, unit="steps",
        info={"max_ratio_vs_interconnect": round(b_med * n / floor, 1),
              "share_of_run_batch": round(floor / med, 3)}))

    _log("throughput per controller ...")
    # lock-step throughput of every controller, closed-loop steps/s
    m = 5 if quick else 200
    for name in CONTROLLERS:
        k = m if name != "flpid" else max(4, m // 4)
        fn = (lambda name=name, k=k: zfl.run_batch(
            name, sc, seeds=range(k), noise="high"))
        fn()
        t_med, t_min, t_ts = _wall(fn, repeat)
        results.append(result(f"lock-step throughput {name}, N = {k}",
                              "lockstep", median=t_med, minimum=t_min,
                              times=t_ts, per_call_items=k * steps,
                              unit="steps"))
    t_line = 1.0 if quick else 2.0
    line = dataclasses.replace(zfl.scenario("line"), T=t_line)
    k = 2 if quick else 4
    fn = lambda: zfl.run_batch("nmpc", line, seeds=range(k), noise="high")  # noqa: E731
    t_med, t_min, t_ts = _wall(fn, 1)
    results.append(result(f"lock-step throughput nmpc (row fallback), N = "
                          f"{k}, line {t_line:g} s", "lockstep", median=t_med,
                          minimum=t_min, times=t_ts,
                          per_call_items=k * len(line.timepts),
                          unit="steps"))

    # peak memory
    info = {"loadavg_at_start": [round(x, 2) for x in os.getloadavg()]}
    sizes = (50, 200) if quick else (1000, 10000)
    memory = {}
    for size in sizes:
        for keep in ("all", "metrics"):
            _log(f"peak memory, {size} runs, keep={keep!r} ...")
            peak = _peak(lambda: zfl.run_batch("zfl", sc, seeds=range(size),
                                               noise="high", keep=keep))
            memory[f"{size} runs, keep={keep!r}"] = round(peak / 2**20, 1)
    info["peak_traced_MiB"] = memory
    finish(results)
    return {"schema": SCHEMA, "quick": quick, "results": results,
            "info": info}


def format_table(report):
    lines = [f"{'benchmark':64s} {'median':>10s} {'steps/s':>10s} "
             f"{'ratio':>8s} target"]
    for r in report["results"]:
        ratio = "" if r["ratio"] is None else f"{r['ratio']:.1f}x"
        lines.append(f"{r['name']:64s} {r['median_us'] / 1e6:9.3f}s "
                     f"{r['throughput_per_s']:10.3g} {ratio:>8s} "
                     f"{r['target_text'] or ''} "
                     f"{'' if r['met'] is None else ('met' if r['met'] else 'MISSED')}")
    lines.append(f"peak traced memory (MiB): {report['info']['peak_traced_MiB']}")
    lines.append(f"load average at start: {report['info']['loadavg_at_start']}")
    return "\n".join(lines)


def main(argv=None):
    return script_main(argv, __doc__, measure, format_table)


if __name__ == "__main__":
    sys.exit(main())
