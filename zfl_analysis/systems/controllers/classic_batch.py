"""Kanayama and pure pursuit on ``(N, 5)`` inputs: lock-step evaluators.

What :meth:`KanayamaController.batch <.classic.KanayamaController.batch>`
and :meth:`PurePursuitController.batch
<.classic.PurePursuitController.batch>` return. Each law is the scalar
law of :mod:`.classic` written elementwise with the same IEEE operations
in the same order (``min(max(.))`` as ``minimum(maximum(.))``, the C
library's ``atan2`` and ``hypot`` row by row (``map``), because
NumPy's own differ from them in the last bit on some inputs), so row i is
bit-identical to the per-run call. Per-run settings (gains, bounds,
look-ahead) are ``(N,)`` arrays, or scalars when every run shares them;
the reference's heading, speed and turn rate are functions of the time
only, computed once per step; pure pursuit's previews of a population
(one look-ahead time per row) are a table over the scenario's sample
times and the distinct look-ahead times ``tau``, built at the first step
from two ``Scenario.reference_each`` calls (element for element the
per-run call's bits; x1 - x0 the per-run subtraction).

The per-run law caps position errors beyond 1e150 m (``_capped``); the
loop's inputs are checked to lie within ``POSITION_LIMIT`` = 2**23 m
first, so the cap never acts there and is omitted here.
"""
import math

import numpy as np

from ..._angles import wrap_angle_array
from ..batch import (check_controller_inputs_batch, resolve_rows,
                     settings_array)
from ..tracking_error import D_MIN
from ._reference import finite_reference as _finite_reference

__all__ = ["KanayamaBatch", "PurePursuitBatch"]

#: Most entries of pure pursuit's preview table (sample times x distinct
#: look-ahead times; 16 MB for both coordinates).
TABLE_LIMIT = 10 ** 6

_atan2 = math.atan2
_hypot = math.hypot
_HALF_PI = 0.5 * math.pi


def _libm(fn, a, b):
    """``fn(a[i], b[i])`` for 1-D float arrays of one length, the C
    library's function row by row (``map`` over lists: a third cheaper
    than ``numpy.frompyfunc``'s object array)."""
    a, b = np.broadcast_arrays(np.asarray(a, dtype=float),
                               np.asarray(b, dtype=float))
    return np.fromiter(map(fn, a.ravel().tolist(), b.ravel().tolist()),
                       float, a.size).reshape(a.shape)


def _raise_nan(name, v, omega, t):
    bad = ~(np.isfinite(v) & np.isfinite(omega)) & ((v != v) | (omega != omega))
    if bad.any():
        i = int(np.argmax(bad))
        raise FloatingPointError(
            f"run {i}: {name}: non-finite command (v={float(v[i])!r}, "
            f"omega={float(omega[i])!r}) at t = {t} s")


class _ClassicBatch:
    fields = ()

    def __init__(self, ctrl, params):
        self.name = ctrl.name
        settings = resolve_rows(ctrl._resolve, params)
        for f in self.fields:
            setattr(self, f, settings_array(settings, f))

    def _bounded(self, v, omega, t):
        _raise_nan(self.name, v, omega, t)
        w = self.omega_max
        return np.column_stack([np.minimum(np.maximum(v, self.v_min),
                                           self.v_max),
                                np.minimum(np.maximum(omega, -w), w)])


class KanayamaBatch(_ClassicBatch):
    """N Kanayama controllers in lock-step (see the module docstring)."""

    fields = ("K_x", "K_y", "K_theta", "v_min", "v_max", "omega_max")

    def __init__(self, ctrl, params):
        super().__init__(ctrl, params)
        self.reference_state = ctrl.reference_state

    def output(self, t, X, U):
        """Commands ``(n, 2)`` (m/s, rad/s) for inputs ``(n, 5)``."""
        check_controller_inputs_batch(U, self.name, t)
        t = float(t)
        xr, yr, x, y, theta = U.T
        dx, dy = xr - x, yr - y
        c, s = np.cos(theta), np.sin(theta)
        theta_r, v_r, omega_r = self.reference_state(t)
        e_x = c * dx + s * dy
        e_y = c * dy - s * dx
        e_theta = wrap_angle_array(theta_r - theta)
        v = v_r * np.cos(e_theta) + self.K_x * e_x
        omega = omega_r + v_r * (self.K_y * e_y
                                 + self.K_theta * np.sin(e_theta))
        return self._bounded(v, omega, t)


class PurePursuitBatch(_ClassicBatch):
    """N pure-pursuit controllers in lock-step (see the module docstring)."""

    fields = ("lookahead_time", "v_min", "v_max", "omega_max")

    def __init__(self, ctrl, params):
        super().__init__(ctrl, params)
        self._preview = ctrl._preview
        self._scenario = ctrl.scenario
        tau = self.lookahead_time
        self._steps = None
        if np.ndim(tau):
            self._taus, self._tau_index = np.unique(tau, return_inverse=True)
        else:
            self._taus = None

    def _previews(self, t):
        """``p_r(t + tau) - p_r(t)`` of every row (m), each element the
        per-run preview's bits: from the table of the scenario's sample
        times (:meth:`_table`) when `t` is one of them, else one
        reference call at ``t`` and one (``Scenario.reference_each``) at
        the distinct ``t + tau`` of the rows."""
        if self._taus is None:
            return self._preview(t, self.lookahead_time)
        if self._steps is None:
            self._table()
        k = self._steps.get(t)
        if k is not None and self._ok[k]:
            return self._dx[k, self._tau_index], self._dy[k, self._tau_index]
        sc, name = self._scenario, self.name
        x0, y0 = _finite_reference(tuple(map(float, sc.reference(t))),
                                   "reference position", name, t)
        x1, y1 = sc.reference_each(t + self._taus)
        bad = ~(np.isfinite(x1) & np.isfinite(y1))
        if bad.any():
            k = int(np.argmax(bad))
            _finite_reference((float(x1[k]), float(y1[k])),
                              f"reference position {float(self._taus[k])} s"
                              " ahead", name, t)
        return ((x1 - x0)[self._tau_index], (y1 - y0)[self._tau_index])

    def _table(self):
        """The previews at every sample time of the controller's scenario
        and distinct look-ahead, ``(H, n_tau)``, in two ``reference_each``
        calls (built at the first step; none beyond ``TABLE_LIMIT``
        entries). A time whose previews are not all finite is left to the
        per-step path, which raises naming it."""
        self._steps = {}
        times = self._scenario.timepts
        if times.size * (self._taus.size + 1) > TABLE_LIMIT:
            return
        x0, y0 = self._scenario.reference_each(times)
        ahead = times[:, None] + self._taus[None, :]
        x1, y1 = self._scenario.reference_each(ahead.ravel())
        self._dx = x1.reshape(ahead.shape) - x0[:, None]
        self._dy = y1.reshape(ahead.shape) - y0[:, None]
        self._ok = np.isfinite(self._dx).all(axis=1) & np.isfinite(
            self._dy).all(axis=1)
        self._steps = {v: k for k, v in enumerate(times.tolist())}

    def output(self, t, X, U):
        """Commands ``(n, 2)`` (m/s, rad/s) for inputs ``(n, 5)``."""
        check_controller_inputs_batch(U, self.name, t)
        t = float(t)
        xr, yr, x, y, theta = U.T
        ddx, ddy = self._previews(t)
        dx = (xr + ddx) - x
        dy = (yr + ddy) - y
        L = _libm(_hypot, dx, dy)
        near = ~(L >= D_MIN)
        alpha = wrap_angle_array(_libm(_atan2, dy, dx)
                                 - wrap_angle_array(theta))
        a = np.abs(alpha)
        front = a <= _HALF_PI
        with np.errstate(divide="ignore", invalid="ignore"):
            kappa = np.where(front, 2.0 * np.sin(alpha) / L,
                             np.copysign(2.0 / L, alpha))
            arc = np.where(front, np.where(a == 0.0, L, L * (a / np.sin(a))),
                           L * _HALF_PI)
            kappa = np.where(near, 0.0, kappa)
            arc = np.where(near, 0.0, arc)
            v = np.minimum(arc / self.lookahead_time, self.v_max)
            k = np.abs(kappa)
            v = np.where(k * v > self.omega_max, self.omega_max / k, v)
        return self._bounded(v, kappa * v, t)
