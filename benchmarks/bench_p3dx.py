"""Physics-plant benchmark: real-time factor of the MuJoCo Pioneer 3DX.

    python benchmarks/bench_p3dx.py [--quick] [--json]

Measures, in one process:

* full runs -- ``zfl.run(controller, "circle", plant="p3dx")`` (25 s of
  simulated time, 501 control steps of 50 ms, 5 RK4 physics steps each;
  the plant is built inside the call) with the fuzzy controllers ``zfl``
  and ``fl1``, through the fused simulator; and ``zfl`` in the real-robot
  configuration (h = 1 s, 100 physics steps per control step);
* the plant alone -- ``control.input_output_response`` of
  ``zfl.p3dx_plant(dt=0.05)`` under a recorded command sequence;
* baselines -- the same ``zfl`` run on the kinematic unicycle, and bare
  ``mujoco.mj_step`` calls on the same model (the physics floor);
* lock-step -- ``plant.batch(N, params)`` (one ``MjData`` per loop) for
  N = 1, 10, 100 loops (1, 10 with ``--quick``), serial and with 2
  threads, against N per-run plants stepped one after the other through
  python-control's ``output``/``dynamics`` (what the fused simulator
  does per loop), in plant steps (loops x control periods) per second;
  the repeats of the three are taken in turn and the ratio is the median
  of the per-repeat ratios;
* the experiments' chunks -- ``reproduce --plant p3dx`` runs each distinct
  run once, in chunks that build the controller and each plant once
  (``paper/p3dx_experiments/runs.py``): one chunk of the NMPC's h = 1 s
  runs on the line (both plants, 4 runs; ``fl1`` with ``--quick``)
  against the same runs as ``zfl.run`` calls that build them each time
  (paired repeats), in runs per second.

The figure of merit is the real-time factor, simulated seconds per wall
second (``throughput_per_s`` in "sim-s/s"); target >= 100x real time for a
full run with a fuzzy controller.  Timings are the median and minimum of
several repeats (the machine is noisy: read the median).  Records use the
schema of ``benchmarks/run.py`` so that it can append ``measure()["results"]``.
"""

from __future__ import annotations

from pathlib import Path
import sys

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import finish, result, script_main, time_per_call, unavailable  # noqa: E402

SCHEMA = "zfl-bench-p3dx/1"
#: Target: simulated seconds per wall second.
TARGET_RTF = {"min_throughput": 100.0}


def _time(fn, repeat):
    """Wall seconds of `fn()` over `repeat` repeats after one warm-up."""
    return time_per_call(fn, repeat=repeat, min_time=0.0, warmup=0.0)


def _record(name, med, mn, times, *, sim_seconds, baseline=None, target=None,
            info=None):
    r = result(name, "physics", median=med, minimum=mn, times=times,
               per_call_items=sim_seconds, unit="sim-s", baseline=baseline,
               target=target, info=info)
    r["real_time_factor"] = sim_seconds / med
    r["real_time_factor_best"] = sim_seconds / mn
    return r


def _unavailable(name, reason, target=None):
    return unavailable(name, "physics", reason, target=target, unit="sim-s")


def measure(quick=False):
    """Run the physics benchmarks; returns a report dict (see module doc).

    Keys: ``schema``, ``quick``, ``results`` (records as in
    ``benchmarks/run.py``), ``real_time_factor`` (median, of the Z-FL
    circle run), ``target_met``, ``info``.
    """
    repeat = 1 if quick else 7
    try:
        import mujoco
        import control as ct
        import zfl_analysis as zfl
    except ImportError as exc:             # mujoco missing: report, no crash
        r = _unavailable("p3dx: zfl circle run (h=0.05)", str(exc), TARGET_RTF)
        return {"schema": SCHEMA, "quick": quick, "results": [r],
                "real_time_factor": None, "target_met": None, "info": {}}

    # quick (the suite's smoke run): short runs; only the report's shape
    # is checked there
    sc = zfl.scenario("circle", T=2.0) if quick else zfl.scenario("circle")
    real = zfl.scenario("circle", real_robot=True, **({"T": 5.0} if quick
                                                      else {}))
    results = []
    base = "unicycle: zfl circle run (h=0.05)"
    med, mn, ts = _time(lambda: zfl.run("zfl", sc), repeat)
    results.append(_record(base, med, mn, ts, sim_seconds=sc.T))
    for c in ("zfl", "fl1"):
        med, mn, ts = _time(lambda c=c: zfl.run(c, sc, plant="p3dx"), repeat)
        results.append(_record(f"p3dx: {c} circle run (h=0.05)", med, mn, ts,
                               sim_seconds=sc.T, baseline=base,
                               target=TARGET_RTF))
    med, mn, ts = _time(lambda: zfl.run("zfl", real, plant="p3dx"), repeat)
    results.append(_record("p3dx: zfl circle run (h=1, real robot)", med, mn,
                           ts, sim_seconds=real.T, target=TARGET_RTF))

    # the plant alone, under the commands of a kinematic Z-FL run
    plant = zfl.p3dx_plant(dt=sc.h)
    ref = zfl.run("zfl", sc)
    U = np.vstack([ref.signal("v"), ref.signal("omega"),
                   np.zeros((2, sc.H))])
    x0 = plant.state_from_pose(sc.initial_pose)
    med, mn, ts = _time(
        lambda: ct.input_output_response(plant, sc.timepts, U, x0), repeat)
    results.append(_record(f"p3dx plant alone ({sc.H} steps, h=0.05)", med, mn,
                           ts, sim_seconds=sc.T))

    # physics floor: bare mj_step on the same model, same number of steps
    ph = plant.physics
    data = mujoco.MjData(ph.model)
    n = ph.substeps * (sc.H - 1)

    def bare():
        mujoco.mj_resetData(ph.model, data)
        mujoco.mj_step(ph.model, data, nstep=n)
    med, mn, ts = _time(bare, repeat)
    results.append(_record(f"mj_step x {n} (physics floor)", med, mn, ts,
                           sim_seconds=sc.T,
                           info={"steps_per_s": n / med}))
    results += _lockstep(zfl, sc, U, quick, repeat)
    results += _chunks(zfl, quick, 1 if quick else 5)
    results = finish(results)
    main = results[1]
    return {"schema": SCHEMA, "quick": quick, "results": results,
            "real_time_factor": main["real_time_factor"],
            "target_met": main["met"],
            "info": {"mujoco": mujoco.__version__,
                     "physics_timestep_s": ph.model.opt.timestep,
                     "substeps_per_control_step": ph.substeps,
                     "integrator": "RK4", "repeats": repeat}}


def _lockstep(zfl, sc, U, quick, repeat):
    """Lock-step plant steps/s for N loops vs N per-run plants (paired)."""
    import time

    records = []
    commands = np.ascontiguousarray(U.T)              # (T, 4)
    for n in ((1, 10) if quick else (1, 10, 100)):
        steps = 100 if n < 100 else 20
        plants = [zfl.p3dx_plant(dt=sc.h) for _ in range(n)]
        batched = plants[0]
        x0 = np.array([batched.state_from_pose((0.01 * i, 0.0, 0.0))
                       for i in range(n)])
        variants = {"per-run": None, "batch": 1, "batch, 2 threads": 2}

        def per_run():
            for p, x in zip(plants, x0):
                prm = p.params
                for k in range(steps):
                    p.output(0.0, x, commands[k], prm)
                    x = p.dynamics(0.0, x, commands[k], prm)

        def lock_step(b):
            X = x0
            for k in range(steps):
                Uk = np.broadcast_to(commands[k], (n, 4))
                b.output(0.0, X, Uk)
                X = b.dynamics(0.0, X, Uk)

        fns = {"per-run": per_run}
        for label, threads in list(variants.items())[1:]:
            b = batched.batch(n, [batched.params] * n, threads=threads)
            fns[label] = (lambda b=b: lock_step(b))
        times = {label: [] for label in fns}
        for fn in fns.values():                         # warm-up
            fn()
        for _ in range(repeat):
            for label, fn in fns.items():
                t0 = time.perf_counter()
                fn()
                times[label].append(time.perf_counter() - t0)
        base = f"lock-step N={n}: {n} per-run plants"
        for label, ts in times.items():
            name = base if label == "per-run" else \
                f"lock-step N={n}: plant.batch ({label})"
            r = result(name, "physics", median=float(np.median(ts)),
                       minimum=min(ts), times=ts, per_call_items=n * steps,
                       unit="plant-steps",
                       baseline=None if label == "per-run" else base,
                       info={"loops": n, "control_steps": steps,
                             "substeps": batched.physics.substeps})
            r["paired"] = True
            records.append(r)
    return records


def _chunks(zfl, quick, repeat):
    """One experiments chunk (one controller build, lock-step batches)
    vs per-run builds of the same runs (the seeds' start poses)."""
    import time

    from zfl_analysis.paper.p3dx_experiments import (build_p3dx_tasks,
                                                     sec_v_options)
    from zfl_analysis.paper.p3dx_experiments.runs import (
        chunk_specs, pioneer_wheels, run_chunk, run_spec)

    c = "fl1" if quick else "nmpc"
    specs = [s for s in (run_spec(t) for t in build_p3dx_tasks(
        [c], ["line"], 2)["comparison"]) if s.real_robot]
    specs = specs[:2] + specs[-2:]
    chunk, = chunk_specs(specs, [False] * len(specs))

    from dataclasses import replace

    from zfl_analysis.paper.p3dx_experiments.poses import start_pose

    def per_run():
        for s in specs:
            sc = zfl.scenario(s.scenario, real_robot=True)
            sc = replace(sc, initial_pose=start_pose(sc.initial_pose,
                                                     s.seed))
            zfl.run(c, sc, noise=s.noise, seed=s.seed, plant=s.plant,
                    geometry=pioneer_wheels(), **sec_v_options(c))
    fns = {"per-run": per_run, "chunk": lambda: run_chunk(chunk)}
    times = {k: [] for k in fns}
    for fn in fns.values():
        fn()
    for _ in range(repeat):
        for k, fn in fns.items():
            t0 = time.perf_counter()
            fn()
            times[k].append(time.perf_counter() - t0)
    base = f"chunk: {len(specs)} zfl.run calls ({c}, line, h=1)"
    out = []
    for k, ts in times.items():
        r = result(base if k == "per-run" else
                   f"chunk: one run_chunk of the same {len(specs)} runs",
                   "physics", median=float(np.median(ts)), minimum=min(ts),
                   times=ts, per_call_items=len(specs), unit="runs",
                   baseline=None if k == "per-run" else base,
                   info={"controller": c, "runs": len(specs)})
        r["paired"] = True
        out.append(r)
    return out


def format_table(report):
    rows = [("name", "median ms", "min ms", "x real time (median)",
             "vs unicycle", "target", "met?")]
    for r in report["results"]:
        if r["name"].startswith(("lock-step", "chunk")):
            continue
        if not r["available"]:
            rows.append((r["name"], "n/a", "", "", "", "",
                         r.get("reason", "")))
            continue
        rows.append((r["name"], f"{r['median_us'] / 1e3:,.1f}",
                     f"{r['min_us'] / 1e3:,.1f}",
                     f"{r['throughput_per_s']:,.0f}",
                     "-" if r["ratio"] is None else f"{r['ratio']:.2f}x",
                     r["target_text"] or "",
                     {True: "yes", False: "NO", None: ""}[r["met"]]))
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    lines = ["  ".join(c.ljust(w) if j == 0 else c.rjust(w)
                       for j, (c, w) in enumerate(zip(row, widths)))
             for row in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    lock = [("lock-step (h = 0.05 s)", "plant steps/s (median)",
             "vs per-run")]
    lock += [(r["name"], f"{r['throughput_per_s']:,.0f}",
              "-" if r["ratio"] is None else f"{r['ratio']:.2f}x")
             for r in report["results"]
             if r["name"].startswith("lock-step")]
    lock += [("experiments' chunks", "runs/s (median)", "vs per-run")]
    lock += [(r["name"], f"{r['throughput_per_s']:,.2f}",
              "-" if r["ratio"] is None else f"{r['ratio']:.2f}x")
             for r in report["results"] if r["name"].startswith("chunk")]
    w = [max(len(row[i]) for row in lock) for i in range(3)]
    lock_lines = ["  ".join(c.ljust(w[j]) if j == 0 else c.rjust(w[j])
                            for j, c in enumerate(row)) for row in lock]
    lock_lines.insert(1, "  ".join("-" * x for x in w))
    info = ", ".join(f"{k} {v}" for k, v in report["info"].items())
    return "\n".join([f"p3dx physics-plant bench "
                      f"({'quick' if report['quick'] else 'full'}); "
                      "x real time = simulated s / wall s", ""] + lines
                     + [""] + lock_lines + ["", info])


def main(argv=None):
    return script_main(argv, __doc__, measure, format_table)


if __name__ == "__main__":
    sys.exit(main())
