"""Measurement perturbations: what the controller sees of the pose.

Each block has inputs ``x, y, theta`` (the pose, or the previous
measurement block's outputs) and outputs ``x_m, y_m, theta_m`` (m, m,
rad), and sits between the plant and the controller (the monitor, and so
every metric, still reads the true pose):

- :class:`MeasurementNoise` -- Gaussian noise and a constant bias;
- :class:`Dropout` -- lost pose updates (independent or in bursts), the
  controller seeing the last received pose; also outputs ``meas_age``
  (samples since the last received measurement, 0 = fresh) and
  ``meas_fresh`` (1.0 / 0.0);
- :class:`Delay` -- the pose of k samples before.

Every block has a lock-step ``batch(n, params)`` whose row i equals the
per-run block with params i bit for bit (same operations, same order).
"""
import math
from dataclasses import dataclass

import control as ct
import numpy as np

from .._angles import wrap_angle_array, wrap_angle_scalar
from ..signals import MEASUREMENT_AGE, POSE
from .base import (CHUNK, MEASUREMENT, Perturbation, SEED_PARAM, SeededDraws,
                   _seed, check_number, check_window, salt, step_index)

__all__ = ["MeasurementNoise", "Dropout", "Delay", "MEASURED_POSE",
           "MEAS_AGE", "MEAS_FRESH"]

#: Outputs of every measurement block.
MEASURED_POSE = ("x_m", "y_m", "theta_m")
#: Samples since the last received measurement (0 = fresh), the signal a
#: controller with an input of this name is connected to (declared once,
#: as :data:`zfl_analysis.signals.MEASUREMENT_AGE`).
MEAS_AGE = MEASUREMENT_AGE
#: 1.0 when the measurement of this sample was received, else 0.0.
MEAS_FRESH = "meas_fresh"


def _triple(value, where, nonnegative):
    try:
        values = tuple(value)
    except TypeError:
        raise TypeError(f"{where} must be three numbers (x m, y m, theta "
                        f"rad), got {value!r}") from None
    if len(values) != 3:
        raise ValueError(f"{where} must be three numbers (x m, y m, theta "
                         f"rad), got {len(values)}: {value!r}")
    return tuple(check_number(v, f"{where}[{s}]",
                              low=0.0 if nonnegative else None)
                 for v, s in zip(values, POSE))


class MeasurementBlock(ct.NonlinearIOSystem):
    """A perturbation block: a NonlinearIOSystem with a lock-step batch."""

    def __init__(self, perturbation, updfcn, outfcn, batch, initial, **kw):
        super().__init__(updfcn, outfcn, **kw)
        self.perturbation = perturbation
        self._batch = batch
        self._initial = initial

    def batch(self, n, params):
        """Lock-step evaluator for `n` loops (row i = the per-run block)."""
        return self._batch(n, params)

    def initial_state_from_pose(self, pose):
        """The block's state at the start of a run from the start pose."""
        return self._initial(np.asarray(pose, dtype=float))


def _no_state(pose):
    return np.zeros(0)


class _Evaluator:
    """Lock-step evaluator: `out(t, X, U, seeds)` and `dyn`, per-run bits."""

    def __init__(self, name, params, out, dyn=None):
        self.name = name
        self.seeds = [_seed(p, name) for p in params]
        self._output_fn, self._dynamics_fn = out, dyn

    def output(self, t, X, U):
        return self._output_fn(t, X, U, self.seeds)

    def dynamics(self, t, X, U):
        return self._dynamics_fn(t, X, U, self.seeds)


@dataclass(frozen=True)
class MeasurementNoise(Perturbation):
    """Gaussian noise and a constant bias on the measured pose.

    ``x_m = x + sigma_x z_x + b_x`` (likewise y), ``theta_m = wrap(theta +
    sigma_theta z_theta + b_theta)``, with ``z`` standard normal, drawn
    afresh every sample from the run's seed.

    Parameters
    ----------
    sigma : three floats, default (0, 0, 0)
        Standard deviations of x, y (m) and theta (rad), >= 0.
    bias : three floats, default (0, 0, 0)
        Constant offsets of x, y (m) and theta (rad).

    Examples
    --------
    >>> import zfl_analysis as zfl
    >>> noisy = zfl.perturbations.MeasurementNoise(sigma=(0.02, 0.02, 0.05))
    >>> res = zfl.run("fl1", "line", perturbations=[noisy], seed=1)
    """

    sigma: tuple = (0.0, 0.0, 0.0)
    bias: tuple = (0.0, 0.0, 0.0)
    kind = "pose_noise"
    stage = MEASUREMENT
    random = True

    def __post_init__(self):
        object.__setattr__(self, "sigma", _triple(
            self.sigma, "MeasurementNoise.sigma", True))
        object.__setattr__(self, "bias", _triple(
            self.bias, "MeasurementNoise.bias", False))

    def block(self, dt, name, position, geometry=None):
        draws = SeededDraws(salt(self.kind, position),
                            lambda rng, prev: rng.standard_normal((CHUNK, 3)))
        (sx, sy, st), (bx, by, bt) = self.sigma, self.bias

        def outfcn(t, x, u, params):
            z = draws.row(params, name, step_index(t, dt))
            return np.array([u[0] + sx * z[0] + bx, u[1] + sy * z[1] + by,
                             wrap_angle_scalar(u[2] + st * z[2] + bt)])

        def out_rows(t, X, U, seeds):
            Z = draws.rows(seeds, step_index(t, dt))
            Y = np.empty((len(U), 3))
            Y[:, 0] = U[:, 0] + sx * Z[:, 0] + bx
            Y[:, 1] = U[:, 1] + sy * Z[:, 1] + by
            Y[:, 2] = wrap_angle_array(U[:, 2] + st * Z[:, 2] + bt)
            return Y

        return MeasurementBlock(self, None, outfcn,
                      lambda n, params: _Evaluator(name, params, out_rows),
                      _no_state, inputs=POSE, outputs=MEASURED_POSE,
                      name=name, dt=dt, params={SEED_PARAM: 0})


@dataclass(frozen=True)
class Dropout(Perturbation):
    """Lost pose updates: the controller sees the last received pose.

    Parameters
    ----------
    p : float
        Share of the samples lost, in [0, 1] (within the window).
    mean_burst : float, optional
        Mean length of a burst of losses, samples (>= 1). None (default):
        every sample is lost independently with probability `p`. Else a
        two-state Markov chain (Gilbert): a lost sample is followed by
        another with probability ``1 - 1/mean_burst``, a received one by
        a loss with probability ``q = p / ((1 - p) mean_burst)``, so the
        long-run share lost is `p` (needs ``q <= 1``, i.e.
        ``p <= mean_burst / (mean_burst + 1)``).
    start, stop : float, default 0 and inf
        The window (s) in which samples can be lost; the first sample of
        a run is always received (the controller starts from a
        measurement).

    Notes
    -----
    Outputs ``x_m, y_m, theta_m`` (the held pose), ``meas_age`` (samples
    since the last received pose) and ``meas_fresh`` (1.0 received, 0.0
    lost); states: the held pose and its age.

    Examples
    --------
    >>> import zfl_analysis as zfl
    >>> lossy = zfl.perturbations.Dropout(p=0.3, mean_burst=4)
    >>> res = zfl.run("zfl", "circle", perturbations=[lossy], seed=2)
    """

    p: float = 0.0
    mean_burst: object = None
    start: float = 0.0
    stop: float = math.inf
    kind = "dropout"
    stage = MEASUREMENT
    random = True

    def __post_init__(self):
        p = check_number(self.p, "Dropout.p", low=0.0, high=1.0)
        object.__setattr__(self, "p", p)
        if self.mean_burst is not None:
            L = check_number(self.mean_burst, "Dropout.mean_burst", low=1.0)
            object.__setattr__(self, "mean_burst", L)
            if p < 1.0 and p / ((1.0 - p) * L) > 1.0:
                raise ValueError(
                    f"Dropout: p = {p!r} with mean_burst = {L!r} is "
                    f"impossible: bursts of mean length L lose at most "
                    f"L/(L+1) = {L / (L + 1):.6g} of the samples")
        start, stop = check_window("Dropout", self.start, self.stop)
        object.__setattr__(self, "start", start)
        object.__setattr__(self, "stop", stop)

    def _chunk(self):
        p, L = self.p, self.mean_burst
        if L is None:
            return lambda rng, prev: (rng.random((CHUNK, 1)) >= p).astype(
                float)
        stay, q = ((1.0, 1.0) if p == 1.0
                   else (1.0 - 1.0 / L, p / ((1.0 - p) * L)))

        def chunk(rng, prev):
            u = rng.random(CHUNK).tolist()
            out = np.empty((CHUNK, 1))
            lost = prev is not None and prev[0] == 0.0
            for j, uj in enumerate(u):
                lost = uj < (stay if lost else q)
                out[j, 0] = 0.0 if lost else 1.0
            return out
        return chunk

    def block(self, dt, name, position, geometry=None):
        draws = SeededDraws(salt(self.kind, position), self._chunk())
        start, stop = self.start, self.stop

        def received(t, k, params):
            return (k == 0 or not start <= t < stop
                    or draws.row(params, name, k)[0] == 1.0)

        def outfcn(t, s, u, params):
            if received(t, step_index(t, dt), params):
                return np.array([u[0], u[1], u[2], 0.0, 1.0])
            return np.array([s[0], s[1], s[2], s[3] + 1.0, 0.0])

        def updfcn(t, s, u, params):
            return outfcn(t, s, u, params)[:4]

        def received_rows(t, seeds):
            k = step_index(t, dt)
            if k == 0 or not start <= t < stop:
                return None
            return draws.rows(seeds, k)[:, 0] == 1.0

        def out_rows(t, X, U, seeds):
            rec = received_rows(t, seeds)
            Y = np.empty((len(U), 5))
            if rec is None:
                Y[:, :3] = U[:, :3]
                Y[:, 3], Y[:, 4] = 0.0, 1.0
                return Y
            Y[:, :3] = np.where(rec[:, None], U[:, :3], X[:, :3])
            Y[:, 3] = np.where(rec, 0.0, X[:, 3] + 1.0)
            Y[:, 4] = np.where(rec, 1.0, 0.0)
            return Y

        def dyn_rows(t, X, U, seeds):
            return out_rows(t, X, U, seeds)[:, :4]

        return MeasurementBlock(
            self, updfcn, outfcn,
            lambda n, params: _Evaluator(name, params, out_rows, dyn_rows),
            lambda pose: np.concatenate([pose, [0.0]]),
            inputs=POSE, outputs=MEASURED_POSE + (MEAS_AGE, MEAS_FRESH),
            states=("x_held", "y_held", "theta_held", "age_held"),
            name=name, dt=dt, params={SEED_PARAM: 0})


@dataclass(frozen=True)
class Delay(Perturbation):
    """The controller sees the pose of `k` samples before.

    A shift register of `k` poses (states ``x_lag1 ... theta_lagk``,
    oldest first): the output at sample j is the pose of sample j - k,
    and the start pose for the first k samples.

    Parameters
    ----------
    k : int
        Delay in samples, >= 1 (``k * h`` seconds).

    Examples
    --------
    >>> import zfl_analysis as zfl
    >>> res = zfl.run("kanayama", "line", perturbations=[
    ...     zfl.perturbations.Delay(k=2)])
    """

    k: int = 1
    kind = "delay"
    stage = MEASUREMENT
    random = False

    def __post_init__(self):
        object.__setattr__(self, "k", check_number(
            self.k, "Delay.k", low=1, high=10_000, integer=True))

    def block(self, dt, name, position, geometry=None):
        k = self.k

        def outfcn(t, s, u, params):
            return s[:3]

        def updfcn(t, s, u, params):
            return np.concatenate([s[3:], u[:3]])

        class _Eval:
            def output(self, t, X, U):
                return X[:, :3]

            def dynamics(self, t, X, U):
                return np.concatenate([X[:, 3:], U[:, :3]], axis=1)

        states = [f"{s}_lag{j}" for j in range(k, 0, -1) for s in POSE]
        return MeasurementBlock(self, updfcn, outfcn, lambda n, params: _Eval(),
                      lambda pose: np.tile(pose, k),
                      inputs=POSE, outputs=MEASURED_POSE, states=states,
                      name=name, dt=dt)
