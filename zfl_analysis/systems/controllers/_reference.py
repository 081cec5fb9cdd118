"""The classic controllers' check of the reference values they read.

Shared by the per-run laws (:mod:`.classic`) and their lock-step
evaluators (:mod:`.classic_batch`), so both raise the same message.
"""
from math import isfinite

__all__ = ["finite_reference"]


def finite_reference(values, what, who, t):
    """`values` (floats) if finite, else a ValueError naming the scenario's
    signal and the time: a NaN reference must never become a silent 0.

    Parameters
    ----------
    values : tuple of float
    what : str
        The signal, e.g. ``"reference position"``.
    who : str
        The controller's name.
    t : float
        Time, s.

    Examples
    --------
    >>> finite_reference((1.0, 2.0), "reference position", "purepursuit", 0.5)
    (1.0, 2.0)
    """
    if not all(isfinite(v) for v in values):
        raise ValueError(f"{who}: scenario {what} at t = {t} s is not "
                         f"finite: {values}")
    return values
