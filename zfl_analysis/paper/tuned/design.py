"""The design of the cross-validated tuned comparison: folds, box, seeds.

Everything the study's numbers depend on is a field of
:class:`TunedDesign`; the draws are functions of it alone, so the study
is deterministic from ``design.seed``:

- **folds** (:func:`folds`): leave one scenario out — for each of the
  paper's five scenarios, tune on the other four and test on it; plus
  the fold ``"all"`` (tuned on all five, nothing held out), whose
  parameters are the loadable ones (:func:`~.options.tuned_options`);
- **start poses** (:func:`start_poses`): the scenario's own start pose
  plus a uniform draw in the box ``±box_xy`` m in x and y and
  ``±box_theta_deg`` degrees in θ, from a generator seeded by
  ``(seed, stream, fold, scenario)``: the training stream (0) and the
  test stream (1) never share a draw;
- **noise seeds**: training runs use :func:`train_noise_seeds` (below
  :data:`TEST_NOISE_BASE`), test runs :func:`eval_noise_seeds` (from it):
  disjoint, so a test run never repeats a training run's wheel noise.
"""
from dataclasses import dataclass, replace
import math
import zlib

import numpy as np

from ...scenarios import scenario as make_scenario
from ...systems.controllers import controller_spec
from ..catalog import paper_controllers, paper_scenarios, rival_controllers

__all__ = ["TunedDesign", "QUICK", "ALL", "folds", "start_poses",
           "training_scenarios", "held_out_scenario", "train_noise_seeds",
           "eval_noise_seeds", "tune_seed", "tuned_controllers",
           "untuned_controllers", "TEST_NOISE_BASE"]

#: Name of the fold tuned on every scenario (nothing held out).
ALL = "all"
#: Test runs use noise seeds from here on; training seeds stay below.
TEST_NOISE_BASE = 100_000
#: Draw streams of the start-pose generator.
_TRAIN, _TEST = 0, 1
#: Rivals that are run at their defaults as a reference, never tuned:
#: NMPC (one run costs ~3.5 s against ~0.05-0.3 s; docs/method.md §18).
UNTUNED = ("nmpc",)


def tuned_controllers():
    """The paper's four and every registered rival with a tunable space,
    except :data:`UNTUNED`."""
    rivals = [c for c in rival_controllers()
              if controller_spec(c).tunable and c not in UNTUNED]
    return tuple(paper_controllers()) + tuple(rivals)


def untuned_controllers():
    """Registered rivals run untuned, as the reference (:data:`UNTUNED`)."""
    return tuple(c for c in UNTUNED if c in rival_controllers())


@dataclass(frozen=True)
class TunedDesign:
    """Every choice the tuned comparison depends on.

    Attributes
    ----------
    budget : int
        Closed-loop runs of every ``zfl.tune`` call (every controller,
        every fold).
    train_draws : int
        Start poses per training scenario.
    train_seeds : int
        Wheel-noise seeds of every training start pose.
    test_draws : int
        M: test runs (start pose + noise seed) on the held-out scenario.
    seed : int
        The study's seed (optimizer seeds and every draw follow from it).
    box_xy : float
        Half-width of the start-position box, m.
    box_theta_deg : float
        Half-width of the start-heading box, degrees.
    h : float
        Sample time, s.
    noise : str
        Wheel-noise level of every run.
    objective : str
        The tuned metric (lower is better).
    plants : tuple of str
        Test plants.
    controllers : tuple of str, optional
        Tuned controllers (default :func:`tuned_controllers`).
    references : tuple of str, optional
        Untuned references (default :func:`untuned_controllers`).
    scenarios : tuple of str, optional
        Default the paper's five.
    """

    budget: int = 200
    train_draws: int = 2
    train_seeds: int = 1
    test_draws: int = 10
    seed: int = 0
    box_xy: float = 0.25
    box_theta_deg: float = 15.0
    h: float = 0.05
    noise: str = "low"
    objective: str = "IAE_D"
    plants: tuple = ("unicycle", "p3dx")
    controllers: tuple = None
    references: tuple = None
    scenarios: tuple = None

    def __post_init__(self):
        for name in ("budget", "train_draws", "train_seeds", "test_draws"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise ValueError(f"TunedDesign.{name} must be a positive "
                                 f"integer, got {v!r}")
        for name in ("box_xy", "box_theta_deg", "h"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v)
                    and v >= 0):
                raise ValueError(f"TunedDesign.{name} must be a finite "
                                 f"number >= 0, got {v!r}")
        if self.h <= 0:
            raise ValueError(f"TunedDesign.h must be > 0 s, got {self.h!r}")
        if self.train_seeds > 100:
            raise ValueError(f"TunedDesign.train_seeds must be <= 100 (each"
                             f" fold has 100 noise seeds), got "
                             f"{self.train_seeds!r}")
        object.__setattr__(self, "controllers", tuple(
            self.controllers if self.controllers is not None
            else tuned_controllers()))
        object.__setattr__(self, "references", tuple(
            self.references if self.references is not None
            else untuned_controllers()))
        object.__setattr__(self, "scenarios", tuple(
            self.scenarios if self.scenarios is not None
            else paper_scenarios()))
        object.__setattr__(self, "plants", tuple(self.plants))
        if len(self.scenarios) < 2:
            raise ValueError("leave-one-scenario-out needs at least two "
                             f"scenarios, got {self.scenarios!r}")

    def as_dict(self):
        """The design as plain values (for the outputs' header)."""
        return {k: (list(v) if isinstance(v, tuple) else v)
                for k, v in self.__dict__.items()}


#: A small design for smoke tests (two scenarios, tiny budgets).
QUICK = dict(budget=40, train_draws=1, train_seeds=1, test_draws=3,
             controllers=("fl1", "purepursuit"), references=(),
             scenarios=("line", "circle"), plants=("unicycle",))


def folds(design):
    """``[(held_out, training scenarios)]``: each scenario held out once,
    then ``(ALL, every scenario)``."""
    scen = list(design.scenarios)
    out = [(s, tuple(x for x in scen if x != s)) for s in scen]
    return out + [(ALL, tuple(scen))]


def _fold_index(design, fold):
    scen = list(design.scenarios)
    return len(scen) if fold == ALL else scen.index(fold)


def start_poses(design, scenario_name, n, stream, fold):
    """`n` start poses of a scenario: its own pose plus a uniform draw in
    the box.

    Parameters
    ----------
    design : TunedDesign
    scenario_name : str
    n : int
    stream : {"train", "test"}
    fold : str
        The fold (held-out scenario or :data:`ALL`); the test draws of a
        scenario are the same in every fold that tests it (only its own).

    Returns
    -------
    ndarray, shape (n, 3)
        ``(x, y, theta)`` in m, m, rad.

    Examples
    --------
    >>> d = TunedDesign()
    >>> start_poses(d, "line", 2, "test", "line").shape
    (2, 3)
    """
    k = {"train": _TRAIN, "test": _TEST}[stream]
    si = list(design.scenarios).index(scenario_name)
    fi = 0 if stream == "test" else _fold_index(design, fold)
    rng = np.random.default_rng([design.seed, k, fi, si])
    base = np.array(make_scenario(scenario_name, h=design.h).initial_pose)
    half = np.array([design.box_xy, design.box_xy,
                     math.radians(design.box_theta_deg)])
    return base + rng.uniform(-1.0, 1.0, size=(n, 3)) * half


def training_scenarios(design, fold, training):
    """The training set of a fold as :class:`~zfl_analysis.Scenario`
    objects, ``design.train_draws`` per training scenario, each started
    at its own pose of :func:`start_poses` (what ``zfl.tune`` receives as
    ``scenarios``)."""
    out = []
    for s in training:
        sc = make_scenario(s, h=design.h)
        for pose in start_poses(design, s, design.train_draws, "train", fold):
            out.append(replace(sc, initial_pose=tuple(map(float, pose))))
    return out


def held_out_scenario(design, name):
    """The held-out scenario at the design's h."""
    return make_scenario(name, h=design.h)


def train_noise_seeds(design, fold):
    """Wheel-noise seeds of a fold's training runs (below
    :data:`TEST_NOISE_BASE`)."""
    fi = _fold_index(design, fold)
    return [1_000 + 100 * fi + k for k in range(design.train_seeds)]


def eval_noise_seeds(design):
    """Wheel-noise seeds of the M test runs of every held-out scenario."""
    return [TEST_NOISE_BASE + j for j in range(design.test_draws)]


def tune_seed(design, controller, fold):
    """The optimizer seed of one ``zfl.tune`` call (from the study's seed,
    the controller's name and the fold; stable across runs and
    machines)."""
    ss = np.random.SeedSequence([design.seed, zlib.crc32(
        controller.encode()), _fold_index(design, fold)])
    return int(ss.generate_state(1)[0])
