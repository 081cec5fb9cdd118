"""Exact periodic orbits of the sampled heading loop, and their stability.

The sampled loop is a map: at ``t_k`` the controller computes
``u_k = F(x_k)`` from the heading error ``x_k`` (deviation from the
operating point), the command applied over ``[t_k, t_k + h)`` is
``u_{k-d}``, an optional first-order lag ``tau`` turns it into the actual
turn rate ``w``, and

``x_{k+1} = x_k - (a h + (w_k - a) tau (1 - e))``,
``w_{k+1} = a + (w_k - a) e``,  ``a = u_{k-d}``, ``e = exp(-h / tau)``

(without lag simply ``x_{k+1} = x_k - h u_{k-d}``). :func:`periodic_orbit`
solves ``x_{k+N} = x_k`` from a guess (e.g. a describing-function
pattern) and takes the stability from the Floquet multipliers of the
orbit: the eigenvalues of the product of the map's Jacobians over one
period, in the full state ``(x, w, u_{k-1}, ..., u_{k-d})``.
"""
import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import root

__all__ = ["PeriodicOrbit", "periodic_orbit", "orbit_of_cycle",
           "sampled_harmonic"]

#: Spectral radii within this of 1 count as neutral: the slice is flat
#: there to within ~1 % (saturated), so the orbit is one of a near-neutral
#: family along which the loop drifts by under 1 % of a perturbation per
#: period; the member the loop settles on can be an asymmetric one (same
#: peak-to-peak swing, offset mean).
NEUTRAL = 1e-2


def sampled_harmonic(x, harmonic=1):
    """Amplitude of one harmonic of one period of samples ``x``.

    The DFT bin: ``(2/N) |sum x_k e^{-2 pi j m k / N}|`` for harmonic m,
    or at the Nyquist bin (``2 m = N``, e.g. a period of two samples)
    ``|sum x_k (-1)^k| / N``. A sinusoid's samples give its amplitude
    exactly (at the Nyquist bin: when sampled at its crests).
    """
    x = np.asarray(x, dtype=float)
    N, m = x.size, int(harmonic)
    if not 1 <= m <= N // 2:
        raise ValueError(f"harmonic must be in 1..{N // 2} for {N} samples, "
                         f"got {harmonic!r}")
    k = np.arange(N)
    if 2 * m == N:
        return float(abs(np.sum(x * (-1.0) ** k)) / N)
    return float(2.0 / N * abs(np.sum(x * np.exp(-2j * math.pi * m * k / N))))


@dataclass(frozen=True, eq=False)
class PeriodicOrbit:
    """An exact periodic orbit of the sampled heading loop.

    Attributes
    ----------
    samples : ndarray, shape (N,)
        Heading error at the sample instants over one period, rad
        (deviation from the operating point).
    commands : ndarray, shape (N,)
        ``F(samples)``, rad/s.
    rates : ndarray, shape (N,) or None
        Actual turn rate at the sample instants (with a lag), rad/s.
    h : float
        s.
    multipliers : ndarray
        Floquet multipliers (complex); ``|mu| < 1`` for all: stable.
    residual : float
        ``max |x_{k+1} - map(x_k)|`` of the solution, rad.
    """

    samples: np.ndarray
    commands: np.ndarray
    rates: np.ndarray
    h: float
    multipliers: np.ndarray
    residual: float

    @property
    def n_samples(self):
        """Samples per period."""
        return int(self.samples.size)

    @property
    def harmonic(self):
        """The dominant harmonic m of the samples (1, or 2 for an orbit
        that repeats after two oscillations: period doubling)."""
        N = self.n_samples
        amps = [sampled_harmonic(self.samples, m) for m in range(1, N // 2 + 1)]
        return int(np.argmax(amps)) + 1

    @property
    def period(self):
        """Period of the dominant oscillation, s."""
        return self.n_samples * self.h / self.harmonic

    @property
    def frequency(self):
        """rad/s."""
        return 2 * math.pi / self.period

    @property
    def peak(self):
        """Largest ``|x_k|``, rad."""
        return float(np.max(np.abs(self.samples)))

    @property
    def amplitude(self):
        """Dominant harmonic of the samples (:func:`sampled_harmonic`), rad."""
        return float(sampled_harmonic(self.samples, self.harmonic))

    @property
    def spectral_radius(self):
        return float(np.max(np.abs(self.multipliers)))

    @property
    def stability(self):
        """``"stable"``, ``"unstable"`` or ``"neutral"`` (a flat slice)."""
        r = self.spectral_radius
        return ("neutral" if abs(r - 1) <= NEUTRAL else
                "stable" if r < 1 else "unstable")


def _step_terms(loop):
    if loop.lag > 0:
        e = math.exp(-loop.h / loop.lag)
        return e, loop.lag * (1 - e)
    return 0.0, 0.0


def _rates(applied, e):
    """Periodic solution of ``w_{k+1} = e w_k + (1 - e) a_k``.

    `applied` is one period, shape (N,), or a batch of periods, shape
    (M, N) (one per row).
    """
    a = np.asarray(applied, dtype=float)
    N = a.shape[-1]
    coef = e ** (N - 1 - np.arange(N)) * (1 - e)
    w = np.empty(a.shape)
    w[..., 0] = (a @ coef) / (1 - e ** N)
    for k in range(N - 1):
        w[..., k + 1] = e * w[..., k] + (1 - e) * a[..., k]
    return w


def _rotate(v, shift):
    """``np.roll(v, shift, axis=-1)``, without its generic overhead.

    The root search evaluates :func:`_residual_rows` thousands of times
    on 2-12 samples, where ``np.roll`` costs more than the arithmetic;
    the values are the same (a copy in the same order).
    """
    k = shift % v.shape[-1]
    return v.copy() if k == 0 else np.concatenate((v[..., -k:], v[..., :-k]),
                                                  axis=-1)


def _residual_rows(X, F, loop):
    """``x_{k+1} - map(x_k)`` of every row of `X`, shape (M, N).

    The nonlinearity is called once for all ``M N`` samples (it is
    elementwise, and a fuzzy map pays a fixed cost per call).
    """
    h, d = loop.h, loop.delay
    u = np.asarray(F(X.ravel()), dtype=float).reshape(X.shape)
    applied = _rotate(u, d)
    step = h * applied
    if loop.lag > 0:
        e, c = _step_terms(loop)
        w = _rates(applied, e)
        step = step + (w - applied) * c
    return _rotate(X, -1) - X + step


def _residual(x, F, loop):
    return _residual_rows(np.asarray(x, dtype=float)[None, :], F, loop)[0]


#: MINPACK's forward-difference step for hybrd with scipy's default
#: ``epsfcn`` (machine epsilon): ``sqrt(eps) |x_j|``, or ``sqrt(eps)`` at 0.
_FD_EPS = math.sqrt(np.finfo(float).eps)


def _jacobian(x, F, loop):
    """The forward-difference Jacobian of :func:`_residual`, in one F call.

    Exactly the difference quotients MINPACK's ``hybrd`` forms itself
    (``fdjac1``: step ``sqrt(eps) |x_j|``, ``sqrt(eps)`` where ``x_j =
    0``, one column per perturbed sample), so ``root(..., jac=)`` takes
    the same path as without it; but the base point and the ``N``
    perturbed points are evaluated as one batch of ``N + 1`` rows
    instead of ``N + 1`` calls.
    """
    x = np.asarray(x, dtype=float)
    n = x.size
    steps = _FD_EPS * np.abs(x)
    steps[steps == 0.0] = _FD_EPS
    X = np.repeat(x[None, :], n + 1, axis=0)
    X[1 + np.arange(n), np.arange(n)] += steps
    R = _residual_rows(X, F, loop)
    return ((R[1:] - R[0]) / steps[:, None]).T


def _slope(F, x):
    # scalar calls on purpose: a fuzzy map's array path can differ from
    # its scalar path in the last bit, which this difference quotient
    # magnifies to ~1e-10 in the multipliers -- enough to move a
    # multiplier across the flip test of orbit_of_cycle in a marginal
    # case (zfl, p = 2, h = 0.05 s, D = 0.1 m, one-sample delay)
    eps = 1e-7 * max(1.0, abs(x))
    return (float(F(x + eps)) - float(F(x - eps))) / (2 * eps)


def _multipliers(x, F, loop):
    """Eigenvalues of the one-period Jacobian in ``(x, w, u_{k-1..k-d})``."""
    h, d = loop.h, loop.delay
    lag = loop.lag > 0
    e, c = _step_terms(loop)
    n = 1 + int(lag) + d
    M = np.eye(n)
    iw = 1 if lag else None
    for xk in x:
        fp = _slope(F, float(xk))
        J = np.zeros((n, n))
        # d(applied)/d(state): the newest command if d = 0, else the oldest
        da = np.zeros(n)
        if d == 0:
            da[0] = fp
        else:
            da[n - 1] = 1.0
        # x' = x - a h - (w - a) c
        J[0] = -(h - c) * da
        J[0, 0] += 1.0
        if lag:
            J[0, iw] -= c
            J[iw] = (1 - e) * da
            J[iw, iw] += e
        if d > 0:
            q0 = 1 + int(lag)
            J[q0, 0] = fp                        # u_k = F(x_k) enters
            for i in range(1, d):
                J[q0 + i, q0 + i - 1] = 1.0      # the queue shifts
        M = J @ M
    return np.linalg.eigvals(M)


def periodic_orbit(nonlinearity, loop, guess, tol=1e-10):
    """The exact periodic orbit of the sampled loop nearest to `guess`.

    Parameters
    ----------
    nonlinearity : StaticNonlinearity (e.g. FuzzySlice)
        ``F``; must accept arrays.
    loop : HeadingLoop
    guess : array_like, shape (N,)
        Heading errors at the sample instants over one period, rad (e.g.
        the samples of a describing-function sinusoid).
    tol : float, default 1e-10
        Largest residual accepted, rad.

    Returns
    -------
    PeriodicOrbit or None
        None if no orbit was found near `guess` (the solver failed, or it
        converged to the equilibrium x = 0).
    """
    x0 = np.asarray(guess, dtype=float)
    if x0.ndim != 1 or x0.size < 2 or not np.all(np.isfinite(x0)):
        raise ValueError(f"guess must be a finite 1-D array of at least 2 "
                         f"samples, got {guess!r}")
    F = nonlinearity
    seen = {}

    def residual(x, F, loop):
        # the residual at a point already evaluated, from memory: scipy
        # checks fun at x0 before MINPACK evaluates it again, and sol.x is
        # a point it evaluated (the same bits: F is deterministic)
        key = np.asarray(x, dtype=float).tobytes()
        if key not in seen:
            seen[key] = _residual(x, F, loop)
        return seen[key].copy()

    best = x0
    best_res = float(np.max(np.abs(residual(x0, F, loop))))
    if best_res > tol:
        sol = root(residual, x0, args=(F, loop), method="hybr",
                   jac=_jacobian, options={"xtol": 1e-14})
        res = float(np.max(np.abs(residual(sol.x, F, loop))))
        if res < best_res:
            best, best_res = sol.x, res
    scale = max(float(np.max(np.abs(x0))), 1e-12)
    if (best_res > tol or float(np.max(np.abs(best))) < 1e-6 * scale):
        return None
    u = F(best)
    rates = None
    if loop.lag > 0:
        rates = _rates(_rotate(np.asarray(u, dtype=float), loop.delay),
                       _step_terms(loop)[0])
    return PeriodicOrbit(best.copy(), np.asarray(u, dtype=float), rates,
                         loop.h, _multipliers(best, F, loop), best_res)


#: Offsets (fractions of the amplitude) tried by :func:`orbit_of_cycle` for
#: asymmetric orbits: a DC offset leaves the first harmonic unchanged.
OFFSETS = (0.1, -0.1, 0.3, -0.3)


def orbit_of_cycle(nonlinearity, loop, n_samples, amplitude, phase,
                   n_phase=24, tolerance=0.15):
    """The exact orbit a describing-function cycle stands for.

    First the orbit polished from the cycle's own sampling pattern
    (``amplitude * sin(2 pi k / n_samples + phase)``). If that one repels
    (or none is found), the samples of the real orbit may sit at another
    phase of the sinusoid -- on a slice with flat stretches (a saturated
    or quantised map) the orbits come in neutral families, and the
    symmetric pattern can land on a repelling member while its
    neighbours hold; and a slice that is not monotonic in saturation has
    asymmetric orbits (same first harmonic, offset mean) beside a
    repelling symmetric one -- so the pattern is polished from `n_phase`
    phases over one sample spacing, then with offsets of ``OFFSETS``
    times the amplitude, and of the orbits of the same period whose
    first harmonic is within `tolerance` of `amplitude`, the least
    unstable is returned (the search stops at the first offset that
    gives one that does not repel).

    Returns
    -------
    PeriodicOrbit or None
    """
    if int(n_samples) != n_samples or n_samples < 2:
        raise ValueError(f"n_samples must be a whole number >= 2, got "
                         f"{n_samples!r}")
    if not (math.isfinite(amplitude) and amplitude > 0
            and math.isfinite(phase)):
        raise ValueError(f"amplitude must be finite and > 0 and phase "
                         f"finite, got {amplitude!r}, {phase!r}")
    n_samples = int(n_samples)
    k = np.arange(n_samples)

    def pattern(psi):
        s = np.sin(2 * math.pi * k / n_samples + psi)
        s[np.abs(s) < 1e-12] = 0.0
        return amplitude * s

    own = periodic_orbit(nonlinearity, loop, pattern(phase))
    if own is not None and own.stability != "unstable":
        return own
    best = own
    phases = phase + np.arange(n_phase) * 2 * math.pi / (n_samples * n_phase)
    for offset in (0.0,) + tuple(f * amplitude for f in OFFSETS):
        for psi in phases:
            if offset == 0.0 and psi == phase:
                continue
            o = periodic_orbit(nonlinearity, loop, pattern(psi) + offset)
            if (o is None or o.n_samples != n_samples
                    or abs(o.amplitude / amplitude - 1) > tolerance):
                continue
            if (best is None
                    or o.spectral_radius < best.spectral_radius - 1e-9):
                best = o
        if best is not None and best.stability != "unstable":
            return best
    if best is not None and np.any((np.abs(best.multipliers.imag) < 1e-9)
                                   & (best.multipliers.real < -1)):
        doubled = _period_doubled(nonlinearity, loop, best, amplitude,
                                  tolerance)
        if doubled is not None:
            return doubled
    return best


def _period_doubled(nonlinearity, loop, orbit, amplitude, tolerance):
    """A stable orbit of twice the period next to a flipping `orbit`.

    A real multiplier below -1 makes a perturbation alternate in sign
    from period to period (a flip); the orbit it grows into repeats
    after two periods. Seeds: the orbit twice, shifted by +-e amplitude
    in alternate periods.
    """
    N = orbit.n_samples
    twice = np.tile(orbit.samples, 2)
    alternate = np.repeat([1.0, -1.0], N)
    for e in (0.05, 0.1, 0.2, 0.3):
        o = periodic_orbit(nonlinearity, loop,
                           twice + e * amplitude * alternate)
        if (o is None or o.n_samples != 2 * N or o.stability == "unstable"
                or np.max(np.abs(o.samples[:N] - o.samples[N:]))
                < 1e-6 * amplitude
                or abs(o.amplitude / amplitude - 1) > tolerance):
            continue
        return o
    return None
