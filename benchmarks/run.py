"""zfl_analysis benchmark suite: one command, baselines measured in the same run.

    python benchmarks/run.py [--json] [--quick] [--no-anchor-venv] [--output FILE]

Measures, on this machine and in this process (the pyfuzzylite anchor runs in a
subprocess of its own venv, one after the other, never concurrently):

* single evaluation -- ``fmap.evaluate(D, phi_e)`` and ``fmap(X)`` with N = 1
  for Z-FL ("zfl") and type-1 ("fl1"), against PyIT2FLS ``T1TSK`` on the same
  153-rule base, called one point at a time;
* batch throughput -- ``fmap(X)`` on N = 1e5 random observations for both maps,
  against pyfuzzylite's vectorised TSK engine (built from the same TOML in
  ``benchmarks/.venv-fuzzylite``, created on demand: pyfuzzylite pins
  numpy < 2 and must never enter the project's environment);
* a 501-step closed loop on the circle -- ``zfl_analysis.run`` through the
  python-control interconnect path and the fused path, against python-control's
  own interconnect of a one-line controller and a simple discrete unicycle.

Every timing is timeit-style: warm-up, an inner loop long enough to swamp the
timer, several repeats; the median and the minimum of the repeats are
reported.  Ratios are baseline time / our time (so "25x" means 25 times faster
than the baseline).  The machine is noisy (2 cores): read the median, and the
minimum as the best case.  The exit status is 0 unless ``--strict`` is given
and a target is missed.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import timeit
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
ANCHOR_VENV = HERE / ".venv-fuzzylite"
ANCHOR_SCRIPT = HERE / "fuzzylite_anchor.py"

sys.path.insert(0, str(HERE))
import _table1  # noqa: E402
from _common import finish, result, time_per_call, unavailable  # noqa: E402

SCHEMA = "zfl-bench/1"
N_STEPS = 501
DT = 0.05


# ------------------------------------------------------------------ timing
class Config:
    def __init__(self, quick: bool):
        self.quick = quick
        self.repeat = 3 if quick else 7
        self.min_time = 0.01 if quick else 0.2     # seconds per repeat, inner loop
        self.warmup = 0.005 if quick else 0.1      # seconds of warm-up calls
        self.n_points = 16 if quick else 64        # distinct points cycled in single-eval loops
        self.n_batch = 10_000 if quick else 100_000
        self.batch_repeat = 3 if quick else 7
        self.loop_repeat = 1 if quick else 5
        self.anchor_repeat = 2 if quick else 5


def time_call(fn, cfg: Config, per_call_divisor: int = 1, min_time=None, repeat=None,
              warm=True):
    """Per-call seconds of ``fn`` with this run's settings (see ``time_per_call``)."""
    return time_per_call(fn, repeat=cfg.repeat if repeat is None else repeat,
                         min_time=cfg.min_time if min_time is None else min_time,
                         warmup=cfg.warmup, divisor=per_call_divisor, warm=warm)


# ----------------------------------------------------------------- results
# ------------------------------------------------------------ test inputs
def random_observations(n, seed):
    """(n, 2) observations (D [m], phi_e [rad]) spread over the universes."""
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(0.0, 2.6, n), rng.uniform(-np.pi, np.pi, n)])


def load_fuzzy_maps():
    """{"zfl": fmap, "fl1": fmap} or a reason why not."""
    try:
        import zfl_analysis
        fuzzy_map = zfl_analysis.fuzzy_map
    except Exception as exc:  # noqa: BLE001 -- report, never crash
        return None, f"zfl_analysis.fuzzy_map not available yet ({type(exc).__name__}: {exc})"
    try:
        return {"zfl": fuzzy_map("zfl"), "fl1": fuzzy_map("fl1")}, None
    except Exception as exc:  # noqa: BLE001
        return None, f"fuzzy_map() failed ({type(exc).__name__}: {exc})"


# -------------------------------------------------------- PyIT2FLS anchor
def build_pyit2fls(table):
    import pyit2fls as it2

    d_lo, d_hi = _table1.universe(table["D"])
    p_lo, p_hi = _table1.universe(table["phi"])
    sd = {k: it2.T1FS(np.linspace(d_lo, d_hi, 11), it2.tri_mf, [*t, 1.0]) for k, t in table["D"].items()}
    sp = {k: it2.T1FS(np.linspace(p_lo, p_hi, 11), it2.tri_mf, [*t, 1.0]) for k, t in table["phi"].items()}
    fls = it2.T1TSK()
    for name in ("D", "phi"):
        fls.add_input_variable(name)
    for name in ("v", "omega"):
        fls.add_output_variable(name)
    for d, p, tv, tw in table["rules"]:
        fls.add_rule([("D", sd[d]), ("phi", sp[p])],
                     [("v", lambda c=table["v"][tv]: c), ("omega", lambda c=table["omega"][tw]: c)])
    return fls


# ----------------------------------------------------- single evaluation
def bench_single(cfg, maps, maps_reason, table, checks):
    out = []
    X = random_observations(cfg.n_points, seed=1)
    pts = [(float(d), float(p)) for d, p in X]
    base = "pyit2fls T1TSK, 1 point"
    try:
        import pyit2fls

        fls = build_pyit2fls(table)
        ev_b = fls.evaluate
        deg = 180.0 / math.pi
        dicts = [{"D": min(max(d, 0.0), 2.5), "phi": p * deg} for d, p in pts]

        def loop_b():
            for dd in dicts:
                ev_b(dd, ())

        med, mn, ts = time_call(loop_b, cfg, len(dicts), min_time=min(cfg.min_time, 0.05))
        out.append(result(base, "single", median=med, minimum=mn, times=ts,
                          info={"pyit2fls_version": _dist_version("pyit2fls")}))
        ref_b = np.array([[fls.evaluate(dd, ())["v"], fls.evaluate(dd, ())["omega"]] for dd in dicts])
    except Exception as exc:  # noqa: BLE001
        out.append(unavailable(base, "single", f"{type(exc).__name__}: {exc}"))
        ref_b = None

    targets = {"zfl": {"max_us": 30.0, "min_ratio": 20.0}, "fl1": {"max_us": 10.0}}
    for key in ("zfl", "fl1"):
        for kind in ("evaluate", "N=1"):
            name = f"{key}.evaluate(D, phi_e)" if kind == "evaluate" else f"{key}(X), N=1"
            tgt = targets[key] if kind == "evaluate" else None
            if maps is None:
                out.append(unavailable(name, "single", maps_reason, baseline=base, target=tgt))
                continue
            fmap = maps[key]
            if kind == "evaluate":
                ev = fmap.evaluate

                def loop(ev=ev):
                    for d, p in pts:
                        ev(d, p)
            else:
                Xs = [np.array([[d, p]]) for d, p in pts]

                def loop(fmap=fmap, Xs=Xs):
                    for x in Xs:
                        fmap(x)
            med, mn, ts = time_call(loop, cfg, len(pts))
            out.append(result(name, "single", median=med, minimum=mn, times=ts,
                              baseline=base, target=tgt))
    if maps is not None and ref_b is not None:
        ours = np.array([maps["fl1"].evaluate(d, p) for d, p in pts], dtype=float)
        checks["fl1_vs_pyit2fls_max_abs_diff"] = float(np.max(np.abs(ours - ref_b)))
    return out


# --------------------------------------------------------- pyfuzzylite
def _venv_python(venv: Path) -> Path:
    return venv / ("Scripts/python.exe" if os.name == "nt" else "bin/python")


def ensure_anchor_venv(venv: Path = ANCHOR_VENV, log=print):
    """Return (python path, None) of a venv with pyfuzzylite, or (None, reason)."""
    py = _venv_python(venv)
    probe = [str(py), "-c", "import fuzzylite, numpy"]
    if py.exists() and subprocess.run(probe, capture_output=True).returncode == 0:
        return py, None
    try:
        if not py.exists():
            log(f"creating {venv} for the pyfuzzylite anchor ...")
            subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True,
                           capture_output=True, text=True, timeout=300)
        log("installing pyfuzzylite and numpy<2 into it ...")
        subprocess.run([str(py), "-m", "pip", "install", "--disable-pip-version-check", "-q",
                        "pyfuzzylite", "numpy<2"], check=True, capture_output=True, text=True,
                       timeout=900)
    except subprocess.CalledProcessError as exc:
        tail = (exc.stderr or exc.stdout or "").strip().splitlines()[-3:]
        return None, f"could not build {venv.name}: " + " | ".join(tail)
    except (OSError, subprocess.TimeoutExpired) as exc:
        return None, f"could not build {venv.name}: {type(exc).__name__}: {exc}"
    if subprocess.run(probe, capture_output=True).returncode != 0:
        return None, f"{venv.name} built but 'import fuzzylite' fails"
    return py, None


class AnchorServer:
    """fuzzylite_anchor.py running in its venv, timing one batch on request.

    Our batch timings are interleaved with the anchor's, one repeat each in
    turn, so both see the same state of this noisy shared machine (its speed
    drifts by 2x over minutes) and the ratio stays meaningful.
    """

    def __init__(self, py, X, cfg, workdir):
        self.xin = Path(workdir) / "batch.npy"
        self.yout = Path(workdir) / "fuzzylite_out.npy"
        np.save(self.xin, X)
        cmd = [str(py), str(ANCHOR_SCRIPT), "--batch", str(self.xin), "--out",
               str(self.yout), "--serve",
               "--single-points", "10" if cfg.quick else "50"]
        self.proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, text=True)
        self._expect("ready")

    def _expect(self, key):
        line = self.proc.stdout.readline()
        if not line:
            err = self.proc.stderr.read().strip().splitlines()[-3:]
            raise RuntimeError("anchor failed: " + " | ".join(err))
        msg = json.loads(line)
        if key not in msg:
            raise RuntimeError(f"anchor sent {msg!r}, expected {key!r}")
        return msg

    def time_batch(self):
        """Seconds of one anchor batch, timed inside its process."""
        self.proc.stdin.write("batch\n")
        self.proc.stdin.flush()
        return self._expect("t")["t"]

    def finish(self):
        """Stop timing; return (the anchor's JSON report, its outputs)."""
        out, err = self.proc.communicate("done\n", timeout=1800)
        if self.proc.returncode != 0:
            raise RuntimeError("anchor failed: " + " | ".join(err.strip().splitlines()[-3:]))
        return json.loads(out.strip().splitlines()[-1]), np.load(self.yout)


def bench_batch(cfg, maps, maps_reason, anchors, checks, use_anchor_venv, log):
    out = []
    X = random_observations(cfg.n_batch, seed=2)
    n = X.shape[0]
    base = f"pyfuzzylite TSK, N={n:.0e}"
    py, reason = None, "disabled (--no-anchor-venv)"
    if use_anchor_venv:
        py, reason = ensure_anchor_venv(log=log)
    tgt = {"min_throughput": 1e6, "min_ratio": 12.0}
    ours = {key: [] for key in ("zfl", "fl1")} if maps is not None else {}
    for key in ours:                                   # warm-up
        maps[key](X)
    anchor_times, info, Yf = [], None, None
    server = None
    if use_anchor_venv and py is not None:
        tmp = tempfile.TemporaryDirectory()
        try:
            server = AnchorServer(py, X, cfg, tmp.name)
        except Exception as exc:  # noqa: BLE001
            reason = f"{type(exc).__name__}: {exc}"
    try:
        for _ in range(cfg.batch_repeat):
            if server is not None:
                anchor_times.append(server.time_batch())
            for key, times in ours.items():
                fmap = maps[key]
                times.append(timeit.Timer(lambda fmap=fmap: fmap(X)).timeit(number=1))
        if server is not None:
            info, Yf = server.finish()
    except Exception as exc:  # noqa: BLE001
        reason, info = f"{type(exc).__name__}: {exc}", None
    finally:
        if server is not None:
            tmp.cleanup()
    if info is None:
        anchors["pyfuzzylite"] = {"available": False, "reason": reason}
        out.append(unavailable(base, "batch", reason, per_call_items=n, unit="obs"))
    else:
        out.append(result(base, "batch", median=statistics.median(anchor_times),
                          minimum=min(anchor_times), times=anchor_times,
                          per_call_items=n, unit="obs",
                          info={"timing": "interleaved with ours, one repeat each in turn"}))
        st = info["single"]["times_s"]
        out.append(result("pyfuzzylite TSK, 1 point (info)", "single",
                          median=statistics.median(st), minimum=min(st), times=st))
        anchors["pyfuzzylite"] = {"available": True, "venv": str(ANCHOR_VENV),
                                  **{k: info[k] for k in ("fuzzylite_version",
                                                          "numpy_version", "python",
                                                          "n_rules", "build_s")}}
        if maps is not None:
            d = np.abs(np.asarray(maps["fl1"](X), dtype=float) - Yf)
            k = np.unravel_index(np.nanargmax(d), d.shape)
            checks["fl1_vs_pyfuzzylite_max_abs_diff"] = float(np.nanmax(d))
            checks["fl1_vs_pyfuzzylite_worst_point"] = [float(X[k[0], 0]), float(X[k[0], 1])]
    for key in ("zfl", "fl1"):
        name = f"{key}(X), N={n:.0e}"
        if maps is None:
            out.append(unavailable(name, "batch", maps_reason, baseline=base, target=tgt))
            continue
        ts = ours[key]
        out.append(result(name, "batch", median=statistics.median(ts), minimum=min(ts),
                          times=ts, per_call_items=n, unit="obs", baseline=base,
                          target=tgt))
        out[-1]["paired"] = bool(anchor_times)     # see finish(): per-pair ratios
    return out


# ----------------------------------------- pyfuzzylite reads our .fis
FIS_SCRIPT = HERE / "fuzzylite_fis.py"


def check_fis_import(cfg, anchors, checks, use_anchor_venv, log):
    """pyfuzzylite's FisImporter on ``write_fis(fuzzy_map("fl1"))``: the
    largest difference of its outputs from our fl1 map's on random
    observations (a check, not a timing; docs/method.md §20)."""
    if not use_anchor_venv or not _venv_python(ANCHOR_VENV).exists():
        anchors["pyfuzzylite_fis"] = {"available": False, "reason": (
            "no benchmarks/.venv-fuzzylite" if use_anchor_venv
            else "disabled (--no-anchor-venv)")}
        return
    try:
        import zfl_analysis as zfl
        # inside the FIS's ranges: beyond them fuzzylite (as MATLAB)
        # evaluates the MFs where the value is, our FIS engine clips
        X = random_observations(200 if cfg.quick else 2000, seed=5)
        X[:, 0] = np.minimum(X[:, 0], 2.5)
        with tempfile.TemporaryDirectory() as tmp:
            fis, xin, yout = (Path(tmp) / n for n in ("t1.fis", "X.npy", "Y.npy"))
            zfl.fuzzy.write_fis(zfl.fuzzy_map("fl1"), fis)
            np.save(xin, np.column_stack([X[:, 0], np.degrees(X[:, 1])]))
            done = subprocess.run([str(_venv_python(ANCHOR_VENV)), str(FIS_SCRIPT),
                                   "--fis", str(fis), "--batch", str(xin),
                                   "--out", str(yout)], capture_output=True,
                                  text=True, timeout=600)
            if done.returncode != 0:
                tail = (done.stderr.strip().splitlines() or ["no message"])[-1]
                anchors["pyfuzzylite_fis"] = {"available": False, "reason": tail}
                return
            info = json.loads(done.stdout.strip().splitlines()[-1])
            Yf = np.load(yout)
        d = np.abs(zfl.fuzzy_map("fl1")(X) - Yf)
        anchors["pyfuzzylite_fis"] = {"available": True, **info}
        checks["fl1_fis_vs_pyfuzzylite_max_abs_diff"] = float(np.nanmax(d))
    except Exception as exc:  # noqa: BLE001 - an optional check must not sink the run
        log(f"pyfuzzylite .fis check: unavailable ({type(exc).__name__}: {exc})")
        anchors["pyfuzzylite_fis"] = {"available": False,
                                      "reason": f"{type(exc).__name__}: {exc}"}


# ------------------------------------------------------------ closed loop
def baseline_loop(n_steps=N_STEPS, dt=DT):
    """python-control's own interconnect: one-line controller, discrete unicycle."""
    import control as ct

    def upd(t, x, u, params):
        return np.array([x[0] + dt * u[0] * math.cos(x[2]),
                         x[1] + dt * u[0] * math.sin(x[2]),
                         x[2] + dt * u[1]])

    plant = ct.nlsys(upd, lambda t, x, u, params: x, inputs=("v", "omega"),
                     outputs=("x", "y", "theta"), states=("x", "y", "theta"), dt=dt, name="plant")
    ctrl = ct.nlsys(None, lambda t, x, u, params: np.array(
        [0.3, 2.0 * (math.atan2(u[1] - u[3], u[0] - u[2]) - u[4])]),
        inputs=("xr", "yr", "x", "y", "theta"), outputs=("v", "omega"), dt=dt, name="ctrl")
    loop = ct.interconnect([plant, ctrl], inplist=["ctrl.xr", "ctrl.yr"],
                           outlist=["plant.x", "plant.y", "plant.theta"], inputs=("xr", "yr"),
                           outputs=("x", "y", "theta"), name="baseline_loop")
    T = np.arange(n_steps) * dt
    R = np.vstack([np.cos(0.3 * T), np.sin(0.3 * T)])     # unit circle at 0.3 m/s
    x0 = np.array([0.0, -0.5, 0.0])
    return lambda: ct.input_output_response(loop, T, R, x0)


def bench_loop(cfg, log):
    out = []
    # quick (the suite's smoke run): 2 s of the circle (41 steps); only the
    # report's shape is checked there
    steps = 41 if cfg.quick else N_STEPS
    base = f"python-control interconnect, trivial ctrl, {steps} steps"
    try:
        fn = baseline_loop(n_steps=steps)
        resp = fn()                                        # doubles as the warm-up
        med, mn, ts = time_call(fn, cfg, min_time=0.0, repeat=cfg.loop_repeat, warm=False)
        out.append(result(base, "loop", median=med, minimum=mn, times=ts, per_call_items=N_STEPS,
                          unit="steps", info={"n_steps": int(np.size(resp.time))}))
    except Exception as exc:  # noqa: BLE001
        out.append(unavailable(base, "loop", f"{type(exc).__name__}: {exc}", unit="steps"))

    try:
        import zfl_analysis
        run = zfl_analysis.run
    except Exception as exc:  # noqa: BLE001
        reason = f"zfl_analysis.run not available yet ({type(exc).__name__}: {exc})"
        for key in ("zfl", "fl1"):
            for method in ("interconnect", "fused"):
                out.append(unavailable(f"run({key!r}, 'circle', method={method!r})", "loop", reason,
                                       baseline=base, unit="steps"))
        return out

    circle = zfl_analysis.scenario("circle", T=(steps - 1) * DT)
    for key in ("zfl", "fl1"):
        ctrl, how = key, "name"
        make = getattr(zfl_analysis, "controller", None)
        if callable(make):
            try:
                ctrl, how = make(key), "zfl_analysis.controller(name)"
            except Exception:  # noqa: BLE001 -- fall back to passing the name
                ctrl, how = key, "name"
        for method in ("interconnect", "fused"):
            name = f"run({key!r}, 'circle', method={method!r})"
            try:
                def fn(ctrl=ctrl, method=method):
                    return run(ctrl, circle, noise="none", seed=None, method=method)

                res = fn()                                 # doubles as the warm-up
                n_steps = int(np.size(res.response.time))
                med, mn, ts = time_call(fn, cfg, min_time=0.0, repeat=cfg.loop_repeat,
                                        warm=False)
                out.append(result(name, "loop", median=med, minimum=mn, times=ts,
                                  per_call_items=n_steps, unit="steps", baseline=base,
                                  info={"n_steps": n_steps, "controller_passed_as": how}))
            except Exception as exc:  # noqa: BLE001
                out.append(unavailable(name, "loop", f"{type(exc).__name__}: {exc}",
                                       baseline=base, unit="steps"))
    return out


# ------------------------------------------------------------ reporting
def _dist_version(dist):
    from importlib import metadata

    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return None


def machine_info():
    info = {
        "python": platform.python_version(),
        "implementation": platform.python_implementation(),
        "platform": platform.platform(),
        "numpy": np.__version__,
        "cpu_count": os.cpu_count(),
        "cpu_affinity": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None,
    }
    if hasattr(os, "getloadavg"):
        info["loadavg_1_5_15"] = [round(x, 2) for x in os.getloadavg()]
    info["threads_env"] = {k: os.environ[k] for k in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS",
                                                       "MKL_NUM_THREADS") if k in os.environ}
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                info["cpu_model"] = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    for dist in ("zfl_analysis", "control", "scipy", "pyit2fls", "simpful"):
        info[dist] = _dist_version(dist)
    try:
        info["git_commit"] = subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short", "HEAD"],
                                            capture_output=True, text=True).stdout.strip() or None
    except OSError:
        info["git_commit"] = None
    return info


def _fmt_us(x):
    if x is None:
        return "-"
    return f"{x:,.1f}" if x < 1e4 else f"{x:,.0f}"


def _fmt_tp(r):
    x = r["throughput_per_s"]
    return "-" if x is None else f"{x:.3g} {r['throughput_unit']}"


def format_table(report):
    rows = [("name", "median us", "min us", "throughput", "vs baseline", "target", "met?")]
    for r in report["results"]:
        met = {True: "yes", False: "NO", None: "?" if r["target"] else ""}[r["met"]]
        ratio = "-" if r["ratio"] is None else f"{r['ratio']:.3g}x"
        if not r["available"]:
            rows.append((r["name"], "n/a", "", "", "", r["target_text"] or "", "?" if r["target"] else ""))
            continue
        rows.append((r["name"], _fmt_us(r["median_us"]), _fmt_us(r["min_us"]), _fmt_tp(r), ratio,
                     r["target_text"] or "", met))
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    lines = []
    for i, row in enumerate(rows):
        lines.append("  ".join(c.ljust(w) if j == 0 else c.rjust(w)
                               for j, (c, w) in enumerate(zip(row, widths))))
        if i == 0:
            lines.append("  ".join("-" * w for w in widths))
    m = report["machine"]
    head = (f"zfl_analysis bench ({'quick' if report['quick'] else 'full'}) -- python {m['python']}, "
            f"numpy {m['numpy']}, {m['cpu_count']} cpus ({m.get('cpu_model', '?')}), "
            f"load avg {m.get('loadavg_at_start')} -> {m.get('loadavg_1_5_15')}")
    notes = []
    for r in report["results"]:
        if not r["available"]:
            notes.append(f"  {r['name']}: unavailable -- {r['reason']}")
    for k, v in report["checks"].items():
        notes.append(f"  check {k}: {v}")
    for k, a in report["anchors"].items():
        if a.get("available"):
            notes.append(f"  anchor {k}: " + ", ".join(f"{kk}={vv}" for kk, vv in a.items()
                                                     if kk != "available"))
    s = report["summary"]
    tail = f"targets: {s['met']} met, {len(s['unmet'])} missed, {len(s['unknown'])} not measurable"
    return "\n".join([head, "ratio = baseline median / our median", ""] + lines + [""] + notes + [tail])


def summarize(results):
    with_t = [r for r in results if r["target"]]
    return {
        "targets": len(with_t),
        "met": sum(r["met"] is True for r in with_t),
        "unmet": [r["name"] for r in with_t if r["met"] is False],
        "unknown": [r["name"] for r in with_t if r["met"] is None],
    }


#: Optional parts, each a module of this folder with ``measure(quick)``.
EXTRA_PARTS = {
    "type2": "bench_type2",       # fl2 vs PyIT2FLS IT2TSK (KM)
    "nmpc": "bench_nmpc",         # CasADi solve times per solver
    "physics": "bench_p3dx",      # MuJoCo plant real-time factor
    "reproduce": "bench_reproduce",   # the paper grid wall time
    "batch": "bench_batch",       # run_batch: 1,000-seed Monte Carlo, throughput, memory
    "tuning": "bench_tune",       # zfl.tune: 2,000 runs over four scenarios
    "robustness": "bench_robustness",  # the robustness grid, extrapolated
}
PARTS = ("fuzzy",) + tuple(EXTRA_PARTS)


def _reproduce_record(rep):
    """The paper-grid report as one record of this suite's schema."""
    wall = rep["wall_s"]
    r = result(f"paper grid: {rep['runs']} runs, {rep['jobs']} jobs",
               "reproduce", median=wall, minimum=wall, times=[wall],
               per_call_items=rep["runs"], unit="runs",
               target={"max_us": rep["target_s"] * 1e6},
               info={k: rep[k] for k in ("grid", "sequential_s", "speedup",
                                          "parallel_equals_sequential",
                                          "ms_per_run_by_controller")
                     if k in rep})
    records = [r]
    job = rep.get("job")
    if job:
        wall = job["wall_s"]
        records.append(result(
            f"{job['command']}: {sum(job['runs'].values())} runs, tables, "
            f"figures", "reproduce", median=wall, minimum=wall,
            times=[wall], per_call_items=1, unit="jobs",
            target={"max_us": job["target_s"] * 1e6},
            info={k: job[k] for k in ("cpu_s", "parts_wall_s", "parts_cpu_s",
                                      "run_cpu_s_by_controller", "loadavg")}))
    return records


def run_extra(part, quick, log):
    """Records of one optional part; unavailable records if it fails."""
    import importlib

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    try:
        module = importlib.import_module(EXTRA_PARTS[part])
        rep = module.measure(quick=quick)
    except Exception as exc:  # a missing optional piece must not sink the suite
        log(f"{part}: unavailable ({type(exc).__name__}: {exc})")
        return [unavailable(part, part, f"{type(exc).__name__}: {exc}")]
    finally:
        sys.path.pop(0)
    if part == "reproduce":
        return _reproduce_record(rep)
    return list(rep.get("results", []))


def run_all(quick=False, use_anchor_venv=True, log=print, parts=PARTS):
    cfg = Config(quick)
    load_before = [round(x, 2) for x in os.getloadavg()] if hasattr(os, "getloadavg") else None
    table = _table1.read_table()
    maps, reason = load_fuzzy_maps()
    anchors = {}
    checks = {}
    results = []
    if "fuzzy" in parts:
        log("single evaluation ...")
        results += bench_single(cfg, maps, reason, table, checks)
        anchors["pyit2fls"] = {"available": any(r["name"].startswith("pyit2fls") and r["available"]
                                                for r in results),
                               "pyit2fls_version": _dist_version("pyit2fls")}
        log("batch throughput ...")
        results += bench_batch(cfg, maps, reason, anchors, checks, use_anchor_venv, log)
        log("pyfuzzylite reads our .fis ...")
        check_fis_import(cfg, anchors, checks, use_anchor_venv, log)
        log("closed loop ...")
        results += bench_loop(cfg, log)
    for part in EXTRA_PARTS:
        if part in parts:
            log(f"{part} ...")
            results += run_extra(part, quick, log)
    order = {"single": 0, "batch": 1, "loop": 2}
    results.sort(key=lambda r: order.get(r["group"], 3))      # stable within a group
    finish(results)
    machine = machine_info()
    machine["loadavg_at_start"] = load_before     # others' load on a shared box skews timings
    return {
        "schema": SCHEMA,
        "quick": quick,
        "machine": machine,
        "results": results,
        "anchors": anchors,
        "checks": checks,
        "summary": summarize(results),
    }


def main(argv=None):
    ap = argparse.ArgumentParser(prog="benchmarks/run.py", description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    ap.add_argument("--quick", action="store_true", help="small sizes and few repeats (smoke run)")
    ap.add_argument("--no-anchor-venv", action="store_true",
                    help="do not build/use benchmarks/.venv-fuzzylite (pyfuzzylite anchor off)")
    ap.add_argument("--output", help="also write the JSON report to this file")
    ap.add_argument("--strict", action="store_true", help="exit 1 if a measurable target is missed")
    ap.add_argument("--only", default=",".join(PARTS),
                    help="comma-separated parts to run (default all): " + ", ".join(PARTS))
    args = ap.parse_args(argv)
    parts = tuple(p.strip() for p in args.only.split(",") if p.strip())
    bad = [p for p in parts if p not in PARTS]
    if bad:
        ap.error(f"unknown part(s) {bad}; choose from {', '.join(PARTS)}")

    def log(msg):
        print(msg, file=sys.stderr, flush=True)

    report = run_all(quick=args.quick, use_anchor_venv=not args.no_anchor_venv, log=log,
                     parts=parts)
    text = json.dumps(report, indent=2)
    if args.output:
        Path(args.output).write_text(text + "\n")
    print(text if args.json else format_table(report))
    return 1 if args.strict and report["summary"]["unmet"] else 0


if __name__ == "__main__":
    sys.exit(main())
