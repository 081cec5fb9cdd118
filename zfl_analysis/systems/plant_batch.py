"""The unicycle plant on ``(N, 3)`` arrays: lock-step evaluation of N loops.

:class:`UnicycleBatch` is what :meth:`UnicyclePlant.batch
<zfl_analysis.systems.unicycle.UnicyclePlant.batch>` returns: the wheel
mapping and clip of :func:`~zfl_analysis.systems.unicycle.wheel_speed_fn`
and the exact zero-order-hold step of
:func:`~zfl_analysis.systems.unicycle.unicycle_step`, written with the
same IEEE operations in the same order as the scalar per-run functions
(``min(max(.))`` as ``minimum(maximum(.))``, the same association of every
product), so row i is bit-identical to the per-run plant (the tests check
it; NumPy's ``sin``/``cos`` equal ``math``'s on this platform, see
docs/method.md).
"""
import math

import numpy as np

from .._angles import wrap_angle_array

__all__ = ["UnicycleBatch"]


class UnicycleBatch:
    """N unicycle plants in lock-step.

    Parameters
    ----------
    name : str
        Plant name (for errors).
    h : float
        Sample time, s.
    actual_for : RuntimeParams
        The plant's run-time wheel parameters (checked once per distinct
        value, here).
    params : sequence of n dicts
        Each loop's params.
    check : callable
        ``check(name, t, state, u)``: the per-run plant's input check
        (raises naming the signal); called on a bad row only.
    sinc_below : float
        ``|a|`` below which the per-run step uses the series of sinc(a).
    """

    def __init__(self, name, h, actual_for, params, check, sinc_below):
        self.name, self.h = name, h
        self._check, self._sinc_below = check, sinc_below
        geometry = []
        for i, p in enumerate(params):
            try:
                actual_for(p)                   # checks, names the key
            except (TypeError, ValueError) as exc:
                raise type(exc)(f"run {i}: {exc}") from None
            values = [p.get(k, actual_for.defaults[k])
                      for k in ("track", "wheel_radius",
                                "wheel_speed_limit")]
            track, radius, limit = (
                actual_for.check(k, v) for k, v in
                zip(("track", "wheel_radius", "wheel_speed_limit"), values))
            geometry.append((float(track), float(radius),
                             math.inf if limit is None else float(limit)))
        geometry = np.array(geometry, dtype=float).reshape(-1, 3)
        if len(geometry) and (geometry == geometry[0]).all():
            geometry = geometry[:1]     # one geometry: scalars, same bits
            track, radius, limit = geometry[0].tolist()
        else:
            track, radius, limit = geometry.T
        self.track, self.radius, self.limit = track, radius, limit
        self.half_track = 0.5 * track
        self.half_radius = 0.5 * radius

    def output(self, t, X, U):
        """The pose ``(n, 3)``: the state (no feedthrough)."""
        return X

    def dynamics(self, t, X, U):
        """The next states ``(n, 3)`` for states ``X`` and inputs ``U``
        ``(n, 4)`` (``v, omega, dwr, dwl``)."""
        if not (np.isfinite(X).all() and np.isfinite(U).all()):
            i = int(np.argmin(np.isfinite(X).all(axis=1)
                              & np.isfinite(U).all(axis=1)))
            try:
                self._check(self.name, t, X[i], U[i])
            except ValueError as exc:
                raise ValueError(f"run {i}: {exc}") from None
        v, omega, dwr, dwl = U[:, 0], U[:, 1], U[:, 2], U[:, 3]
        # wheel_speed_fn and _body_velocity_fn, elementwise
        wr = (v + omega * self.half_track) / self.radius
        wl = (v - omega * self.half_track) / self.radius
        low = -self.limit
        wr = np.minimum(np.maximum(wr, low), self.limit) + dwr
        wl = np.minimum(np.maximum(wl, low), self.limit) + dwl
        v = (wr + wl) * self.half_radius
        omega = (wr - wl) * self.radius / self.track
        # unicycle._step, elementwise
        h = self.h
        turn = omega * h
        half = 0.5 * turn
        with np.errstate(invalid="ignore", divide="ignore"):
            sinc = np.where(np.abs(half) < self._sinc_below,
                            1.0 - half * half / 6.0, np.sin(half) / half)
        chord = v * h * sinc
        heading = X[:, 2] + half
        out = np.empty_like(X)
        out[:, 0] = X[:, 0] + chord * np.cos(heading)
        out[:, 1] = X[:, 1] + chord * np.sin(heading)
        out[:, 2] = wrap_angle_array(X[:, 2] + turn)
        return out
