"""Lock-step evaluation of blocks over N loops: the batch protocol's helpers.

A block (a python-control ``NonlinearIOSystem``) may offer
``batch(n, params)`` (:class:`~zfl_analysis.systems.protocols.HasBatch`):
set-up once for n loops, then ``output(t, X, U)`` and ``dynamics(t, X, U)``
on ``(n, nstates)`` / ``(n, ninputs)`` arrays, row i equal to the per-run
call ``sys.output(t, X[i], U[i], params[i])``. :func:`batch_evaluator`
returns that evaluator, or, for a block without ``batch``, the generic
:class:`RowwiseBatch` (the per-run calls, row by row: correct, not fast).

The other helpers keep the per-run path's input checks and messages on
arrays: a bad row raises the per-run error for that row, prefixed by the
run index (``"run 3: zfl: at t = 0.1 s, pose theta must be finite, got
nan"``).
"""
import numpy as np

from .._checks import HEADING_LIMIT, POSITION_LIMIT
from .tracking_error import _error_rows, _raise_nonfinite

__all__ = ["batch_evaluator", "RowwiseBatch", "check_controller_inputs_batch",
           "DHRows", "dh_rows", "in_run", "resolve_rows", "group_rows", "settings_array"]


def in_run(i, exc):
    """`exc` (TypeError/ValueError/...) re-raised with ``"run i: "`` first."""
    return type(exc)(f"run {i}: {exc}")


def resolve_rows(resolve, params):
    """``[resolve(p) for p in params]``, an error naming the run (row)."""
    out = []
    for i, p in enumerate(params):
        try:
            out.append(resolve(p))
        except (TypeError, ValueError, KeyError) as exc:
            raise in_run(i, exc) from None
    return out


class RowwiseBatch:
    """The generic lock-step evaluator of a block without ``batch``.

    Calls ``sys.output(t, X[i], U[i], params[i])`` (and ``dynamics``) for
    every row: exactly the per-run path, so bit-identical to it, at the
    per-run cost. An error in row i is re-raised naming the run.

    Parameters
    ----------
    sys : control.NonlinearIOSystem
    n : int
        Number of loops.
    params : sequence of n dicts
        The parameters of each loop (as :class:`~zfl_analysis.simulation`
        merges them).
    """

    def __init__(self, sys, n, params):
        self.sys, self.n = sys, int(n)
        self.params = list(params)
        if len(self.params) != self.n:
            raise ValueError(f"{sys.name}: batch of {n} loops got "
                             f"{len(self.params)} params dicts")
        self._hook = getattr(sys, "run_statistics", None)

    def _rows(self, fn, t, X, U, width):
        out = np.empty((self.n, width))
        for i, p in enumerate(self.params):
            try:
                out[i] = fn(t, X[i], U[i], p)
            except (ValueError, TypeError, FloatingPointError) as exc:
                raise in_run(i, exc) from None
        return out

    def output(self, t, X, U):
        """``(n, noutputs)``: row i is ``sys.output(t, X[i], U[i], params[i])``."""
        return self._rows(self.sys.output, t, X, U, self.sys.noutputs)

    def dynamics(self, t, X, U):
        """``(n, nstates)``: row i is ``sys.dynamics(t, X[i], U[i], params[i])``."""
        return self._rows(self.sys.dynamics, t, X, U, self.sys.nstates)

    def run_statistics(self, i, response):
        """The block's own ``run_statistics(response)`` (records keyed by
        state, so one block serves every loop), or {} without the hook."""
        return dict(self._hook(response)) if callable(self._hook) else {}


def batch_evaluator(sys, n, params):
    """The lock-step evaluator of `sys` for `n` loops with `params`.

    Parameters
    ----------
    sys : control.NonlinearIOSystem
    n : int
    params : sequence of n dicts

    Returns
    -------
    object
        ``sys.batch(n, params)`` if the block offers it, else
        :class:`RowwiseBatch`.
    """
    hook = getattr(sys, "batch", None)
    if callable(hook):
        return hook(n, params)
    return RowwiseBatch(sys, n, params)


def check_controller_inputs_batch(U, block, t):
    """Refuse controller inputs ``(n, 5)`` (``xr, yr, x, y, theta``) that are
    non-finite or out of the loop's range, as
    :func:`~zfl_analysis.systems.tracking_error.check_controller_inputs`
    does per row; the error names the run (row), the block, the time and
    the signal. Cheap when they are fine (two vectorised comparisons).
    """
    ok = (np.abs(U[:, :4]) < POSITION_LIMIT).all(axis=1) \
        & (np.abs(U[:, 4]) < HEADING_LIMIT)
    if not ok.all():
        i = int(np.argmin(ok))
        _raise_nonfinite(U[i].tolist(),
                         context=f"run {i}: {block}: at t = {t} s, ")


def group_rows(objects):
    """Rows sharing one object, ``[(obj, rows)]`` in order of first use.

    Identity (``is``), not equality: the run-time parameter caches return
    one object per distinct value, so equal params give one group.
    """
    groups = {}
    for i, obj in enumerate(objects):
        groups.setdefault(id(obj), (obj, []))[1].append(i)
    return [(obj, np.array(rows, dtype=int)) for obj, rows in groups.values()]


def settings_array(settings, field):
    """``(n,)`` float array of attribute `field` of each row's settings, or
    the scalar itself when every row has the same object (broadcasts the
    same bits)."""
    first = settings[0]
    if all(s is first for s in settings):
        return getattr(first, field)
    return np.array([getattr(s, field) for s in settings], dtype=float)


class DHRows:
    """The DH block on checked ``(n, 5)`` inputs, memoised on their bits.

    ``self(U, block, t)`` is ``check_controller_inputs_batch(U, block, t)``
    then :func:`~zfl_analysis.systems.tracking_error._error_rows` of the
    columns of `U`: ``(D, phi_e)``, two read-only ``(n,)`` arrays. In a
    lock-step loop the monitor and the controller read the same
    ``xr, yr, x, y, theta`` at each step (the wiring of
    :data:`~zfl_analysis.simulation.WIRING`), so the second call of a step
    returns the first call's result instead of computing the DH block
    (its C-library ``atan2``, ~80 ns a row, is the lock-step loop's
    costliest elementwise operation) again.

    A one-entry cache of a pure function (as ``functools.lru_cache(1)``):
    a hit needs the same shape and the same bits (``-0.0`` is not
    ``0.0``), so it returns exactly what a fresh call would, and inputs
    that passed the check once pass it again (only the message's block
    name would differ). Entries are replaced whole, so threads sharing it
    see a consistent key and result.
    """

    def __init__(self):
        self._last = None

    def __call__(self, U, block, t):
        key = np.ascontiguousarray(U, dtype=float)
        last = self._last
        if last is not None and last[0].shape == key.shape and np.array_equal(
                last[0].view(np.uint64), key.view(np.uint64)):
            return last[1]
        check_controller_inputs_batch(key, block, t)
        D, phi = _error_rows(key[:, 0], key[:, 1], key[:, 2], key[:, 3],
                             key[:, 4])
        D, phi = np.array(D, dtype=float), np.array(phi, dtype=float)
        for a in (D, phi):
            a.flags.writeable = False
        self._last = (key.copy(), (D, phi))
        return D, phi


#: The DH block of lock-step evaluators (monitor, fuzzy controllers, FL-PID).
dh_rows = DHRows()
