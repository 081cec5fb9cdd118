"""Linguistic variables: a universe and named triangular terms."""
from dataclasses import dataclass, field

import numpy as np

from .sets import check_triangles


@dataclass(frozen=True, eq=False)
class LinguisticVariable:
    """An input variable of a rule base.

    Parameters
    ----------
    name : str
        Signal name (e.g. ``"D"``).
    term_names : tuple of str
        Term names in ascending order of their cores.
    triangles : array_like, shape (n, 3)
        Term membership functions, in `unit`.
    unit : str
        Unit of the universe (e.g. ``"m"``, ``"deg"``).
    description : str, optional
    reliability : tuple of str, optional
        Name of the antecedent reliability term of each term (default: all
        ``"U"``).

    Notes
    -----
    The universe is ``[cores[0], cores[-1]]``; inputs outside it are clipped
    before evaluation, so the first and last terms act as shoulders.
    """

    name: str
    term_names: tuple
    triangles: np.ndarray
    unit: str = ""
    description: str = ""
    reliability: tuple = field(default=None)

    def __post_init__(self):
        tri = check_triangles(self.triangles, f"terms of {self.name!r}")
        if tri.ndim != 2 or tri.shape[0] < 2:
            raise ValueError(
                f"variable {self.name!r} needs at least 2 terms, got "
                f"{tri.shape[0] if tri.ndim == 2 else tri.shape}")
        names = tuple(self.term_names)
        if len(names) != tri.shape[0]:
            raise ValueError(
                f"variable {self.name!r}: {len(names)} names for "
                f"{tri.shape[0]} triangles")
        if len(set(names)) != len(names):
            raise ValueError(f"variable {self.name!r}: duplicate term names")
        tri.setflags(write=False)
        object.__setattr__(self, "triangles", tri)
        object.__setattr__(self, "term_names", names)
        rel = self.reliability
        rel = ("U",) * len(names) if rel is None else tuple(rel)
        if len(rel) != len(names):
            raise ValueError(
                f"variable {self.name!r}: {len(rel)} reliabilities for "
                f"{len(names)} terms")
        object.__setattr__(self, "reliability", rel)

    @property
    def n_terms(self):
        """Number of terms."""
        return len(self.term_names)

    @property
    def cores(self):
        """Term cores ``a2`` (ascending)."""
        return self.triangles[:, 1]

    @property
    def universe(self):
        """``(low, high)``: the span of the cores, where inputs are clipped."""
        return float(self.cores[0]), float(self.cores[-1])

    def term_index(self, term):
        """Index of the term named `term` (KeyError naming the variable)."""
        try:
            return self.term_names.index(term)
        except ValueError:
            raise KeyError(
                f"variable {self.name!r} has no term {term!r}; known: "
                + ", ".join(self.term_names)) from None

    def index_coordinates(self, x):
        """Map values to index coordinates, where term cores sit on integers.

        Piecewise linear between cores (the Z-FL distance normalisation of
        ``docs/method.md``); values outside the cores extrapolate linearly
        with the end cells' slope.

        Returns
        -------
        k : ndarray of int
            Cell index, in ``[0, n_terms - 2]``.
        s : ndarray of float
            Position in the cell; in [0, 1] for values inside the universe.
        """
        c = self.cores
        x = np.asarray(x, dtype=float)
        k = np.clip(np.searchsorted(c, x, side="right") - 1,
                    0, self.n_terms - 2)
        return k, (x - c[k]) / (c[k + 1] - c[k])

    def is_ruspini(self, atol=1e-12):
        """True if each term's feet are its neighbours' cores (a partition
        of unity with at most two terms active at any point)."""
        c, tri = self.cores, self.triangles
        left = np.concatenate([[c[0]], c[:-1]])
        right = np.concatenate([c[1:], [c[-1]]])
        return bool(np.allclose(tri[:, 0], left, atol=atol, rtol=0)
                    and np.allclose(tri[:, 2], right, atol=atol, rtol=0))


@dataclass(frozen=True, eq=False)
class OutputVariable:
    """A consequent variable: named triangular terms and a stated bound.

    Parameters
    ----------
    name : str
        Signal name (e.g. ``"omega"``).
    term_names : tuple of str
    triangles : array_like, shape (n, 3)
        Consequent fuzzy numbers, in `unit`.
    bound : (float, float)
        The range every command of this output is guaranteed to lie in.
    unit : str
    description : str
    scale_name : str, optional
        Name of the scale the triangles and the bound are multiples of
        (a rule file's ``scale = "omega_max"``), or None.
    scale : float, default 1
        The value of that scale the triangles and the bound were built
        with (e.g. 6.0 rad/s).
    """

    name: str
    term_names: tuple
    triangles: np.ndarray
    bound: tuple
    unit: str = ""
    description: str = ""
    scale_name: str = None
    scale: float = 1.0

    def __post_init__(self):
        tri = check_triangles(self.triangles, f"terms of {self.name!r}")
        if tri.ndim != 2 or len(self.term_names) != tri.shape[0]:
            raise ValueError(
                f"output {self.name!r}: {len(self.term_names)} names for "
                f"triangles of shape {tri.shape}")
        tri.setflags(write=False)
        object.__setattr__(self, "triangles", tri)
        object.__setattr__(self, "term_names", tuple(self.term_names))
        lo, hi = (float(b) for b in self.bound)
        if not (np.isfinite(lo) and np.isfinite(hi) and lo <= hi):
            raise ValueError(
                f"output {self.name!r}: bound must be finite with low <= "
                f"high, got {self.bound!r}")
        object.__setattr__(self, "bound", (lo, hi))
        scale = float(self.scale)
        if not (np.isfinite(scale) and scale > 0):
            raise ValueError(f"output {self.name!r}: scale must be positive "
                             f"and finite, got {self.scale!r}")
        object.__setattr__(self, "scale", scale)

    def rescaled(self, value):
        """A copy built for scale `value` instead of :attr:`scale`.

        Triangles and bound are multiplied by ``value / scale``; an output
        without a scale, or `value` equal to its scale, is returned as is.
        """
        if self.scale_name is None or value == self.scale:
            return self
        factor = float(value) / self.scale
        return OutputVariable(
            self.name, self.term_names, self.triangles * factor,
            tuple(factor * b for b in self.bound), unit=self.unit,
            description=self.description, scale_name=self.scale_name,
            scale=float(value))

    def term_index(self, term):
        """Index of the term named `term` (KeyError naming the output)."""
        try:
            return self.term_names.index(term)
        except ValueError:
            raise KeyError(
                f"output {self.name!r} has no term {term!r}; known: "
                + ", ".join(self.term_names)) from None
