"""Triangular fuzzy numbers stored as ``(..., 3)`` arrays of vertices.

A triangle ``(a1, a2, a3)`` with ``a1 <= a2 <= a3`` has the membership of
eq. 5 of the paper; degenerate sides (``a1 == a2`` or ``a2 == a3``) are
shoulders and a singleton is ``(b, b, b)``.
"""
import numpy as np

#: The eleven alpha-levels 0, 0.1, ..., 1 of the alpha-cut distance
#: (alpha = 0 is the support, alpha = 1 the core).
ALPHA_LEVELS = np.linspace(0.0, 1.0, 11)


def check_triangles(triangles, name="triangle"):
    """Return `triangles` as a float ``(..., 3)`` array, refusing bad ones.

    Raises
    ------
    ValueError
        If the last axis is not of length 3, a vertex is not finite, or the
        vertices are not ordered ``a1 <= a2 <= a3``.
    """
    tri = np.asarray(triangles, dtype=float)
    if tri.ndim == 0 or tri.shape[-1] != 3:
        raise ValueError(
            f"{name} must have 3 vertices (a1, a2, a3), got shape {tri.shape}")
    if not np.all(np.isfinite(tri)):
        raise ValueError(f"{name} must be finite, got {tri.tolist()}")
    if np.any(tri[..., 0] > tri[..., 1]) or np.any(tri[..., 1] > tri[..., 2]):
        raise ValueError(
            f"{name} must satisfy a1 <= a2 <= a3, got {tri.tolist()}")
    return tri


def membership(triangles, x):
    """Membership grade of `x` in triangular fuzzy numbers (eq. 5).

    Parameters
    ----------
    triangles : array_like, shape (..., 3)
        Vertices ``(a1, a2, a3)``.
    x : array_like
        Points, broadcast against ``triangles[..., 0]``.

    Returns
    -------
    ndarray
        Grades in [0, 1]; a shoulder side is 1 on its flat side.
    """
    tri = np.asarray(triangles, dtype=float)
    a1, a2, a3 = tri[..., 0], tri[..., 1], tri[..., 2]
    x = np.asarray(x, dtype=float)
    # a near-degenerate side (a2 - a1 ~ 1e-300) overflows to +-inf, which
    # the clip below maps to the right grade
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        rising = np.where(a2 > a1, (x - a1) / (a2 - a1), (x >= a1) * 1.0)
        falling = np.where(a3 > a2, (a3 - x) / (a3 - a2), (x <= a3) * 1.0)
    return np.clip(np.where(x <= a2, rising, falling), 0.0, 1.0)


def alpha_cuts(triangles, alphas=ALPHA_LEVELS):
    """Lower and upper ends of the alpha-cuts of triangles.

    ``L_alpha = a1 + alpha (a2 - a1)`` and ``U_alpha = a3 - alpha (a3 - a2)``;
    the cut at ``alpha = 1`` is the core ``a2`` exactly (the formulas lose
    it to cancellation when one side is far narrower than ``|a1|`` or
    ``|a3|``, e.g. ``(0, 1e-121, 1)``, putting the core outside the set).

    Returns
    -------
    lower, upper : ndarray, shape (..., len(alphas))
    """
    tri = np.asarray(triangles, dtype=float)
    alphas = np.asarray(alphas, dtype=float)
    a1, a2, a3 = (tri[..., i, None] for i in range(3))
    core = alphas == 1.0
    return (np.where(core, a2, a1 + alphas * (a2 - a1)),
            np.where(core, a2, a3 - alphas * (a3 - a2)))


def gmir(triangles):
    """Graded mean integration representation P(A) of eq. 17.

    ``P(A) = (a1 + 4 a2 + a3) / 6``, the closed form of eq. 16 for a
    triangle of any height.
    """
    tri = np.asarray(triangles, dtype=float)
    return (tri[..., 0] + 4.0 * tri[..., 1] + tri[..., 2]) / 6.0
