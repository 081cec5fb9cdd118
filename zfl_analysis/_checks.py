"""Input validation shared by every public entry point.

Errors name the offending value and where it came from, so a user never
meets a silent NaN or a traceback from deep inside NumPy. Values that
``float()`` or ``numpy.asarray(..., dtype=float)`` would silently
reinterpret are refused: booleans (``True`` is not 1 m), strings (``"0.5"``
is text, not a number), complex numbers (the imaginary part would be
dropped), ``datetime64``/``timedelta64`` (nanosecond counts) and masked
arrays (the mask would be ignored; masked values get a meaning in a later
robustness issue, not before).

The physical limits below bound what the closed loop accepts as a pose or
a reference; each states why it is where it is.
"""
import math
import numbers

import numpy as np

#: Largest |x|, |y| (m) of a pose or reference position the loop accepts.
#: Below 2**23 m the spacing of doubles is at most 2**-30 m ~ 9.3e-10 m,
#: finer than the DH block's on-target distance D_MIN = 1e-9 m; at and
#: beyond it a position cannot be resolved to D_MIN (and ~1.3e154 m, where
#: a squared distance overflows, is far away). 8.4e6 m exceeds any
#: wheeled-robot workspace (the Earth's radius is 6.4e6 m).
POSITION_LIMIT = 2.0 ** 23
#: Largest |theta| (rad) of a heading the loop accepts: the same 1e-9
#: resolution argument (the plant wraps the heading after its first step).
HEADING_LIMIT = 2.0 ** 23
#: Sanity bound (m/s) of a speed: a reference or a speed bound, 100 m/s =
#: 360 km/h. Above it a value is a unit error, not a wheeled robot.
SPEED_LIMIT = 100.0
#: Sanity bound (rad/s) of a yaw rate or yaw-rate bound (100 rad/s = 16
#: turns per second; the paper's robot is limited to 6 rad/s or 6 rpm).
YAW_RATE_LIMIT = 100.0


def _not_real(value):
    """Why `value` is not a real number, or None if it is one.

    Only scalars are judged; 0-d numeric arrays count as scalars.
    """
    if value is None:
        return "None"
    if isinstance(value, np.ma.MaskedArray) or value is np.ma.masked:
        return "a masked value (masks are not supported: the mask would be " \
               "ignored)"
    if isinstance(value, (bool, np.bool_)):
        return "a bool"
    if isinstance(value, (str, bytes)):
        return "a string (convert it with float() yourself if it is meant " \
               "as a number)"
    if isinstance(value, (complex, np.complexfloating)):
        return "a complex number (the imaginary part would be dropped)"
    if isinstance(value, (np.datetime64, np.timedelta64)):
        return "a datetime64/timedelta64"
    if isinstance(value, np.ndarray):
        if value.ndim:
            return f"an array of shape {value.shape}, not a single number"
        return _not_real(value[()])
    if not isinstance(value, numbers.Real):
        return f"of type {type(value).__name__}"
    return None


def as_real(value, name):
    """Return `value` as a finite Python float.

    Parameters
    ----------
    value : real number
        A Python or NumPy real number (or a 0-d array of one).
    name : str
        What the value is, for messages (e.g. ``"observation D"``).

    Raises
    ------
    TypeError
        For anything that is not a real number: None, bool, str, complex,
        datetime64, masked values, arrays with more than one element,
        other objects (the message names `name` and says what it got).
    ValueError
        If the value is NaN, infinite, or an integer too large for a float.
    """
    if type(value) is float:                # the per-step fast path
        if math.isfinite(value):
            return value
        raise ValueError(f"{name} must be finite, got {value!r}")
    why = _not_real(value)
    if why is not None:
        raise TypeError(f"{name} must be a real number, got "
                        f"{short_repr(value)} ({why})")
    try:
        out = float(value)
    except OverflowError:
        raise ValueError(f"{name} must be finite, got an integer of "
                         f"{len(str(abs(int(value))))} digits, too large "
                         "for a float") from None
    if not math.isfinite(out):
        raise ValueError(f"{name} must be finite, got {out!r}")
    return out


def range_text(low=None, high=None, open_low=False, open_high=False,
               unit=""):
    """``"(0, 100] rad/s"``-style text of an interval."""
    lo = "-inf" if low is None else f"{low:g}"
    hi = "inf" if high is None else f"{high:g}"
    text = (f"{'(' if open_low or low is None else '['}{lo}, "
            f"{hi}{')' if open_high or high is None else ']'}")
    return f"{text} {unit}".rstrip()


def check_range(value, name, low=None, high=None, *, open_low=False,
                open_high=False, unit=""):
    """Return `value` (a finite float, see :func:`as_real`) if inside the
    interval, else raise ValueError stating the interval.

    Parameters
    ----------
    value : real number
    name : str
    low, high : float, optional
        Bounds (inclusive unless `open_low` / `open_high`); None for none.
    unit : str, optional
        Unit for the message (e.g. ``"rad/s"``).
    """
    value = as_real(value, name)
    if ((low is not None and (value < low or (open_low and value == low)))
            or (high is not None
                and (value > high or (open_high and value == high)))):
        raise ValueError(
            f"{name} must be in "
            f"{range_text(low, high, open_low, open_high, unit)}, "
            f"got {value!r}")
    return value


def _array_kind_error(arr):
    kind = arr.dtype.kind
    if kind == "b":
        return "booleans"
    if kind == "c":
        return "complex numbers (the imaginary part would be dropped)"
    if kind in "SU":
        return "strings"
    if kind in "mM":
        return "datetime64/timedelta64 values"
    if kind == "V":
        return "structured values"
    return None


def _has_bool(value, depth=0):
    """True if a nested list/tuple holds a bool (NumPy would upcast it to
    1.0 or 0.0 silently next to floats)."""
    if isinstance(value, (bool, np.bool_)):
        return True
    if isinstance(value, (list, tuple)) and depth < 32:
        return any(_has_bool(v, depth + 1) for v in value)
    return False


def _real_array(value, name):
    """`value` as a float array, refusing what is not real-valued data."""
    if isinstance(value, np.ma.MaskedArray) or value is np.ma.masked:
        raise TypeError(f"{name} must be numeric, got a masked array (masks"
                        " are not supported: the mask would be ignored; pass"
                        " .filled(...) or .data if that is what you mean)")
    if isinstance(value, (list, tuple)) and _has_bool(value):
        raise TypeError(f"{name} must be numeric, got booleans in "
                        f"{short_repr(value)}")
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name} must be numeric, got {value!r}") from exc
    why = _array_kind_error(raw)
    if why is None and raw.dtype.kind == "O":
        flat = raw.ravel()
        why = next((w for w in map(_not_real, flat) if w is not None), None)
    if why is not None:
        raise TypeError(f"{name} must be numeric, got {why}: "
                        f"{short_repr(value)}")
    try:
        return np.asarray(raw, dtype=float)
    except OverflowError:
        raise ValueError(f"{name} must be finite, got an integer too large "
                         "for a float") from None
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name} must be numeric, got {value!r}") from exc


def as_finite_array(value, name, *, shape=None, ndim=None):
    """Return `value` as a float array, refusing non-finite entries.

    Parameters
    ----------
    value : array_like
        The data to check: real numbers only (see the module docstring for
        what is refused).
    name : str
        What the data is, used in error messages (e.g. ``"pose x"``).
    shape : tuple of (int or None), optional
        Required shape; ``None`` entries match any length.
    ndim : int, optional
        Required number of dimensions.

    Raises
    ------
    TypeError
        If `value` is not real-valued numeric data (booleans, strings,
        complex, datetime64 and masked arrays included).
    ValueError
        If the shape is wrong or an entry is NaN, infinite or too large for
        a float.
    """
    # fast path: a float or a plain float64 array needs no type checks
    # (the per-step scalar calls of a scenario's reference come here)
    if type(value) is float or (type(value) is np.ndarray
                                and value.dtype == np.float64):
        arr = np.asarray(value)
    else:
        arr = _real_array(value, name)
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
            f"{name} must be finite, got {float(arr[tuple(bad)])!r}{where}")
    return arr


def check_choice(value, name, choices):
    """Return `value` if it is one of `choices`, else raise ValueError."""
    try:
        known = bool(value in choices)
    except (TypeError, ValueError):         # unhashable, or an array
        known = False
    if not known or isinstance(value, bool):
        raise ValueError(
            f"unknown {name} {value!r}; choose one of "
            + ", ".join(repr(c) for c in choices))
    return value


def check_positive(value, name, *, allow_zero=False, allow_none=False,
                   high=None, unit=""):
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
    high : float, optional
        Inclusive upper bound (a sanity or overflow bound).
    unit : str, optional
        Unit for the message.

    Raises
    ------
    TypeError
        If `value` is not a real number (booleans and strings included).
    ValueError
        If it is NaN, infinite, negative, zero when not allowed, or above
        `high`; the message states the valid range.
    """
    if value is None and allow_none:
        return None
    what = "non-negative" if allow_zero else "positive"
    interval = range_text(0.0, high, open_low=not allow_zero, unit=unit)
    try:
        x = as_real(value, name)
    except ValueError:                      # NaN, inf, a huge integer
        x = math.nan
    if not (math.isfinite(x) and (x >= 0.0 if allow_zero else x > 0.0)
            and (high is None or x <= high)):
        raise ValueError(f"{name} must be {what} and finite, in {interval}, "
                         f"got {short_repr(value)}")
    return x


def short_repr(value, limit=60):
    """``repr(value)``, shortened to `limit` characters for messages."""
    text = repr(value)
    return text if len(text) <= limit else text[:limit - 3] + "..."


def check_timebase(dt, name="dt"):
    """A python-control time base: None (adopt the loop's), 0
    (continuous), True (discrete, unspecified) or a positive, finite
    sample time in s.

    Raises
    ------
    TypeError, ValueError
        Naming `name` and the valid values.
    """
    if dt is None or dt is True:
        return dt
    if isinstance(dt, (bool, np.bool_)):
        raise TypeError(f"{name} must be None, True, 0 or a sample time in "
                        f"s, got {dt!r}")
    x = check_positive(dt, f"{name} (None, True, 0 or a sample time)",
                       allow_zero=True, unit="s")
    return 0 if x == 0.0 else x
