"""Metrics a grid run records besides the paper's: transients, ground speed."""
import numpy as np

from ...metrics import METRIC_UNITS

#: Units of the transient metrics of :func:`transient_metrics`.
TRANSIENT_UNITS = {"overshoot_x": "m", "overshoot_y": "m",
                   "sse_x": "m", "sse_y": "m"}
#: Units of the speed-over-ground metrics of :func:`ground_speed_metrics`.
GROUND_UNITS = {"mean_v_ground": "m/s", "std_v_ground": "m/s",
                "TV_v_ground": "m/s"}
#: Units of every metric written to the tables.
UNITS = {**METRIC_UNITS, **TRANSIENT_UNITS, **GROUND_UNITS}
#: Fraction of the run, at its end, over which steady-state error is taken.
STEADY_WINDOW = 0.2
#: Fraction of the run, at its start, holding the initial error peak.
INITIAL_WINDOW = 0.25


def transient_metrics(t, x_err, y_err, steady_window=STEADY_WINDOW,
                      initial_window=INITIAL_WINDOW):
    """Overshoot and steady-state error of the X and Y errors (our reading).

    The paper compares "minimum overshoot and steady state error of X(t)
    and Y(t) displacement errors" without defining them. For each error
    signal ``e`` (``X_e = xr - x``, ``Y_e = yr - y``):

    - **overshoot** ``overshoot_x``, ``overshoot_y`` (m): with ``k*`` the
      sample of the largest ``|e|`` in the first `initial_window` of the
      run (the initial error) and ``s = sign(e[k*])``, the largest swing
      past zero afterwards, ``max(0, max_{k > k*} -s e_k)``;
    - **steady-state error** ``sse_x``, ``sse_y`` (m): the mean of ``|e|``
      over the last `steady_window` of the run.

    Parameters
    ----------
    t : array_like, shape (H,)
    x_err, y_err : array_like, shape (H,)
    steady_window, initial_window : float in (0, 1]

    Returns
    -------
    dict of str -> float
    """
    t = np.asarray(t, dtype=float)
    T = t[-1] - t[0]
    out = {}
    for axis, e in (("x", np.asarray(x_err, float)),
                    ("y", np.asarray(y_err, float))):
        first = t <= t[0] + initial_window * T
        k = int(np.argmax(np.abs(np.where(first, e, 0.0))))
        s = np.sign(e[k])
        after = -s * e[k + 1:]
        out[f"overshoot_{axis}"] = (float(max(0.0, after.max()))
                                    if after.size and s != 0 else 0.0)
        last = t >= t[-1] - steady_window * T
        out[f"sse_{axis}"] = float(np.mean(np.abs(e[last])))
    return out


def ground_speed(t, x, y):
    """Speed over ground ``|p_{k+1} - p_k| / (t_{k+1} - t_k)``, m/s.

    What the robot did, whatever it was told: the commanded ``v`` of an
    unbounded controller (FL-PID) can exceed what the wheels deliver
    (clipped at 12 rad/s), and noise changes the achieved speed. One value
    per step (H - 1 values); plant-agnostic.
    """
    t, x, y = (np.asarray(a, dtype=float) for a in (t, x, y))
    return np.hypot(np.diff(x), np.diff(y)) / np.diff(t)


def ground_speed_metrics(t, x, y):
    """Mean, standard deviation and total variation of :func:`ground_speed`.

    Returns
    -------
    dict
        ``mean_v_ground``, ``std_v_ground`` (population), ``TV_v_ground``
        (``sum |Δ speed|``), all m/s.
    """
    v = ground_speed(t, x, y)
    return {"mean_v_ground": float(np.mean(v)),
            "std_v_ground": float(np.std(v)),
            "TV_v_ground": float(np.sum(np.abs(np.diff(v))))}
