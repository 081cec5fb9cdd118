"""Input validation shared by every public entry point.

Errors name the offending value and where it came from, so a user never
meets a silent NaN or a traceback from deep inside NumPy.
"""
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
