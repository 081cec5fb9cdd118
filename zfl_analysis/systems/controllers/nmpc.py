"""Nonlinear model-predictive tracking controller (CasADi) as a python-control system.

``nmpc`` previews the scenario's reference over a horizon of ``N`` samples
and solves, once per sample, the multiple-shooting problem of
:mod:`.nmpc_problem` (position error + heading-tangent term + control-change
penalty, bounds ``0 <= v <= v_max``, ``|omega| <= omega_max`` and the wheel
limits). docs/method.md, "Nonlinear MPC", gives the formulation and the
choices.

**Timing: a one-sample computation delay, compensated.** The solve lives in
the *update* function (called once per step by both simulators, with the
final inputs) and the command is *state*: the output function only reads
the held command, so it is pure, cheap and indifferent to the provisional
inputs of an interconnect's fixed-point passes. The command computed from
the measurement at ``t_k`` is applied over ``[t_{k+1}, t_{k+2})``, like a
real controller that needs its sample period to compute. The problem
starts from the pose *predicted* at ``t_{k+1}`` with the command in flight
(exact for the noise-free exact-arc plant), so the delay costs little.
The first sample applies the initial held command (0, 0): the robot starts
at rest.

State ``[v_held, omega_held, solver_failures, warm_started, w...]``: ``w``
is the warm start, the previous primal solution shifted by one stage (the
multipliers start at zero every step), so a run is a pure function of its
inputs and :attr:`NMPCController.initial_state` (``warm_started = 0``)
resets everything; the first solve starts from rest with IPOPT. A failed solve never stops a run:
the previous plan's next control is applied, the plan shifted again, and
``solver_failures`` incremented. Solve times are kept outside the state (a
side record keyed by time, state and input, so repeated calls of one step
are not counted twice); :meth:`NMPCController.run_statistics` reads them
back for a response.

Run-time parameters: the command bounds ``v_max`` (m/s) and ``omega_max``
(rad/s) are the system's ``params`` (they are arguments of every solve,
not part of the NLP); a value given at run time is used instead, checked
once per distinct value. The horizon, solver, model, weights and wheel
limits shape the NLP and are fixed when the controller is built
(:attr:`NMPCController.options`).
"""
import math
import time
from math import isfinite

import control as ct
import numpy as np

from ..._checks import as_finite_array, check_choice, check_positive
from ..._params import ParamCheck, RuntimeParams
from ...maps import OMEGA_MAX_PRESETS, resolve_omega_max
from ...signals import COMMAND, CONTROLLER_INPUTS
from ..tracking_error import check_controller_inputs
from ..unicycle import WheelGeometry
from .spec import ControllerSpec, Option, Tunable

__all__ = ["NMPCController", "nmpc", "NMPC_SOLVERS", "NMPC_DYNAMICS"]

#: Solver options (``"ipopt"`` reference, ``"fatrop"`` structure-exploiting
#: interior point, ``"sqp-rti"`` one Gauss-Newton SQP iteration per step,
#: ``"sqp"`` Gauss-Newton SQP to convergence).
NMPC_SOLVERS = ("ipopt", "fatrop", "sqp-rti", "sqp")
#: Prediction models: the exact zero-order-hold arc or one RK4 step.
NMPC_DYNAMICS = ("exact", "rk4")
_HEADER = 4                          # v_held, omega_held, failures, warm
_REFERENCE_TOL = 1e-9                # m, input vs previewed reference
_RECORD_LIMIT = 200_000              # side-record entries kept


class _Bounds:
    """Command bounds of one setting: the solver's box and the projection."""

    __slots__ = ("v_max", "omega_max", "box", "project")

    def __init__(self, problem, v_max, omega_max):
        pb = problem
        half_track, rim = pb.wheel if pb.wheel is not None else (0.0, math.inf)
        if not rim > v_max:
            raise ValueError(f"v_max = {v_max} m/s must be below the wheel "
                             f"rim-speed limit {rim} m/s")
        self.v_max, self.omega_max = v_max, omega_max
        self.box = pb.control_box(v_max, omega_max)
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


_NMPC_CHECKS = {
    "v_max": ParamCheck(lambda v: check_positive(v, "v_max"),
                        "a positive, finite speed bound in m/s, below the "
                        "wheel rim-speed limit"),
    "omega_max": ParamCheck(
        resolve_omega_max, "a positive, finite yaw-rate bound in rad/s, or a "
        "preset " + ", ".join(f"{k!r} ({v:.4g} rad/s)"
                              for k, v in OMEGA_MAX_PRESETS.items())),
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
        wheel limits), fixed when it was built.
    """

    def __init__(self, scenario, problem, *, name, options):
        self.scenario, self.problem = scenario, problem
        self.options = dict(options)
        self._records = {}
        pb = problem
        nw, N = pb.nw, pb.N
        self._window = self._reference_table(scenario, pb.h, N)
        prefix = f"{name}: "
        h = pb.h
        n_ref = scenario.H
        xs, ys = self._window[:n_ref, 0], self._window[:n_ref, 1]
        defaults = {"v_max": pb.v_max, "omega_max": pb.omega_max}
        resolve = RuntimeParams(
            name, defaults, _NMPC_CHECKS,
            lambda v_max, omega_max: _Bounds(pb, v_max, omega_max))
        self._resolve = resolve

        def outfcn(t, state, u, params):
            v, omega = state[0], state[1]
            if not (isfinite(v) and isfinite(omega)):
                raise FloatingPointError(
                    f"{prefix}held command (v={v!r}, omega={omega!r}) at "
                    f"t = {t} s is not finite; start from initial_state")
            return v, omega

        def updfcn(t, state, u, params):
            start = time.perf_counter()
            xr, yr, x, y, theta = u.tolist()
            check_controller_inputs(xr, yr, x, y, theta, name, t)
            if not np.all(np.isfinite(state)):
                raise ValueError(f"{prefix}state at t = {t} s is not finite; "
                                 "start from initial_state")
            k = round(t / h)
            if not (k >= 0 and abs(t - k * h) <= 1e-9 * max(1.0, abs(t))):
                raise ValueError(f"{prefix}t = {t} s is not a sample time "
                                 f"k * h of the scenario (h = {h} s)")
            if k < n_ref and (abs(xr - xs[k]) > _REFERENCE_TOL
                              or abs(yr - ys[k]) > _REFERENCE_TOL):
                raise ValueError(
                    f"{prefix}reference input (xr, yr) = ({xr}, {yr}) at "
                    f"t = {t} s differs from scenario {scenario.name!r} "
                    f"({xs[k]}, {ys[k]}) that the controller previews; "
                    "build it with the scenario being run")
            new, res = self._step(k, state, (x, y, theta), resolve(params))
            self._record(t, state, u, (res.seconds, res.cpu_seconds,
                                       time.perf_counter() - start,
                                       res.status))
            return new

        labels = (["v_held", "omega_held", "solver_failures", "warm_started"]
                  + [f"w[{i}]" for i in range(nw)])
        super().__init__(updfcn, outfcn, inputs=CONTROLLER_INPUTS,
                         outputs=COMMAND, states=labels, name=name, dt=h,
                         params=defaults)

    def bounds(self, params=None):
        """The command bounds for `params` (overrides of :attr:`params`):
        an object with ``v_max``, ``omega_max``, the solver's ``box`` and
        ``project(v, omega)``."""
        return self._resolve(dict(self.params, **(params or {})))

    # -- the step ----------------------------------------------------------
    @staticmethod
    def _reference_table(sc, h, N):
        """(x, y, cos, sin) of the reference at t_j = j h, held beyond T."""
        t = np.minimum(np.arange(sc.H + N + 2) * h, sc.T)
        x, y = sc.reference(t)
        heading = sc.reference_heading(t)
        return np.column_stack([x, y, np.cos(heading), np.sin(heading)])

    def _step(self, k, state, pose, bounds):
        """Next state from the state and measured pose at sample k, with
        the command bounds `bounds` (a :class:`_Bounds`)."""
        pb = self.problem
        u_held = state[0:2]
        failures, warm = state[2], state[3] > 0.5
        pose = np.asarray(pose)
        if warm:
            guess = pb.align_heading(state[_HEADER:], pose[2] + pb.h * u_held[1])
        else:
            guess = pb.cold_guess(pose, u_held)
        j = np.minimum(np.arange(k + 2, k + 2 + pb.N), len(self._window) - 1)
        p = pb.parameters(pose, u_held, self._window[j])
        res = pb.solve(p, guess, cold=not warm, box=bounds.box)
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

    # -- side record ----------------------------------------------------------
    @staticmethod
    def _key(t, state, u):
        return (float(t), hash(np.ascontiguousarray(state, float).tobytes()),
                hash(np.ascontiguousarray(u, float).tobytes()))

    def _record(self, t, state, u, entry):
        records = self._records
        if len(records) >= _RECORD_LIMIT:
            del records[next(iter(records))]
        records[self._key(t, state, u)] = entry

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
            record the sample; ``status`` (list of str or None);
            ``solver_failures`` (int, from the state at the last sample).
        """
        X, U = self._trajectory(response)
        T = len(response.time)
        times = np.full((3, T), np.nan)
        status = [None] * T
        for k, t in enumerate(response.time):
            rec = self._records.get(self._key(t, X[:, k], U[:, k]))
            if rec is not None:
                times[:, k] = rec[:3]
                status[k] = rec[3]
        times *= 1e3
        return {"solve_ms": times[0], "solve_cpu_ms": times[1],
                "step_ms": times[2], "status": status,
                "solver_failures": int(X[2, -1])}

    def run_statistics(self, response):
        """Solver statistics of a run, for ``RunResult.metrics``.

        Returns
        -------
        dict
            ``solver_failures`` (solves that failed and fell back on the
            previous plan, among those whose command was applied), and the
            median, 99th percentile and maximum solver-call time (ms) over
            the samples of the response.
        """
        log = self.solve_log(response)
        ms = log["solve_ms"][np.isfinite(log["solve_ms"])]
        stats = (np.median(ms), np.percentile(ms, 99), ms.max()) if ms.size \
            else (math.nan,) * 3
        return {"solver_failures": log["solver_failures"],
                **dict(zip(("solve_time_median_ms", "solve_time_p99_ms",
                            "solve_time_max_ms"), map(float, stats)))}

    def _trajectory(self, response):
        """Controller states and inputs of a response, shape (n, T)."""
        if list(response.state_labels) == list(self.state_labels):
            X = response.states
            U = response.inputs
            return X, U
        prefix = f"{self.name}_"
        labels = list(response.state_labels)
        try:
            first = labels.index(prefix + self.state_labels[0])
        except ValueError:
            raise ValueError(
                f"response {response.sysname!r} has no states of controller "
                f"{self.name!r}") from None
        X = response.states[first:first + self.nstates]
        # each controller input is a loop output (the pose) or a loop
        # input (the reference)
        out, ins = list(response.output_labels), list(response.input_labels)
        missing = [s for s in CONTROLLER_INPUTS if s not in out + ins]
        if missing:
            raise ValueError(f"response {response.sysname!r} lacks signals "
                             f"{missing} (the controller's inputs) among its "
                             "outputs and inputs")
        U = np.vstack([response.outputs[out.index(s)] if s in out
                       else response.inputs[ins.index(s)]
                       for s in CONTROLLER_INPUTS])
        return X, U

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


def _resolve_scenario(scenario):
    if scenario is None:
        raise TypeError(
            "nmpc needs the reference trajectory to preview: pass scenario= "
            "(a zfl_analysis.Scenario or a name such as 'circle'); zfl.run "
            "passes it automatically")
    if isinstance(scenario, str):
        from ...scenarios import scenario as make_scenario
        return make_scenario(scenario)
    needed = ("reference", "reference_heading", "H", "T", "h")
    missing = [m for m in needed if not hasattr(scenario, m)]
    if missing:
        raise TypeError(f"nmpc: scenario must be a zfl_analysis.Scenario; "
                        f"{scenario!r} lacks {missing}")
    return scenario


def _positive(value, name, allow_zero=False):
    value = float(as_finite_array(value, name, ndim=0))
    if value < 0 or (value == 0 and not allow_zero):
        raise ValueError(f"{name} must be {'non-negative' if allow_zero else 'positive'}, got {value!r}")
    return value


def nmpc(*, scenario=None, dt=None, horizon=20, solver="ipopt",
         dynamics="exact", v_max=0.5, omega_max="rad_s", weights=None,
         wheel_limits=True, geometry=None, name="nmpc"):
    """Nonlinear MPC tracker (CasADi), previewing the scenario's reference.

    Parameters
    ----------
    scenario : Scenario or str
        The reference to track and preview (``zfl.run`` passes it). Beyond
        its ``T`` the final reference position and heading are held.
    dt : float, optional
        Sample time, s; must equal ``scenario.h`` (the default). The
        prediction step is the same ``h``.
    horizon : int, default 20
        N, prediction intervals (20 x 0.05 s = 1 s).
    solver : {"ipopt", "fatrop", "sqp-rti", "sqp"}, default "ipopt"
        ``"ipopt"`` (reference, exact Hessian), ``"fatrop"`` (fast,
        structure-exploiting interior point), ``"sqp-rti"`` (one
        Gauss-Newton SQP iteration with qrqp per step, real-time
        iteration; the first step runs to convergence) or ``"sqp"``
        (Gauss-Newton SQP to convergence).
    dynamics : {"exact", "rk4"}, default "exact"
        Prediction model: the exact zero-order-hold arc (the plant's own
        map) or one RK4 step per interval.
    v_max : float, default 0.5
        Speed bound, m/s (``v >= 0``).
    omega_max : {"rad_s", "rpm"} or float, default "rad_s"
        Yaw-rate bound: 6 rad/s, 6 rpm, or a value in rad/s.
    weights : dict, optional
        Overrides of :data:`~.nmpc_problem.DEFAULT_WEIGHTS`: ``position``
        (1/m^2), ``heading`` (of 1 - cos), ``dv``, ``domega`` (control
        change per step) and ``terminal`` (factor on the last stage).
    wheel_limits : bool, default True
        Constrain ``|v +- omega L/2| <= r_w * wheel_speed_limit`` so that
        the plan stays inside what the plant's wheel clip lets through.
    geometry : WheelGeometry, optional
        For the wheel limits; default the paper's robot.
    name : str, default "nmpc"

    Returns
    -------
    NMPCController
        ``params`` ``v_max``, ``omega_max`` (honoured per call);
        ``options`` the rest.
    """
    from .nmpc_problem import DEFAULT_WEIGHTS, NMPCProblem

    sc = _resolve_scenario(scenario)
    if dt is not None and not math.isclose(float(dt), sc.h, rel_tol=1e-12):
        raise ValueError(f"nmpc: dt = {dt} s differs from the scenario's "
                         f"sample time h = {sc.h} s")
    if isinstance(horizon, bool) or not isinstance(horizon, (int, np.integer)):
        raise TypeError(f"horizon must be an integer, got {horizon!r}")
    if horizon < 1:
        raise ValueError(f"horizon must be at least 1, got {horizon}")
    check_choice(solver, "NMPC solver", NMPC_SOLVERS)
    check_choice(dynamics, "NMPC dynamics", NMPC_DYNAMICS)
    v_max = _positive(v_max, "v_max")
    w_max = resolve_omega_max(omega_max)
    w = dict(DEFAULT_WEIGHTS)
    for key, value in (weights or {}).items():
        check_choice(key, "NMPC weight", tuple(DEFAULT_WEIGHTS))
        w[key] = _positive(value, f"NMPC weight {key}",
                           allow_zero=key not in ("position", "terminal"))
    wheel = None
    if wheel_limits:
        geometry = geometry or WheelGeometry()
        if geometry.wheel_speed_limit is not None:
            rim = geometry.wheel_radius * geometry.wheel_speed_limit
            if rim <= v_max:
                raise ValueError(
                    f"wheel rim-speed limit {rim} m/s must exceed v_max = "
                    f"{v_max} m/s")
            wheel = (0.5 * geometry.track, rim)
    problem = NMPCProblem(int(horizon), sc.h, v_max, w_max, wheel, w,
                          dynamics, solver)
    options = {"horizon": int(horizon), "solver": solver,
               "dynamics": dynamics, "wheel_limits": wheel,
               **{f"w_{k}": v for k, v in w.items()}}
    return NMPCController(sc, problem, name=name, options=options)


# -------------------------------------------------------------------- spec
SPECS = (
    ControllerSpec(
        "nmpc", nmpc, "NMPC",
        "nonlinear MPC (CasADi multiple shooting; IPOPT, FATROP, GN-SQP / "
        "RTI), 1 s preview",
        group="rival", order=12, needs_scenario=True, cost=40.0,
        options=(
            Option("scenario", "the reference to preview (zfl.run passes it)"),
            Option("dt", "sample time, s (must equal the scenario's h)"),
            Option("horizon", "prediction intervals N", kind="int", low=1),
            Option("solver", "NLP solver", kind="str", presets=NMPC_SOLVERS),
            Option("dynamics", "prediction model", kind="str",
                   presets=NMPC_DYNAMICS),
            Option("v_max", "speed bound, m/s", kind="float", low=0.0,
                   open_low=True),
            Option("omega_max", "yaw-rate bound, rad/s, or a preset",
                   kind="float", low=0.0, open_low=True,
                   presets=("rad_s", "rpm")),
            Option("weights", "overrides of the cost weights (dict)"),
            Option("wheel_limits", "constrain the wheel rim speeds",
                   kind="bool"),
            Option("geometry", "WheelGeometry for the wheel limits"),
            Option("name", "system name", kind="str")),
        presets={"real_robot": {"omega_max": "rpm"}},
        tunable=(Tunable("weights.position", 0.1, 1000.0, "log"),
                 Tunable("weights.heading", 0.0, 10.0),
                 Tunable("weights.dv", 0.0, 10.0),
                 Tunable("weights.domega", 0.0, 10.0))),
)
