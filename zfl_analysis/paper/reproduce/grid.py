"""The grids of :func:`~zfl_analysis.paper.reproduce.reproduce`: configurations, tasks.

A :class:`Task` is everything one run needs, by value; :func:`build_tasks`
lists the tasks of one grid (a key of :data:`CONFIGS`).
"""
from dataclasses import dataclass, field

from ...noise import NOISE_LEVELS
from ...scenarios import (ScenarioSpec, ensure_scenario_registered, scenario,
                          scenario_spec)
from ...systems.controllers import (ControllerSpec, controller_spec,
                                    ensure_registered)
from ..catalog import run_options, step_cost

#: Header of the long-form metric tables.
CSV_HEADER = ("scenario", "controller", "noise", "seed", "metric", "value")
#: ``--quick``: scenarios and seeds.
QUICK = {"scenarios": ("line", "circle"), "seeds": 2}

#: The grids (see the module docstring): the configuration whose presets
#: the controllers use (a key of ``CONFIGURATIONS``), a yaw-rate bound
#: imposed on every controller that takes one, noise levels, and whether
#: only controllers taking ``omega_max`` run.
CONFIGS = {
    "sim": {"real_robot": False, "omega_max": None,
            "noises": tuple(NOISE_LEVELS), "needs_omega_max": False,
            "csv": "metrics.csv",
            "title": "Sec. IV: h = 0.05 s, kinematic unicycle"},
    "real_robot": {"real_robot": True, "omega_max": None,
                   "noises": tuple(NOISE_LEVELS), "needs_omega_max": False,
                   "csv": "metrics_real_robot.csv",
                   "title": "Sec. V stand-in: h = 1 s, start heading 0, "
                            "omega_max = 6 rpm, kinematic unicycle"},
    "omega_rpm": {"real_robot": False, "omega_max": "rpm",
                  "noises": ("none",), "needs_omega_max": True,
                  "csv": "metrics_omega_rpm.csv",
                  "title": "ablation: h = 0.05 s, omega_max = 6 rpm"},
}


def config_options(config, controller):
    """The ``zfl.run`` keyword options of `controller` in grid `config`."""
    spec = CONFIGS[config]
    options = run_options(controller,
                          "real_robot" if spec["real_robot"] else "sim",
                          omega_max=spec["omega_max"])
    if spec["real_robot"]:
        options["real_robot"] = True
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
    controller_spec : ControllerSpec, optional
        The controller's spec, so that a worker process or a Dask worker
        that never saw the registration (a controller registered by the
        user's script) can rebuild it; :func:`build_tasks` attaches it.
    scenario_spec : ScenarioSpec, optional
        The same for the scenario.
    """

    config: str
    controller: str
    scenario: str
    noise: str
    seed: int
    keep: bool = False
    extra: tuple = ()
    controller_spec: ControllerSpec = field(default=None, compare=False,
                                            repr=False)
    scenario_spec: ScenarioSpec = field(default=None, compare=False,
                                        repr=False)

    def register(self):
        """Register the task's specs in this process unless known (workers)."""
        if self.controller_spec is not None:
            ensure_registered(self.controller_spec)
        if self.scenario_spec is not None:
            ensure_scenario_registered(self.scenario_spec)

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
    cpu_seconds : float
        CPU time of the run on its worker (process time; a lock-step
        batch's divided by its runs), s: inflates less than the wall
        time on a shared machine.
    """

    task: Task
    metrics: dict
    statistics: dict
    result: object = None
    seconds: float = 0.0
    worker: str = ""
    cpu_seconds: float = 0.0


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
                       if controller_spec(c).takes("omega_max")]
    extra = tuple(sorted((extra or {}).items()))
    specs = {c: controller_spec(c) for c in controllers}
    scenario_specs = {s: scenario_spec(s) for s in scenarios}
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
                                      bool(wanted), extra, specs[c],
                                      scenario_specs[s]))
    return tasks


def task_cost(task):
    """Relative cost of a task (steps x the controller's cost per step)."""
    sc = scenario(task.scenario, real_robot=CONFIGS[task.config]["real_robot"])
    return sc.H * step_cost(task.controller)
