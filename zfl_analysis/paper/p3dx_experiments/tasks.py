"""The runs of the physics-plant experiments as tasks an executor can ship.

Every run of :func:`~zfl_analysis.paper.p3dx_experiments.reproduce_p3dx`
is a :class:`P3dxTask` (names, a seed, flags: a pure function of its
fields) and :func:`run_p3dx_task` runs one, so the grid goes through the
same executors as ``reproduce``'s
(:func:`zfl_analysis.paper.reproduce.run_grid`: in-process, local
processes, Dask) and its results do not depend on where or in which order
the tasks ran. The grid itself runs each *distinct* run once, in chunks
that share the controller's set-up (:mod:`.runs`); :func:`run_p3dx_task`
is the same code for one task.
"""
from dataclasses import dataclass

from ...noise import NOISE_LEVELS
from ..reproduce.grid import TaskResult
from .runs import RunChunk, pioneer_wheels, run_chunk, run_spec
from .settings import (CONFIGURATIONS, SENSITIVITY_VARIANTS,
                       sensitivity_seeds)

__all__ = ["P3dxTask", "run_p3dx_task", "p3dx_task_cost", "build_p3dx_tasks",
           "pioneer_wheels"]


@dataclass(frozen=True)
class P3dxTask:
    """One run of the physics-plant experiments, by value (picklable).

    Attributes
    ----------
    grid : {"sec_v", "comparison", "sensitivity"}
    controller, scenario, noise : str
    seed : int
    real_robot : bool
        Sec. V settings (h = 1 s, start heading 0, :func:`sec_v_options`).
    plant : {"p3dx", "unicycle"}
        In ``"comparison"`` both plants get the Pioneer's wheels.
    variant : int
        Index into :data:`SENSITIVITY_VARIANTS` (``"sensitivity"`` only).
    keep : bool
        Return the full run (for the tracking figures).
    """

    grid: str
    controller: str
    scenario: str
    noise: str = "none"
    seed: int = 0
    real_robot: bool = False
    plant: str = "p3dx"
    variant: int = 0
    keep: bool = False

    @property
    def label(self):
        """E.g. ``"Sec. V: fl1 line noise low seed 1 on p3dx"``."""
        where = {"sec_v": "Sec. V",
                 "comparison": CONFIGURATIONS[int(self.real_robot)][0],
                 "sensitivity": "sensitivity: "
                 + SENSITIVITY_VARIANTS[self.variant][0]}[self.grid]
        return (f"{where}: {self.controller} {self.scenario} noise "
                f"{self.noise} seed {self.seed} on {self.plant}")


def run_p3dx_task(task):
    """Run one :class:`P3dxTask` (top level, so executors can ship it).

    The same code as the grid's chunks (:func:`~.runs.run_chunk` of the
    task's :func:`~.runs.run_spec`), for one task.

    Returns
    -------
    TaskResult
        Its metrics (floats, without wall-clock timings), the controller's
        timings as ``statistics`` and, when ``task.keep``, the
        :class:`~zfl_analysis.RunResult`.
    """
    o, = run_chunk(RunChunk((run_spec(task),), (task.keep,)))
    return TaskResult(task, o.metrics, o.timings, o.result, o.seconds,
                      o.worker)


def p3dx_task_cost(task):
    """Relative cost of a task (steps x controller x plant)."""
    return run_spec(task).cost()


def build_p3dx_tasks(controllers, scenarios, seeds):
    """Every task of :func:`reproduce_p3dx`, by grid.

    Parameters
    ----------
    controllers, scenarios : sequence of str
    seeds : int
        Seeds ``0 .. seeds - 1`` of every cell, each noise level (none
        included); the sensitivity variants run the first
        :func:`~.settings.sensitivity_seeds` of them. Seed k starts at
        :func:`~.poses.start_pose` ``(pose, k)`` and draws the wheel noise
        of a noisy level.

    Returns
    -------
    dict of str -> list of P3dxTask
        ``"sec_v"``, ``"comparison"`` and ``"sensitivity"``, each in the
        order of its tables (configuration, scenario, controller, noise,
        seed, plant; the sensitivity by variant, scenario, controller,
        seed).

    Examples
    --------
    >>> grids = build_p3dx_tasks(["fl1"], ["line"], 1)
    >>> [len(grids[g]) for g in ("sec_v", "comparison", "sensitivity")]
    [3, 12, 8]
    """
    grids = {"sec_v": [], "comparison": [], "sensitivity": []}
    for s in scenarios:
        for c in controllers:
            for noise in NOISE_LEVELS:
                for seed in range(seeds):
                    grids["sec_v"].append(P3dxTask(
                        "sec_v", c, s, noise, seed, True, "p3dx",
                        keep=NOISE_LEVELS[noise] == 0 and seed == 0))
    for _, real_robot in CONFIGURATIONS:
        for s in scenarios:
            for c in controllers:
                for noise in NOISE_LEVELS:
                    for seed in range(seeds):
                        for plant in ("unicycle", "p3dx"):
                            grids["comparison"].append(P3dxTask(
                                "comparison", c, s, noise, seed, real_robot,
                                plant, keep=(plant == "p3dx" and not
                                             real_robot and
                                             NOISE_LEVELS[noise] == 0
                                             and seed == 0)))
    for k in range(len(SENSITIVITY_VARIANTS)):
        for s in scenarios:
            for c in controllers:
                for seed in range(sensitivity_seeds(seeds)):
                    grids["sensitivity"].append(P3dxTask(
                        "sensitivity", c, s, seed=seed, variant=k))
    return grids
