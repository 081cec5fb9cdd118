"""The robustness grid as picklable lock-step tasks: :func:`run_robustness`.

Controllers x kinds x levels x scenarios x seeds. One
:class:`RobustnessTask` is one controller on one scenario under one kind:
every level's seeds as one ``zfl.run_batch`` (one lock-step group per
level, each run seeded by its seed: wheel noise at the design's level and
the perturbations' draws). The unperturbed runs (level 0, shared by every
kind) are one task per controller and scenario. Tasks go to
:func:`~zfl_analysis.paper.reproduce.runner.run_grid` (local processes,
progress bar, Ctrl-C), NMPC's first.
"""
import dataclasses
import time
from dataclasses import dataclass, field

import numpy as np

from ...batch import run_batch
from ...scenarios import scenario
from ..catalog import (default_scenarios, paper_controllers,
                       rival_controllers, run_options, step_cost)
from ..reproduce.runner import make_progress, run_grid
from .kinds import KINDS, kind

__all__ = ["RobustnessDesign", "RobustnessTask", "QUICK", "tasks",
           "run_robustness", "run_robustness_task", "METRICS", "NOMINAL"]

#: Metrics kept per run.
METRICS = ("IAE_D", "IAE_xy", "RMSE_D", "max_D", "D_end", "track_lost")
#: The kind name of the unperturbed runs (level 0).
NOMINAL = "none"


def _all_controllers():
    return paper_controllers() + rival_controllers()


@dataclass(frozen=True)
class RobustnessDesign:
    """What the grid runs.

    Attributes
    ----------
    controllers, scenarios, kinds : tuple of str
        Default: the paper's four and the rivals (catalog order), the
        paper's five scenarios, every registered kind.
    seeds : int
        Seeds per cell (0 .. seeds-1).
    noise : str
        Wheel-speed noise of every run (``"low"``: every cell varies
        with the seed, also under the deterministic kinds).
    levels : int or None
        Use only the first `levels` levels of each kind (None: all).
    T : float or None
        Run length override, s (None: the scenarios' own).
    """

    controllers: tuple = field(default_factory=_all_controllers)
    scenarios: tuple = field(default_factory=default_scenarios)
    kinds: tuple = KINDS
    seeds: int = 20
    noise: str = "low"
    levels: object = None
    T: object = None

    def __post_init__(self):
        for k in self.kinds:
            kind(k)
        if not (isinstance(self.seeds, int) and self.seeds >= 2):
            raise ValueError(f"RobustnessDesign.seeds must be an integer >= "
                             f"2 (paired tests), got {self.seeds!r}")

    def levels_of(self, name):
        """The levels of kind `name` this design runs."""
        lv = kind(name).levels
        return lv if self.levels is None else lv[:self.levels]

    def scenario(self, name):
        sc = scenario(name)
        return sc if self.T is None else dataclasses.replace(
            sc, T=min(float(self.T), sc.T))

    @property
    def n_runs(self):
        per = len(self.scenarios) * self.seeds
        return per * sum(1 + sum(len(self.levels_of(k)) for k in self.kinds
                                 if kind(k).applies_to(c))
                         for c in self.controllers)


#: The grid of ``--quick`` (tests): two controllers, one short scenario.
QUICK = dict(controllers=("zfl", "fl1"), scenarios=("circle",),
             kinds=KINDS, seeds=3, levels=2, T=4.0)


@dataclass(frozen=True)
class RobustnessTask:
    """`controller` on `scenario` under kind `kind` (``"none"``: level 0)."""

    design: RobustnessDesign
    controller: str
    scenario: str
    kind: str

    @property
    def levels(self):
        return ((0.0,) if self.kind == NOMINAL
                else self.design.levels_of(self.kind))

    @property
    def runs(self):
        return len(self.levels) * self.design.seeds

    @property
    def label(self):
        return f"{self.controller} {self.scenario} {self.kind}"

    def __call__(self):
        d = self.design
        t0 = time.process_time()
        seeds = list(range(d.seeds))
        if self.kind == NOMINAL:
            perts, options = [()], [{}]
        else:
            made = [kind(self.kind)(lv) for lv in self.levels]
            perts, options = [p for p, _ in made], [o for _, o in made]
        base = run_options(self.controller, "sim")
        res = run_batch(
            self.controller, d.scenario(self.scenario),
            seeds=[s for _ in self.levels for s in seeds], noise=d.noise,
            options=[{**base, **o} for o in options for _ in seeds],
            perturbations=[p for p in perts for _ in seeds], keep="metrics")
        table = res.metrics
        rows = []
        for i in range(len(res)):
            j, s = divmod(i, d.seeds)
            row = {"controller": self.controller, "scenario": self.scenario,
                   "kind": self.kind, "level": float(self.levels[j]),
                   "seed": seeds[s]}
            row.update({m: float(table[m].iloc[i]) for m in METRICS})
            rows.append(row)
        return rows, time.process_time() - t0


def run_robustness_task(task):
    """The runner of :func:`run_grid`: ``task() -> (rows, cpu seconds)``."""
    return task()


def tasks(design):
    """Every task of the design, the costliest first."""
    out = [RobustnessTask(design, c, s, NOMINAL)
           for c in design.controllers for s in design.scenarios]
    out += [RobustnessTask(design, c, s, k) for c in design.controllers
            for s in design.scenarios for k in design.kinds
            if kind(k).applies_to(c)]
    return sorted(out, key=lambda t: -step_cost(t.controller) * t.runs)


def _cost(task):
    return step_cost(task.controller) * task.runs


def run_robustness(design, *, jobs=1, executor=None, progress=None):
    """Run the grid.

    Parameters
    ----------
    design : RobustnessDesign
    jobs : int, default 1
        Local worker processes (the result does not depend on it).
    executor : concurrent.futures.Executor, optional
    progress : bool or progress object, optional
        True / None: a progress bar over the runs.

    Returns
    -------
    rows : pandas.DataFrame
        One row per run: ``controller, scenario, kind, level, seed`` and
        :data:`METRICS`.
    cpu_seconds : float
        Summed over the tasks.
    """
    import pandas as pd

    ts = tasks(design)
    bar = make_progress(progress, sum(t.runs for t in ts))
    try:
        results = run_grid(ts, executor=executor, jobs=jobs, progress=bar,
                           runner=run_robustness_task, cost=_cost)
    finally:
        if bar is not None:
            bar.close()
    rows = [r for res, _ in results for r in res]
    cpu = float(sum(c for _, c in results))
    order = {c: i for i, c in enumerate(design.controllers)}
    table = pd.DataFrame(rows)
    table["_c"] = table["controller"].map(order)
    kinds = {k: i for i, k in enumerate((NOMINAL,) + tuple(design.kinds))}
    table["_k"] = table["kind"].map(kinds)
    table = table.sort_values(["_k", "level", "_c", "scenario", "seed"],
                              kind="stable").drop(columns=["_c", "_k"])
    return table.reset_index(drop=True), cpu
