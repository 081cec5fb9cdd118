"""Caps on each NMPC solve, and the solvers' statuses as readable names.

Every solve of :class:`~.nmpc_problem.NMPCProblem` is capped three ways
(docs/method.md §14, "Solver caps"):

- **iterations**, ``max_iter``: IPOPT's and FATROP's ``max_iter``,
  ``sqpmethod``'s ``max_iter`` (the real-time iteration keeps its one; the
  IPOPT cold start from rest keeps IPOPT's 200);
- **CPU time**, ``max_cpu_time`` (default :data:`CPU_CAP_PERIODS` control
  periods, ``10 h``): IPOPT's
  ``max_cpu_time``; for ``sqpmethod`` an iteration callback
  (:class:`TimeLimit`) that stops the solve after the iteration that
  crossed it. Set it to the control period ``h`` to emulate a real-time
  controller whose late solves fail;
- **wall time**, ``max_wall_time`` (default :data:`BACKSTOP_WALL_TIME`):
  IPOPT's ``max_wall_time``, the same callback for ``sqpmethod``.

Why the default time caps are backstops, not the period [choice,
docs/method.md §14]: a cap on a
clock makes a simulation's result depend on the machine and its load,
and results must be reproducible from a seed. Measured on the shared
2-core machine at load 8-15: with a CPU cap of ``h`` and a wall cap of
``20 h`` the high-noise circle gave IAE_D 0.713817 and 0.713943 in two
runs (0.713793 unloaded), and a 1 s run failed 9 of 20 solves on
``Maximum_WallTime_Exceeded``. The deterministic bound on a step's work
is the iteration cap; the CPU backstop (10 h: 75 times the slowest warm
IPOPT solve measured quiet, ~18 times under load) stops a runaway solve
(GN-SQP from an unreachable start: 18.7 s a step uncapped), and the
wall-time backstop one that hangs.

FATROP (CasADi 3.8.2) has no time option and does not call iteration
callbacks: its iteration cap bounds it (300 iterations at ~0.1-0.3 ms).

A capped solve is a failed solve: the controller falls back on the
previous plan, and the run's statistics say why
(:func:`status_name`).
"""
import time

import casadi as ca

__all__ = ["DEFAULT_MAX_ITER", "MAX_ITER_LIMIT", "CPU_CAP_PERIODS",
           "BACKSTOP_WALL_TIME", "TimeLimit", "status_name",
           "FATROP_STATUS"]

#: Iteration cap of each solver when ``max_iter`` is not given: the values
#: the controller was tuned with (method.md §14), so default runs do not
#: change. ``"sqp-rti"`` is one iteration by definition; every cold start
#: (IPOPT) uses IPOPT's cap.
DEFAULT_MAX_ITER = {"ipopt": 200, "fatrop": 300, "sqp": 100, "sqp-rti": 1}
#: Default CPU-time cap of each solve, in control periods.
CPU_CAP_PERIODS = 10
#: Default wall-time cap of each solve, s: a backstop against a hung
#: solve, 300 times the slowest solve of the paper's runs under load.
BACKSTOP_WALL_TIME = 30.0
#: Largest ``max_iter`` accepted (a sanity bound: 50 times the defaults).
MAX_ITER_LIMIT = 10_000

#: FATROP's return codes (``stats()["return_status"]`` is the code as a
#: string): 0 converged (to ``tol``, to ``acceptable_tol`` for
#: ``acceptable_iter`` iterations, or on a tiny step), 1 stopped (the
#: iteration cap, or a failed line search: FATROP has no restoration
#: phase), -1 an exception in FATROP. Code 1 is told apart by the
#: iteration count.
FATROP_STATUS = {"0": "Solve_Succeeded", "-1": "FATROP_Exception"}


def status_name(solver, stats, max_iter, stopped_by=None):
    """A readable status of one solve.

    Parameters
    ----------
    solver : {"ipopt", "fatrop", "sqp", "sqp-rti"}
        The solver that ran (the cold start is always IPOPT).
    stats : dict
        ``casadi.Function.stats()`` of the call.
    max_iter : int
        The iteration cap it ran with.
    stopped_by : str, optional
        The :class:`TimeLimit` reason, if the callback stopped the solve.

    Returns
    -------
    str
        IPOPT's and ``sqpmethod``'s own names (``"Solve_Succeeded"``,
        ``"Maximum_Iterations_Exceeded"``, ``"Maximum_CpuTime_Exceeded"``,
        ...); FATROP's codes mapped to names (:data:`FATROP_STATUS`,
        ``"Maximum_Iterations_Exceeded"``, ``"Line_Search_Failed"``).
    """
    status = str(stats.get("return_status", stats.get("success")))
    if stopped_by is not None and status == "User_Requested_Stop":
        return stopped_by
    if solver != "fatrop":
        return status
    if status == "1":
        iterations = stats.get("iter_count", 0)
        return ("Maximum_Iterations_Exceeded" if iterations >= max_iter
                else "Line_Search_Failed")
    return FATROP_STATUS.get(status, f"FATROP_Return_Code_{status}")


class TimeLimit(ca.Callback):
    """``sqpmethod`` iteration callback that stops a solve on time.

    Parameters
    ----------
    nx, ng, np_ : int
        Numbers of variables, constraints and parameters of the NLP (the
        sizes of the callback's inputs, the NLP solver's outputs).
    max_cpu_time, max_wall_time : float
        Caps, s, from :meth:`arm` to the end of an iteration.

    Notes
    -----
    Checked once per SQP iteration, so a solve overruns its cap by at most
    one iteration. :attr:`stopped_by` is the reason of the last stop
    (``"Maximum_CpuTime_Exceeded"`` or ``"Maximum_WallTime_Exceeded"``)
    or None.
    """

    def __init__(self, nx, ng, np_, max_cpu_time, max_wall_time):
        ca.Callback.__init__(self)
        self._sizes = {"x": nx, "lam_x": nx, "g": ng, "lam_g": ng,
                       "lam_p": np_, "f": 1}
        self.max_cpu_time, self.max_wall_time = max_cpu_time, max_wall_time
        self.stopped_by = None
        self._cpu0 = self._wall0 = 0.0
        self.construct("nmpc_time_limit", {})

    def arm(self):
        """Start the clocks of the next solve."""
        self.stopped_by = None
        self._cpu0, self._wall0 = time.thread_time(), time.perf_counter()

    # -- casadi.Callback interface -------------------------------------
    def get_n_in(self):
        return ca.nlpsol_n_out()

    def get_n_out(self):
        return 1

    def get_name_in(self, i):
        return ca.nlpsol_out(i)

    def get_name_out(self, i):
        return "ret"

    def get_sparsity_in(self, i):
        n = self._sizes.get(ca.nlpsol_out(i), 0)
        return ca.Sparsity.dense(n, 1) if n else ca.Sparsity(0, 0)

    def eval(self, arg):
        if time.thread_time() - self._cpu0 > self.max_cpu_time:
            self.stopped_by = "Maximum_CpuTime_Exceeded"
        elif time.perf_counter() - self._wall0 > self.max_wall_time:
            self.stopped_by = "Maximum_WallTime_Exceeded"
        return [1 if self.stopped_by else 0]
