"""FL-PID on ``(N, 5)`` states and inputs: the lock-step evaluator.

What :meth:`FuzzyPIDController.batch <.fuzzy_pid.FuzzyPIDController.batch>`
returns. The two loops' integrals, previous errors and "started" flags
are the ``(N, 5)`` state (:data:`~.fuzzy_pid.FUZZY_PID_STATES`); the DH
block, the error changes, the normalisation and the PID sums are the
per-run operations elementwise (bit-identical). The gain scheduler is
the Mamdani engine's ``evaluate_rows`` over the ``2 N`` normalised
errors of both loops at once: row i bit for bit its scalar
``evaluate_one`` (the per-observation centroid's breakpoints and
left-to-right sums on all rows; docs/method.md §12). The engine's plain
batch path (``engine(X)``) orders the exact-centroid sums differently (a
few ulps, 2.7e-15 measured), and the FL-PID loop amplifies such
differences into different trajectories (measured: the first difference
at step 72 of the circle grew to metres), so it is not used here.
"""
import numpy as np

from ..._angles import wrap_angle_array
from ..batch import (dh_rows, resolve_rows,
                     settings_array)

__all__ = ["FuzzyPIDBatch"]

_STATE_NAMES = ("I_v", "I_omega", "e_v_prev", "e_omega_prev", "started")


class _LoopArrays:
    """One loop's constants, ``(N,)`` arrays or shared scalars."""

    def __init__(self, loops):
        for f in ("kp_min", "kp_max", "kd_min", "kd_max", "e_scale",
                  "de_full"):
            setattr(self, f, settings_array(loops, f))
        self.wrap = loops[0].wrap


class FuzzyPIDBatch:
    """N FL-PID controllers in lock-step (see the module docstring)."""

    def __init__(self, ctrl, params):
        self.name, self.h, self.engine = ctrl.name, ctrl.h, ctrl.engine
        settings = resolve_rows(ctrl._resolve, params)
        self.lin = _LoopArrays([s[0] for s in settings])
        self.ang = _LoopArrays([s[1] for s in settings])

    def _errors(self, t, X, U):
        if not np.isfinite(X).all():
            i, j = np.argwhere(~np.isfinite(X))[0]
            raise ValueError(f"run {i}: {self.name}: state {_STATE_NAMES[j]}"
                             f" must be finite at t = {t} s, got "
                             f"{float(X[i, j])!r}")
        D, phi = dh_rows(U, self.name, t)
        return D * np.cos(phi), phi

    def output(self, t, X, U):
        """Commands ``(n, 2)`` (m/s, rad/s)."""
        lin, ang, h = self.lin, self.ang, self.h
        e_v, e_w = self._errors(t, X, U)
        started = X[:, 4] > 0.5
        de_v = e_v - X[:, 2]
        de_w = e_w - X[:, 3]
        if lin.wrap:
            de_v = wrap_angle_array(de_v)
        if ang.wrap:
            de_w = wrap_angle_array(de_w)
        de_v = np.where(started, de_v, 0.0)
        de_w = np.where(started, de_w, 0.0)
        I_v = X[:, 0] + h * e_v
        I_w = X[:, 1] + h * e_w
        n = len(X)
        obs = np.empty((2 * n, 2))
        obs[:n, 0] = np.minimum(np.maximum(e_v / lin.e_scale, -1.0), 1.0)
        obs[:n, 1] = np.minimum(np.maximum(de_v / lin.de_full, -1.0), 1.0)
        obs[n:, 0] = np.minimum(np.maximum(e_w / ang.e_scale, -1.0), 1.0)
        obs[n:, 1] = np.minimum(np.maximum(de_w / ang.de_full, -1.0), 1.0)
        gains = self.engine.evaluate_rows(obs)
        v = self._command(lin, gains[:n], e_v, de_v, I_v)
        w = self._command(ang, gains[n:], e_w, de_w, I_w)
        ok = np.isfinite(v) & np.isfinite(w)
        if not ok.all():
            i = int(np.argmin(ok))
            raise ValueError(
                f"run {i}: {self.name}: non-finite command (v, omega) = "
                f"({float(v[i])!r}, {float(w[i])!r}) at t = {t} s")
        return np.column_stack([v, w])

    def _command(self, loop, gains, e, de, integral):
        kp_s, kd_s, alpha = gains[:, 0], gains[:, 1], gains[:, 2]
        kp = loop.kp_min + kp_s * (loop.kp_max - loop.kp_min)
        kd = loop.kd_min + kd_s * (loop.kd_max - loop.kd_min)
        ki = kp * kp / (alpha * kd)
        return kp * e + ki * integral + kd * de / self.h

    def dynamics(self, t, X, U):
        """Next states ``(n, 5)``: integrals, previous errors, started."""
        e_v, e_w = self._errors(t, X, U)
        h = self.h
        return np.column_stack([X[:, 0] + h * e_v, X[:, 1] + h * e_w, e_v,
                                e_w, np.ones(len(X))])
