"""Lock-step evaluation of the NMPC over N closed loops (issue 12).

:meth:`NMPCController.batch(n, params) <.nmpc_system.NMPCController.batch>`
returns an :class:`NMPCBatch`: the block's ``output``/``dynamics`` on
``(n, size)`` arrays, one row per loop, as the lock-step simulator calls
them (plant -> monitor -> controller on one bus; the controller reads the
plant's pose). Each loop keeps everything the per-run controller keeps:
its warm start, failure count and held command are rows of the state
``X`` (the controller's state, as per run), its bounds come from its own
``params[i]``, and its per-step solver record (times, statuses) is its own
:class:`~.nmpc_stats.SolveRecord`, so :meth:`NMPCBatch.run_statistics`
reports for loop i what :meth:`NMPCController.run_statistics` reports for
the same run alone.

**How the N problems of a step are solved** (docs/method.md §14, "Lock-step
batches"): one after the other, each with the controller's own per-run
step (:meth:`NMPCController._step`): row i is the per-run step of loop i,
the same floating-point operations on the same inputs, hence equal bit for
bit. Measured and rejected: CasADi ``Function.map(n, "thread", 2)`` of the
solver (the mapped function reports no per-instance status, so the
fallback on a failed solve cannot be decided as per run), and one
block-structured NLP of the n problems (one step length, one barrier
parameter and one convergence test for all blocks: different iterates,
not the per-run results). ``threads=2`` solves the rows in two Python
threads, each with its own solver instances (:meth:`NMPCProblem.replica`):
the same results (a solve stopped by a time cap in a thread is redone
alone, since IPOPT's CPU clock counts the whole process), but no CPU time
saved -- only wall time, when a core is idle.
"""
import time
import weakref
from collections.abc import Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from ..._checks import HEADING_LIMIT, POSITION_LIMIT
from . import nmpc_stats

__all__ = ["NMPCBatch", "BATCH_THREADS_LIMIT"]

#: Largest number of solver threads a batch accepts (the machine this
#: project targets has 2 cores; more threads only add solver copies).
BATCH_THREADS_LIMIT = 16
# statuses of a solve stopped by a clock: with threads, IPOPT's CPU clock
# (the process's) runs faster than the solve's own, so such a solve is
# redone alone to get the per-run outcome
_CLOCK_STOPS = ("Maximum_CpuTime_Exceeded", "Maximum_WallTime_Exceeded")


def check_batch_args(name, n, params, threads):
    """`n` as an int >= 1 and `params` as a list of n dicts, or an error
    naming the value."""
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)):
        raise TypeError(f"{name}.batch: n (the number of loops) must be a "
                        f"positive integer, got {n!r}")
    if n < 1:
        raise ValueError(f"{name}.batch: n (the number of loops) must be "
                         f">= 1, got {n}")
    if isinstance(params, (str, bytes, Mapping)) or not isinstance(
            params, Sequence):
        raise TypeError(f"{name}.batch: params must be a sequence of n = {n}"
                        f" dicts (one per loop), got {type(params).__name__}")
    if len(params) != n:
        raise ValueError(f"{name}.batch: params has {len(params)} entries "
                         f"for n = {n} loops")
    for i, p in enumerate(params):
        if not isinstance(p, Mapping):
            raise TypeError(f"{name}.batch: params[{i}] must be a dict of "
                            f"run-time parameters, got {p!r}")
    if (isinstance(threads, bool)
            or not isinstance(threads, (int, np.integer))
            or not 1 <= threads <= BATCH_THREADS_LIMIT):
        raise ValueError(f"{name}.batch: threads must be an integer in "
                         f"[1, {BATCH_THREADS_LIMIT}], got {threads!r}")
    return int(n), [dict(p) for p in params], int(threads)


class NMPCBatch:
    """Lock-step evaluator of one :class:`~.nmpc_system.NMPCController`
    for n loops (build it with ``controller.batch(n, params)``).

    Parameters
    ----------
    controller : NMPCController
    n : int
        Number of loops.
    params : sequence of n dicts
        Loop i's run-time parameters (``v_max``, m/s, ``omega_max``,
        rad/s; keys of other blocks are ignored, as per run). Checked here,
        once, with the loop named in the error.
    threads : int, default 1
        Solver threads (each beyond the first builds its own solvers,
        ~0.1 s).

    Attributes
    ----------
    n : int
    bounds : list of _Bounds
        Command bounds of each loop.
    records : list of SolveRecord
        Per-loop solver record (what the per-run controller keeps in its
        own record).

    Examples
    --------
    >>> import numpy as np, zfl_analysis as zfl
    >>> sc = zfl.scenario("circle", T=1)
    >>> ctrl = zfl.controller("nmpc", scenario=sc)
    >>> b = ctrl.batch(2, [{}, {"v_max": 0.3}])
    >>> X = np.tile(ctrl.initial_state, (2, 1))
    >>> U = np.array([[*sc.reference(0.0), 0.0, -1.0, 0.0]] * 2)
    >>> b.output(0.0, X, U)
    array([[0., 0.],
           [0., 0.]])
    >>> X1 = b.dynamics(0.0, X, U)          # one solve per loop
    >>> bool(X1[1, 0] <= 0.3)
    True
    """

    def __init__(self, controller, n, params, threads=1):
        self.controller = ctrl = controller
        name = ctrl._label
        self.n, params, threads = check_batch_args(name, n, params, threads)
        bounds = []
        for i, p in enumerate(params):
            try:
                bounds.append(ctrl._resolve(dict(ctrl.params, **p)))
            except (TypeError, ValueError) as exc:
                raise type(exc)(f"{name}.batch: params[{i}]: {exc}") from None
        self.bounds = bounds
        self.records = [nmpc_stats.SolveRecord() for _ in range(self.n)]
        self._shape = (self.n, ctrl.nstates)
        self._n_ref = ctrl.scenario.H
        self._ref_xy = ctrl._window[:self._n_ref, :2]
        self._h = ctrl.problem.h
        self._reference_tol = ctrl.reference_tol
        self.threads = min(threads, self.n)
        self._pool = None
        if self.threads > 1:
            self._problems = [ctrl.problem] + [
                ctrl.problem.replica() for _ in range(self.threads - 1)]
            self._chunks = np.array_split(np.arange(self.n), self.threads)
            self._pool = ThreadPoolExecutor(self.threads,
                                            thread_name_prefix="nmpc-batch")
            weakref.finalize(self, self._pool.shutdown, wait=False)

    # -- the protocol ------------------------------------------------------
    def output(self, t, X, U):
        """Held commands ``(v, omega)`` of every loop, shape (n, 2)."""
        X = self._as_states(X)
        Y = X[:, 0:2].copy()
        if not np.isfinite(Y).all():
            i = int(np.flatnonzero(~np.isfinite(Y).all(axis=1))[0])
            raise FloatingPointError(
                f"{self.controller._label} (loop {i}): held command "
                f"(v={Y[i, 0]!r}, omega={Y[i, 1]!r}) at t = {t} s is not "
                "finite; start from initial_state")
        return Y

    def dynamics(self, t, X, U):
        """Next states: one NMPC step (solve, fallback, shift, projection)
        per loop, shape (n, nstates)."""
        start = time.perf_counter()
        X = self._as_states(X)
        U = np.asarray(U, dtype=float)
        if U.shape != (self.n, 5):
            raise ValueError(f"{self.controller._label}.batch: inputs U must "
                             f"have shape ({self.n}, 5), got {U.shape}")
        k = self._check(t, X, U)
        poses = U[:, 2:5].tolist()
        new = np.empty(self._shape)
        if self._pool is None:
            step = self.controller._step
            for i in range(self.n):
                begin = time.perf_counter()
                new[i], res = step(k, X[i], poses[i], self.bounds[i])
                self._record(i, t, X, U, res, time.perf_counter() - begin)
        else:
            self._threaded(k, t, X, U, poses, new)
        self.last_step_seconds = time.perf_counter() - start
        return new

    def run_statistics(self, i, response):
        """Solver statistics of loop i's run, as
        :meth:`NMPCController.run_statistics` reports them for the run
        alone (the solve times are this batch's measurements)."""
        i = self._loop(i)
        return nmpc_stats.run_statistics(
            self.controller, response,
            self.controller.options["warn_failure_share"],
            records=self.records[i], where=f" (loop {i})")

    def solve_log(self, i, response):
        """Per-sample solver record of loop i (see
        :meth:`NMPCController.solve_log`)."""
        return nmpc_stats.solve_log(self.controller, response,
                                    self.records[self._loop(i)])

    # -- helpers -------------------------------------------------------------
    def _loop(self, i):
        if isinstance(i, bool) or not isinstance(i, (int, np.integer)) \
                or not 0 <= i < self.n:
            raise IndexError(f"{self.controller._label}.batch: loop index "
                             f"must be an integer in [0, {self.n}), got {i!r}")
        return int(i)

    def _as_states(self, X):
        X = np.asarray(X, dtype=float)
        if X.shape != self._shape:
            raise ValueError(f"{self.controller._label}.batch: states X must "
                             f"have shape {self._shape}, got {X.shape}")
        return X

    def _check(self, t, X, U):
        """Sample index; the per-run checks, vectorised, and on any
        failure the per-run check of the first bad loop (its error)."""
        h = self._h
        k = round(t / h)
        ok = (k >= 0 and abs(t - k * h) <= 1e-9 * max(1.0, abs(t))
              and bool((np.abs(U[:, :4]) < POSITION_LIMIT).all())
              and bool((np.abs(U[:, 4]) < HEADING_LIMIT).all())
              and bool(np.isfinite(X).all()))
        if ok and k < self._n_ref:
            ok = bool((np.abs(U[:, :2] - self._ref_xy[k])
                       <= self._reference_tol).all())
        if not ok:
            for i in range(self.n):
                self.controller._check_step(t, X[i], U[i], f" (loop {i})")
        return k

    def _record(self, i, t, X, U, res, seconds):
        self.records[i].add(t, X[i], U[i], (res.seconds, res.cpu_seconds,
                                             seconds, res.status, res.ok))

    def _threaded(self, k, t, X, U, poses, new):
        step = self.controller._step

        def work(chunk, problem):
            out = []
            for i in chunk:
                begin = time.perf_counter()
                state, res = step(k, X[i], poses[i], self.bounds[i], problem)
                out.append((i, state, res, time.perf_counter() - begin))
            return out

        futures = [self._pool.submit(work, c, p)
                   for c, p in zip(self._chunks, self._problems)]
        for f in futures:
            for i, state, res, seconds in f.result():
                if res.status in _CLOCK_STOPS:        # redo alone
                    begin = time.perf_counter()
                    state, res = step(k, X[i], poses[i], self.bounds[i])
                    seconds = time.perf_counter() - begin
                new[i] = state
                self._record(i, t, X, U, res, seconds)

