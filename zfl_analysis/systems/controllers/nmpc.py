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
``solver_failures`` incremented. Solve times and statuses are kept outside
the state (a side record keyed by time, state and input, so repeated calls
of one step are not counted twice, :mod:`.nmpc_stats`);
:meth:`NMPCController.run_statistics` reads them back for a response and
warns when more than ``warn_failure_share`` of the solves failed.

**Caps.** Every solve is capped in iterations, CPU time and wall time
(:mod:`.nmpc_limits`); the defaults keep a step's computation inside the
control period on a dedicated core without changing the paper's runs.

The class is in :mod:`.nmpc_system`; this module holds the factory and
the spec.

Run-time parameters: the command bounds ``v_max`` (m/s) and ``omega_max``
(rad/s) are the system's ``params`` (they are arguments of every solve,
not part of the NLP); a value given at run time is used instead, checked
once per distinct value. The horizon, solver, model, weights and wheel
limits shape the NLP and are fixed when the controller is built
(:attr:`NMPCController.options`).
"""
import math
from collections.abc import Mapping

import numpy as np

from ..._checks import SPEED_LIMIT, check_choice, check_positive, check_range
from ...maps import OMEGA_MAX_LIMIT, resolve_omega_max
from ..unicycle import WheelGeometry
from . import nmpc_stats
from .nmpc_limits import MAX_ITER_LIMIT
from .nmpc_system import NMPCController, check_v_max
from .spec import ControllerSpec, Option, Tunable

__all__ = ["NMPCController", "nmpc", "NMPC_SOLVERS", "NMPC_DYNAMICS"]

#: Solver options (``"ipopt"`` reference, ``"fatrop"`` structure-exploiting
#: interior point, ``"sqp-rti"`` one Gauss-Newton SQP iteration per step,
#: ``"sqp"`` Gauss-Newton SQP to convergence).
NMPC_SOLVERS = ("ipopt", "fatrop", "sqp-rti", "sqp")
#: Prediction models: the exact zero-order-hold arc or one RK4 step.
NMPC_DYNAMICS = ("exact", "rk4")
#: Largest horizon accepted: at N = 200 (10 s at h = 0.05 s) the NLP takes
#: ~2 s to build and a cold solve ~0.3 s on the development machine; beyond
#: it no solve fits a control period.
HORIZON_LIMIT = 200
#: Largest cost weight accepted (a sanity bound, 1000 times the top of the
#: tunable ranges): the cost is a sum of squared weighted residuals, and
#: interior-point tolerances (1e-8) mean nothing across a larger spread.
WEIGHT_LIMIT = 1e6
#: Largest time cap accepted for one solve, s.
SOLVE_TIME_LIMIT = 3600.0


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


def _positive(value, name, allow_zero=False, high=None):
    return check_positive(value, name, allow_zero=allow_zero, high=high)


def _optional(value, check):
    return None if value is None else check(value)


def nmpc(*, scenario=None, dt=None, horizon=20, solver="ipopt",
         dynamics="exact", v_max=0.5, omega_max="rad_s", weights=None,
         wheel_limits=True, geometry=None, name="nmpc", max_iter=None,
         max_cpu_time=None, max_wall_time=None,
         warn_failure_share=nmpc_stats.WARN_FAILURE_SHARE):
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
    max_iter : int, optional
        Iteration cap of each per-step solve, in ``[1, 10000]``; default
        the solver's own (IPOPT 200, FATROP 300, SQP 100). ``"sqp-rti"``
        is one iteration by definition (None or 1 only). The IPOPT cold
        start keeps 200 iterations (capped lower the controller would
        never start); the time caps apply to it too.
    max_cpu_time : float, optional
        CPU-time cap of each solve, s (default ``10 h``, a backstop; the
        sample time ``h`` emulates a real-time controller whose late solves
        fail, at the price of results that depend on the machine). Not
        available for FATROP, which is bounded by `max_iter`.
    max_wall_time : float, optional
        Wall-time cap of each solve, s (default 30 s, a backstop against a
        hung solve that no solve of the paper's runs comes near; see
        :mod:`.nmpc_limits`).
    warn_failure_share : float in [0, 1], default 0.05
        ``zfl.run`` (:meth:`NMPCController.run_statistics`) warns when
        more than this share of a run's solves failed.

    Returns
    -------
    NMPCController
        ``params`` ``v_max``, ``omega_max`` (honoured per call);
        ``options`` the rest.

    Raises
    ------
    TypeError, ValueError
        For an option of the wrong type or out of its range (the message
        gives the range), or a scenario whose previewed reference is not
        finite.
    """
    from .nmpc_problem import DEFAULT_WEIGHTS, NMPCProblem

    sc = _resolve_scenario(scenario)
    if dt is not None and not math.isclose(float(dt), sc.h, rel_tol=1e-12):
        raise ValueError(f"nmpc: dt = {dt} s differs from the scenario's "
                         f"sample time h = {sc.h} s")
    for value, what, limit in ((horizon, "horizon", HORIZON_LIMIT),
                               (max_iter, "max_iter", MAX_ITER_LIMIT)):
        if value is None and what == "max_iter":
            continue
        if isinstance(value, bool) or not isinstance(value,
                                                     (int, np.integer)):
            raise TypeError(f"{what} must be an integer in [1, {limit}], "
                            f"got {value!r}")
        if not 1 <= value <= limit:
            raise ValueError(f"{what} must be an integer in [1, {limit}], "
                             f"got {value}")
    check_choice(solver, "NMPC solver", NMPC_SOLVERS)
    if solver == "sqp-rti" and max_iter not in (None, 1):
        raise ValueError(f"solver 'sqp-rti' takes one SQP iteration a step "
                         f"by definition: max_iter must be None or 1, got "
                         f"{max_iter!r}")
    check_choice(dynamics, "NMPC dynamics", NMPC_DYNAMICS)
    v_max = check_v_max(v_max)
    w_max = resolve_omega_max(omega_max)
    max_cpu_time, max_wall_time = (
        _optional(value, lambda v, n=what: check_positive(
            v, n, high=SOLVE_TIME_LIMIT, unit="s"))
        for value, what in ((max_cpu_time, "max_cpu_time"),
                            (max_wall_time, "max_wall_time")))
    warn_failure_share = check_range(warn_failure_share,
                                     "warn_failure_share", 0.0, 1.0)
    if not isinstance(wheel_limits, (bool, np.bool_)):
        raise TypeError(f"wheel_limits must be True or False, got "
                        f"{wheel_limits!r}")
    if weights is not None and not isinstance(weights, Mapping):
        raise TypeError(f"weights must be a dict of NMPC weights (keys "
                        f"{sorted(DEFAULT_WEIGHTS)}), got {weights!r}")
    w = dict(DEFAULT_WEIGHTS)
    for key, value in (weights or {}).items():
        check_choice(key, "NMPC weight", tuple(DEFAULT_WEIGHTS))
        w[key] = _positive(value, f"NMPC weight {key}",
                           allow_zero=key not in ("position", "terminal"),
                           high=WEIGHT_LIMIT)
    if geometry is not None and not isinstance(geometry, WheelGeometry):
        raise TypeError(f"geometry must be a WheelGeometry, got "
                        f"{type(geometry).__name__}")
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
                          dynamics, solver, max_iter=max_iter,
                          max_cpu_time=max_cpu_time,
                          max_wall_time=max_wall_time)
    options = {"horizon": int(horizon), "solver": solver,
               "dynamics": dynamics, "wheel_limits": wheel,
               **{f"w_{k}": v for k, v in w.items()},
               **problem.limits, "warn_failure_share": warn_failure_share}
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
            Option("dt", "sample time, s (must equal the scenario's h)",
                   kind="float", low=0.0, open_low=True, allow_none=True),
            Option("horizon", "prediction intervals N", kind="int", low=1,
                   high=HORIZON_LIMIT),
            Option("solver", "NLP solver", kind="str", presets=NMPC_SOLVERS),
            Option("dynamics", "prediction model", kind="str",
                   presets=NMPC_DYNAMICS),
            Option("v_max", "speed bound, m/s", kind="float", low=0.0,
                   high=SPEED_LIMIT, open_low=True),
            Option("omega_max", "yaw-rate bound, rad/s, or a preset",
                   kind="float", low=0.0, high=OMEGA_MAX_LIMIT, open_low=True,
                   presets=("rad_s", "rpm")),
            Option("weights", "overrides of the cost weights (dict)"),
            Option("wheel_limits", "constrain the wheel rim speeds",
                   kind="bool"),
            Option("geometry", "WheelGeometry for the wheel limits"),
            Option("name", "system name", kind="str"),
            Option("max_iter", "iteration cap of each solve (None: the "
                   "solver's)", kind="int", low=1, high=MAX_ITER_LIMIT,
                   allow_none=True),
            Option("max_cpu_time", "CPU-time cap of each solve, s (None: "
                   "10 h)", kind="float", low=0.0, high=SOLVE_TIME_LIMIT,
                   open_low=True, allow_none=True),
            Option("max_wall_time", "wall-time cap of each solve, s (None: "
                   "30 s)", kind="float", low=0.0, high=SOLVE_TIME_LIMIT,
                   open_low=True, allow_none=True),
            Option("warn_failure_share", "warn when more than this share of"
                   " the solves failed", kind="float", low=0.0, high=1.0)),
        # Every experiment grid (reproduce's h = 0.05 s and h = 1 s grids,
        # the p3dx experiments) solves with FATROP (2.5-2.9x less CPU than
        # IPOPT, results equal to ~4 significant digits, hence
        # table_digits=4); zfl.controller("nmpc") keeps IPOPT, the
        # reference (docs/method.md §14, "Would a faster solver change
        # the published results?").
        presets={"sim": {"solver": "fatrop"},
                 "real_robot": {"omega_max": "rpm", "solver": "fatrop"}},
        table_digits=4,
        tunable=(Tunable("weights.position", 0.1, 1000.0, "log"),
                 Tunable("weights.heading", 0.0, 10.0),
                 Tunable("weights.dv", 0.0, 10.0),
                 Tunable("weights.domega", 0.0, 10.0))),
)
