"""Running the cross-validated tuned comparison: :func:`run_tuned_study`.

Two kinds of task, both picklable and independent, so any
``concurrent.futures`` executor runs them (the result does not depend on
how many workers there are):

- :class:`TuneTask` — one ``zfl.tune`` of one controller on one fold's
  training set (:func:`~.design.training_scenarios`: the fold's training
  scenarios, each at ``train_draws`` start poses in the box), kinematic
  plant, the design's h, noise, objective and budget;
- :class:`HeldOutTask` — one controller on one held-out scenario on one
  plant: the M test draws (start pose in the box + a noise seed) of the
  default and of the tuned options, as one ``zfl.run_batch`` (2M rows).
"""
from dataclasses import dataclass, field
import time

import numpy as np

from ...batch import run_batch
from ...metrics import METRIC_UNITS
from ...tuning import tune
from ..catalog import run_options, step_cost
from ..reproduce.runner import make_progress
from .design import (folds, start_poses, eval_noise_seeds,
                     held_out_scenario, train_noise_seeds, training_scenarios,
                     tune_seed)

__all__ = ["SETTINGS", "TuneTask", "HeldOutTask", "TunedStudy", "run_tuned_study",
           "tune_tasks", "held_out_tasks", "path_lengths"]

#: Settings of a test run: the controller as shipped, or tuned.
SETTINGS = ("default", "tuned")


@dataclass(frozen=True)
class TuneTask:
    """``zfl.tune`` of `controller` on fold `fold` (held-out scenario or
    ``"all"``), training on `training`."""

    design: object
    controller: str
    fold: str
    training: tuple

    def __call__(self):
        d = self.design
        t0 = time.process_time()
        res = tune(self.controller,
                   scenarios=training_scenarios(d, self.fold, self.training),
                   budget=d.budget, seeds=train_noise_seeds(d, self.fold),
                   noise=d.noise, objective=d.objective,
                   seed=tune_seed(d, self.controller, self.fold),
                   plant="unicycle",
                   options=run_options(self.controller, "sim"))
        return res, time.process_time() - t0


@dataclass(frozen=True)
class HeldOutTask:
    """`controller` on held-out scenario `scenario`, plant `plant`: the M
    test draws, with each of `options` (``{setting: options}``)."""

    design: object
    controller: str
    scenario: str
    plant: str
    options: tuple = field(default=())

    def __call__(self):
        d = self.design
        t0 = time.process_time()
        sc = held_out_scenario(d, self.scenario)
        poses = start_poses(d, self.scenario, d.test_draws, "test",
                            self.scenario)
        seeds = eval_noise_seeds(d)
        settings = [s for s, _ in self.options]
        opts = [o for _, o in self.options]
        m = d.test_draws
        res = run_batch(self.controller, sc,
                        seeds=[s for _ in opts for s in seeds],
                        noise=d.noise,
                        initial_poses=np.concatenate([poses] * len(opts)),
                        options=[o for o in opts for _ in range(m)],
                        plant=self.plant)
        paths = path_lengths(res)
        rows = []
        table = res.metrics
        for i in range(len(res)):
            k, j = divmod(i, m)
            row = {"plant": self.plant, "scenario": self.scenario,
                   "controller": self.controller, "setting": settings[k],
                   "draw": j, "seed": seeds[j],
                   "x0": float(poses[j, 0]), "y0": float(poses[j, 1]),
                   "theta0": float(poses[j, 2]), "path": float(paths[i])}
            for col in METRIC_UNITS:
                if col in table.columns:
                    row[col] = float(table[col].iloc[i])
            rows.append(row)
        return rows, time.process_time() - t0


def path_lengths(result):
    """Path over ground of every run of a :class:`~zfl_analysis.BatchResult`
    (m): the summed distance between consecutive sampled positions."""
    labels = list(result.output_labels)
    x = result.outputs[:, labels.index("x")]
    y = result.outputs[:, labels.index("y")]
    return np.hypot(np.diff(x, axis=1), np.diff(y, axis=1)).sum(axis=1)


def tune_tasks(design):
    """Every :class:`TuneTask` of the design, the costliest first."""
    tasks = [TuneTask(design, c, fold, training)
             for c in design.controllers for fold, training in folds(design)]
    return sorted(tasks, key=lambda t: -step_cost(t.controller))


def held_out_tasks(design, tuned):
    """Every :class:`HeldOutTask`; `tuned` maps ``(controller, fold)`` to the
    tuned options. A reference (untuned) controller runs its defaults."""
    tasks = []
    for plant in design.plants:
        for s in design.scenarios:
            for c in design.controllers:
                base = run_options(c, "sim")
                tasks.append(HeldOutTask(design, c, s, plant, (
                    ("default", base), ("tuned", tuned[c, s]))))
            for c in design.references:
                tasks.append(HeldOutTask(design, c, s, plant, (
                    ("default", run_options(c, "sim")),)))
    return sorted(tasks, key=lambda t: -step_cost(t.controller))


def _call(task):
    return task()


@dataclass
class TunedStudy:
    """What :func:`run_tuned_study` produced.

    Attributes
    ----------
    design : TunedDesign
    tunes : dict
        ``{(controller, fold): TuneResult}`` (fold a held-out scenario or
        ``"all"``).
    runs : pandas.DataFrame
        One row per test run: ``plant, scenario, controller, setting,
        draw, seed, x0, y0, theta0, path`` and the run's metrics.
    cpu_seconds : dict
        CPU time summed over the tasks: ``tuning``, ``testing`` and
        ``by_controller`` (tuning, per controller).
    """

    design: object
    tunes: dict
    runs: object
    cpu_seconds: dict


def _what(task):
    """A task's label for the progress bar."""
    return " ".join(str(getattr(task, k)) for k in ("controller", "fold",
                                                    "plant", "scenario")
                    if hasattr(task, k))


def _map(tasks, executor, bar=None):
    """Results of `tasks` in their order; `bar` (a progress object) counts
    each task as it ends, in whatever order the workers finish."""
    if executor is None:
        out = []
        for t in tasks:
            out.append(t())
            if bar is not None:
                bar.update(1, _what(t))
        return out
    from concurrent.futures import as_completed
    futures = {executor.submit(_call, t): t for t in tasks}
    for f in as_completed(futures):
        f.result()                      # a failure ends the study here
        if bar is not None:
            bar.update(1, _what(futures[f]))
    return [f.result() for f in futures]


def run_tuned_study(design, *, jobs=1, progress=None):
    """Tune every controller on every fold, then test on the held-out
    scenarios.

    Parameters
    ----------
    design : TunedDesign
    jobs : int, default 1
        Local worker processes (1: in this process). The result does not
        depend on it.
    progress : bool or progress object, optional
        True: a progress bar (count and ETA) over the tunings, then one
        over the test runs (:func:`~..reproduce.runner.make_progress`).

    Returns
    -------
    TunedStudy

    Examples
    --------
    >>> from zfl_analysis.paper.tuned import QUICK, TunedDesign
    >>> study = run_tuned_study(TunedDesign(**QUICK))   # doctest: +SKIP
    """
    import pandas as pd
    from concurrent.futures import ProcessPoolExecutor

    executor = ProcessPoolExecutor(jobs) if jobs > 1 else None
    try:
        t_tasks = tune_tasks(design)
        bar = make_progress(progress, len(t_tasks), label="tunings")
        out = _map(t_tasks, executor, bar)
        if bar is not None:
            bar.close()
        tunes = {(t.controller, t.fold): r for t, (r, _) in zip(t_tasks, out)}
        by_c = {}
        for t, (_, sec) in zip(t_tasks, out):
            by_c[t.controller] = by_c.get(t.controller, 0.0) + sec
        tuned = {k: r.options for k, r in tunes.items()}
        s_tasks = held_out_tasks(design, tuned)
        bar = make_progress(progress, len(s_tasks), label="test batches")
        tested = _map(s_tasks, executor, bar)
        if bar is not None:
            bar.close()
    finally:
        if executor is not None:
            executor.shutdown()
    order = {(p, s, c): i for i, (p, s, c) in enumerate(
        (p, s, c) for p in design.plants for s in design.scenarios
        for c in design.controllers + design.references)}
    rows = sorted((r for rs, _ in tested for r in rs), key=lambda r: (
        order[r["plant"], r["scenario"], r["controller"]],
        SETTINGS.index(r["setting"]), r["draw"]))
    cpu = {"tuning": sum(sec for _, sec in out),
           "testing": sum(sec for _, sec in tested),
           "by_controller": by_c}
    tunes = {k: tunes[k] for k in sorted(tunes, key=lambda k: (
        design.controllers.index(k[0]),
        [f for f, _ in folds(design)].index(k[1])))}
    return TunedStudy(design, tunes, pd.DataFrame(rows), cpu)

