"""Tracking-performance metrics of the paper (eqs. 18-22) and smoothness.

Every metric is computed from the H samples ``t_k`` of a run, each from
the pose at ``t_k`` (before the step-k command acts). Where the printed
equations are ambiguous the choices below are made (design note
``zfl-method.md`` Sec. 6.3):

- the integrals of eqs. 18-19 use the trapezoidal rule over the samples;
- ``MAE_xy`` (eq. 20) takes absolute values, as its name "maximum absolute
  error" says, although the printed formula has none;
- ``RMSE_D`` (eq. 22) is ``sqrt(mean_k D_k^2)``; the printed
  ``(1/H) integral D^2 dt`` would scale the value by ``sqrt(h)``.
"""
import numpy as np

from ._checks import as_finite_array

__all__ = ["PAPER_METRICS", "METRIC_UNITS", "tracking_metrics",
           "tracking_metrics_rows", "tracking_failure_rows", "LOST_TRACK_D",
           "LOST_TRACK_TAIL", "FAILURE_METRIC_UNITS"]

#: The paper's five metrics, in the order of eqs. 18-22 and its figures.
PAPER_METRICS = ("IAE_xy", "IAE_D", "MAE_xy", "max_D", "RMSE_D")

#: Unit of every key :func:`tracking_metrics` can return.
METRIC_UNITS = {
    "IAE_xy": "m·s",
    "IAE_D": "m·s",
    "MAE_xy": "m",
    "max_D": "m",
    "RMSE_D": "m",
    "mean_v": "m/s",
    "std_v": "m/s",
    "std_omega": "rad/s",
    "TV_v": "m/s",
    "TV_omega": "rad/s",
}


def _trapezoid(values, t):
    # Written out rather than np.trapezoid/np.trapz, whose name changed
    # between NumPy 1.x and 2.x.
    return float(np.sum(0.5 * (values[1:] + values[:-1]) * np.diff(t)))


def _total_variation(values):
    return float(np.sum(np.abs(np.diff(values))))


def _signal(value, name, n_samples):
    arr = as_finite_array(value, name, ndim=1)
    if arr.size != n_samples:
        raise ValueError(f"{name} has {arr.size} samples but t has "
                         f"{n_samples}; all signals must share the time base")
    return arr


def tracking_metrics(t, x, y, xr, yr, v=None, omega=None):
    """Tracking metrics of one run (paper eqs. 18-22, plus smoothness).

    Parameters
    ----------
    t : array_like, shape (H,)
        Strictly increasing sample times, s; H >= 2.
    x, y : array_like, shape (H,)
        Robot position at `t`, m.
    xr, yr : array_like, shape (H,)
        Reference position at `t`, m.
    v : array_like, shape (H,), optional
        Commanded forward speed at `t`, m/s.
    omega : array_like, shape (H,), optional
        Commanded yaw rate at `t`, rad/s.

    Returns
    -------
    dict of str to float
        Always the :data:`PAPER_METRICS`, with ``X_e = xr - x``,
        ``Y_e = yr - y`` and ``D = hypot(X_e, Y_e)``:

        - ``IAE_xy`` = integral of ``|X_e| + |Y_e|`` dt, m·s (eq. 18);
        - ``IAE_D`` = integral of ``D`` dt, m·s (eq. 19);
        - ``MAE_xy`` = ``max(max|X_e|, max|Y_e|)``, m (eq. 20);
        - ``max_D`` = ``max D``, m (eq. 21);
        - ``RMSE_D`` = ``sqrt(mean D^2)``, m (eq. 22).

        If `v` is given, also ``mean_v`` and ``std_v`` (sample mean and
        population standard deviation, m/s) and ``TV_v`` (total variation
        ``sum |v_{k+1} - v_k|``, m/s). If `omega` is given, also
        ``std_omega`` and ``TV_omega`` (rad/s). Units are in
        :data:`METRIC_UNITS`.

    Raises
    ------
    ValueError
        If a signal is not 1-D, holds a NaN or infinity, or differs in
        length from `t`; if there are fewer than 2 samples; or if `t` is
        not strictly increasing. The message names the signal.

    Examples
    --------
    A constant 1 m offset in x over 2 s:

    >>> m = tracking_metrics([0, 1, 2], [0, 0, 0], [0, 0, 0],
    ...                      [1, 1, 1], [0, 0, 0])
    >>> m["IAE_D"], m["MAE_xy"], m["RMSE_D"]
    (2.0, 1.0, 1.0)
    """
    t = as_finite_array(t, "t", ndim=1)
    if t.size < 2:
        raise ValueError(f"t must hold at least 2 samples, got {t.size}")
    steps = np.diff(t)
    if np.any(steps <= 0):
        k = int(np.argmax(steps <= 0))
        raise ValueError(f"t must be strictly increasing; t[{k + 1}] = "
                         f"{t[k + 1]!r} follows t[{k}] = {t[k]!r}")
    x, y, xr, yr = (_signal(value, name, t.size) for value, name in
                    ((x, "x"), (y, "y"), (xr, "xr"), (yr, "yr")))

    x_err, y_err = xr - x, yr - y
    distance = np.hypot(x_err, y_err)
    result = {
        "IAE_xy": _trapezoid(np.abs(x_err) + np.abs(y_err), t),
        "IAE_D": _trapezoid(distance, t),
        "MAE_xy": float(max(np.max(np.abs(x_err)), np.max(np.abs(y_err)))),
        "max_D": float(np.max(distance)),
        "RMSE_D": float(np.sqrt(np.mean(distance ** 2))),
    }
    if v is not None:
        v = _signal(v, "v", t.size)
        result.update(mean_v=float(np.mean(v)), std_v=float(np.std(v)),
                      TV_v=_total_variation(v))
    if omega is not None:
        omega = _signal(omega, "omega", t.size)
        result.update(std_omega=float(np.std(omega)),
                      TV_omega=_total_variation(omega))
    return result


def tracking_metrics_rows(t, x, y, xr, yr, v, omega):
    """:func:`tracking_metrics` of N runs at once, one dict of arrays.

    Parameters
    ----------
    t : ndarray, shape (H,)
        Sample times, s (strictly increasing, checked by the caller).
    x, y, xr, yr, v, omega : ndarray, shape (N, H)
        Each run's signals (m, m/s, rad/s), finite, C-contiguous rows.

    Returns
    -------
    dict of str to ndarray, shape (N,)
        The keys of :func:`tracking_metrics` with `v` and `omega` given.

    Notes
    -----
    Row i equals ``tracking_metrics(t, x[i], ...)`` bit for bit: every
    reduction runs along the contiguous last axis, where NumPy sums each
    row with the same pairwise summation as a 1-D array, and the
    elementwise operations are the same (the tests check it).

    Examples
    --------
    >>> m = tracking_metrics_rows(np.array([0., 1, 2]), np.zeros((1, 3)),
    ...     np.zeros((1, 3)), np.ones((1, 3)), np.zeros((1, 3)),
    ...     np.zeros((1, 3)), np.zeros((1, 3)))
    >>> float(m["IAE_D"][0])
    2.0
    """
    x_err, y_err = xr - x, yr - y
    distance = np.hypot(x_err, y_err)
    dt = np.diff(t)

    def trapezoid(values):
        return np.sum(0.5 * (values[:, 1:] + values[:, :-1]) * dt, axis=1)

    ax, ay = np.abs(x_err), np.abs(y_err)
    return {
        "IAE_xy": trapezoid(ax + ay),
        "IAE_D": trapezoid(distance),
        "MAE_xy": np.maximum(np.max(ax, axis=1), np.max(ay, axis=1)),
        "max_D": np.max(distance, axis=1),
        "RMSE_D": np.sqrt(np.mean(distance ** 2, axis=1)),
        "mean_v": np.mean(v, axis=1),
        "std_v": np.std(v, axis=1),
        "TV_v": np.sum(np.abs(np.diff(v, axis=1)), axis=1),
        "std_omega": np.std(omega, axis=1),
        "TV_omega": np.sum(np.abs(np.diff(omega, axis=1)), axis=1),
    }


#: A run has lost track when the mean distance D over its last
#: :data:`LOST_TRACK_TAIL` share of samples exceeds both its initial D and
#: this many metres (docs/method.md, "Tracking failure").
LOST_TRACK_D = 0.5
#: The share of a run's samples (its end) over which D is averaged.
LOST_TRACK_TAIL = 0.1
#: Units of :func:`tracking_failure_rows`'s keys.
FAILURE_METRIC_UNITS = {"D_end": "m", "track_lost": "1"}


def tracking_failure_rows(D):
    """Whether each run lost track, from its distance D, shape ``(N, T)``.

    ``D_end`` is the mean of D (m) over the last ``ceil(LOST_TRACK_TAIL *
    T)`` samples; a run has lost track (``track_lost = 1.0``, else 0.0)
    when ``D_end > max(D[0], LOST_TRACK_D)``: it ends farther from the
    reference than it started and than half a metre. A run that loses
    track is a result (a tracking failure), not an error.

    Returns
    -------
    dict
        ``{"D_end": (N,) ndarray, "track_lost": (N,) ndarray}``.

    Examples
    --------
    >>> import numpy as np
    >>> rows = tracking_failure_rows(np.array([[0.2] * 10 + [0.1] * 10,
    ...                                        [0.2] * 10 + [0.9] * 10]))
    >>> rows["track_lost"].tolist()
    [0.0, 1.0]
    """
    D = np.asarray(D, dtype=float)
    if D.ndim != 2 or D.shape[1] < 1:
        raise ValueError(f"D must have shape (N, T), got {D.shape}")
    tail = max(1, int(np.ceil(LOST_TRACK_TAIL * D.shape[1])))
    end = D[:, -tail:].mean(axis=1)
    lost = end > np.maximum(D[:, 0], LOST_TRACK_D)
    return {"D_end": end, "track_lost": lost.astype(float)}
