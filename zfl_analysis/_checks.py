"""Input validation shared by every public entry point.

Errors name the offending value and where it came from, so a user never
meets a silent NaN or a traceback from deep inside NumPy.
"""
import math
import numbers

import numpy as np


def as_finite_array(value, name, *, shape=None, ndim=None):
    """Return `value` as a float array, refusing non-finite entries.

    Parameters
    ----------
    value : array_like
        The data to check.
    name : str
        What the data is, used in error messages (e.g. ``"pose x"``).
    shape : tuple of (int or None), optional
        Required shape; ``None`` entries match any length.
    ndim : int, optional
        Required number of dimensions.

    Raises
    ------
    TypeError
        If `value` is not numeric.
    ValueError
        If the shape is wrong or an entry is NaN or infinite.
    """
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name} must be numeric, got {value!r}") from exc
    if ndim is not None and arr.ndim != ndim:
        raise ValueError(
            f"{name} must have {ndim} dimension(s), got shape {arr.shape}")
    if shape is not None:
        if arr.ndim != len(shape) or any(
                want is not None and want != got
                for want, got in zip(shape, arr.shape)):
            want = "(" + ", ".join("N" if s is None else str(s)
                                   for s in shape) + ")"
            raise ValueError(
                f"{name} must have shape {want}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = np.argwhere(~np.isfinite(arr))[0]
        where = "" if arr.ndim == 0 else f" at index {tuple(int(i) for i in bad)}"
        raise ValueError(
            f"{name} must be finite, got {arr[tuple(bad)]!r}{where}")
    return arr


def check_choice(value, name, choices):
    """Return `value` if it is one of `choices`, else raise ValueError."""
    if value not in choices:
        raise ValueError(
            f"unknown {name} {value!r}; choose one of "
            + ", ".join(repr(c) for c in choices))
    return value


def check_positive(value, name, *, allow_zero=False, allow_none=False):
    """Return `value` as a positive (or non-negative) finite float.

    Parameters
    ----------
    value : float
        The value to check.
    name : str
        What it is, for the message (e.g. ``"dt"``, ``"K_x"``).
    allow_zero : bool, default False
        Accept 0.
    allow_none : bool, default False
        Pass None through (an "off" setting).

    Raises
    ------
    TypeError
        If `value` is not a real number (booleans included).
    ValueError
        If it is NaN, infinite, negative, or zero when not allowed.
    """
    if value is None and allow_none:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        if not (isinstance(value, np.ndarray) and value.ndim == 0
                and np.issubdtype(value.dtype, np.number)):
            raise TypeError(f"{name} must be a number, got {value!r}")
    value = float(value)
    ok = value >= 0.0 if allow_zero else value > 0.0
    if not (math.isfinite(value) and ok):
        what = "non-negative" if allow_zero else "positive"
        raise ValueError(f"{name} must be {what} and finite, got {value!r}")
    return value
