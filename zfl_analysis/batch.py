"""N tracking runs in lock-step: :func:`run_batch` and :class:`BatchResult`.

``zfl.run_batch("zfl", "circle", seeds=range(1000), noise="high")`` runs
1,000 closed loops at once: at each time step one vectorised evaluation
of the plant, the monitor and the controller over all loops
(:class:`~zfl_analysis.simulation_batch.FusedBatchLoop`). Run i equals
``zfl.run(...)`` with the same seed, noise, initial pose and options
(to 1e-12; docs/method.md, "Lock-step batch simulation").
"""
import dataclasses
import numbers
from collections.abc import Mapping

import control as ct
import numpy as np

from ._checks import check_choice
from .experiment import DEFAULT_SEED, RunResult
from .metrics import tracking_failure_rows, tracking_metrics_rows
from .noise import wheel_noise_rows
from .perturbations import (Perturbation, SEED_PARAM, check_perturbations,
                            plant_options)
from .scenarios import Scenario, scenario as make_scenario
from .signals import REFERENCE_OUTPUT
from .simulation import _check_params, closed_loop
from .simulation_batch import FusedBatchLoop
from .systems.batch import in_run
from .systems.controllers import controller_spec, needs_scenario
from .systems.fuzzy_map import FuzzyController, firing_map, recorded_firing
from .systems.protocols import check_records_firing
from .systems.plants import named_plant
from .systems.unicycle import WheelGeometry, unicycle

__all__ = ["run_batch", "BatchResult", "KEEP"]

#: What :func:`run_batch` keeps: everything, or the metrics only.
KEEP = ("all", "metrics")
#: Loops stepped together at most (bounds the working memory of one pass:
#: about 2 kB per loop and sample).
CHUNK = 1024

_PER_RUN = ("seeds", "noise", "initial_poses", "options", "params")


def _is_mapping_or_none(v):
    return v is None or isinstance(v, Mapping)


def _perturbations_arg(perturbations):
    """One tuple of declarations for every run, or a list of N tuples."""
    if perturbations is None or isinstance(perturbations, Perturbation):
        return check_perturbations(perturbations)
    if isinstance(perturbations, (str, bytes, Mapping)):
        return check_perturbations(perturbations)      # raises, naming it
    entries = list(perturbations)
    if entries and all(isinstance(e, Perturbation) for e in entries):
        return tuple(entries)
    return [check_perturbations(e, f"perturbations[{i}]")
            for i, e in enumerate(entries)]


def _per_run(seeds, noise, initial_poses, options, params,
             perturbations=()):
    """Each argument as a scalar (broadcast) or a list, and N."""
    values = {"perturbations": _perturbations_arg(perturbations)}
    if seeds is None or (isinstance(seeds, numbers.Integral)
                         and not isinstance(seeds, bool)):
        values["seeds"] = DEFAULT_SEED if seeds is None else seeds
    elif isinstance(seeds, (str, bytes, Mapping, float, bool)):
        raise TypeError(f"seeds must be an int or a sequence of ints, got "
                        f"{seeds!r}")
    else:
        values["seeds"] = list(seeds)
    values["noise"] = (noise if isinstance(noise, (str, numbers.Real))
                       else list(noise))
    if initial_poses is None:
        values["initial_poses"] = None
    else:
        if isinstance(initial_poses, (str, bytes)):
            raise TypeError(f"initial_poses must be an array of (x, y, "
                            f"theta), got {initial_poses!r}")
        try:
            arr = np.array(initial_poses, dtype=float)
        except (TypeError, ValueError) as exc:
            raise TypeError(f"initial_poses must be (x, y, theta) or an (N, "
                            f"3) array of numbers: {exc}") from None
        if arr.shape == (3,):
            values["initial_poses"] = arr
        elif arr.ndim == 2 and arr.shape[1] == 3:
            values["initial_poses"] = list(arr)
        else:
            raise ValueError(f"initial_poses must have shape (3,) or (N, 3)"
                             f", got {arr.shape}")
    for key, value in (("options", options), ("params", params)):
        if _is_mapping_or_none(value):
            values[key] = dict(value or {})
        elif isinstance(value, (str, bytes)):
            raise TypeError(f"{key} must be a dict or a sequence of dicts, "
                            f"got {value!r}")
        else:
            value = list(value)
            bad = [i for i, v in enumerate(value) if not _is_mapping_or_none(v)]
            if bad:
                raise TypeError(f"{key}[{bad[0]}] must be a dict, got "
                                f"{value[bad[0]]!r}")
            values[key] = [dict(v or {}) for v in value]
    lengths = {k: len(v) for k, v in values.items() if isinstance(v, list)}
    empty = [k for k, n in lengths.items() if n == 0]
    if empty:
        raise ValueError(f"{empty[0]} is empty: give at least one value "
                         "(N runs come from the lengths of seeds, noise, "
                         "initial_poses, options, params, perturbations)")
    if len(set(lengths.values())) > 1:
        raise ValueError(
            "per-run arguments disagree in length: " + ", ".join(
                f"{k} has {n}" for k, n in lengths.items())
            + "; each is one value for every run or a sequence of N")
    n = next(iter(lengths.values()), 1)
    return n, {k: (v if isinstance(v, list) else [v] * n)
               for k, v in values.items()}


def _key(options):
    """A grouping key of an options dict (reprs: values may be unhashable)."""
    return tuple(sorted((k, repr(v)) for k, v in options.items()))


def _scalar_items(d):
    return {k: v for k, v in d.items() if isinstance(v, (str, int, float))}


@dataclasses.dataclass(eq=False)
class _Group:
    """Runs that share one built loop."""
    loop: object
    controller: object
    plant: object
    rows: np.ndarray
    states: object = None          # (n_group, nstates, T) or None


class BatchResult:
    """The outcome of :func:`run_batch`: N runs of one controller and scenario.

    Attributes
    ----------
    controller : str
        Controller name.
    scenario : Scenario
        The scenario (each run's own initial pose is in :attr:`metrics`
        when `initial_poses` was given).
    time : ndarray, shape (T,)
        Sample times, s.
    metrics : pandas.DataFrame
        One row per run (index ``run``): the run's ``seed``, ``noise``, its
        options and params (one column per key), its initial pose
        (``x0, y0, theta0``) and every metric of
        :attr:`RunResult.metrics <zfl_analysis.RunResult.metrics>`.
    outputs : ndarray, shape (N, 9, T) or None
        Loop outputs per run, in the order of :attr:`output_labels`
        (``x, y, theta, v, omega, D, phi_e, xr_out, yr_out``); None with
        ``keep="metrics"``.
    output_labels : list of str
    firing : list or None
        With ``record_firing=True``: run i's rule activations at every
        step (a RuleFiring, ``values`` ``(T, n_rules)``; FL-PID a dict of
        them per loop; also ``result[i].firing``); else None.

    Notes
    -----
    ``len(result)`` is N; iterating yields :class:`~zfl_analysis.RunResult`
    objects; ``result[i]`` is run i as :func:`zfl_analysis.run` returns it
    (a ``control.TimeResponseData`` response, the same metrics, info and
    statistics); ``result.signal("x")`` is the ``(N, T)`` array of one
    output.

    Examples
    --------
    >>> import zfl_analysis as zfl
    >>> mc = zfl.run_batch("fl1", zfl.scenario("line", T=1.0), seeds=range(2),
    ...                    noise="high")
    >>> len(mc), mc.signal("x").shape                   # N runs, (N, samples)
    (2, (2, 21))
    >>> list(mc.metrics["seed"]), mc[1].seed
    ([0, 1], 1)
    """

    def __init__(self, controller, scenario, time, metrics, outputs,
                 output_labels, runs, groups, noise_inputs, reference,
                 statistics, infos, firing=None):
        self.controller, self.scenario, self.time = controller, scenario, time
        self.metrics = metrics
        self.outputs = outputs
        self.output_labels = list(output_labels)
        self._runs = runs
        self._groups = groups
        self._noise = noise_inputs
        self._reference = reference
        self._statistics = statistics
        self._infos = infos
        self.firing = firing

    def __len__(self):
        return len(self._runs)

    def __iter__(self):
        return (self[i] for i in range(len(self)))

    def signal(self, name):
        """One loop output for every run, ``(N, T)`` (units of the signal)."""
        self._need_trajectories()
        return self.outputs[:, self.output_labels.index(name)]

    def _need_trajectories(self):
        if self.outputs is None:
            raise ValueError("this batch was run with keep='metrics': no "
                             "trajectories were kept; run it with "
                             "keep='all' (the default) to index runs")

    def __getitem__(self, i):
        """Run i as a :class:`~zfl_analysis.RunResult`."""
        if isinstance(i, bool) or not isinstance(i, numbers.Integral):
            raise TypeError(f"a batch is indexed by run number, got {i!r}")
        n = len(self)
        if not -n <= i < n:
            raise IndexError(f"run {i} out of range for a batch of {n} runs")
        i = int(i) % n
        self._need_trajectories()
        run = self._runs[i]
        group = self._groups[run["group"]]
        local = int(np.searchsorted(group.rows, i))
        sys = group.loop.system
        U = np.vstack([self._reference, self._noise[i]])
        resp = ct.TimeResponseData(
            self.time, self.outputs[i], group.states[local], U,
            issiso=sys.issiso(), output_labels=sys.output_labels,
            input_labels=sys.input_labels, state_labels=sys.state_labels,
            sysname=sys.name, params=dict(run["params"]) or None,
            title="Input/output response for " + sys.name, success=True)
        return RunResult(self.controller, run["scenario"], run["noise"],
                         run["seed"], resp, dict(run["metrics"]),
                         self._infos[i],
                         self._statistics[i],
                         None if self.firing is None else self.firing[i])

    def run_records(self):
        """Each run's identity and metrics, as :func:`zfl_analysis.metrics_table`
        reads them.

        Returns
        -------
        list of dict
            Per run: ``scenario`` (name), ``controller``, ``noise``,
            ``seed``, ``run`` (its index) and ``metrics`` (a dict, as
            :attr:`RunResult.metrics <zfl_analysis.RunResult.metrics>`).
            Available with ``keep="metrics"`` too.
        """
        return [{"scenario": run["scenario"].name,
                 "controller": self.controller, "noise": run["noise"],
                 "seed": run["seed"], "run": i,
                 "metrics": dict(run["metrics"])}
                for i, run in enumerate(self._runs)]

    def __repr__(self):
        return (f"<BatchResult {self.controller!r} on "
                f"{self.scenario.name!r}: {len(self)} runs of "
                f"{len(self.time)} samples>")


def _build_controller(controller, options, sc, reads):
    if isinstance(controller, str):
        extra = {"scenario": sc, "dt": sc.h} if reads else {}
        return controller_spec(controller).build(**extra, **options)
    return controller


def _build_plant(plant, sc, geometry, options=None):
    if isinstance(plant, str):
        return named_plant(plant, dt=sc.h, geometry=geometry,
                           **(options or {}))
    if plant is None:
        return unicycle(dt=sc.h, geometry=geometry or WheelGeometry())
    if not isinstance(plant, ct.InputOutputSystem):
        raise TypeError(f"plant must be 'unicycle', 'p3dx' or a "
                        f"python-control system, got {plant!r}")
    if plant.dt != sc.h:
        raise ValueError(f"plant {plant.name!r} has dt = {plant.dt} s but "
                         f"scenario {sc.name!r} samples at h = {sc.h} s")
    return plant


def run_batch(controller="zfl", scenario="circle", *, seeds=None,
              noise="none", initial_poses=None, options=None, params=None,
              plant="unicycle", real_robot=False, h=None, geometry=None,
              keep="all", record_firing=False, perturbations=None):
    """Simulate N closed-loop tracking runs in lock-step.

    Parameters
    ----------
    controller : str or control.NonlinearIOSystem, default "zfl"
        Controller name (:func:`zfl_analysis.available_controllers`) or a
        system with inputs ``xr, yr, x, y, theta`` and outputs ``v,
        omega`` (then `options` must be empty).
    scenario : str or Scenario, default "circle"
    seeds : int or sequence of int, optional
        Noise seed of each run (default 0, as :func:`zfl_analysis.run`).
    noise : {"none", "low", "high"}, float, or a sequence of them
        Wheel-speed noise level of each run (delta in rad/s for a number).
    initial_poses : array_like, shape (3,) or (N, 3), optional
        Start pose ``(x, y, theta)`` (m, m, rad) of each run; default the
        scenario's.
    options : dict or sequence of N dicts, optional
        Controller options of each run, as ``zfl.run(**options)``. Runs
        whose options build different systems are grouped (one loop per
        group, each group in lock-step); options that are run-time
        parameters of a controller with a lock-step ``batch`` (e.g.
        ``omega_max``, ``p`` of Z-FL, Kanayama's gains) do not split a
        group: they are passed per run as params (the same numbers).
    params : dict or sequence of N dicts, optional
        Run-time parameters of each run's blocks, as ``zfl.run(params=)``
        (e.g. the plant's ``wheel_speed_limit``).
    plant : {"unicycle", "p3dx"} or control.NonlinearIOSystem
        Default the exact discrete unicycle at the scenario's h.
    real_robot : bool, default False
        The paper's real-robot configuration (h = 1 s) for a scenario name.
    h : float, optional
        Sample time override, s, for a scenario name.
    geometry : WheelGeometry, optional
        Wheel geometry of a named plant.
    keep : {"all", "metrics"}, default "all"
        ``"metrics"`` keeps only the metrics table (no trajectories: for
        large batches; ``result[i]`` is then unavailable).
    record_firing : bool, default False
        Keep each run's rule activations (:attr:`BatchResult.firing`;
        controllers with rules), recomputed from its recorded ``D,
        phi_e`` (FL-PID: from its states) as :func:`zfl_analysis.run`
        does: the simulation is the same with or without them. Memory: 8 bytes per run, sample and
        rule (1,000 runs of Table 1 over 501 samples: 0.6 GB; twice that
        for ``fl2``'s intervals).
    perturbations : list of Perturbation, or a sequence of N such lists
        Perturbation blocks of every run (:func:`zfl_analysis.run`), or
        of each run. Runs with equal declarations share one loop (one
        lock-step group); each run's draws come from its seed. When the
        argument is given (even as empty lists) the metrics also hold
        ``D_end`` and ``track_lost`` and the table a ``perturbations``
        column. Runs whose loops record
        different signals (e.g. with and without a dropout) need
        ``keep="metrics"``.

    Returns
    -------
    BatchResult

    Notes
    -----
    Broadcasting: each of `seeds`, `noise`, `initial_poses`, `options`,
    `params` is either one value (every run) or a sequence; all sequences
    must have the same length N (else ``ValueError`` naming the lengths);
    with no sequence N = 1. Run i is, to 1e-12, ``zfl.run(controller,
    scenario_i, noise=noise[i], seed=seeds[i], params=params[i],
    **options[i])`` with ``scenario_i`` the scenario started at
    ``initial_poses[i]``; its wheel noise is ``wheel_noise(t, noise[i],
    seed=seeds[i])``.

    Raises
    ------
    ValueError, TypeError
        Before simulating, for disagreeing lengths, an empty sequence, an
        unknown option or parameter, a bad seed or noise level, a
        non-finite or out-of-range initial pose (naming the run), or a
        reference that is not finite; during the run, for a non-finite
        signal, naming the run, the block, the signal and the time.

    Examples
    --------
    >>> import zfl_analysis as zfl
    >>> res = zfl.run_batch("zfl", "line", seeds=range(3), noise="low")
    >>> len(res), res.metrics["IAE_D"].shape
    (3, (3,))
    """
    import pandas as pd

    check_choice(keep, "keep", KEEP)
    if not isinstance(record_firing, bool):
        raise TypeError(f"record_firing must be True or False, got "
                        f"{record_firing!r}")
    if not isinstance(scenario, (str, Scenario)):
        raise TypeError(f"scenario must be a scenario name or a "
                        f"zfl_analysis.Scenario, got {scenario!r}")
    sc = (scenario if isinstance(scenario, Scenario)
          else make_scenario(scenario, real_robot=real_robot, h=h))
    n, per = _per_run(seeds, noise, initial_poses, options, params,
                      perturbations)
    if isinstance(controller, str):
        reads = needs_scenario(controller)
        name = controller
    elif isinstance(controller, ct.InputOutputSystem):
        if any(per["options"]):
            raise TypeError("controller options need a controller name, "
                            "not a system")
        reads = getattr(controller, "scenario", None) is not None
        name = controller.name
    else:
        raise TypeError(
            "controller must be a controller name (see zfl_analysis."
            "available_controllers()) or a python-control system, got "
            f"{controller!r}")
    sc.check_reference(derivatives=reads)
    t = sc.timepts
    reference = sc.reference_inputs()

    # the noise of every run, before anything is simulated
    noise_inputs = wheel_noise_rows(t, per["noise"], per["seeds"])

    # group the runs by the system their options build
    try:
        probe = _build_controller(controller, per["options"][0], sc, reads)
    except (TypeError, ValueError) as exc:
        raise in_run(0, exc) from None
    runtime = (set(probe.params) if callable(getattr(probe, "batch", None))
               else set())
    build_opts, run_params, keys = [], [], {}
    for i, opts in enumerate(per["options"]):
        b = {k: v for k, v in opts.items() if k not in runtime}
        r = {k: v for k, v in opts.items() if k in runtime}
        build_opts.append(b)
        run_params.append({**r, **per["params"][i]})
        keys.setdefault((_key(b), per["perturbations"][i]), []).append(i)
    plant_sys = None if isinstance(plant, str) else _build_plant(
        plant, sc, geometry)
    groups = []
    for g, rows in enumerate(keys.values()):
        first = rows[0]
        try:
            ctrl = (probe if build_opts[first] == per["options"][0]
                    else _build_controller(controller, build_opts[first],
                                           sc, reads))
        except (TypeError, ValueError) as exc:
            raise in_run(first, exc) from None
        try:
            perts, plant_opts = plant_options(per["perturbations"][first],
                                              plant)
            p_sys = (plant_sys if plant_sys is not None and not plant_opts
                     else _build_plant(plant, sc, geometry, plant_opts))
            loop = closed_loop(ctrl, p_sys, perturbations=perts)
            if record_firing:
                check_records_firing(ctrl)  # refuse one without rules now
        except (TypeError, ValueError) as exc:
            raise in_run(first, exc) from None
        if perts and SEED_PARAM in loop.system.params:
            for i in rows:
                run_params[i] = {SEED_PARAM: per["seeds"][i],
                                 **run_params[i]}
        groups.append(_Group(loop, ctrl, p_sys, np.array(rows, dtype=int)))

    # initial states and params, checked per run (errors name the run)
    X0, checked = {}, [None] * n
    for group in groups:
        for i in group.rows:
            try:
                checked[i] = _check_params(group.loop, run_params[i] or None)
                pose = (sc.initial_pose if per["initial_poses"][i] is None
                        else per["initial_poses"][i])
                X0[i] = group.loop.initial_state(pose)
            except (TypeError, ValueError) as exc:
                raise in_run(int(i), exc) from None

    labels = {tuple(g.loop.system.output_labels) for g in groups}
    if keep == "all" and len(labels) > 1:
        raise ValueError(
            "the runs' loops record different signals ("
            + "; ".join(", ".join(lab) for lab in sorted(labels))
            + "): their perturbations differ in kind; run them with "
            "keep='metrics' or in separate batches")
    nout = len(groups[0].loop.system.output_labels)
    outputs = np.empty((n, nout, len(t))) if keep == "all" else None
    metrics = [None] * n
    statistics = [{} for _ in range(n)]
    row_infos = [None] * n          # the evaluator's record of each loop
    out_labels = groups[0].loop.system.output_labels
    firing = [None] * n if record_firing else None
    for group in groups:
        hook = getattr(group.controller, "run_statistics", None)
        group_states = []
        for start in range(0, len(group.rows), CHUNK):
            rows = group.rows[start:start + CHUNK]
            U = np.empty((len(rows), 4, len(t)))
            U[:, :2] = reference
            U[:, 2:] = noise_inputs[rows]
            sim = FusedBatchLoop(group.loop, [checked[i] for i in rows])
            states, outs = sim.run(t, U, np.stack([X0[i] for i in rows]))
            ev = sim.evaluators["controller"]
            sig = {s: outs[:, out_labels.index(s)] for s in
                   ("x", "y", "v", "omega") + REFERENCE_OUTPUT}
            xr, yr = (sig[s] for s in REFERENCE_OUTPUT)
            table = tracking_metrics_rows(t, sig["x"], sig["y"], xr, yr,
                                          sig["v"], sig["omega"])
            if perturbations is not None:
                table.update(tracking_failure_rows(
                    outs[:, group.loop.system.output_labels.index("D")]))
            if record_firing and isinstance(group.controller,
                                            FuzzyController):
                _record_firing(firing, group.controller, rows, outs,
                               out_labels, t, run_params)
            elif record_firing:         # the controller's hook, per run
                sys = group.loop.system
                for j, i in enumerate(rows):
                    firing[i] = group.controller.recorded_firing(
                        ct.TimeResponseData(
                            t, outs[j], states[j], U[j], issiso=False,
                            output_labels=sys.output_labels,
                            input_labels=sys.input_labels,
                            state_labels=sys.state_labels,
                            sysname=sys.name, success=True),
                        run_params[i])
            row_info = getattr(ev, "row_info", None)
            for j, i in enumerate(rows):
                if callable(row_info):
                    row_infos[i] = row_info(j)
                m = {k: float(a[j]) for k, a in table.items()}
                if callable(hook):
                    sys = group.loop.system
                    resp = ct.TimeResponseData(
                        t, outs[j], states[j], U[j], issiso=sys.issiso(),
                        output_labels=sys.output_labels,
                        input_labels=sys.input_labels,
                        state_labels=sys.state_labels, sysname=sys.name,
                        params=checked[i], success=True)
                    own = getattr(ev, "run_statistics", None)
                    stats = dict(own(j, resp) if callable(own)
                                 else hook(resp))
                    statistics[i] = stats
                    m.update({k: v for k, v in stats.items()
                              if isinstance(v, numbers.Real)
                              and not isinstance(v, bool)})
                metrics[i] = m
            if keep == "all":
                outputs[rows] = outs
                group_states.append(states)
        if keep == "all":
            group.states = np.concatenate(group_states)

    # the table and the per-run records
    runs, infos, rows_table = [], [], []
    group_of = np.empty(n, dtype=int)
    for g, group in enumerate(groups):
        group_of[group.rows] = g
    for i in range(n):
        g = int(group_of[i])
        group = groups[g]
        pose = per["initial_poses"][i]
        sc_i = sc if pose is None else dataclasses.replace(
            sc, initial_pose=tuple(float(v) for v in pose))
        opts = per["options"][i]
        info = {"method": "fused", "h": sc.h, "T": sc.T,
                "real_robot": sc.real_robot, "plant": group.plant.name,
                **({"perturbations": "; ".join(
                    p.describe() for p in per["perturbations"][i])}
                   if per["perturbations"][i] else {}),
                **(row_infos[i] if row_infos[i] is not None else getattr(
                    getattr(group.controller, "fuzzy_map", None), "params",
                    {})),
                **_scalar_items(opts), **_scalar_items(per["params"][i])}
        infos.append(info)
        given = per["params"][i]
        if SEED_PARAM in group.loop.system.params and group.loop.perturbations:
            given = {SEED_PARAM: per["seeds"][i], **given}   # as zfl.run
        runs.append({"group": g, "seed": per["seeds"][i],
                     "noise": per["noise"][i], "scenario": sc_i,
                     "params": given, "metrics": metrics[i]})
        row = {"run": i, "seed": per["seeds"][i], "noise": per["noise"][i]}
        row.update({k: (v if isinstance(v, (str, int, float, bool))
                        else repr(v)) for k, v in opts.items()})
        row.update({k: (v if isinstance(v, (str, int, float, bool))
                        else repr(v)) for k, v in per["params"][i].items()})
        if initial_poses is not None:
            row.update(zip(("x0", "y0", "theta0"),
                           map(float, sc_i.initial_pose)))
        if perturbations is not None:
            row["perturbations"] = "; ".join(
                p.describe() for p in per["perturbations"][i])
        row.update(metrics[i])
        rows_table.append(row)
    table = pd.DataFrame(rows_table).set_index("run")
    return BatchResult(name, sc, t, table, outputs, out_labels, runs,
                       groups, noise_inputs, reference, statistics, infos,
                       firing)


def _record_firing(firing, controller, rows, outs, labels, t, run_params):
    """Each run's rule activations from its recorded D, phi_e
    (:func:`~zfl_analysis.systems.fuzzy_map.recorded_firing`), one map
    call for the runs of equal settings."""
    D, phi = outs[:, labels.index("D")], outs[:, labels.index("phi_e")]
    fmap = firing_map(controller)
    same = {}
    for j, i in enumerate(rows):
        key = _key({k: v for k, v in run_params[i].items()
                    if k in fmap.settings})
        same.setdefault(key, []).append(j)
    for js in same.values():
        batch = recorded_firing(controller, D[js], phi[js], t,
                                run_params[rows[js[0]]])
        for k, j in enumerate(js):
            firing[rows[j]] = batch.take(k)
