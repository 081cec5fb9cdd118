"""The paper's three-phase wheel-speed noise (Sec. IV-D).

Each wheel's angular velocity is disturbed additively,
``omega_wheel <- omega_wheel + delta * p`` with ``p ~ N(0, 1)``. The run is
split into thirds: the right wheel only, then the left wheel only, then
both. The result feeds the plant inputs ``dwr, dwl``
(:data:`zfl_analysis.signals.WHEEL_DISTURBANCE`).
"""
import numbers

import numpy as np

from ._checks import as_finite_array, check_choice

__all__ = ["NOISE_LEVELS", "noise_delta", "wheel_noise", "wheel_noise_rows"]

#: Named noise levels: delta in rad/s of wheel angular velocity (the paper
#: gives no unit; rad/s of wheel speed is this package's reading).
NOISE_LEVELS = {"none": 0.0, "low": 0.1, "high": 1.0}

# Samples this close (relative to the run length) to a phase boundary count
# as on it, so that t = T/3 falls in the second phase despite rounding in
# k*h (e.g. 3 * 0.05 != 0.15 in floating point).
_BOUNDARY_TOL = 1e-9


def noise_delta(level):
    """Return the noise amplitude delta (rad/s) for a level.

    Parameters
    ----------
    level : str or float
        A key of :data:`NOISE_LEVELS` (``"none"``, ``"low"``, ``"high"``;
        case-insensitive) or a non-negative amplitude in rad/s.

    Returns
    -------
    float
        Standard deviation of the disturbance on an affected wheel, rad/s.

    Raises
    ------
    ValueError
        If the name is unknown or the amplitude is negative or not finite.
    TypeError
        If `level` is neither a string nor a real number.

    Examples
    --------
    >>> noise_delta("high"), noise_delta("low"), noise_delta(0.2)   # rad/s
    (1.0, 0.1, 0.2)
    """
    if isinstance(level, str):
        return NOISE_LEVELS[check_choice(level.lower(), "noise level",
                                         tuple(NOISE_LEVELS))]
    # bool is an Integral; True as "1 rad/s" would hide a bug.
    if isinstance(level, bool) or not isinstance(level, numbers.Real):
        raise TypeError("noise level must be one of "
                        + ", ".join(repr(k) for k in NOISE_LEVELS)
                        + f" or a non-negative number, got {level!r}")
    delta = float(as_finite_array(level, "noise level delta", ndim=0))
    if delta < 0:
        raise ValueError(f"noise level delta must be >= 0 rad/s, got {delta}")
    return delta


def _generator(seed, rng):
    if rng is not None:
        if seed is not None:
            raise ValueError("give either seed or rng, not both")
        if not isinstance(rng, np.random.Generator):
            raise TypeError(
                f"rng must be a numpy.random.Generator, got {rng!r}")
        return rng
    if seed is None or isinstance(seed, np.random.SeedSequence):
        return np.random.default_rng(seed)
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral):
        raise TypeError(
            f"seed must be None, a non-negative int or a "
            f"numpy.random.SeedSequence, got {seed!r}")
    if seed < 0:
        raise ValueError(f"seed must be non-negative, got {seed}")
    return np.random.default_rng(int(seed))


def wheel_noise(timepts, level, seed=None, rng=None):
    """Three-phase Gaussian wheel-speed disturbance of the paper.

    Parameters
    ----------
    timepts : array_like, shape (H,)
        Strictly increasing sample times, s (e.g. ``Scenario.timepts``).
    level : str or float
        ``"none"``, ``"low"`` (delta = 0.1 rad/s), ``"high"`` (delta = 1
        rad/s), or a non-negative delta in rad/s; see :func:`noise_delta`.
    seed : int or numpy.random.SeedSequence, optional
        Seed for ``numpy.random.default_rng``; the same seed gives
        identical arrays. None draws fresh entropy.
    rng : numpy.random.Generator, optional
        Generator to draw from instead of `seed` (it is advanced by
        ``2 H`` normal draws).

    Returns
    -------
    ndarray, shape (2, H)
        Rows ``(dwr, dwl)``: additive right and left wheel angular-velocity
        disturbances, rad/s.

    Notes
    -----
    With ``T0, T1 = timepts[0], timepts[-1]`` and ``s = (t - T0)/(T1 - T0)``
    (for the usual ``timepts`` starting at 0, ``s = t/T``):

    - ``s < 1/3``: right wheel only;
    - ``1/3 <= s < 2/3``: left wheel only;
    - ``s >= 2/3``: both wheels.

    One independent N(0, 1) draw per affected wheel per sample, times
    delta, held over the sample step by the discrete plant. A full
    ``(2, H)`` block of standard normals is always drawn and the
    unaffected entries are set to zero, so the random stream does not
    depend on `level`: with the same seed every level scales the very same
    draws (``"high"``, delta = 1 rad/s, *is* the draws; ``"low"`` is 0.1
    times them), and ``"none"`` is all zeros. So ``"high"`` is 10 times
    ``"low"`` to within one rounding of the product (at most 4.4e-16 rad/s
    here), not bit for bit: 0.1 is not a binary fraction, and
    ``10 * (0.1 * p)`` differs from ``p`` in the last bit for about a fifth
    of the draws.

    Raises
    ------
    ValueError
        If `timepts` is not a finite, strictly increasing 1-D array of at
        least 2 samples, or `level` or `seed` is invalid.
    TypeError
        If `seed` or `rng` has the wrong type.

    Examples
    --------
    >>> dw = wheel_noise(np.arange(141) * 0.05, "low", seed=1)
    >>> dw.shape
    (2, 141)
    """
    t = as_finite_array(timepts, "timepts", ndim=1)
    if t.size < 2:
        raise ValueError(f"timepts must hold at least 2 samples, got {t.size}")
    if np.any(np.diff(t) <= 0):
        first = int(np.argmax(np.diff(t) <= 0))
        raise ValueError(
            f"timepts must be strictly increasing; timepts[{first + 1}] = "
            f"{t[first + 1]!r} follows timepts[{first}] = {t[first]!r}")
    delta = noise_delta(level)
    draws = _generator(seed, rng).standard_normal((2, t.size))
    # Adding 0.0 turns the -0.0 of delta = 0 times a negative draw into 0.0.
    return np.where(_phase_mask(t), delta * draws, 0.0) + 0.0


def _phase_mask(t):
    """``(2, H)`` bool: which wheel is disturbed at each sample."""
    thirds = 3.0 * (t - t[0]) / (t[-1] - t[0])
    nearest = np.round(thirds)
    thirds = np.where(np.abs(thirds - nearest) < 3 * _BOUNDARY_TOL,
                      nearest, thirds)
    right_on = (thirds < 1) | (thirds >= 2)
    left_on = thirds >= 1
    return np.vstack([right_on, left_on])


def wheel_noise_rows(timepts, levels, seeds):
    """:func:`wheel_noise` of N runs, ``(N, 2, H)``: row i is
    ``wheel_noise(timepts, levels[i], seed=seeds[i])`` bit for bit.

    The phase mask is computed once and the scaling is vectorised; the
    draws are per seed (one generator each, as the per-run call).

    Parameters
    ----------
    timepts : array_like, shape (H,)
    levels : sequence of N noise levels (see :func:`noise_delta`)
    seeds : sequence of N seeds (int or SeedSequence)

    Returns
    -------
    ndarray, shape (N, 2, H)
        rad/s.

    Raises
    ------
    ValueError, TypeError
        As :func:`wheel_noise`, the message prefixed by ``"run i: "``.

    Examples
    --------
    >>> wheel_noise_rows(np.arange(4) * 0.5, ["low", "high"], [1, 2]).shape
    (2, 2, 4)
    """
    t = as_finite_array(timepts, "timepts", ndim=1)
    if len(levels) != len(seeds):
        raise ValueError(f"{len(levels)} noise levels for {len(seeds)} seeds")
    wheel_noise(t, "none")          # checks timepts (errors name them)
    draws = np.empty((len(seeds), 2, t.size))
    delta = np.empty((len(seeds), 1, 1))
    for i, (level, seed) in enumerate(zip(levels, seeds)):
        try:
            delta[i] = noise_delta(level)
            draws[i] = _generator(seed, None).standard_normal((2, t.size))
        except (TypeError, ValueError) as exc:
            raise type(exc)(f"run {i}: {exc}") from None
    return np.where(_phase_mask(t), delta * draws, 0.0) + 0.0
