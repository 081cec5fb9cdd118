"""What the NMPC's solver did during a run: per-step record and statistics.

The solve of each step happens in the controller's update function, and
its timing and status are kept outside the state, in a side record keyed
by (time, state, input): a pure function of the step, so the repeated
calls of an interconnect's passes and a second simulation of the same
step do not count twice. :func:`solve_log` reads the record back for a
response and :func:`run_statistics` summarises it for ``zfl.run``,
warning when too many solves failed (a failed solve falls back on the
previous plan, which keeps a run going but is not what the user asked
for).
"""
import math
import warnings
from collections import Counter

import numpy as np

from ...signals import CONTROLLER_INPUTS

__all__ = ["SolveRecord", "solve_log", "run_statistics",
           "WARN_FAILURE_SHARE", "STATISTICS_UNITS"]

#: Units of the numbers :func:`run_statistics` reports (``"1"``: a count
#: or a ratio).
STATISTICS_UNITS = {"solver_failures": "1", "solver_failure_share": "1",
                    "solve_time_median_ms": "ms", "solve_time_p99_ms": "ms",
                    "solve_time_max_ms": "ms"}

#: Default share of failed solves above which a run warns (5 %).
WARN_FAILURE_SHARE = 0.05
_RECORD_LIMIT = 200_000              # side-record entries kept
_FAILURES = 2                        # state index of the failure count


class SolveRecord(dict):
    """``{(t, hash(state), hash(u)): (solve s, cpu s, step s, status, ok)}``,
    oldest entries dropped beyond 200 000."""

    @staticmethod
    def key(t, state, u):
        return (float(t), hash(np.ascontiguousarray(state, float).tobytes()),
                hash(np.ascontiguousarray(u, float).tobytes()))

    def add(self, t, state, u, entry):
        if len(self) >= _RECORD_LIMIT:
            del self[next(iter(self))]
        self[self.key(t, state, u)] = entry


def trajectory(ctrl, response):
    """Controller states and inputs of a response, shape (n, T)."""
    if list(response.state_labels) == list(ctrl.state_labels):
        return response.states, response.inputs
    prefix = f"{ctrl.name}_"
    labels = list(response.state_labels)
    try:
        first = labels.index(prefix + ctrl.state_labels[0])
    except ValueError:
        raise ValueError(
            f"response {response.sysname!r} has no states of controller "
            f"{ctrl.name!r}") from None
    X = response.states[first:first + ctrl.nstates]
    # each controller input is a loop output (the pose) or a loop input
    # (the reference)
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


def solve_log(ctrl, response, records=None):
    """Per-sample solver record of a response (see
    :meth:`~.nmpc.NMPCController.solve_log`); `records` is the
    :class:`SolveRecord` to read (default the controller's own; a lock-step
    batch keeps one per loop)."""
    records = ctrl._records if records is None else records
    X, U = trajectory(ctrl, response)
    T = len(response.time)
    times = np.full((3, T), np.nan)
    status, failed = [None] * T, [None] * T
    for k, t in enumerate(response.time):
        rec = records.get(SolveRecord.key(t, X[:, k], U[:, k]))
        if rec is not None:
            times[:, k] = rec[:3]
            status[k], failed[k] = rec[3], not rec[4]
        elif k + 1 < T:
            # not solved in this process: the failure count tells
            failed[k] = bool(X[_FAILURES, k + 1] > X[_FAILURES, k])
    times *= 1e3
    return {"solve_ms": times[0], "solve_cpu_ms": times[1],
            "step_ms": times[2], "status": status, "failed": failed,
            "solver_failures": int(X[_FAILURES, -1])}


def run_statistics(ctrl, response, warn_share=WARN_FAILURE_SHARE,
                   records=None, where=""):
    """Solver statistics of a run, warning if too many solves failed.

    `records` is the :class:`SolveRecord` of the run (default the
    controller's own; see :func:`solve_log`); `where` (e.g. ``" (loop
    3)"``) follows the controller's name in the warning.

    Returns
    -------
    dict
        Numbers (``zfl.run`` adds them to ``RunResult.metrics``):
        ``solver_failures`` (solves that failed and fell back on the
        previous plan, among those whose command was applied),
        ``solver_failure_share`` (that count over the ``T - 1`` applied
        solves), ``solve_time_median_ms``, ``solve_time_p99_ms``,
        ``solve_time_max_ms`` (solver-call wall time over the samples).
        And per step (``RunResult.statistics``): ``solver_status`` (the
        readable status of each sample's solve, None where this process
        did not record it), ``solver_failed`` (True, False or None),
        ``solver_failure_statuses`` (``{status: count}`` of the failed
        solves, most common first).

    Warns
    -----
    RuntimeWarning
        If ``solver_failure_share`` exceeds `warn_share`, with the share,
        the count and the most common status of the failed solves.
    """
    log = solve_log(ctrl, response, records)
    ms = log["solve_ms"][np.isfinite(log["solve_ms"])]
    times = (np.median(ms), np.percentile(ms, 99), ms.max()) if ms.size \
        else (math.nan,) * 3
    failures = log["solver_failures"]
    applied = max(1, len(response.time) - 1)
    share = failures / applied
    # statuses of the solves whose commands were applied (not the last)
    reasons = Counter(
        s if s is not None else "unrecorded (solved in another process)"
        for s, f in zip(log["status"][:-1], log["failed"][:-1]) if f)
    if share > warn_share:
        common, n = (reasons.most_common(1)[0] if reasons
                     else ("unknown", failures))
        warnings.warn(
            f"{ctrl.name}{where}: {failures} of {applied} solves failed "
            f"({100 * share:.1f} % > {100 * warn_share:g} %) and fell back "
            f"on the previous plan; most common status {common!r} ({n} "
            "times). The run's statistics list every step's status "
            "(RunResult.statistics['solver_status']); see the controller's "
            "max_iter / max_cpu_time options", RuntimeWarning, stacklevel=3)
    return {"solver_failures": failures,
            "solver_failure_share": float(share),
            **dict(zip(("solve_time_median_ms", "solve_time_p99_ms",
                        "solve_time_max_ms"), map(float, times))),
            "solver_status": tuple(log["status"]),
            "solver_failed": tuple(log["failed"]),
            "solver_failure_statuses": dict(reasons.most_common())}
