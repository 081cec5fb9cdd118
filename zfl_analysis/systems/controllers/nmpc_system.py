"""The NMPC tracker as a python-control system: :class:`NMPCController`.

Built by :func:`~.nmpc.nmpc` (the factory, its options and its spec);
the timing, the state and the run-time parameters are described in
:mod:`.nmpc`. The NLP lives in :mod:`.nmpc_problem`, the caps of each
solve in :mod:`.nmpc_limits`, the per-step record in :mod:`.nmpc_stats`.
"""
import math
import time
from math import isfinite

import control as ct
import numpy as np

from ..._checks import SPEED_LIMIT, as_finite_array, check_positive
from ..._params import ParamCheck, RuntimeParams
from ...maps import OMEGA_MAX_LIMIT, OMEGA_MAX_PRESETS, resolve_omega_max
from ...signals import COMMAND, CONTROLLER_INPUTS
from ..tracking_error import check_controller_inputs
from . import nmpc_stats
from .nmpc_batch import NMPCBatch

__all__ = ["NMPCController", "check_v_max"]

_HEADER = 4                          # v_held, omega_held, failures, warm
_REFERENCE_TOL = 1e-9                # m, input vs previewed reference


class _Bounds:
    """Command bounds of one setting: the solver's box and the projection."""

    __slots__ = ("v_max", "omega_max", "box", "box_dm", "project")

    def __init__(self, problem, v_max, omega_max):
        pb = problem
        half_track, rim = pb.wheel if pb.wheel is not None else (0.0, math.inf)
        if not rim > v_max:
            raise ValueError(f"v_max = {v_max} m/s must be below the wheel "
                             f"rim-speed limit {rim} m/s")
        self.v_max, self.omega_max = v_max, omega_max
        self.box = pb.control_box(v_max, omega_max)
        self.box_dm = pb.solver_box(self.box)      # converted once
        w_max = omega_max

        def project(v, omega):
            # Box, then the wheel polytope by lowering |omega| (v <= v_max
            # < rim keeps it feasible); never outside, never non-finite.
            if not (isfinite(v) and isfinite(omega)):
                return 0.0, 0.0
            v = min(max(v, 0.0), v_max)
            omega = min(max(omega, -w_max), w_max)
            if half_track and v + abs(omega) * half_track > rim:
                omega = math.copysign((rim - v) / half_track, omega)
            return v, omega

        self.project = project


def check_v_max(value):
    return check_positive(value, "v_max", high=SPEED_LIMIT, unit="m/s")


_NMPC_CHECKS = {
    "v_max": ParamCheck(check_v_max, "a positive, finite speed bound in m/s, "
                        f"at most {SPEED_LIMIT:g} and below the wheel "
                        "rim-speed limit"),
    "omega_max": ParamCheck(
        resolve_omega_max, "a positive, finite yaw-rate bound in rad/s, at "
        f"most {OMEGA_MAX_LIMIT:g}, or a preset " + ", ".join(
            f"{k!r} ({v:.4g} rad/s)" for k, v in OMEGA_MAX_PRESETS.items())),
}


class NMPCController(ct.NonlinearIOSystem):
    """Discrete-time NMPC tracker: inputs ``xr, yr, x, y, theta``, outputs ``v, omega``.

    Build it with :func:`nmpc`.

    Attributes
    ----------
    problem : NMPCProblem
        The NLP and its solver, built once.
    scenario : Scenario
        The previewed reference.
    params : dict
        The run-time parameters ``v_max`` (m/s) and ``omega_max`` (rad/s).
    options : dict
        The options that shape the NLP (horizon, solver, model, weights,
        wheel limits), the caps of each solve (``max_iter``,
        ``max_iter_cold``, ``max_cpu_time``, ``max_wall_time``) and
        ``warn_failure_share``, fixed when it was built.
    """

    #: Largest difference, m, between the reference inputs and the
    #: previewed reference at a sample.
    reference_tol = _REFERENCE_TOL

    def __init__(self, scenario, problem, *, name, options):
        self.scenario, self.problem = scenario, problem
        self.options = dict(options)
        self._records = nmpc_stats.SolveRecord()
        pb = problem
        nw, N = pb.nw, pb.N
        self._window = self._reference_table(scenario, pb.h, N)
        # the window of every sample of the scenario, flattened, once:
        # row k previews the reference at t_{k+2} ... t_{k+N+1}
        last = len(self._window) - 1
        self._preview = np.stack([
            self._window[np.minimum(np.arange(k + 2, k + 2 + N), last)]
            .reshape(-1) for k in range(scenario.H)])
        defaults = {"v_max": pb.v_max, "omega_max": pb.omega_max}
        self._resolve = resolve = RuntimeParams(
            name, defaults, _NMPC_CHECKS,
            lambda v_max, omega_max: _Bounds(pb, v_max, omega_max))
        self._label = name                  # for errors, as built
        prefix = f"{name}: "
        records = self._records

        def outfcn(t, state, u, params):
            v, omega = state[0], state[1]
            if not (isfinite(v) and isfinite(omega)):
                raise FloatingPointError(
                    f"{prefix}held command (v={v!r}, omega={omega!r}) at "
                    f"t = {t} s is not finite; start from initial_state")
            return v, omega

        def updfcn(t, state, u, params):
            start = time.perf_counter()
            k, pose = self._check_step(t, state, u)
            new, res = self._step(k, state, pose, resolve(params))
            records.add(t, state, u, (res.seconds, res.cpu_seconds,
                                      time.perf_counter() - start,
                                      res.status, res.ok))
            return new

        labels = (["v_held", "omega_held", "solver_failures", "warm_started"]
                  + [f"w[{i}]" for i in range(nw)])
        super().__init__(updfcn, outfcn, inputs=CONTROLLER_INPUTS,
                         outputs=COMMAND, states=labels, name=name, dt=pb.h,
                         params=defaults)

    def bounds(self, params=None):
        """The command bounds for `params` (overrides of :attr:`params`):
        an object with ``v_max``, ``omega_max``, the solver's ``box`` and
        ``project(v, omega)``."""
        return self._resolve(dict(self.params, **(params or {})))

    # -- the step ----------------------------------------------------------
    def _check_step(self, t, state, u, where=""):
        """Sample index k and measured pose of an update call, or an error
        naming the signal and the time (`where`: e.g. " (loop 3)")."""
        prefix = f"{self._label}{where}: "
        xr, yr, x, y, theta = u.tolist()
        check_controller_inputs(xr, yr, x, y, theta, self._label + where, t)
        if not np.all(np.isfinite(state)):
            raise ValueError(f"{prefix}state at t = {t} s is not finite; "
                             "start from initial_state")
        h = self.problem.h
        k = round(t / h)
        if not (k >= 0 and abs(t - k * h) <= 1e-9 * max(1.0, abs(t))):
            raise ValueError(f"{prefix}t = {t} s is not a sample time "
                             f"k * h of the scenario (h = {h} s)")
        if k < self.scenario.H:
            xs, ys = self._window[k, 0], self._window[k, 1]
            if (abs(xr - xs) > self.reference_tol
                    or abs(yr - ys) > self.reference_tol):
                raise ValueError(
                    f"{prefix}reference input (xr, yr) = ({xr}, {yr}) at "
                    f"t = {t} s differs from scenario "
                    f"{self.scenario.name!r} ({xs}, {ys}) that the "
                    "controller previews; build it with the scenario being "
                    "run")
        return k, (x, y, theta)

    def _preview_at(self, k):
        """Reference window of sample k, flattened (N x (x, y, cos, sin))."""
        if k < len(self._preview):
            return self._preview[k]
        j = np.minimum(np.arange(k + 2, k + 2 + self.problem.N),
                       len(self._window) - 1)
        return self._window[j].reshape(-1)

    @staticmethod
    def _reference_table(sc, h, N):
        """(x, y, cos, sin) of the reference at t_j = j h, held beyond T.

        Raises ValueError naming the scenario, the signal and the first
        time where the previewed reference is not finite: a NaN in the
        window would only make every solve fail, silently.
        """
        t = np.minimum(np.arange(sc.H + N + 2) * h, sc.T)
        x, y = sc.reference(t)
        heading = sc.reference_heading(t)
        for values, what in ((x, "reference xr"), (y, "reference yr"),
                             (heading, "reference heading (from its "
                              "velocity)")):
            bad = np.flatnonzero(~np.isfinite(values))
            if bad.size:
                at = round(float(t[bad[0]]), 9)
                raise ValueError(
                    f"nmpc: scenario {sc.name!r} {what} at t = {at!r} s is "
                    f"{float(values[bad[0]])!r}; the preview needs a finite "
                    "reference")
        return np.column_stack([x, y, np.cos(heading), np.sin(heading)])

    def _step(self, k, state, pose, bounds, problem=None):
        """Next state from the state and measured pose at sample k, with
        the command bounds `bounds` (a :class:`_Bounds`), solved by
        `problem` (default :attr:`problem`; a replica in another thread).
        A pure function of its arguments."""
        pb = self.problem if problem is None else problem
        u_held = state[0:2]
        failures, warm = state[2], state[3] > 0.5
        pose = np.asarray(pose)
        if warm:
            guess = pb.align_heading(state[_HEADER:], pose[2] + pb.h * u_held[1])
        else:
            guess = pb.cold_guess(pose, u_held)
        p = np.concatenate([pose, u_held, self._preview_at(k)])
        res = pb.solve(p, guess, cold=not warm, box=bounds.box_dm)
        if res.ok:
            command = pb.first_control(res.w)
            nxt = pb.shift(res.w)
        else:
            failures += 1.0
            if warm:                # the previous plan, one step on
                command = pb.first_control(guess)
                nxt = pb.shift(guess)
            else:                   # nothing to fall back on: stand still
                command, nxt = (0.0, 0.0), guess
        v, omega = bounds.project(float(command[0]), float(command[1]))
        new = np.empty(self.nstates)
        new[0:4] = v, omega, failures, 1.0 if (res.ok or warm) else 0.0
        new[_HEADER:] = nxt
        return new, res

    # -- lock-step batches (nmpc_batch) -------------------------------------
    def batch(self, n, params, *, threads=1):
        """A lock-step evaluator of this controller for `n` loops.

        Parameters
        ----------
        n : int
            Number of loops.
        params : sequence of n dicts
            Loop i's run-time parameters, as python-control would pass
            them to this block (``v_max`` m/s, ``omega_max`` rad/s; other
            blocks' keys are ignored).
        threads : int, default 1
            Solver threads (see :mod:`.nmpc_batch`; equal results, no CPU
            time saved).

        Returns
        -------
        NMPCBatch
            ``output(t, X, U)``, ``dynamics(t, X, U)`` on ``(n, .)``
            arrays and ``run_statistics(i, response)``; row i equals this
            controller's per-run path for loop i bit for bit.
        """
        return NMPCBatch(self, n, params, threads=threads)

    # -- side record (nmpc_stats) -------------------------------------------
    def solve_log(self, response):
        """Per-sample solver record of a response of this controller.

        Parameters
        ----------
        response : control.TimeResponseData
            A closed-loop response (inputs ``xr, yr``, outputs ``x, y,
            theta``; the controller's states prefixed ``<name>_``) or the
            controller's own response.

        Returns
        -------
        dict
            ``solve_ms`` (wall time of the solver call), ``solve_cpu_ms``
            (its thread CPU time), ``step_ms`` (wall time of the whole
            update function): arrays, NaN where this process did not
            record the sample; ``status`` (list of readable statuses or
            None); ``failed`` (list of bool or None: the solve failed and
            the previous plan was used); ``solver_failures`` (int, from the
            state at the last sample).
        """
        return nmpc_stats.solve_log(self, response)

    def run_statistics(self, response):
        """Solver statistics of a run, for ``zfl.run``.

        See :func:`~.nmpc_stats.run_statistics`: failure count and share
        and solve times (numbers, into ``RunResult.metrics``), every
        step's status (into ``RunResult.statistics``), and a
        ``RuntimeWarning`` when the failure share exceeds the
        ``warn_failure_share`` option.
        """
        return nmpc_stats.run_statistics(
            self, response, self.options["warn_failure_share"])

    @property
    def initial_state(self):
        """State that starts a run afresh: command (0, 0), no warm start.

        The robot stands still over the first sample while the first plan
        is computed (see :meth:`initial_state_at` to avoid it).
        """
        return np.zeros(self.nstates)

    def initial_state_at(self, pose, params=None):
        """State of a controller switched on one sample before t = 0.

        Solves (cold) at ``t = -h`` with the robot at rest at `pose`, so
        that the command over the first sample is already the NMPC's
        instead of (0, 0). Deterministic (a function of `pose`, the
        scenario and the options); valid only for a run starting at that
        pose. A failed solve gives :attr:`initial_state`.

        Parameters
        ----------
        pose : array_like
            ``(x, y, theta)`` at t = 0, m, m, rad.
        params : dict, optional
            Overrides of :attr:`params` (the bounds of the run).
        """
        pb = self.problem
        bounds = self.bounds(params)
        pose = as_finite_array(pose, "initial pose (x, y, theta)", shape=(3,))
        rest = np.zeros(2)
        j = np.minimum(np.arange(1, 1 + pb.N), len(self._window) - 1)
        res = pb.solve(pb.parameters(pose, rest, self._window[j]),
                       pb.cold_guess(pose, rest), cold=True, box=bounds.box)
        state = self.initial_state
        if res.ok:
            state[0:2] = bounds.project(*map(float, pb.first_control(res.w)))
            state[3] = 1.0
            state[_HEADER:] = pb.shift(res.w)
        return state

    def __str__(self):
        opts = ", ".join(f"{k}={v}" for k, v in {**self.options,
                                                  **self.params}.items())
        return super().__str__() + f"\nNMPC({opts})"
