"""The grids of :func:`~zfl_analysis.reproduce.reproduce`: controllers, tasks.

A :class:`Task` is everything one run needs, by value; :func:`build_tasks`
lists the tasks of one grid (a key of :data:`CONFIGS`).
"""
from dataclasses import dataclass
import inspect

from ..noise import NOISE_LEVELS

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
    from ..systems.controllers import available_controllers

    available = list(available or available_controllers())
    return ([c for c in PAPER_CONTROLLERS if c in available]
            + [c for c in available if c not in PAPER_CONTROLLERS])


def is_extra(name):
    """True for a controller the paper did not compare."""
    return name not in PAPER_CONTROLLERS


def accepts_option(controller, option):
    """True if `controller`'s factory takes keyword `option`."""
    from ..systems import controllers as registry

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
    from ..scenarios import scenario
    sc = scenario(task.scenario, real_robot=CONFIGS[task.config]["real_robot"])
    return sc.H * _STEP_COST.get(task.controller, 1.0)
