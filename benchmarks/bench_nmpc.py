"""NMPC benchmark: per-step solve time of each solver option on the circle.

    python benchmarks/bench_nmpc.py [--quick] [--json]

For every solver of ``zfl.controller("nmpc")`` (``ipopt``, ``fatrop``,
``sqp-rti``, ``sqp``; N = 20, h = 0.05 s, exact-arc model, wheel limits)
the noise-free circle is run closed loop (fused simulator) and the
controller's own record of every sample is read back:

* ``solve`` -- wall time of the CasADi solver call, warm steps (samples
  1 ... H-1; sample 0 is the cold start from rest, always IPOPT, reported
  separately as ``cold_start_ms``);
* ``solve_cpu`` -- thread CPU time of the same call: what it would take
  on an unloaded core (the machine is shared; when the two differ a lot,
  other processes were running);
* ``step`` -- the whole update function (input checks, reference window,
  heading alignment, solve, shift, projection): what a real controller
  must fit into its period; ``ovh`` is the median of step - solve.

Median, 99th percentile and maximum are over all warm samples of all
repeats; the real-time margin is the period (50 ms) over the p99 and the
max of ``step``. Targets: IPOPT median <= 3 ms; the fast options (FATROP,
SQP-RTI) median <= 1 ms and p99 <= 5 ms. ``sqp`` (GN-SQP to convergence)
has no target. The machine is shared (2 cores): read medians first.

**Lock-step** (issue 12): ``NMPCController.batch(n, params)`` steps N
loops of the high-noise circle (seeds 0 .. N-1) in lock-step, N = 1, 10,
21 (quick: 1, 10 on 1 s of the circle), against the same N runs by
``zfl.run`` one after the other in the same process (baseline, repeats
taken in turn); records ``nmpc ipopt lock-step N=n`` with the ratio
(per-run time / lock-step time: > 1 means the batch is faster) and the
closed-loop steps per second. The two do the same solves, so the ratio
measures the per-run overheads the batch removes (building the NLP once
per batch instead of once per run, the per-run simulator's set-up);
``threads=2`` is reported alongside (``info.threads2_ratio``).

``measure(quick=False)`` returns ``{"schema", "machine", "results",
"nmpc"}``; ``results`` uses the record schema of ``benchmarks/run.py``
(``name, group, median_us, min_us, ..., target, target_text, met``) with
``met`` judged here (median and p99), so ``run.py`` can append them.
"""

from __future__ import annotations

import gc
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import script_main  # noqa: E402

SCHEMA = "zfl-bench-nmpc/1"
PERIOD_MS = 50.0
SOLVERS = ("ipopt", "fatrop", "sqp-rti", "sqp")
TARGETS_MS = {"ipopt": {"median": 3.0},
              "fatrop": {"median": 1.0, "p99": 5.0},
              "sqp-rti": {"median": 1.0, "p99": 5.0},
              "sqp": {}}


def _stats(ms):
    ms = np.asarray(ms, dtype=float)
    return {"median": float(np.median(ms)), "p99": float(np.percentile(ms, 99)),
            "max": float(ms.max()), "min": float(ms.min()), "n": int(ms.size)}


def _target_text(t):
    parts = [f"{k} <= {v:g} ms" for k, v in t.items()]
    return ", ".join(parts)


def measure_solver(solver, scenario, repeat):
    """Per-sample records of `repeat` closed-loop runs with one solver."""
    import zfl_analysis as zfl

    solve, cpu, step, cold, wall, iae, failures = [], [], [], [], [], [], 0
    for _ in range(repeat):
        ctrl = zfl.controller("nmpc", scenario=scenario, solver=solver)
        gc.collect()
        gc.disable()
        try:
            t0 = time.perf_counter()
            res = zfl.run(ctrl, scenario)
            wall.append(time.perf_counter() - t0)
        finally:
            gc.enable()
        log = ctrl.solve_log(res.response)
        cold.append(log["step_ms"][0])
        solve.extend(log["solve_ms"][1:])
        cpu.extend(log["solve_cpu_ms"][1:])
        step.extend(log["step_ms"][1:])
        iae.append(res.metrics["IAE_D"])
        failures += res.metrics["solver_failures"]
    s_solve, s_cpu, s_step = _stats(solve), _stats(cpu), _stats(step)
    t = TARGETS_MS[solver]
    met = None
    if t:
        met = all(s_solve[k] <= v for k, v in t.items())
    return {
        "solver": solver, "scenario": scenario.name, "T": scenario.T,
        "repeats": repeat, "solve_ms": s_solve, "solve_cpu_ms": s_cpu,
        "step_ms": s_step,
        "overhead_median_ms": float(np.median(np.subtract(step, solve))),
        "cold_start_ms": float(np.median(cold)),
        "run_wall_s": float(np.median(wall)),
        "margin_p99_x": PERIOD_MS / s_step["p99"],
        "margin_max_x": PERIOD_MS / s_step["max"],
        "slack_max_ms": PERIOD_MS - s_step["max"],
        "solver_failures": failures, "IAE_D": float(np.median(iae)),
        "target_ms": t, "met": met,
    }


def _record(d):
    """One record in the schema of benchmarks/run.py."""
    s = d["solve_ms"]
    return {
        "name": f"nmpc {d['solver']} solve", "group": "nmpc",
        "available": True, "median_us": 1e3 * s["median"],
        "min_us": 1e3 * s["min"], "times_us": None,
        "throughput_per_s": 1e3 / s["median"], "throughput_unit": "solves/s",
        "baseline": None, "ratio": None,
        "target": {f"{k}_max_us": 1e3 * v for k, v in d["target_ms"].items()}
        or None,
        "target_text": _target_text(d["target_ms"]), "met": d["met"],
        "info": {"p99_us": 1e3 * s["p99"], "max_us": 1e3 * s["max"],
                 "cpu_median_us": 1e3 * d["solve_cpu_ms"]["median"],
                 "cpu_p99_us": 1e3 * d["solve_cpu_ms"]["p99"],
                 "step_median_us": 1e3 * d["step_ms"]["median"],
                 "overhead_median_us": 1e3 * d["overhead_median_ms"],
                 "step_p99_us": 1e3 * d["step_ms"]["p99"],
                 "cold_start_us": 1e3 * d["cold_start_ms"],
                 "margin_p99_x": d["margin_p99_x"],
                 "solver_failures": d["solver_failures"],
                 "IAE_D": d["IAE_D"]},
    }


def machine_info():
    import casadi
    import control

    try:
        load = os.getloadavg()
    except OSError:
        load = None
    return {"python": platform.python_version(), "platform": platform.platform(),
            "cpu_count": os.cpu_count(), "loadavg": load,
            "casadi": casadi.__version__, "control": control.__version__}


def _lockstep_run(ctrl, sc, seeds, noise, threads=1):
    """N loops (one per seed) in lock-step through ``ctrl.batch``; the
    plant rows stepped by the per-run unicycle (as tests/test_nmpc_batch.py
    does until ``zfl.run_batch`` lands). Returns the outputs (n, 5, T)."""
    import zfl_analysis as zfl
    from zfl_analysis.noise import wheel_noise
    from zfl_analysis.simulation import closed_loop

    plant = zfl.unicycle(dt=sc.h)
    loop = closed_loop(ctrl, plant)
    n, t = len(seeds), sc.timepts
    params = dict(loop.system.params)
    b = ctrl.batch(n, [dict(ctrl.params, **params)] * n, threads=threads)
    pp = dict(plant.params, **params)
    ref = sc.reference_inputs()
    dist = np.stack([wheel_noise(t, noise, seed=s) for s in seeds])
    x0 = loop.initial_state(sc.initial_pose)
    Xc = np.tile(x0[:ctrl.nstates], (n, 1))
    Xp = np.tile(x0[ctrl.nstates:ctrl.nstates + plant.nstates], (n, 1))
    out = np.empty((n, 5, len(t)))
    zero = np.zeros(plant.ninputs)
    for k, tk in enumerate(t):
        pose = np.stack([plant.output(tk, Xp[i], zero, pp) for i in range(n)])
        Uc = np.column_stack([np.tile(ref[:, k], (n, 1)), pose])
        cmd = b.output(tk, Xc, Uc)
        out[:, :, k] = np.column_stack([pose, cmd])
        Up = np.column_stack([cmd, dist[:, :, k]])
        Xp = np.stack([plant.dynamics(tk, Xp[i], Up[i], pp) for i in range(n)])
        Xc = b.dynamics(tk, Xc, Uc)
    return out


def measure_lockstep(quick=False, solver="ipopt", sizes=None, log=None,
                     T=None):
    """Lock-step NMPC against N per-run runs, same process, in turn.

    Returns a list of run.py records (group ``nmpc``).
    """
    import warnings

    import zfl_analysis as zfl
    from _common import finish, result

    sc = zfl.scenario("circle", T=T or (1 if quick else 5))
    sizes = sizes or ((1, 10) if quick else (1, 10, 21))
    repeat = 1 if quick else 3
    records = []
    for n in sizes:
        if log:
            log(f"nmpc: lock-step {solver} N = {n} vs {n} per-run runs")
        seeds = list(range(n))
        per, lock, lock2, cpu_per, cpu_lock = [], [], [], [], []
        equal = True
        for _ in range(repeat):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                c0, w0 = time.process_time(), time.perf_counter()
                runs = [zfl.run("nmpc", sc, "high", s, solver=solver)
                        for s in seeds]
                per.append(time.perf_counter() - w0)
                cpu_per.append(time.process_time() - c0)
                c0, w0 = time.process_time(), time.perf_counter()
                ctrl = zfl.controller("nmpc", scenario=sc, solver=solver)
                out = _lockstep_run(ctrl, sc, seeds, "high")
                lock.append(time.perf_counter() - w0)
                cpu_lock.append(time.process_time() - c0)
                w0 = time.perf_counter()
                ctrl = zfl.controller("nmpc", scenario=sc, solver=solver)
                out2 = _lockstep_run(ctrl, sc, seeds, "high", threads=2)
                lock2.append(time.perf_counter() - w0)
            for i, r in enumerate(runs):
                ref = np.stack([r.signal(s) for s in
                                ("x", "y", "theta", "v", "omega")])
                equal &= bool(np.array_equal(out[i], ref)
                              and np.array_equal(out2[i], ref))
        steps = n * sc.H
        base = f"nmpc {solver} per-run x{n}"
        records.append(result(base, "nmpc", median=float(np.median(per)) / steps,
                              minimum=min(per) / steps,
                              times=[t / steps for t in per],
                              unit="loop-steps",
                              info={"cpu_s": float(np.median(cpu_per)),
                                    "loops": n, "steps": sc.H}))
        r = result(f"nmpc {solver} lock-step N={n}", "nmpc",
                   median=float(np.median(lock)) / steps,
                   minimum=min(lock) / steps, times=[t / steps for t in lock],
                   unit="loop-steps", baseline=base,
                   info={"cpu_s": float(np.median(cpu_lock)),
                         "threads2_ratio": float(np.median(per)
                                                 / np.median(lock2)),
                         "equal_to_per_run": equal, "loops": n,
                         "steps": sc.H})
        r["paired"] = True
        records.append(r)
    return finish(records)


def measure(quick=False, solvers=SOLVERS, log=None, lockstep=True):
    """Solve-time statistics of every solver option on the circle.

    Parameters
    ----------
    quick : bool
        5 s of the circle, one run per solver (seconds in all) instead of
        the full 25 s circle, three runs per solver.
    lockstep : bool, default True
        Also measure the lock-step NMPC (:func:`measure_lockstep`).

    Returns
    -------
    dict
        ``schema``, ``machine``, ``results`` (run.py records) and ``nmpc``
        (one detailed dict per solver).
    """
    import zfl_analysis as zfl

    sc = zfl.scenario("circle", T=5) if quick else zfl.scenario("circle")
    repeat = 1 if quick else 3
    details = []
    for solver in solvers:
        if log:
            log(f"nmpc: {solver} x {repeat} on {sc.name} (T = {sc.T:g} s)")
        details.append(measure_solver(solver, sc, repeat))
    lockstep = measure_lockstep(quick, log=log) if lockstep else []
    return {"schema": SCHEMA, "quick": quick, "machine": machine_info(),
            "period_ms": PERIOD_MS,
            "results": [_record(d) for d in details] + lockstep,
            "nmpc": details, "lockstep": lockstep}


def format_table(report):
    rows = [f"NMPC per-step times on the circle (N = 20, h = 0.05 s, period "
            f"{report['period_ms']:g} ms; warm steps; ms)",
            f"{'solver':8s} {'solve med':>9s} {'p99':>6s} {'max':>6s} "
            f"{'cpu med':>8s} {'p99':>6s} {'ovh':>5s} "
            f"{'step med':>9s} {'p99':>6s} {'max':>6s} {'cold':>6s} "
            f"{'margin':>7s} {'fail':>4s} {'IAE_D':>7s}  target"]
    for d in report["nmpc"]:
        s, c, p = d["solve_ms"], d["solve_cpu_ms"], d["step_ms"]
        met = {True: "met", False: "MISSED", None: ""}[d["met"]]
        rows.append(
            f"{d['solver']:8s} {s['median']:9.3f} {s['p99']:6.2f} "
            f"{s['max']:6.2f} {c['median']:8.3f} {c['p99']:6.2f} "
            f"{d['overhead_median_ms']:5.2f} "
            f"{p['median']:9.3f} {p['p99']:6.2f} "
            f"{p['max']:6.2f} {d['cold_start_ms']:6.1f} "
            f"{d['margin_p99_x']:6.0f}x {d['solver_failures']:4d} "
            f"{d['IAE_D']:7.4f}  {_target_text(d['target_ms'])} {met}")
    rows.append("ovh = median of (step - solve): the Python around the "
                "solver; margin = period / p99 of the whole step; cold = "
                "first solve from rest (IPOPT); targets judged on the solve "
                "wall time")
    rows.append("")
    rows.append("lock-step (high-noise circle, seeds 0..N-1) vs N per-run "
                "runs; us per loop-step; ratio = per-run / lock-step")
    for r in report.get("lockstep", []):
        info = r.get("info", {})
        extra = ""
        if r["baseline"]:
            extra = (f"  ratio {r['ratio']:.2f}x  threads=2 "
                     f"{info['threads2_ratio']:.2f}x  equal "
                     f"{info['equal_to_per_run']}")
        rows.append(f"{r['name']:28s} {r['median_us']:9.0f} us  "
                    f"{r['throughput_per_s']:7.0f} steps/s  cpu "
                    f"{info['cpu_s']:6.2f} s{extra}")
    load = report["machine"].get("loadavg")
    if load:
        rows.append(f"load average {load[0]:.2f} on "
                    f"{report['machine']['cpu_count']} cores")
    return "\n".join(rows)


def main(argv=None):
    return script_main(argv, __doc__, measure, format_table,
                       log=lambda m: print(m, file=sys.stderr))


if __name__ == "__main__":
    sys.exit(main())
