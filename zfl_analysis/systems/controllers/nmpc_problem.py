"""The NMPC optimal-control problem, built once as a CasADi ``nlpsol``.

Multiple shooting over ``N`` steps of length ``h`` with stage state
``s = (x, y, theta, v_prev, omega_prev)`` (the previous control carried as
a state, so every cost and constraint term is stage-local, which FATROP's
structure detection needs) and control ``u = (v, omega)``::

    min   sum_{i=1..N} q_p |p_i - p_ref,i|^2 + q_th (1 - cos(theta_i - theta_ref,i))
        + sum_{i=0..N-1} r_v (v_i - v_prev,i)^2 + r_w (omega_i - omega_prev,i)^2
    s.t.  s_{i+1} = F(s_i, u_i)                       (gap constraints)
          s_0 = F((pose_meas, u_held), u_held)        (initial value)
          0 <= v_i <= v_max, |omega_i| <= omega_max,
          v_i +- omega_i L/2 <= r_w w_max             (wheel limits, optional)

``F`` is the exact zero-order-hold arc of the unicycle (default, the
plant's own map) or one RK4 step; the last stage's tracking terms are
weighted by ``terminal`` times the stage weights. The heading term is written as the
residual ``sqrt(q_th/2) (cos theta - cos theta_ref, sin theta - sin
theta_ref)``, whose square is ``q_th (1 - cos(theta - theta_ref))``: wrap
free, and the whole cost is a sum of squares, so a Gauss-Newton Hessian is
available for the SQP solvers. Parameters: the measured pose, the command
being applied now (``u_held``) and the reference window (``x, y, cos,
sin`` of the reference at the N predicted instants).

This module knows nothing of python-control; :mod:`.nmpc` wraps it.
"""
import copy
import math
import time

import casadi as ca
import numpy as np

from .nmpc_limits import (BACKSTOP_WALL_TIME, CPU_CAP_PERIODS,
                          DEFAULT_MAX_ITER, TimeLimit, status_name)

__all__ = ["SOLVERS", "DYNAMICS", "DEFAULT_WEIGHTS", "NMPCProblem",
           "SolveResult"]

#: Solver options of :class:`NMPCProblem`.
SOLVERS = ("ipopt", "fatrop", "sqp-rti", "sqp")
#: Prediction models.
DYNAMICS = ("exact", "rk4")
#: Cost weights: position (1/m^2), heading, control changes (s^2/m^2,
#: s^2/rad^2 per step) and the terminal-stage factor.
DEFAULT_WEIGHTS = {"position": 1.0, "heading": 0.01, "dv": 0.05,
                   "domega": 0.002, "terminal": 1.0}

NX, NU = 5, 2                     # stage state, control
_STAGE = NX + NU
_IPOPT_OPTIONS = {"print_level": 0, "sb": "yes",
                  "max_iter": DEFAULT_MAX_ITER["ipopt"], "tol": 1e-8}
# From the shifted previous solution a small initial barrier parameter cuts
# IPOPT's iterations by a third (circle: 7.4 -> 4.5 per solve, same
# solutions); the cold start keeps IPOPT's default 0.1.
_IPOPT_WARM_OPTIONS = dict(_IPOPT_OPTIONS, mu_init=1e-3)
# FATROP's dual infeasibility stalls near 1e-6 on this (unscaled) problem:
# with its default tol 1e-8 it failed 1-5 solves a run (and, from rest, ran
# 259 iterations); with 1e-6 it takes 3-6 iterations a step and the same
# solutions as IPOPT (measured on four scenarios, with and without noise).
_FATROP_OPTIONS = {"print_level": 0, "tol": 1e-6, "mu_init": 1e-3,
                   "max_iter": DEFAULT_MAX_ITER["fatrop"]}
# A cycling QP (qrqp's active-set loop on a degenerate set) then fails in
# ~3 ms instead of spinning 1000 iterations (~30 ms); the step falls back.
_QRQP_OPTIONS = {"print_iter": False, "print_header": False,
                 "print_info": False, "error_on_fail": False,
                 "max_iter": 100}
# GN-SQP to convergence: Gauss-Newton converges only linearly while the
# residuals are large (metres, in the start-up transient), and CasADi's
# default of 3 line-search steps then ends most solves early; 10 steps and
# 100 iterations cut the line scenario's failures from 28 to 1.
_SQP_ITERATIONS = DEFAULT_MAX_ITER["sqp"]
_SQP_LINE_SEARCH = 10
# Added to the Gauss-Newton Hessian, which is singular in the last stage's
# carried control (no cost acts on it); keeps qrqp's KKT systems regular at
# no visible change of the solution.
_GN_REGULARISATION = 1e-9
# "Maximum_Iterations_Exceeded" is the normal outcome of a real-time
# iteration (one SQP step), not a failure.
_RTI_OK = ("Solve_Succeeded", "Maximum_Iterations_Exceeded")


def _sinc(a):
    """sin(a)/a, smooth and exact to rounding, with no 0/0 branch.

    Below |a| = 0.25 a Horner series to a^12 (truncation < 1e-17); the
    other branch sees a safe argument, so no NaN leaks through if_else.
    """
    small = ca.fabs(a) < 0.25
    a2 = a * a
    series = 1 - a2 / 6 * (1 - a2 / 20 * (1 - a2 / 42 * (1 - a2 / 72 * (
        1 - a2 / 110 * (1 - a2 / 156)))))
    safe = ca.if_else(small, 1.0, a)
    return ca.if_else(small, series, ca.sin(safe) / safe)


def _model(h, dynamics):
    """CasADi map F(s, u) -> s+ of the stage state (pose, previous control)."""
    s, u = ca.SX.sym("s", NX), ca.SX.sym("u", NU)
    x, y, th, v, w = s[0], s[1], s[2], u[0], u[1]
    if dynamics == "exact":
        half = 0.5 * h * w
        chord = v * h * _sinc(half)
        pose = ca.vertcat(x + chord * ca.cos(th + half),
                          y + chord * ca.sin(th + half), th + 2 * half)
    else:
        def f(p):
            return ca.vertcat(v * ca.cos(p[2]), v * ca.sin(p[2]), w)
        p0 = ca.vertcat(x, y, th)
        k1 = f(p0)
        k2 = f(p0 + 0.5 * h * k1)
        k3 = f(p0 + 0.5 * h * k2)
        k4 = f(p0 + h * k3)
        pose = p0 + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return ca.Function("nmpc_model", [s, u], [ca.vertcat(pose, u)])


def _sinc_float(a):
    """:func:`_sinc` on a float: the same operations in the same order."""
    if abs(a) < 0.25:
        a2 = a * a
        return 1 - a2 / 6 * (1 - a2 / 20 * (1 - a2 / 42 * (1 - a2 / 72 * (
            1 - a2 / 110 * (1 - a2 / 156)))))
    return math.sin(a) / a


def _model_float(h, dynamics):
    """The model of :func:`_model` on floats, for the warm-start shift.

    The same floating-point operations in the same order as CasADi's
    evaluation of the SX graph (constants ``0.5 h`` and ``h / 6`` folded
    as Python folds them when the graph is built; libm's sin and cos in
    both), so the results are equal bit for bit (tested on random inputs
    against the CasADi model). A CasADi call costs ~0.1-0.4 ms a step in
    NumPy <-> DM conversions; this costs ~2 us.
    """
    c = 0.5 * h
    if dynamics == "exact":
        def model(x, y, th, v, w):
            half = c * w
            chord = v * h * _sinc_float(half)
            return (x + chord * math.cos(th + half),
                    y + chord * math.sin(th + half), th + 2 * half, v, w)
        return model
    d = h / 6

    def model(x, y, th, v, w):
        vc, vs = v * math.cos(th), v * math.sin(th)
        t2 = th + c * w
        vc2, vs2 = v * math.cos(t2), v * math.sin(t2)
        t3 = th + c * w
        vc3, vs3 = v * math.cos(t3), v * math.sin(t3)
        t4 = th + h * w
        vc4, vs4 = v * math.cos(t4), v * math.sin(t4)
        return (x + d * (vc + 2 * vc2 + 2 * vc3 + vc4),
                y + d * (vs + 2 * vs2 + 2 * vs3 + vs4),
                th + d * (w + 2 * w + 2 * w + w), v, w)
    return model


class SolveResult:
    """Outcome of one :meth:`NMPCProblem.solve`.

    Attributes
    ----------
    ok : bool
        The solver converged (or, for ``"sqp-rti"``, took its one step) and
        the solution is finite.
    status : str
        The solver's return status as a readable name
        (:func:`~.nmpc_limits.status_name`: FATROP's codes mapped, a stop
        on time named ``Maximum_CpuTime_Exceeded`` or
        ``Maximum_WallTime_Exceeded``), or the exception text.
    w : ndarray
        Primal solution (the guess when not `ok`).
    seconds, cpu_seconds : float
        Wall and thread CPU time of the solver call (CPU time is what the
        call would take on an unloaded core).
    """
    __slots__ = ("ok", "status", "w", "seconds", "cpu_seconds")

    def __init__(self, ok, status, w, seconds, cpu_seconds):
        self.ok, self.status, self.w = ok, status, w
        self.seconds, self.cpu_seconds = seconds, cpu_seconds


class NMPCProblem:
    """Multiple-shooting tracking NLP with its solver, built once.

    Parameters
    ----------
    horizon : int
        N, number of shooting intervals.
    h : float
        Interval length, s (the loop's sample time).
    v_max, omega_max : float
        Command bounds, m/s and rad/s (``0 <= v <= v_max``).
    wheel : (float, float) or None
        ``(half_track, rim_speed_limit)`` (m, m/s) for the wheel-speed
        constraints ``|v +- omega L/2| <= rim_speed_limit``; None for none.
    weights : dict
        Keys of :data:`DEFAULT_WEIGHTS`.
    dynamics : {"exact", "rk4"}
    solver : {"ipopt", "fatrop", "sqp-rti", "sqp"}
    max_iter : int, optional
        Iteration cap of the per-step solver (default
        :data:`~.nmpc_limits.DEFAULT_MAX_ITER` of the solver; ``"sqp-rti"``
        keeps its one iteration). The IPOPT cold start (the first step,
        from rest) keeps IPOPT's 200: capped lower, the controller would
        never start.
    max_cpu_time, max_wall_time : float, optional
        CPU-time (solving thread) and wall-time caps of each solve, s
        (default ``CPU_CAP_PERIODS * h`` and
        :data:`~.nmpc_limits.BACKSTOP_WALL_TIME` s: backstops far above any
        solve of the paper's runs, so results do not depend on the
        machine's load); see :mod:`.nmpc_limits`.

    Attributes
    ----------
    nw, ng, npar : int
        Numbers of decision variables, constraints and parameters.
    limits : dict
        The caps in force: ``max_iter`` (warm solver), ``max_iter_cold``,
        ``max_cpu_time``, ``max_wall_time`` (s).
    """

    def __init__(self, horizon, h, v_max, omega_max, wheel, weights,
                 dynamics, solver, max_iter=None, max_cpu_time=None,
                 max_wall_time=None):
        self.N, self.h = N, h = int(horizon), float(h)
        self.limits = {
            "max_iter": (DEFAULT_MAX_ITER[solver] if solver == "sqp-rti"
                         or max_iter is None else int(max_iter)),
            "max_iter_cold": DEFAULT_MAX_ITER["ipopt"],
            "max_cpu_time": (CPU_CAP_PERIODS * h if max_cpu_time is None
                             else float(max_cpu_time)),
            "max_wall_time": (BACKSTOP_WALL_TIME if max_wall_time is None
                              else float(max_wall_time))}
        self._time_limit = None
        self.v_max, self.omega_max, self.wheel = v_max, omega_max, wheel
        self.weights, self.dynamics, self.solver = weights, dynamics, solver
        self.model = F = _model(h, dynamics)
        self._model_float = _model_float(h, dynamics)
        P = ca.SX.sym("p", 5 + 4 * N)
        S = [ca.SX.sym(f"s{i}", NX) for i in range(N + 1)]
        U = [ca.SX.sym(f"u{i}", NU) for i in range(N)]
        q_p = math.sqrt(weights["position"])
        q_h = math.sqrt(0.5 * weights["heading"])
        r = (math.sqrt(weights["dv"]), math.sqrt(weights["domega"]))
        term = math.sqrt(weights["terminal"])
        w, g, res, lbg, ubg = [], [], [], [], []
        for i in range(N):
            w += [S[i], U[i]]
            g.append(S[i + 1] - F(S[i], U[i]))             # gap first,
            lbg += [0.0] * NX
            ubg += [0.0] * NX
            if i == 0:                                      # then the x0
                g.append(S[0] - F(P[:5], P[3:5]))
                lbg += [0.0] * NX
                ubg += [0.0] * NX
            if wheel is not None:
                half_track, rim = wheel
                g.append(ca.vertcat(U[i][0] + half_track * U[i][1],
                                    U[i][0] - half_track * U[i][1]))
                # one-sided: with v >= 0 the lower sides are implied by
                # the other row's upper side, and stating them anyway
                # makes qrqp cycle on the redundant active set
                lbg += [-np.inf, -np.inf]
                ubg += [rim, rim]
            ref = P[5 + 4 * i: 9 + 4 * i]
            nxt = S[i + 1]
            wt = term if i == N - 1 else 1.0
            res += [wt * q_p * (nxt[0] - ref[0]), wt * q_p * (nxt[1] - ref[1]),
                    wt * q_h * (ca.cos(nxt[2]) - ref[2]),
                    wt * q_h * (ca.sin(nxt[2]) - ref[3]),
                    r[0] * (U[i][0] - S[i][3]), r[1] * (U[i][1] - S[i][4])]
        w.append(S[N])
        w, g, res = ca.vertcat(*w), ca.vertcat(*g), ca.vertcat(*res)
        self.nw, self.ng, self.npar = w.shape[0], g.shape[0], P.shape[0]
        self.lbg, self.ubg = np.array(lbg), np.array(ubg)
        lbx, ubx = np.full(self.nw, -np.inf), np.full(self.nw, np.inf)
        for i in range(N):
            lbx[i * _STAGE + NX: i * _STAGE + _STAGE] = (0.0, -omega_max)
            ubx[i * _STAGE + NX: i * _STAGE + _STAGE] = (v_max, omega_max)
        self.lbx, self.ubx = lbx, ubx
        self.box = (lbx, ubx)
        # the constant solver arguments as CasADi matrices, converted once
        # (a NumPy -> DM conversion costs ~70 us a vector: 4 a step)
        self._g_bounds = (ca.DM(self.lbg), ca.DM(self.ubg))
        self._box_dm = self.solver_box(self.box)
        nlp = {"x": w, "p": P, "f": ca.dot(res, res), "g": g}
        self._symbolic = (nlp, w, P, res, g)
        self._solvers = self._build(nlp, w, P, res, g, solver)
        self.cold_solver = self._solvers[1]

    def replica(self):
        """A copy with its own solver instances (and time-limit callback).

        The NLP is shared (symbolic, immutable); the CasADi solvers are
        built afresh (~0.1 s), so a replica can solve in another thread
        while this one solves: a CasADi ``Function`` called from two
        Python threads at once is not safe (measured: a segmentation
        fault). Solutions equal this problem's bit for bit (the same
        solver, options and inputs).
        """
        new = copy.copy(self)
        new._time_limit = None
        new._solvers = new._build(*self._symbolic, self.solver)
        new.cold_solver = new._solvers[1]
        return new

    # -- construction -----------------------------------------------------
    def _build(self, nlp, w, P, res, g, solver):
        """(warm solver, cold-start solver) as CasADi Functions.

        The cold start (the first step, from rest) always uses IPOPT: a
        Gauss-Newton SQP from the all-at-rest guess with the reference
        metres away fails its line search (measured on the line).
        """
        common = {"print_time": False, "error_on_fail": False}
        lim = self.limits
        # IPOPT checks both clocks itself (CPU time of the process, which
        # runs one solver thread, and wall time since the call)
        clocks = {"max_cpu_time": lim["max_cpu_time"],
                  "max_wall_time": lim["max_wall_time"]}
        ipopt = ca.nlpsol("nmpc_ipopt_cold", "ipopt", nlp, dict(
            common, ipopt=dict(_IPOPT_OPTIONS, max_iter=lim["max_iter_cold"],
                               **clocks)))
        if solver == "ipopt":
            return ca.nlpsol("nmpc_ipopt", "ipopt", nlp, dict(
                common, ipopt=dict(_IPOPT_WARM_OPTIONS,
                                   max_iter=lim["max_iter"], **clocks))), ipopt
        if solver == "fatrop":
            eq = [bool(lo == hi) for lo, hi in zip(self.lbg, self.ubg)]
            s = ca.nlpsol("nmpc_fatrop", "fatrop", nlp, dict(
                common, structure_detection="auto", equality=eq,
                fatrop=dict(_FATROP_OPTIONS, max_iter=lim["max_iter"])))
            return s, ipopt
        # Gauss-Newton Hessian of f = |res|^2: 2 J^T J (exact-Hessian SQP
        # would need convexification, which misbehaves in CasADi 3.8.2).
        lam_f, lam_g = ca.SX.sym("lam_f"), ca.SX.sym("lam_g", g.shape[0])
        J = ca.jacobian(res, w)
        hess = ca.Function(
            "nmpc_gn_hessian", [w, P, lam_f, lam_g],
            [lam_f * 2 * ca.mtimes(J.T, J)
             + _GN_REGULARISATION * ca.DM.eye(w.shape[0])],
            ["x", "p", "lam_f", "lam_g"], ["hess_gamma_x_x"])
        sqp = dict(common, qpsol="qrqp", qpsol_options=dict(_QRQP_OPTIONS),
                   hess_lag=hess, print_header=False, print_iteration=False,
                   print_status=False)
        if solver == "sqp-rti":
            sqp = dict(sqp, max_iter=1)
        else:
            # sqpmethod has no time option: a callback checks the clocks
            # after every iteration
            self._time_limit = TimeLimit(self.nw, self.ng, self.npar,
                                         lim["max_cpu_time"],
                                         lim["max_wall_time"])
            sqp = dict(sqp, max_iter=lim["max_iter"],
                       max_iter_ls=_SQP_LINE_SEARCH,
                       iteration_callback=self._time_limit)
        return ca.nlpsol(f"nmpc_{solver.replace('-', '_')}", "sqpmethod",
                         nlp, sqp), ipopt

    def control_box(self, v_max, omega_max):
        """Variable bounds ``(lbx, ubx)`` for other command bounds.

        The bounds are arguments of every solve, not part of the NLP, so
        the same solver serves any ``0 <= v <= v_max`` (m/s), ``|omega|
        <= omega_max`` (rad/s).
        """
        if v_max == self.v_max and omega_max == self.omega_max:
            return self.box
        lbx, ubx = self.lbx.copy(), self.ubx.copy()
        for i in range(self.N):
            lbx[i * _STAGE + NX: i * _STAGE + _STAGE] = (0.0, -omega_max)
            ubx[i * _STAGE + NX: i * _STAGE + _STAGE] = (v_max, omega_max)
        return lbx, ubx

    @staticmethod
    def solver_box(box):
        """`box` ``(lbx, ubx)`` as the CasADi matrices a solve passes.

        Convert once per setting (:class:`~.nmpc_system._Bounds` does), not
        per step; the values are the same doubles.
        """
        lbx, ubx = box
        return (lbx if isinstance(lbx, ca.DM) else ca.DM(lbx),
                ubx if isinstance(ubx, ca.DM) else ca.DM(ubx))

    # -- per step ------------------------------------------------------------
    def parameters(self, pose, u_held, ref):
        """Parameter vector: pose (3), held command (2), window (N, 4)."""
        return np.concatenate([pose, u_held, ref.reshape(-1)])

    def predict(self, s, u):
        """Stage state after one interval, NumPy in and out."""
        return np.asarray(self.model(s, u)).reshape(-1)

    def cold_guess(self, pose, u_held):
        """Initial guess from rest: every state at the predicted pose."""
        s0 = self.predict(np.concatenate([pose, u_held]), u_held)
        return np.tile(np.concatenate([s0, np.zeros(NU)]), self.N + 1)[:self.nw]

    def solve(self, p, w0, cold=False, box=None):
        """One solve from the primal guess `w0`; never raises for a failure.

        `box` is ``(lbx, ubx)`` from :meth:`control_box` (default the
        problem's own bounds), as arrays or, cheaper, as
        :meth:`solver_box` made them.

        Multipliers start at zero: warm-starting them from the shifted
        previous solution gains nothing measurable for IPOPT and FATROP,
        and hands qrqp an initial active set on which it cycles to its
        iteration limit (30 ms QPs on the line and circle).

        Returns
        -------
        SolveResult
        """
        solver = self.cold_solver if cold else self._solvers[0]
        lbx, ubx = self._box_dm if box is None else self.solver_box(box)
        lbg, ubg = self._g_bounds
        limit = None if cold else self._time_limit
        if limit is not None:
            limit.arm()
        start, cpu = time.perf_counter(), time.thread_time()
        try:
            out = solver.call({"x0": w0, "p": p, "lbx": lbx,
                               "ubx": ubx, "lbg": lbg, "ubg": ubg})
            seconds = time.perf_counter() - start
            cpu = time.thread_time() - cpu
            stats = solver.stats()
        except RuntimeError as exc:          # CasADi evaluation errors
            return SolveResult(False, f"exception: {exc}".splitlines()[0],
                               w0, time.perf_counter() - start,
                               time.thread_time() - cpu)
        name = "ipopt" if cold else self.solver
        status = status_name(
            name, stats, self.limits["max_iter_cold" if cold else "max_iter"],
            None if limit is None else limit.stopped_by)
        ok = bool(stats.get("success", False))
        if not cold and self.solver == "sqp-rti":
            ok = ok or status in _RTI_OK
        w = np.asarray(out["x"]).reshape(-1)
        if not np.all(np.isfinite(w)):
            ok, status = False, f"non-finite solution ({status})"
        return SolveResult(ok, status, w if ok else w0, seconds, cpu)

    def align_heading(self, w, theta):
        """The guess `w` with its headings moved by a multiple of 2 pi
        so that its first heading is within pi of `theta` (rad).

        The measured heading is wrapped to (-pi, pi] but a plan's headings
        are continuous; the problem is invariant under theta -> theta +
        2 pi k, and without this a guess 2 pi away from the new initial
        state is a poor linearisation point (a real-time iteration then
        chatters between +-omega_max).
        """
        turns = round((w[2] - theta) / (2.0 * math.pi))
        if turns:
            w = w.copy()
            w[2::_STAGE] -= turns * (2.0 * math.pi)
        return w

    def first_control(self, w):
        """The first control ``(v, omega)`` of a trajectory."""
        return w[NX], w[NX + 1]

    def shift(self, w):
        """Warm start for the next step: drop stage 0, extend the tail.

        The last control is repeated and the last state propagated with
        the model.
        """
        w_new = np.empty_like(w)
        w_new[:-_STAGE] = w[_STAGE:]
        v, om, x, y, th, _, _ = w[-NX - NU:].tolist()    # u_{N-1}, s_N
        w_new[-_STAGE:-NX] = v, om
        w_new[-NX:] = self._model_float(x, y, th, v, om)
        return w_new
