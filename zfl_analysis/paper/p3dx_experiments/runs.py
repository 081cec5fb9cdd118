"""The distinct runs behind the p3dx tasks, and chunks that share set-up.

The three grids of :func:`~.entry.reproduce_p3dx` ask for some runs twice:
every Sec. V run is also the h = 1 s physics half of the kinematic-vs-
physics grid (the Pioneer's wheels are the plant's defaults), and the
sensitivity check's ``"defaults"`` variant is the noise-free h = 0.05 s
physics run of that grid. A run is a pure function of what it is called
with, so :func:`run_spec` reduces a :class:`~.tasks.P3dxTask` to that --
a :class:`RunSpec`: controller and its options, scenario and start shift,
noise level and seed, the plant and *every* argument of its factory (the
defaults filled in, so two spellings of one plant are one key) -- and
each distinct spec is run once per invocation; the tasks that share it
share its result.

The distinct runs travel in :class:`RunChunk`\\ s of one controller,
scenario and configuration (at most :data:`MAX_RUNS` runs): a chunk builds
the controller once and runs the specs of each distinct plant as one
lock-step :func:`zfl_analysis.run_batch` (run i of a batch equals
``zfl.run`` of its seed, noise and start pose to 1e-12;
``tests/test_p3dx_runs.py`` checks a chunk against fresh ``zfl.run``
calls on the well-conditioned h = 1 s loops). The chunks are a fixed
function of the grid (not of ``--jobs``), so the files do not depend on
the executor, the order or the worker.
"""
from dataclasses import dataclass
import functools
import inspect
import time

from ...scenarios import scenario as make_scenario
from ..catalog import step_cost
from ..reproduce.runner import _host
from ..reproduce.tables import is_timing
from .poses import start_pose
from .settings import SENSITIVITY_VARIANTS, sec_iv_options, sec_v_options

__all__ = ["RunSpec", "RunChunk", "RunOutcome", "run_spec", "chunk_specs",
           "run_chunk", "pioneer_wheels", "MAX_RUNS", "PHYSICS_COST"]

#: Largest number of runs in a chunk (one lock-step batch per plant): every
#: run of one controller, scenario and configuration -- 3 noise levels x
#: the seeds x 2 plants, and the sensitivity variants' seeds at h = 0.05 s
#: -- fits in one chunk for up to 12 seeds.
MAX_RUNS = 256
#: Relative cost of a step on the MuJoCo plant (RK4 substeps) against the
#: kinematic unicycle, for the order in which chunks are submitted.
PHYSICS_COST = 20.0
# p3dx_plant keywords that do not change the simulation
_NOT_MODEL = ("batch_threads", "name")
# columns of run_batch's table that are not metrics
_NOT_METRICS = ("seed", "noise", "x0", "y0", "theta0")


@functools.lru_cache(maxsize=None)
def _p3dx_defaults():
    from ...systems.p3dx import p3dx_plant

    return {k: p.default for k, p in
            inspect.signature(p3dx_plant).parameters.items()
            if k not in _NOT_MODEL and k != "dt"}


@dataclass(frozen=True)
class RunSpec:
    """One distinct closed-loop run, by value: what ``zfl.run`` is given.

    Attributes
    ----------
    controller, scenario : str
    noise : str
        Noise level.
    seed : int
        Draws the start pose (:func:`~.poses.start_pose`) and, at a noisy
        level, the wheel noise.
    real_robot : bool
        ``zfl.scenario(scenario, real_robot=...)``.
    options : tuple of (str, object)
        Controller options, sorted.
    plant : {"p3dx", "unicycle"}
    plant_options : tuple of (str, object)
        For ``"p3dx"`` every keyword of :func:`~zfl_analysis.p3dx_plant`
        that shapes the model (defaults filled in); for ``"unicycle"``
        the ``WheelGeometry`` fields.
    dx : float
        Shift of the start position along x, m.
    """

    controller: str
    scenario: str
    noise: str = "none"
    seed: int = 0
    real_robot: bool = False
    options: tuple = ()
    plant: str = "p3dx"
    plant_options: tuple = ()
    dx: float = 0.0

    @property
    def label(self):
        cfg = "h = 1 s" if self.real_robot else "h = 0.05 s"
        extra = [f"{k} {v}" for k, v in self.plant_options
                 if self.plant == "p3dx" and _p3dx_defaults()[k] != v]
        if self.dx:
            extra.append(f"start +{self.dx} m")
        return (f"{cfg}: {self.controller} {self.scenario} noise "
                f"{self.noise} seed {self.seed} on {self.plant}"
                + (f" ({', '.join(extra)})" if extra else ""))

    @property
    def controller_key(self):
        """What the controller's system depends on."""
        return (self.controller, self.scenario, self.real_robot,
                self.options)

    def cost(self):
        """Relative cost (steps x controller x plant)."""
        sc = make_scenario(self.scenario, real_robot=self.real_robot)
        return sc.H * step_cost(self.controller) * (
            PHYSICS_COST if self.plant == "p3dx" else 1.0)


@functools.lru_cache(maxsize=None)
def pioneer_wheels():
    """The physics plant's wheels as a unicycle ``WheelGeometry``."""
    from ...systems.p3dx import p3dx_plant
    from ...systems.unicycle import WheelGeometry

    g = p3dx_plant(dt=0.05).physics.geometry
    return WheelGeometry(g.track, g.wheel_radius, g.wheel_speed_limit)


def _plant_options(plant, geometry=None, **options):
    if plant == "unicycle":
        g = geometry
        return (("track", g.track), ("wheel_radius", g.wheel_radius),
                ("wheel_speed_limit", g.wheel_speed_limit))
    if geometry is not None:
        options = dict(options, track=geometry.track,
                       wheel_radius=geometry.wheel_radius,
                       wheel_speed_limit=geometry.wheel_speed_limit)
    return tuple(sorted({**_p3dx_defaults(), **options}.items()))


def run_spec(task):
    """The :class:`RunSpec` of a :class:`~.tasks.P3dxTask`.

    Tasks with equal specs are the same run (same controller, options,
    scenario, start, noise, seed and plant).

    Examples
    --------
    >>> from zfl_analysis.paper.p3dx_experiments import build_p3dx_tasks
    >>> grids = build_p3dx_tasks(["fl1"], ["line"], 1)
    >>> sec_v = grids["sec_v"][0]                  # h = 1 s, physics
    >>> twin = [t for t in grids["comparison"] if t.real_robot
    ...         and t.plant == "p3dx" and t.noise == "none"][0]
    >>> run_spec(sec_v) == run_spec(twin)
    True
    """
    c = task.controller
    if task.grid == "sensitivity":
        _, options, dx = SENSITIVITY_VARIANTS[task.variant]
        return RunSpec(c, task.scenario, seed=task.seed,
                       options=tuple(sorted(sec_iv_options(c).items())),
                       plant="p3dx",
                       plant_options=_plant_options("p3dx", **options),
                       dx=float(dx))
    options = sec_v_options(c) if task.real_robot else sec_iv_options(c)
    geometry = pioneer_wheels() if task.grid == "comparison" else None
    return RunSpec(c, task.scenario, task.noise, task.seed, task.real_robot,
                   tuple(sorted(options.items())), task.plant,
                   _plant_options(task.plant, geometry))


@dataclass(frozen=True)
class RunChunk:
    """Distinct runs of one controller system, run in one call.

    Attributes
    ----------
    specs : tuple of RunSpec
        Sharing :attr:`RunSpec.controller_key`.
    keep : tuple of bool
        Whether the full ``RunResult`` of each spec is wanted.
    """

    specs: tuple
    keep: tuple

    @property
    def runs(self):
        """Number of runs (the progress bar counts runs, not chunks)."""
        return len(self.specs)

    @property
    def label(self):
        first = self.specs[0]
        return first.label if len(self.specs) == 1 else (
            f"{first.label} and {len(self.specs) - 1} more of "
            f"{first.controller} {first.scenario}")

    def cost(self):
        return sum(s.cost() for s in self.specs)


@dataclass(frozen=True)
class RunOutcome:
    """What one run of a chunk gives.

    Attributes
    ----------
    metrics : dict of str -> float
        Tracking metrics and the controller's numeric statistics that are
        not wall-clock times (NMPC's ``solver_failures``).
    timings : dict of str -> float
        The controller's wall-clock statistics (NMPC's solve times, ms).
    result : RunResult or None
        When the chunk's ``keep`` asked for it.
    seconds : float
        Wall time of the run (the chunk's builds included in its first).
    cpu_seconds : float
        CPU time of this process during the run (builds as above).
    worker : str
        ``host:pid``.
    """

    metrics: dict
    timings: dict
    result: object = None
    seconds: float = 0.0
    cpu_seconds: float = 0.0
    worker: str = ""


def chunk_specs(specs, keep, max_runs=MAX_RUNS):
    """Group distinct specs into :class:`RunChunk`\\ s.

    Parameters
    ----------
    specs : sequence of RunSpec
        Distinct.
    keep : sequence of bool
        One per spec.
    max_runs : int, default :data:`MAX_RUNS`
        Largest chunk (>= 1).

    Returns
    -------
    list of RunChunk
        Specs of one :attr:`RunSpec.controller_key` in their order, split
        every `max_runs`; every spec appears once.
    """
    if isinstance(max_runs, bool) or not isinstance(max_runs, int) \
            or max_runs < 1:
        raise ValueError(f"max_runs must be an integer >= 1, got "
                         f"{max_runs!r}")
    groups = {}
    for spec, k in zip(specs, keep):
        groups.setdefault(spec.controller_key, []).append((spec, bool(k)))
    return [RunChunk(tuple(s for s, _ in members[at:at + max_runs]),
                     tuple(k for _, k in members[at:at + max_runs]))
            for members in groups.values()
            for at in range(0, len(members), max_runs)]


def run_chunk(chunk):
    """Run a :class:`RunChunk` (top level, so executors can ship it).

    The controller is built once; the runs of each distinct plant go
    through one lock-step :func:`zfl_analysis.run_batch` with that
    controller and plant (seed k starts at :func:`~.poses.start_pose` and,
    at a noisy level, draws wheel noise k).

    Returns
    -------
    list of RunOutcome
        In the order of ``chunk.specs``; each run's ``seconds`` and
        ``cpu_seconds`` are its share of the chunk's (builds included).
    """
    from ...batch import run_batch
    from ...systems.controllers import controller as make_controller
    from ...systems.controllers import needs_scenario
    from ...systems.plants import named_plant
    from ...systems.unicycle import WheelGeometry

    first = chunk.specs[0]
    for spec in chunk.specs:
        if spec.controller_key != first.controller_key:
            raise ValueError(f"a chunk's runs share one controller: "
                             f"{spec.label!r} after {first.label!r}")
    w0, c0 = time.perf_counter(), time.process_time()
    sc = make_scenario(first.scenario, real_robot=first.real_robot)
    extra = ({"scenario": sc, "dt": sc.h}
             if needs_scenario(first.controller) else {})
    ctrl = make_controller(first.controller, **extra, **dict(first.options))
    groups = {}
    for i, spec in enumerate(chunk.specs):
        groups.setdefault((spec.plant, spec.plant_options), []).append(i)
    found = [None] * len(chunk.specs)
    for (plant, plant_options), rows in groups.items():
        kw = dict(plant_options)
        system = (named_plant("unicycle", dt=sc.h,
                              geometry=WheelGeometry(**kw))
                  if plant == "unicycle" else
                  named_plant("p3dx", dt=sc.h, **kw))
        specs = [chunk.specs[i] for i in rows]
        keep = any(chunk.keep[i] for i in rows)
        res = run_batch(
            ctrl, sc, seeds=[s.seed for s in specs],
            noise=[s.noise for s in specs],
            initial_poses=[start_pose(sc.initial_pose, s.seed, s.dx)
                           for s in specs],
            plant=system, keep="all" if keep else "metrics")
        names = [c for c in res.metrics.columns if c not in _NOT_METRICS]
        for j, i in enumerate(rows):
            row = res.metrics.iloc[j]
            found[i] = ({m: float(row[m]) for m in names},
                        res[j] if chunk.keep[i] else None)
    seconds = (time.perf_counter() - w0) / len(found)
    cpu = (time.process_time() - c0) / len(found)
    host = _host()
    return [RunOutcome({m: v for m, v in values.items() if not is_timing(m)},
                       {m: v for m, v in values.items() if is_timing(m)},
                       result, seconds, cpu, host)
            for values, result in found]
