"""Reproduce the paper: the experiment grid, its tables, statistics, claims, figures.

``zfl-analysis reproduce`` is :func:`reproduce`. It runs three grids of
:func:`zfl_analysis.run`, each a list of :class:`Task`:

- ``"sim"`` — the paper's Sec. IV: h = 0.05 s, start heading -pi, every
  controller with its defaults; noise-free once (seed 0) and each noise
  level with seeds ``0 .. seeds - 1``. Written to ``metrics.csv``.
- ``"real_robot"`` — a kinematic stand-in for Sec. V: the same grid with
  h = 1 s and start heading 0 (``zfl.scenario(name, real_robot=True)``),
  ``omega_max="rpm"`` for every controller that takes it (the only reading
  under which the fuzzy controllers drive at h = 1 s, docs/method.md §3)
  and the Kanayama gains method.md §11 gives for h = 1 s. Written to
  ``metrics_real_robot.csv``. The physics plant (issue 6) replaces it.
- ``"omega_rpm"`` — the omega_max ablation: every controller that takes
  ``omega_max``, noise-free, with the paper's literal 6 rpm. Written to
  ``metrics_omega_rpm.csv`` and compared with ``"sim"`` in
  ``omega_max_ablation.md``.

Every task is a pure function of its fields: the controller, the plant and
the noise are built inside :func:`run_task` from names and the seed, so a
result does not depend on which worker ran it or in which order. The grid
runs in-process, on local processes (``jobs``), or on any
:class:`concurrent.futures.Executor` — e.g. a Dask cluster's
``Client.get_executor()`` (``scheduler=``). Nothing is cached: every call
runs every task.

Besides the paper's metrics, every run records four transient metrics of
the X and Y errors (the paper's "overshoot and steady-state error of X(t)
and Y(t)", which it never defines; :func:`transient_metrics` gives our
reading).
"""
from concurrent.futures import as_completed
from dataclasses import dataclass
import csv
import inspect
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

from .metrics import METRIC_UNITS, PAPER_METRICS
from .noise import NOISE_LEVELS
from .scenarios import SCENARIOS

__all__ = ["PAPER_CONTROLLERS", "EXTRA_CONTROLLERS", "DISPLAY_NAMES",
           "CONFIGS", "Task", "TaskResult", "build_tasks", "run_task",
           "run_grid", "transient_metrics", "reproduce", "rows_of",
           "default_controllers", "Progress", "CSV_HEADER", "QUICK",
           "dask_executor"]

#: The paper's four controllers, in its order (Z-FL, FL, FL-Type 2, FL-PID).
PAPER_CONTROLLERS = ("zfl", "fl1", "fl2", "flpid")
#: Controllers the paper did not compare (drawn as marked extras).
EXTRA_CONTROLLERS = ("nmpc", "kanayama", "purepursuit")
#: Names in figures and tables.
DISPLAY_NAMES = {"zfl": "Z-FL", "fl1": "FL", "fl2": "FL-Type 2",
                 "flpid": "FL-PID", "nmpc": "NMPC", "kanayama": "Kanayama",
                 "purepursuit": "pure pursuit"}
#: Header of the long-form metric tables.
CSV_HEADER = ("scenario", "controller", "noise", "seed", "metric", "value")
#: ``--quick``: scenarios and seeds.
QUICK = {"scenarios": ("line", "circle"), "seeds": 2}

#: Units of the transient metrics of :func:`transient_metrics`.
TRANSIENT_UNITS = {"overshoot_x": "m", "overshoot_y": "m",
                   "sse_x": "m", "sse_y": "m"}
#: Units of the speed-over-ground metrics of :func:`ground_speed_metrics`.
GROUND_UNITS = {"mean_v_ground": "m/s", "std_v_ground": "m/s",
                "TV_v_ground": "m/s"}
#: Units of every metric written to the tables.
UNITS = {**METRIC_UNITS, **TRANSIENT_UNITS, **GROUND_UNITS}
#: Fraction of the run, at its end, over which steady-state error is taken.
STEADY_WINDOW = 0.2
#: Fraction of the run, at its start, holding the initial error peak.
INITIAL_WINDOW = 0.25

#: Kanayama gains for h = 1 s (docs/method.md §11).
_REAL_ROBOT_KANAYAMA = {"K_x": 0.5, "K_y": 4.0, "K_theta": 4.0}

#: The grids (see the module docstring): run options, whether the option
#: ``omega_max="rpm"`` applies, noise levels, controllers restricted to
#: those taking omega_max.
CONFIGS = {
    "sim": {"real_robot": False, "omega_max": None,
            "noises": tuple(NOISE_LEVELS), "needs_omega_max": False,
            "csv": "metrics.csv",
            "title": "Sec. IV: h = 0.05 s, kinematic unicycle"},
    "real_robot": {"real_robot": True, "omega_max": "rpm",
                   "noises": tuple(NOISE_LEVELS), "needs_omega_max": False,
                   "csv": "metrics_real_robot.csv",
                   "title": "Sec. V stand-in: h = 1 s, start heading 0, "
                            "omega_max = 6 rpm, kinematic unicycle"},
    "omega_rpm": {"real_robot": False, "omega_max": "rpm",
                  "noises": ("none",), "needs_omega_max": True,
                  "csv": "metrics_omega_rpm.csv",
                  "title": "ablation: h = 0.05 s, omega_max = 6 rpm"},
}

#: Relative cost of a step, for submitting the slow tasks first.
_STEP_COST = {"nmpc": 40.0, "flpid": 2.0, "zfl": 1.5}


# ------------------------------------------------------------- controllers
def display_name(name):
    """The paper's name of a controller (its registry name otherwise)."""
    return DISPLAY_NAMES.get(name, name)


def default_controllers(available=None):
    """Registered controllers: the paper's four first, then the others."""
    from .systems.controllers import available_controllers

    available = list(available or available_controllers())
    return ([c for c in PAPER_CONTROLLERS if c in available]
            + [c for c in available if c not in PAPER_CONTROLLERS])


def is_extra(name):
    """True for a controller the paper did not compare."""
    return name not in PAPER_CONTROLLERS


def accepts_option(controller, option):
    """True if `controller`'s factory takes keyword `option`."""
    from .systems import controllers as registry

    factory = getattr(registry, "_FACTORIES", {}).get(controller)
    if factory is None:
        return False
    try:
        params = inspect.signature(factory).parameters
    except (TypeError, ValueError):
        return False
    return option in params or any(
        p.kind is inspect.Parameter.VAR_KEYWORD for p in params.values())


def config_options(config, controller):
    """The ``zfl.run`` keyword options of `controller` in grid `config`."""
    spec = CONFIGS[config]
    options = {}
    if spec["real_robot"]:
        options["real_robot"] = True
        if controller == "kanayama":
            options.update(_REAL_ROBOT_KANAYAMA)
    if spec["omega_max"] is not None and accepts_option(controller,
                                                        "omega_max"):
        options["omega_max"] = spec["omega_max"]
    return options


# ------------------------------------------------------------------ tasks
@dataclass(frozen=True)
class Task:
    """One run of a grid: everything :func:`run_task` needs, by value.

    Attributes
    ----------
    config : str
        Grid name (a key of :data:`CONFIGS`).
    controller, scenario, noise : str
    seed : int
    keep : bool
        Return the full :class:`~zfl_analysis.RunResult` (for figures),
        not only its metrics.
    extra : tuple of (str, object)
        Further ``zfl.run`` options, sorted by name (e.g. a plant name).
    """

    config: str
    controller: str
    scenario: str
    noise: str
    seed: int
    keep: bool = False
    extra: tuple = ()

    @property
    def label(self):
        return (f"{self.config} {self.controller} {self.scenario} "
                f"{self.noise} seed {self.seed}")

    def options(self):
        return {**config_options(self.config, self.controller),
                **dict(self.extra)}


@dataclass(frozen=True, eq=False)
class TaskResult:
    """What :func:`run_task` returns.

    Attributes
    ----------
    task : Task
    metrics : dict of str -> float
        Tracking metrics (paper, smoothness, transient), in a fixed order.
    statistics : dict of str -> float
        Other numbers the controller reports (e.g. solver statistics);
        they may depend on the machine's timing.
    result : RunResult or None
        The run itself when ``task.keep``.
    seconds : float
        Wall time of the run on its worker.
    worker : str
        ``host:pid`` of the worker (for the record; results never depend
        on it).
    """

    task: Task
    metrics: dict
    statistics: dict
    result: object = None
    seconds: float = 0.0
    worker: str = ""


def transient_metrics(t, x_err, y_err, steady_window=STEADY_WINDOW,
                      initial_window=INITIAL_WINDOW):
    """Overshoot and steady-state error of the X and Y errors (our reading).

    The paper compares "minimum overshoot and steady state error of X(t)
    and Y(t) displacement errors" without defining them. For each error
    signal ``e`` (``X_e = xr - x``, ``Y_e = yr - y``):

    - **overshoot** ``overshoot_x``, ``overshoot_y`` (m): with ``k*`` the
      sample of the largest ``|e|`` in the first `initial_window` of the
      run (the initial error) and ``s = sign(e[k*])``, the largest swing
      past zero afterwards, ``max(0, max_{k > k*} -s e_k)``;
    - **steady-state error** ``sse_x``, ``sse_y`` (m): the mean of ``|e|``
      over the last `steady_window` of the run.

    Parameters
    ----------
    t : array_like, shape (H,)
    x_err, y_err : array_like, shape (H,)
    steady_window, initial_window : float in (0, 1]

    Returns
    -------
    dict of str -> float
    """
    t = np.asarray(t, dtype=float)
    T = t[-1] - t[0]
    out = {}
    for axis, e in (("x", np.asarray(x_err, float)),
                    ("y", np.asarray(y_err, float))):
        first = t <= t[0] + initial_window * T
        k = int(np.argmax(np.abs(np.where(first, e, 0.0))))
        s = np.sign(e[k])
        after = -s * e[k + 1:]
        out[f"overshoot_{axis}"] = (float(max(0.0, after.max()))
                                    if after.size and s != 0 else 0.0)
        last = t >= t[-1] - steady_window * T
        out[f"sse_{axis}"] = float(np.mean(np.abs(e[last])))
    return out


def ground_speed(t, x, y):
    """Speed over ground ``|p_{k+1} - p_k| / (t_{k+1} - t_k)``, m/s.

    What the robot did, whatever it was told: the commanded ``v`` of an
    unbounded controller (FL-PID) can exceed what the wheels deliver
    (clipped at 12 rad/s), and noise changes the achieved speed. One value
    per step (H - 1 values); plant-agnostic.
    """
    t, x, y = (np.asarray(a, dtype=float) for a in (t, x, y))
    return np.hypot(np.diff(x), np.diff(y)) / np.diff(t)


def ground_speed_metrics(t, x, y):
    """Mean, standard deviation and total variation of :func:`ground_speed`.

    Returns
    -------
    dict
        ``mean_v_ground``, ``std_v_ground`` (population), ``TV_v_ground``
        (``sum |Δ speed|``), all m/s.
    """
    v = ground_speed(t, x, y)
    return {"mean_v_ground": float(np.mean(v)),
            "std_v_ground": float(np.std(v)),
            "TV_v_ground": float(np.sum(np.abs(np.diff(v))))}


def _host():
    import socket
    return f"{socket.gethostname()}:{os.getpid()}"


def run_task(task):
    """Run one :class:`Task` (a top-level function, so executors can ship it).

    Returns
    -------
    TaskResult
    """
    from .experiment import run

    start = time.perf_counter()
    res = run(task.controller, task.scenario, noise=task.noise,
              seed=task.seed, **task.options())
    t = res.response.time
    x_err = res.signal("xr") - res.signal("x")
    y_err = res.signal("yr") - res.signal("y")
    metrics, statistics = {}, {}
    for key, value in res.metrics.items():
        (metrics if key in UNITS else statistics)[key] = float(value)
    metrics.update(transient_metrics(t, x_err, y_err))
    metrics.update(ground_speed_metrics(t, res.signal("x"), res.signal("y")))
    return TaskResult(task, metrics, statistics,
                      res if task.keep else None,
                      time.perf_counter() - start, _host())


def build_tasks(controllers, scenarios, seeds, config="sim", keep=None,
                extra=None):
    """The tasks of one grid, in the order of the tables.

    Parameters
    ----------
    controllers, scenarios : sequence of str
    seeds : int
        Seeds ``0 .. seeds - 1`` of every noisy level; noise-free runs use
        seed 0 only (they are deterministic).
    config : str
        A key of :data:`CONFIGS`.
    keep : callable, optional
        ``keep(task) -> bool``: return the full run (default: the
        noise-free runs of ``"sim"``, for Figs. 8-12).
    extra : mapping, optional
        Further ``zfl.run`` options for every task.

    Returns
    -------
    list of Task
        Ordered by scenario, controller, noise level, seed.
    """
    spec = CONFIGS[config]
    if spec["needs_omega_max"]:
        controllers = [c for c in controllers
                       if accepts_option(c, "omega_max")]
    extra = tuple(sorted((extra or {}).items()))
    tasks = []
    for s in scenarios:
        for c in controllers:
            for noise in spec["noises"]:
                for seed in ([0] if NOISE_LEVELS[noise] == 0
                             else range(seeds)):
                    task = Task(config, c, s, noise, int(seed), extra=extra)
                    wanted = (keep(task) if keep else
                              (config == "sim" and NOISE_LEVELS[noise] == 0))
                    tasks.append(Task(config, c, s, noise, int(seed),
                                      bool(wanted), extra))
    return tasks


def _cost(task):
    from .scenarios import scenario
    sc = scenario(task.scenario, real_robot=CONFIGS[task.config]["real_robot"])
    return sc.H * _STEP_COST.get(task.controller, 1.0)


# --------------------------------------------------------------- progress
class Progress:
    """A progress bar on a terminal, a few plain lines elsewhere.

    Parameters
    ----------
    total : int
    stream : file, default sys.stderr
    label : str
    enabled : bool, optional
        Default: draw the bar when `stream` is a terminal; otherwise print
        a line at every tenth of the total (logs stay short).
    """

    def __init__(self, total, stream=None, label="runs", enabled=None):
        self.total, self.done, self.label = total, 0, label
        self.stream = sys.stderr if stream is None else stream
        isatty = getattr(self.stream, "isatty", lambda: False)()
        self.bar = isatty if enabled is None else enabled
        self.start = time.perf_counter()
        self._last_draw = 0.0
        self._next_line = 0

    def update(self, n=1, what=""):
        self.done += n
        now = time.perf_counter()
        elapsed = now - self.start
        rate = self.done / elapsed if elapsed > 0 else 0.0
        eta = (self.total - self.done) / rate if rate > 0 else math.inf
        if self.bar:
            if now - self._last_draw < 0.1 and self.done < self.total:
                return
            self._last_draw = now
            width = 28
            fill = int(width * self.done / max(self.total, 1))
            line = (f"\r{self.label} [{'#' * fill}{'.' * (width - fill)}] "
                    f"{self.done}/{self.total} {elapsed:5.1f} s "
                    f"{rate:5.1f}/s ETA {eta:4.0f} s  {what[:40]:<40}")
            self.stream.write(line)
            if self.done >= self.total:
                self.stream.write("\n")
            self.stream.flush()
        elif self.done >= self._next_line or self.done >= self.total:
            self.stream.write(
                f"[{self.done}/{self.total}] {self.label}: {elapsed:.1f} s, "
                f"{rate:.1f}/s{', last ' + what if what else ''}\n")
            self.stream.flush()
            self._next_line = self.done + max(1, self.total // 10)

    def message(self, text):
        if self.bar:
            self.stream.write("\r" + " " * 110 + "\r")
        self.stream.write(text + "\n")
        self.stream.flush()


# ------------------------------------------------------------------- grid
def dask_executor(address):
    """``(client, executor)`` of the Dask scheduler at `address`.

    Raises
    ------
    ImportError
        If ``dask.distributed`` is not installed (``pip install
        "zfl_analysis[dask]"``).
    """
    try:
        from distributed import Client
    except ImportError as exc:
        raise ImportError(
            "--scheduler needs dask.distributed: pip install "
            "'zfl_analysis[dask]'") from exc
    client = Client(address, timeout=30)
    return client, client.get_executor()


def run_grid(tasks, executor=None, jobs=1, progress=None):
    """Run every task; results in the order of `tasks`.

    Parameters
    ----------
    tasks : sequence of Task
    executor : concurrent.futures.Executor, optional
        Where to run (it is not shut down). Default: `jobs` local
        processes, or in this process when ``jobs == 1``.
    jobs : int, default 1
    progress : Progress, optional

    Returns
    -------
    list of TaskResult

    Raises
    ------
    RuntimeError
        If a run fails; the message names the task (the remaining tasks
        are cancelled).
    """
    tasks = list(tasks)
    results = [None] * len(tasks)
    own = None
    if executor is None and jobs > 1 and len(tasks) > 1:
        from concurrent.futures import ProcessPoolExecutor
        own = executor = ProcessPoolExecutor(max_workers=jobs)
    try:
        if executor is None:
            for i, task in enumerate(tasks):
                results[i] = _checked_run(task)
                if progress:
                    progress.update(1, task.label)
            return results
        # Slowest first, so the last tasks to finish are short ones.
        order = sorted(range(len(tasks)), key=lambda i: -_cost(tasks[i]))
        futures = {executor.submit(run_task, tasks[i]): i for i in order}
        try:
            for fut in as_completed(futures):
                i = futures[fut]
                try:
                    results[i] = fut.result()
                except Exception as exc:
                    raise RuntimeError(
                        f"run {tasks[i].label} failed: "
                        f"{type(exc).__name__}: {exc}") from exc
                if progress:
                    progress.update(1, tasks[i].label)
        except BaseException:
            for fut in futures:
                fut.cancel()
            raise
        return results
    finally:
        if own is not None:
            own.shutdown(wait=True, cancel_futures=True)


def _checked_run(task):
    try:
        return run_task(task)
    except Exception as exc:
        raise RuntimeError(f"run {task.label} failed: "
                           f"{type(exc).__name__}: {exc}") from exc


def rows_of(results):
    """Long-form metric rows of task results, in task order."""
    return [{"scenario": r.task.scenario, "controller": r.task.controller,
             "noise": r.task.noise, "seed": r.task.seed, "metric": m,
             "value": v}
            for r in results for m, v in r.metrics.items()]


# ----------------------------------------------------------------- writing
def write_metrics_csv(path, rows):
    """Long-form table; values as ``repr`` of the float (round-trips)."""
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(CSV_HEADER)
        for r in rows:
            w.writerow([r["scenario"], r["controller"], r["noise"],
                        r["seed"], r["metric"], repr(float(r["value"]))])
    return Path(path)


def read_metrics_csv(path):
    """Rows of a table written by :func:`write_metrics_csv` (values float)."""
    with open(path, newline="", encoding="utf-8") as fh:
        return [{**r, "seed": int(r["seed"]), "value": float(r["value"])}
                for r in csv.DictReader(fh)]


def write_run_statistics(path, results):
    keys = list(dict.fromkeys(k for r in results for k in r.statistics))
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(["config", "scenario", "controller", "noise", "seed"]
                   + keys)
        for r in results:
            if r.statistics:
                t = r.task
                w.writerow([t.config, t.scenario, t.controller, t.noise,
                            t.seed] + [repr(r.statistics.get(k, math.nan))
                                       for k in keys])
    return Path(path)


def _fmt(value, digits=3):
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "–"
    if isinstance(value, float) and math.isinf(value):
        return "∞" if value > 0 else "−∞"
    if value == 0:
        return "0"
    mag = abs(value)
    if mag >= 1000 or mag < 1e-3:
        return f"{value:.{digits}g}"
    decimals = max(0, digits - 1 - int(math.floor(math.log10(mag))))
    return f"{value:.{decimals}f}"


def _ordered_metrics(rows):
    names = list(dict.fromkeys(r["metric"] for r in rows))
    first = [m for m in PAPER_METRICS if m in names]
    return first + [m for m in names if m not in first]


def write_summary_md(path, rows, controllers, scenarios, title, seeds):
    """Mean ± 95 % CI over seeds per scenario × controller × noise × metric."""
    from .statistics import mean_ci

    values = {}
    for r in rows:
        values.setdefault((r["scenario"], r["controller"], r["noise"],
                           r["metric"]), []).append(float(r["value"]))
    metrics = _ordered_metrics(rows)
    noises = [n for n in NOISE_LEVELS if any(r["noise"] == n for r in rows)]
    lines = [f"# Metric summary — {title}", "",
             "Mean ± half-width of the 95 % Student-t confidence interval "
             f"of the mean over seeds (noise-free: one deterministic run; "
             f"noisy: {seeds} seeds, 0…{seeds - 1}). Lower is better for "
             "every error metric. Columns: the paper's four controllers, "
             "then the extras (marked †, not in the paper). Metrics and "
             "units: see the end of the file; `overshoot_*`, `sse_*` are "
             "our reading of the paper's undefined \"overshoot\" and "
             "\"steady-state error\" (`zfl_analysis.reproduce."
             "transient_metrics`).", ""]
    heads = [display_name(c) + ("†" if is_extra(c) else "")
             for c in controllers]
    for noise in noises:
        delta = NOISE_LEVELS[noise]
        lines += [f"## Noise {noise} (δ = {delta:g} rad/s)", ""]
        for s in scenarios:
            lines += [f"### {s} — noise {noise}", "",
                      "| metric | unit | " + " | ".join(heads) + " |",
                      "|---|---|" + "---:|" * len(heads)]
            for m in metrics:
                cells = []
                for c in controllers:
                    v = values.get((s, c, noise, m))
                    if not v:
                        cells.append("–")
                        continue
                    mean, half = mean_ci(v)
                    cells.append(_fmt(mean) if len(v) == 1 or
                                 math.isnan(half)
                                 else f"{_fmt(mean)} ± {_fmt(half, 2)}")
                lines.append(f"| {m} | {UNITS.get(m, '')} | "
                             + " | ".join(cells) + " |")
            lines.append("")
    lines += ["## Metrics", "",
              "IAE_xy = ∫(|X_e|+|Y_e|)dt, IAE_D = ∫D dt (eqs. 18–19, "
              "trapezoidal); MAE_xy = max(max|X_e|, max|Y_e|), max_D = "
              "max D (eqs. 20–21); RMSE_D = √(mean D²) (eq. 22); mean_v, "
              "std_v: mean and standard deviation of the commanded speed; "
              "TV_v, TV_omega: total variation Σ|Δv|, Σ|Δω|; std_omega; "
              "overshoot_x/y: largest swing of X_e/Y_e past zero after the "
              "initial error; sse_x/y: mean |X_e|/|Y_e| over the last 20 % "
              "of the run; *_v_ground: the same statistics of the speed over "
              "ground |Δp|/h the robot achieved (the commanded v of FL-PID, "
              "which has no bound, exceeds what the clipped wheels deliver).",
              ""]
    Path(path).write_text("\n".join(lines), encoding="utf-8")
    return Path(path)


STATISTICS_HEADER = ("scenario", "noise", "metric", "a", "b", "group", "n",
                     "mean_a", "mean_b", "mean_diff", "rel_diff", "ci_low",
                     "ci_high", "wilcoxon", "p", "p_holm", "rank_biserial",
                     "cohen_dz", "a_lower")


def write_statistics(csv_path, md_path, comparisons, title, seeds):
    """All paired comparisons (CSV) and the paper metrics' ones (Markdown)."""
    with open(csv_path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(STATISTICS_HEADER)
        for c in comparisons:
            w.writerow([c[k] if isinstance(c[k], (str, int)) else repr(c[k])
                        for k in STATISTICS_HEADER])
    rivals = list(dict.fromkeys(c["b"] for c in comparisons))
    heads = [display_name(b) + ("†" if is_extra(b) else "") for b in rivals]
    lines = [f"# Paired tests: Z-FL against every other controller — {title}",
             "",
             f"Per scenario, noise level and metric: Z-FL and the rival on "
             f"the same {seeds} seeds (same noise realisation). Cell: "
             "relative difference of the means `mean(Z-FL)/mean(rival) − 1` "
             "(negative: Z-FL lower, i.e. better for an error metric), the "
             "Holm-adjusted two-sided Wilcoxon signed-rank p-value, and the "
             "matched-pairs rank-biserial correlation r (−1: Z-FL lower on "
             "every seed). **Bold**: Holm p < 0.05. Holm families: the "
             "paper's baselines (FL, FL-Type 2, FL-PID) of one cell, and "
             "separately the extras (†). Exact 10-seed minimum p is "
             "0.00195. All comparisons and all metrics, with bootstrap "
             "95 % CIs of the mean difference and Cohen's d_z, are in "
             "`statistics.csv`.", ""]
    for noise in ("low", "high"):
        cells = [c for c in comparisons if c["noise"] == noise]
        if not cells:
            continue
        lines += [f"## Noise {noise}", ""]
        for s in dict.fromkeys(c["scenario"] for c in cells):
            lines += [f"### {s} — noise {noise}", "",
                      "| metric | " + " | ".join(heads) + " |",
                      "|---|" + "---:|" * len(heads)]
            metrics = [m for m in PAPER_METRICS + ("overshoot_x",
                       "overshoot_y", "sse_x", "sse_y", "mean_v_ground",
                       "std_v_ground", "TV_v_ground")
                       if any(c["metric"] == m and c["scenario"] == s
                              for c in cells)]
            for m in metrics:
                row = []
                for b in rivals:
                    c = next((c for c in cells if c["scenario"] == s and
                              c["metric"] == m and c["b"] == b), None)
                    if c is None:
                        row.append("–")
                        continue
                    txt = (f"{100 * c['rel_diff']:+.0f} % (p={c['p_holm']:.3g}"
                           f", r={c['rank_biserial']:+.2f})")
                    row.append(f"**{txt}**" if c["p_holm"] < 0.05 else txt)
                lines.append(f"| {m} | " + " | ".join(row) + " |")
            lines.append("")
    Path(md_path).write_text("\n".join(lines), encoding="utf-8")
    return Path(csv_path), Path(md_path)


# -------------------------------------------------------------- ablation
def steady_speed_bound(kappa, omega_max, P=1.0, F=0.5):
    """``v_ss <= P F omega_max / (omega_max + kappa F)`` (method.md §3)."""
    kappa = np.abs(np.asarray(kappa, dtype=float))
    return P * F * omega_max / (omega_max + kappa * F)


def write_ablation_md(path, sim_rows, rpm_rows, scenarios):
    """The omega_max ablation: 6 rad/s (default) against 6 rpm (the letter)."""
    from .maps import OMEGA_MAX_PRESETS
    from .scenarios import scenario

    P_U = 0.85
    presets = OMEGA_MAX_PRESETS
    lines = [
        "# Ablation: the angular-velocity bound, 6 rad/s (default) vs 6 rpm "
        "(the paper's letter)", "",
        "The paper bounds ω to [−6 rpm, 6 rpm] = ±0.628 rad/s. With Table 1, "
        "forward speed comes only from the φ_e = OFF row, where ω = 0. For "
        "maps whose outputs share one set of rule weights (type-1 FL, Z-FL) "
        "a weight a on the other rows gives v ≤ P·F·(1 − a) and |ω| ≤ "
        "P·ω_max·a, so on a path of curvature κ the steady speed is bounded "
        "(docs/method.md §3):", "",
        "    v_ss ≤ P · F · ω_max / (ω_max + κ F),   F = 0.5 m/s, P = P(U) = "
        "0.85 for Z-FL, 1 for FL", "",
        "FL-Type 2's Karnik–Mendel type reduction picks switch points per "
        "output, so the shared-weight argument holds only approximately for "
        "it; FL-PID has no bound at all (the paper says so) and is not in "
        "the ablation. Kanayama, pure pursuit and NMPC clip ω at the same "
        "preset.", "",
        "## Where the bound bites", "",
        "Reference speed v_r(t) against the bound at the reference's own "
        "curvature κ(t) = |turn rate|/speed, over the run: the share of "
        "time with v_r > v_ss, i.e. where a shared-weight fuzzy map cannot "
        "keep up even in steady state.", "",
        "| scenario | mean v_r (m/s) | median κ (1/m) | max κ (1/m) | "
        "Z-FL 6 rad/s | Z-FL 6 rpm | FL 6 rad/s | FL 6 rpm |",
        "|---|---:|---:|---:|---:|---:|---:|---:|"]
    for s in scenarios:
        sc = scenario(s)
        t = np.linspace(0.0, sc.T, 2001)
        speed = sc.reference_speed(t)
        kappa = np.abs(sc.reference_turn_rate(t)) / np.maximum(speed, 1e-12)
        cells = []
        for P in (P_U, 1.0):
            for key in ("rad_s", "rpm"):
                bound = steady_speed_bound(kappa, presets[key], P=P)
                cells.append(f"{100 * np.mean(speed > bound):.0f} %")
        lines.append(f"| {s} | {np.mean(speed):.3f} | "
                     f"{np.median(kappa):.2f} | {np.max(kappa):.2f} | "
                     + " | ".join(cells) + " |")
    circle = [steady_speed_bound(1.0, presets[k], P=P)
              for P in (1.0, P_U) for k in ("rpm", "rad_s")]
    lines += ["", f"On the circle (κ = 1 1/m, v_r = 0.3 m/s): FL ≤ "
              f"{circle[0]:.3f} m/s and Z-FL ≤ {circle[2]:.3f} m/s under "
              f"6 rpm — below the reference speed, so no choice of "
              f"membership functions lets them track — against "
              f"{circle[1]:.3f} and {circle[3]:.3f} m/s under 6 rad/s.", ""]

    def index(rows):
        return {(r["scenario"], r["controller"], r["metric"]): float(r["value"])
                for r in rows if r["noise"] == "none"}

    a, b = index(sim_rows), index(rpm_rows)
    controllers = list(dict.fromkeys(r["controller"] for r in rpm_rows))
    lines += ["## Measured, noise-free", "",
              "Same runs as Fig. 13 (6 rad/s, `metrics.csv`) against the same "
              "controllers with `omega_max=\"rpm\"` "
              "(`metrics_omega_rpm.csv`). † = not in the paper.", "",
              "| scenario | controller | IAE_D 6 rad/s (m·s) | IAE_D 6 rpm "
              "(m·s) | ratio | RMSE_D 6 rad/s (m) | RMSE_D 6 rpm (m) | "
              "mean v 6 rad/s (m/s) | mean v 6 rpm (m/s) |",
              "|---|---|---:|---:|---:|---:|---:|---:|---:|"]
    for s in scenarios:
        for c in controllers:
            if (s, c, "IAE_D") not in b or (s, c, "IAE_D") not in a:
                continue
            name = display_name(c) + ("†" if is_extra(c) else "")
            lines.append(
                f"| {s} | {name} | {_fmt(a[s, c, 'IAE_D'])} | "
                f"{_fmt(b[s, c, 'IAE_D'])} | "
                f"{b[s, c, 'IAE_D'] / a[s, c, 'IAE_D']:.2f}× | "
                f"{_fmt(a[s, c, 'RMSE_D'])} | {_fmt(b[s, c, 'RMSE_D'])} | "
                f"{_fmt(a[s, c, 'mean_v'])} | {_fmt(b[s, c, 'mean_v'])} |")
    lines += ["", "At the real robot's h = 1 s the verdict flips: one held "
              "command of 6 rad/s turns the robot by up to 5.1 rad per step "
              "and the fuzzy controllers never reach the OFF row, so the "
              "Sec. V stand-in (`metrics_real_robot.csv`) uses 6 rpm "
              "(docs/method.md §3).", ""]
    Path(path).write_text("\n".join(lines), encoding="utf-8")
    return Path(path)


# --------------------------------------------------------------- figures
FIGURE_FORMATS = ("png", "svg")


def save_figure(fig, out, stem, formats=FIGURE_FORMATS, dpi=110):
    """Save `fig` as ``out/stem.<format>`` for each format; the paths.

    SVGs get a fixed hash salt and no date, so regenerating them gives the
    same bytes.
    """
    import matplotlib

    paths = []
    with matplotlib.rc_context({"svg.hashsalt": "zfl_analysis",
                                "svg.fonttype": "path"}):
        for fmt in formats:
            path = Path(out) / f"{stem}.{fmt}"
            meta = {"Date": None} if fmt in ("svg", "pdf") else {}
            fig.savefig(path, dpi=dpi, metadata=meta)
            paths.append(path)
    return paths


def tracking_stem(scenario_name):
    k = SCENARIOS.index(scenario_name) if scenario_name in SCENARIOS else 0
    return f"fig{8 + k:02d}_tracking_{scenario_name}"


SUMMARY_STEMS = {"none": "fig13_metrics_noise_free",
                 "low": "fig14_metrics_low_noise",
                 "high": "fig15_metrics_high_noise"}


# ------------------------------------------------------------- reproduce
def reproduce(out="paper_figures", controllers=None, scenarios=None,
              seeds=10, jobs=None, executor=None, scheduler=None,
              quick=False, progress=None, configs=tuple(CONFIGS),
              formats=FIGURE_FORMATS, run_options=None, figures=True):
    """Run the grids and write every table, statistic, claim and figure.

    Parameters
    ----------
    out : str or Path
        Output directory (created).
    controllers : sequence of str, optional
        Default: every registered controller, the paper's four first.
    scenarios : sequence of str, optional
        Default: all five (``--quick``: line and circle).
    seeds : int, default 10
        Seeds of every noisy level (``--quick``: 2 unless given).
    jobs : int, optional
        Local worker processes (default: the CPUs available; 1 runs in
        this process). Ignored when `executor` or `scheduler` is given.
    executor : concurrent.futures.Executor, optional
        Where to run the grid.
    scheduler : str, optional
        Address of a Dask scheduler (``tcp://host:8786``); needs
        ``dask.distributed``.
    quick : bool
        Small grid for tests and CI.
    progress : bool or Progress-like, optional
        Default: a bar on stderr when it is a terminal, a few lines
        otherwise. False: silent.
    configs : sequence of str
        Grids to run (keys of :data:`CONFIGS`); ``"sim"`` always runs.
    formats : sequence of str
        Figure formats (PNG first is the one a reader sees).
    run_options : mapping, optional
        Extra ``zfl.run`` options for every task (e.g. a plant name).
    figures : bool
        Draw the figures.

    Returns
    -------
    dict
        ``files`` (every path written, in order), ``runs`` (per grid),
        ``seconds`` (grid, statistics, figures, total), ``runs_per_s``,
        ``jobs`` and ``claims`` (id -> verdict).
    """
    from . import claims as claims_mod
    from .scenarios import scenario as make_scenario
    from .statistics import compare

    t_start = time.perf_counter()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    controllers = list(controllers or default_controllers())
    if scenarios is None:
        scenarios = QUICK["scenarios"] if quick else SCENARIOS
    scenarios = list(dict.fromkeys(make_scenario(s).name for s in scenarios))
    configs = ["sim"] + [c for c in configs if c != "sim"]
    if jobs is None:
        try:
            jobs = len(os.sched_getaffinity(0))
        except AttributeError:
            jobs = os.cpu_count() or 1

    tasks = {cfg: build_tasks(controllers, scenarios, seeds, cfg,
                              extra=run_options) for cfg in configs}
    flat = [t for cfg in configs for t in tasks[cfg]]
    if progress is None or progress is True:
        bar = Progress(len(flat))
    elif progress is False:
        bar = None
    else:
        bar = progress
    client = None
    if executor is None and scheduler:
        client, executor = dask_executor(scheduler)
    try:
        t0 = time.perf_counter()
        results = run_grid(flat, executor=executor, jobs=jobs, progress=bar)
        grid_seconds = time.perf_counter() - t0
    finally:
        if client is not None:
            client.close()
    by_cfg, k = {}, 0
    for cfg in configs:
        by_cfg[cfg] = results[k:k + len(tasks[cfg])]
        k += len(tasks[cfg])

    def note(text):
        if bar is not None:
            bar.message(text)

    files = []
    rows = {cfg: rows_of(by_cfg[cfg]) for cfg in configs}
    for cfg in configs:
        files.append(write_metrics_csv(out / CONFIGS[cfg]["csv"], rows[cfg]))
    files.append(write_run_statistics(out / "run_statistics.csv", results))
    files.append(write_summary_md(out / "summary.md", rows["sim"],
                                  controllers, scenarios,
                                  CONFIGS["sim"]["title"], seeds))
    if "real_robot" in configs:
        files.append(write_summary_md(
            out / "summary_real_robot.md", rows["real_robot"], controllers,
            scenarios, CONFIGS["real_robot"]["title"], seeds))

    t0 = time.perf_counter()
    note("statistics: paired tests")
    rivals = [c for c in controllers if c != "zfl"]
    groups = {c: ("extra" if is_extra(c) else "paper") for c in rivals}
    comparisons = {}
    if "zfl" in controllers:
        for cfg in ("sim", "real_robot"):
            if cfg in configs:
                comparisons[cfg] = compare(rows[cfg], "zfl", rivals, groups)
        files += write_statistics(out / "statistics.csv",
                                  out / "statistics.md", comparisons["sim"],
                                  CONFIGS["sim"]["title"], seeds)
        if "real_robot" in comparisons:
            files += write_statistics(
                out / "statistics_real_robot.csv",
                out / "statistics_real_robot.md",
                comparisons["real_robot"], CONFIGS["real_robot"]["title"],
                seeds)
    if "omega_rpm" in configs:
        files.append(write_ablation_md(out / "omega_max_ablation.md",
                                       rows["sim"], rows["omega_rpm"],
                                       scenarios))
    verdicts = {}
    if "zfl" in controllers:
        ctx = claims_mod.Context(rows=rows, comparisons=comparisons,
                                 controllers=controllers, scenarios=scenarios,
                                 seeds=seeds)
        claim_results = claims_mod.evaluate(ctx)
        files.append(claims_mod.write_markdown(out / "claims.md",
                                               claim_results, ctx))
        verdicts = {c.claim.id: c.verdict for c in claim_results}
    stats_seconds = time.perf_counter() - t0

    t0 = time.perf_counter()
    if figures:
        files += _draw_figures(out, by_cfg["sim"], rows["sim"], controllers,
                               scenarios, seeds, formats, note)
    fig_seconds = time.perf_counter() - t0
    files.append(_write_index(out, files, controllers, scenarios, seeds,
                              configs, quick))
    n_runs = {cfg: len(tasks[cfg]) for cfg in configs}
    total = time.perf_counter() - t_start
    per_controller = {}
    for r in results:
        per_controller[r.task.controller] = (
            per_controller.get(r.task.controller, 0.0) + r.seconds)
    return {"files": files, "runs": n_runs, "jobs": jobs,
            "executor": ("dask " + scheduler if scheduler else
                         type(executor).__name__ if executor else
                         f"{jobs} local process(es)" if jobs > 1
                         else "in-process"),
            "seconds": {"grid": grid_seconds, "statistics": stats_seconds,
                        "figures": fig_seconds, "total": total},
            "runs_per_s": len(flat) / grid_seconds if grid_seconds else 0.0,
            "run_seconds_by_controller": per_controller,
            "claims": verdicts}


def _draw_figures(out, sim_results, sim_rows, controllers, scenarios, seeds,
                  formats, note):
    from . import figures_paper as fp

    files = []
    note("figure: Fig. 5 membership functions")
    fig = fp.membership_figure()
    files += save_figure(fig, out, "fig05_membership_functions", formats)
    note("figure: Fig. 7 scenarios")
    files += save_figure(fp.scenarios_figure(), out, "fig07_scenarios",
                         formats)
    clean = {}
    for r in sim_results:
        if r.result is not None:
            clean.setdefault(r.task.scenario, []).append(r.result)
    for s in scenarios:
        if s not in clean:
            continue
        note(f"figure: tracking {s}")
        fig = fp.paper_tracking_figure(clean[s])
        files += save_figure(fig, out, tracking_stem(s), formats)
    for noise, stem in SUMMARY_STEMS.items():
        if not any(r["noise"] == noise for r in sim_rows):
            continue
        note(f"figure: metric summary, noise {noise}")
        fig = fp.metric_summary_figure(sim_rows, noise=noise,
                                       controllers=controllers,
                                       scenarios=scenarios)
        files += save_figure(fig, out, stem, formats)
    return files


def _write_index(out, files, controllers, scenarios, seeds, configs, quick):
    from . import __version__

    path = Path(out) / "README.md"
    described = {
        "metrics.csv": "long-form metrics of the Sec. IV grid (scenario, "
                       "controller, noise, seed, metric, value)",
        "metrics_real_robot.csv": "the same for the Sec. V stand-in (h = 1 s)",
        "metrics_omega_rpm.csv": "noise-free runs with omega_max = 6 rpm",
        "run_statistics.csv": "what controllers report besides metrics "
                              "(NMPC solver statistics; timings vary)",
        "summary.md": "mean ± 95 % CI over seeds, Sec. IV grid",
        "summary_real_robot.md": "the same, Sec. V stand-in",
        "statistics.md": "paired Wilcoxon tests of Z-FL vs each rival, Holm",
        "statistics.csv": "every paired comparison, with bootstrap CIs and "
                          "effect sizes",
        "statistics_real_robot.md": "paired tests, Sec. V stand-in",
        "statistics_real_robot.csv": "every paired comparison, Sec. V "
                                     "stand-in",
        "claims.md": "each claim of Secs. IV-C, IV-D and V with its verdict",
        "omega_max_ablation.md": "6 rad/s vs 6 rpm, with the steady-speed "
                                 "bound",
        "fig05_membership_functions": "Fig. 5: MFs of D, φ_e, reliability",
        "fig07_scenarios": "Fig. 7: the five references and start poses",
        "fig13_metrics_noise_free": "Fig. 13: metrics, noise-free",
        "fig14_metrics_low_noise": "Fig. 14: metrics, low noise",
        "fig15_metrics_high_noise": "Fig. 15: metrics, high noise",
    }
    for k, s in enumerate(SCENARIOS):
        described[tracking_stem(s)] = (f"Fig. {8 + k}: {s}, trajectories, "
                                       "X/Y errors, linear velocity")
    command = "zfl-analysis reproduce" + (" --quick" if quick else "") + (
        f" --seeds {seeds}" if seeds != 10 else "")
    lines = ["# paper_figures", "",
             f"Written by `{command}` (zfl_analysis {__version__}): "
             f"controllers {', '.join(controllers)}; scenarios "
             f"{', '.join(scenarios)}; noise none (seed 0) and low/high "
             f"(seeds 0…{seeds - 1}); grids {', '.join(configs)}. "
             "Deterministic: the same command writes the same numbers.", "",
             "| file | what |", "|---|---|"]
    seen = set()
    for f in files:
        f = Path(f)
        key = f.name if f.name in described else f.stem
        shown = f.name if f.name in described else f"{f.stem}.*"
        if shown in seen:
            continue
        seen.add(shown)
        lines.append(f"| `{shown}` | {described.get(key, '')} |")
    written = {Path(f).name for f in files} | {path.name}
    others = {}
    for f in sorted(Path(out).iterdir()):
        if f.is_file() and f.name not in written:
            others.setdefault(f.name.split("_")[0].split(".")[0], []).append(
                f.name)
    if others:
        lines += ["", "Also in this folder, not written by this command: "
                  + "; ".join(f"`{k}_*` ({len(v)} files"
                              + (", `zfl-analysis reproduce --plant p3dx`"
                                 if k == "p3dx" else "") + ")"
                              for k, v in others.items()) + "."]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path
