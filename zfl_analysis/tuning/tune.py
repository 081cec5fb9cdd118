"""Equal-budget tuning: :func:`tune`.

Every controller is tuned the same way, so that a comparison of tuned
controllers is a comparison of the laws, not of how much care each got:

- the **space** is the controller's declared
  :class:`~zfl_analysis.systems.controllers.spec.Tunable` dimensions
  (:class:`~.space.ParameterSpace`), searched in the unit cube;
- the **optimizer** is SciPy's ``differential_evolution`` (well kept,
  already a core dependency, population-based so that a whole generation
  is evaluated in one call), ``vectorized=True``, ``polish=False``, no
  early stop (``tol = atol = 0``): every controller gets its whole budget;
- the **budget** is counted in closed-loop runs: a candidate costs
  ``len(scenarios) * len(seeds)`` runs; the population and the number of
  generations follow from the budget (:func:`plan`), and the controller's
  default point is one member of the first population;
- each **generation** is evaluated as one :func:`zfl_analysis.run_batch`
  per training scenario (candidates × seeds rows), training scenarios
  that differ only in their start pose as one batch together (each row
  started at its own pose: the same numbers, fewer lock-step loops;
  :func:`_pose_groups`). The controller is
  built once per scenario and the candidates are its run-time
  ``params`` (the fuzzy maps' core warps, ``p``, the FOU, FL-PID's and the
  classic trackers' gains), so a generation steps as ONE lock-step group
  (docs/method.md §16); a controller whose tuned parameters are not all
  run-time parameters of a lock-step block (NMPC's weights) passes them as
  options instead, one group per candidate;
- the **objective** is the sum over the scenarios of the seed-mean of a
  metric (default ``IAE_D``, m·s). A candidate whose run fails (an error
  naming the run) scores +inf and keeps its message in the history;
- **deterministic** from `seed` (the optimizer's generator) and the run
  seeds; the objectives are bit-identical to ``zfl.run`` per candidate,
  so the result is the per-candidate path's.

Cost (``benchmarks/bench_tune.py``, docs/method.md §16): FL with a
budget of 2,000 runs over four scenarios, 38.5 CPU-s (124 s wall on a
machine loaded 5x over; 608 s before a generation was one group); Z-FL
67 CPU-s, Kanayama 31 CPU-s; NMPC (not population-batched) about 3.5
CPU-s a run.
"""
from dataclasses import dataclass, field, replace
import math

import numpy as np

from ..batch import run_batch
from ..scenarios import Scenario, scenario as make_scenario
from ..systems.controllers import controller_spec
from .space import ParameterSpace

__all__ = ["tune", "TuneResult", "plan"]

#: Smallest population DE can work with (it draws 3 others per member).
MIN_POPULATION = 5


def plan(budget, runs_per_candidate, dim):
    """Population size and generations for a budget.

    Parameters
    ----------
    budget : int
        Closed-loop runs available.
    runs_per_candidate : int
    dim : int
        Number of tuned parameters.

    Returns
    -------
    population, generations : int
        ``population * (generations + 1) * runs_per_candidate <= budget``
        (the first population is generation 0). The population is
        ``10 * dim`` (SciPy's default 15 per dimension is for long runs),
        at least :data:`MIN_POPULATION`, and shrunk so that at least four
        generations fit.

    Examples
    --------
    >>> plan(2000, 4, 3)
    (30, 15)
    """
    budget, runs_per_candidate = int(budget), int(runs_per_candidate)
    candidates = budget // runs_per_candidate
    if candidates < 2 * MIN_POPULATION:
        raise ValueError(
            f"budget {budget} runs buys {candidates} candidates of "
            f"{runs_per_candidate} runs; differential evolution needs at "
            f"least {2 * MIN_POPULATION} (two populations of "
            f"{MIN_POPULATION}): raise the budget or use fewer scenarios "
            "or seeds")
    population = max(MIN_POPULATION, min(10 * dim, candidates // 5))
    return population, candidates // population - 1


@dataclass
class TuneResult:
    """What :func:`tune` found.

    Attributes
    ----------
    controller : str
    options : dict
        The best candidate's controller options (``zfl.run(**options)``).
    objective : float
        Its objective (sum over the training scenarios).
    default_options : dict
    default_objective : float
        The controller's default point, evaluated in the first population.
    history : pandas.DataFrame
        One row per candidate: ``generation``, the parameters, the
        objective, one column per scenario, ``error``.
    runs : int
        Closed-loop runs spent (at most the budget).
    budget : int
    settings : dict
        Everything the result depends on (scenarios, seeds, noise,
        objective, seed, population, generations, plant).
    """

    controller: str
    options: dict
    objective: float
    default_options: dict
    default_objective: float
    history: object
    runs: int
    budget: int
    settings: dict = field(default_factory=dict)

    def rule_base(self):
        """The tuned rule base of a fuzzy controller (its core warps
        applied), or None for a controller without ``core_warp``."""
        warp = self.options.get("core_warp")
        if not warp:
            return None
        from ..fuzzy import load_rule_base
        from ..fuzzy.reshape import with_warped_cores
        from ..maps import resolve_omega_max
        rb = self.options.get("rule_base")
        if rb is None or not hasattr(rb, "n_rules"):
            w = resolve_omega_max(self.options.get("omega_max", "rad_s"))
            rb = load_rule_base(rb, scales={"omega_max": w})
        return with_warped_cores(rb, **warp)

    def write_rule_base(self, path):
        """Write :meth:`rule_base` as a rule file (TOML) any user can load
        with ``rule_base=``; returns the Path."""
        from ..fuzzy.rulefile_writer import write_rule_base
        rb = self.rule_base()
        if rb is None:
            raise ValueError(f"{self.controller} has no tuned rule base (no "
                             "core_warp among its tuned parameters)")
        header = (f"Tuned by zfl_analysis.tune: {self.controller}, "
                  f"objective {self.settings.get('objective')} = "
                  f"{self.objective:.6g} over {self.settings.get('scenarios')}"
                  f"\ncore warps {self.options['core_warp']} applied to the "
                  "shipped Table 1 cores (docs/method.md)")
        return write_rule_base(rb, path, header=header)


def _probe_params(controller, scenario, base):
    spec = controller_spec(controller)
    extra = {"scenario": scenario} if spec.needs_scenario else {}
    return dict(spec.build(**extra, **base).params)


def tune(controller, *, scenarios, budget, seeds=(0,), noise="low",
         objective="IAE_D", seed=0, plant="unicycle", real_robot=False,
         h=None, options=None, progress=None):
    """Tune a controller's declared parameters under a budget of runs.

    Parameters
    ----------
    controller : str
        A registered controller with a tunable space.
    scenarios : sequence of str
        Training scenarios.
    budget : int
        Closed-loop runs (the same for every controller of a comparison).
    seeds : sequence of int, default (0,)
        Run seeds (wheel noise) of every candidate on every scenario.
    noise : {"none", "low", "high"} or float, default "low"
    objective : str, default "IAE_D"
        A metric of :func:`zfl_analysis.run` (lower is better).
    seed : int, default 0
        The optimizer's seed.
    plant : {"unicycle", "p3dx"}, default "unicycle"
    real_robot : bool, h : float, optional
        Run configuration, as :func:`zfl_analysis.run_batch`.
    options : dict, optional
        Fixed options beneath the tuned ones (e.g. ``omega_max``).
    progress : callable, optional
        Called as ``progress(runs_done, budget)`` after each generation.

    Returns
    -------
    TuneResult

    Examples
    --------
    >>> import zfl_analysis as zfl
    >>> res = zfl.tune("purepursuit", scenarios=["line"], budget=40)
    >>> res.runs <= 40, sorted(res.options)
    (True, ['lookahead_time'])
    """
    import pandas as pd
    from scipy.optimize import differential_evolution

    scenarios = list(scenarios)
    seeds = [int(s) for s in seeds]
    if not scenarios or not seeds:
        raise ValueError("tune needs at least one scenario and one seed")
    base = dict(options or {})
    space = ParameterSpace.of(controller)
    per_candidate = len(scenarios) * len(seeds)
    population, generations = plan(budget, per_candidate, space.dim)
    probe = _probe_params(controller, scenarios[0], base)
    default_values, _ = space.defaults(probe)
    records, spent = [], [0]
    runner = _Runner(controller, base, space, noise, seeds, plant,
                     real_robot, h)
    groups = _pose_groups(scenarios)

    def evaluate(z):
        """Objective of the candidates ``z`` (shape (d, S), DE's layout)."""
        zs = np.atleast_2d(np.asarray(z, dtype=float).T)
        values = space.values(zs)
        cands = [space.options(v, base) for v in values]
        per_scen = np.zeros((len(cands), len(scenarios)))
        errs = [[""] * len(cands) for _ in scenarios]
        for group in groups:
            per_scen[:, group] = runner.scores_poses(
                [scenarios[k] for k in group], cands, objective,
                [errs[k] for k in group])
        # a candidate's first error in the scenarios' order
        errors = [next((e[i] for e in errs if e[i]), "")
                  for i in range(len(cands))]
        spent[0] += len(cands) * per_candidate
        total = per_scen.sum(axis=1)
        generation = len({r["generation"] for r in records})
        for i, opts in enumerate(cands):
            rec = {"generation": generation}
            rec.update(zip(space.names, values[i]))
            rec["objective"] = total[i]
            rec.update(zip(scenarios, per_scen[i]))
            rec["error"] = errors[i]
            records.append(rec)
        if progress is not None:
            progress(spent[0], budget)
        return total

    init = _initial_population(space, population, default_values, seed)
    differential_evolution(
        evaluate, [(0.0, 1.0)] * space.dim, maxiter=generations,
        popsize=1, init=init, tol=0.0, atol=0.0, polish=False,
        vectorized=True, updating="deferred", seed=seed)
    history = pd.DataFrame(records)
    finite = history[np.isfinite(history["objective"])]
    if finite.empty:
        raise RuntimeError(f"tuning {controller}: every candidate failed; "
                           f"first error: {history['error'].iloc[0]}")
    best = finite["objective"].idxmin()
    best_values = history.loc[best, list(space.names)].to_numpy(float)
    default = history.iloc[0]
    return TuneResult(
        controller, space.options(best_values, base),
        float(history.loc[best, "objective"]),
        space.options(default_values, base), float(default["objective"]),
        history, spent[0], int(budget),
        {"scenarios": scenarios, "seeds": seeds, "noise": noise,
         "objective": objective, "seed": seed, "population": population,
         "generations": generations, "plant": plant,
         "real_robot": real_robot, "h": h, "options": base})


def _pose_groups(scenarios):
    """Indices of the training scenarios grouped by everything but the
    start pose (``[[0, 1], [2, 3], ...]`` for two start poses of each
    path): one lock-step batch per group, its rows started at their own
    poses. A scenario name is its own group."""
    groups = {}
    for k, sc in enumerate(scenarios):
        key = (replace(sc, initial_pose=(0.0, 0.0, 0.0))
               if isinstance(sc, Scenario) else ("name", k))
        groups.setdefault(key, []).append(k)
    return list(groups.values())


def _initial_population(space, population, default_values, seed):
    """Latin hypercube of `population` points, the first replaced by the
    controller's default point (so the default is always a candidate)."""
    from scipy.stats import qmc
    pts = qmc.LatinHypercube(d=space.dim, seed=seed).random(population)
    pts[0] = space.unit(default_values)
    return pts


class _Runner:
    """Evaluates candidates on one scenario: :meth:`scores`.

    With every tuned parameter a run-time parameter of a controller that
    has a lock-step ``batch`` (all but NMPC), the controller is built
    once per scenario (`base` options) and the candidates go to
    :func:`~zfl_analysis.run_batch` as per-run ``params``: one lock-step
    group per call, and the fuzzy maps of the candidates built once for
    all the scenarios (the map's variant cache). Otherwise the candidates
    are per-run ``options`` (run_batch groups the runs by the system they
    build).
    """

    def __init__(self, controller, base, space, noise, seeds, plant,
                 real_robot, h):
        self.controller, self.base, self.space = controller, base, space
        self.noise, self.seeds, self.plant = noise, seeds, plant
        self.real_robot, self.h = real_robot, h
        self.spec = controller_spec(controller)
        self.heads = sorted({t.name.split(".")[0] for t in space.tunables})
        self._systems = {}

    def _system(self, scenario):
        """The controller for `scenario` built from the base options, or
        None when the candidates must be options."""
        key = scenario if isinstance(scenario, str) else id(scenario)
        if key not in self._systems:
            sc = (scenario if isinstance(scenario, Scenario) else
                  make_scenario(scenario, real_robot=self.real_robot,
                                h=self.h))
            extra = ({"scenario": sc, "dt": sc.h}
                     if self.spec.needs_scenario else {})
            ctrl = self.spec.build(**extra, **self.base)
            ok = callable(getattr(ctrl, "batch", None)) and all(
                k in ctrl.params for k in self.heads)
            self._systems[key] = ctrl if ok else None
        return self._systems[key]

    def _run(self, scenario, cands, seeds):
        ctrl = self._system(scenario)
        rows = [c for c in cands for _ in seeds]
        common = dict(seeds=[s for _ in cands for s in seeds],
                      noise=self.noise, plant=self.plant,
                      real_robot=self.real_robot, h=self.h, keep="metrics")
        if ctrl is None:
            return run_batch(self.controller, scenario, options=rows,
                             **common)
        # the candidate's tuned values (mapping options merged with the
        # base's, as space.options made them); the blocks check them
        return run_batch(ctrl, scenario, params=[
            {k: c[k] for k in self.heads} for c in rows], **common)

    def scores_poses(self, scens, cands, objective, errors):
        """`objective` ``(len(cands), len(scens))`` for scenarios that
        differ only in their start pose: one run_batch over scenarios x
        candidates x seeds (each row started at its scenario's pose; row
        for row the per-scenario batch's numbers, so only the number of
        lock-step loops changes). On an error, or for candidates that are
        options (no lock-step controller), scenario by scenario
        (:meth:`scores`); `errors` is one list per scenario."""
        out = np.empty((len(cands), len(scens)))
        ctrl = self._system(scens[0]) if len(scens) > 1 else None
        if ctrl is not None:
            n_seeds, m = len(self.seeds), len(cands) * len(self.seeds)
            rows = [{k: c[k] for k in self.heads}
                    for _ in scens for c in cands for _ in self.seeds]
            try:
                res = run_batch(
                    ctrl, scens[0], params=rows,
                    seeds=[s for _ in scens for _ in cands
                           for s in self.seeds],
                    initial_poses=np.repeat(
                        [sc.initial_pose for sc in scens], m, axis=0),
                    noise=self.noise, plant=self.plant,
                    real_robot=self.real_robot, h=self.h, keep="metrics")
                if objective in res.metrics:
                    vals = res.metrics[objective].to_numpy(float)
                    return vals.reshape(len(scens), len(cands),
                                        n_seeds).mean(axis=2).T
            except (ValueError, RuntimeError, ArithmeticError):
                pass
        for k, sc in enumerate(scens):
            out[:, k] = self.scores(sc, cands, objective, errors[k])
        return out

    def scores(self, scenario, cands, objective, errors):
        """Seed-mean of `objective` of every candidate on `scenario`: one
        run_batch over candidates × seeds; on an error, candidate by
        candidate (a failing candidate scores +inf, its message kept in
        `errors`)."""
        n_seeds = len(self.seeds)
        try:
            res = self._run(scenario, cands, self.seeds)
            if objective not in res.metrics:
                raise KeyError(
                    f"objective {objective!r} is not a metric of "
                    f"{self.controller}'s runs; metrics: "
                    + ", ".join(res.metrics.columns))
            vals = res.metrics[objective].to_numpy(float)
            return vals.reshape(len(cands), n_seeds).mean(axis=1)
        except (ValueError, RuntimeError, ArithmeticError):
            pass
        out = np.empty(len(cands))
        for i, c in enumerate(cands):
            try:
                res = self._run(scenario, [c], self.seeds)
                out[i] = float(res.metrics[objective].mean())
            except (ValueError, RuntimeError, ArithmeticError) as exc:
                out[i] = math.inf
                errors[i] = errors[i] or f"{scenario}: {exc}"
        return out
