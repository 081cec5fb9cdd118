"""Sparse rule bases: drawing them (:func:`sparsify`) and filling their gaps.

A rule base of two inputs is *sparse* when some cells of its table (some
combinations of an input-0 term and an input-1 term) have no rule; a
:class:`~.rules.RuleBase` then simply lists fewer rules, and a rule file
writes the absent cells as ``-`` under ``missing = "allow"``
(``docs/method.md`` §2, "Rule files", and §5b).

What each engine does on a gap (``docs/method.md`` §5b):

- Z-FL (:class:`~.zfl.ZFLInference`) interpolates from the rules that
  exist: eq. 13's weighted average runs over the present rules only.
  With Kóczy–Hirota's flanking rules, an observation whose cell has none
  of its four corner rules uses every present rule instead.
- FL, FL-Type 2 (and Z-FL with ``gaps="fill"``) see the base completed
  by :func:`fill_gaps`: each absent cell gets the output term nearest to
  the mean consequent of its present neighbours in the table, and the
  least reliable reliability term of the base.
- FL-PID's Mamdani tables (:func:`~.mamdani_file.load_mamdani`) are
  filled the same way when loaded (:func:`fill_table`).

Examples
--------
>>> from zfl_analysis.fuzzy import load_rule_base
>>> from zfl_analysis.fuzzy.sparse import sparsify, fill_gaps, missing_cells
>>> rb = load_rule_base(scales={"omega_max": 6.0})
>>> half = sparsify(rb, keep=0.5, seed=1)
>>> half.n_rules, len(missing_cells(half))
(76, 77)
>>> fill_gaps(half).n_rules
153
"""
import numpy as np

from .rules import RuleBase, RuleBaseError
from .sets import gmir

__all__ = ["sparsify", "fill_gaps", "fill_table", "missing_cells",
           "is_complete", "PATTERNS"]

#: Sparsity patterns of :func:`sparsify`.
PATTERNS = ("random", "rows", "columns", "checkerboard")


def _grid_shape(rule_base):
    if len(rule_base.inputs) != 2:
        raise RuleBaseError(f"{rule_base.source}: sparse rule bases have two "
                            f"inputs (a table), this one "
                            f"{len(rule_base.inputs)}")
    return tuple(v.n_terms for v in rule_base.inputs)


def _present(rule_base):
    """Boolean (n0, n1): which cells of the table have a rule."""
    n0, n1 = _grid_shape(rule_base)
    have = np.zeros((n0, n1), dtype=bool)
    a = np.asarray(rule_base.antecedents)
    have[a[:, 0], a[:, 1]] = True
    return have


def is_complete(rule_base):
    """True if every cell of the two-input table has a rule."""
    return bool(_present(rule_base).all())


def missing_cells(rule_base):
    """Term indices ``(k0, k1)`` of the absent cells, shape (k, 2), in
    row-major order of input 1 then input 0 (the rule file's order)."""
    have = _present(rule_base)
    k0, k1 = np.nonzero(~have)
    order = np.lexsort((k0, k1))
    return np.stack([k0[order], k1[order]], axis=1)


def _subset(rule_base, keep_rows, what):
    """A RuleBase of the rules `keep_rows` (indices, ascending)."""
    rb = rule_base
    idx = np.asarray(keep_rows, dtype=int)
    return RuleBase(
        rb.inputs, rb.outputs, rb.antecedents[idx], rb.consequents[idx],
        rb.reliability, rb.antecedent_reliability[idx],
        rb.consequent_reliability[idx], name=rb.name,
        source=f"{rb.source} [{what}]",
        labels=tuple(rb.labels[i] for i in idx))


def _check_keep(keep):
    if isinstance(keep, bool) or not isinstance(keep, (int, float, np.number)) \
            or not 0.0 < float(keep) <= 1.0:
        raise ValueError(f"sparsify: keep must be a fraction in (0, 1], got "
                         f"{keep!r}")
    return float(keep)


def sparsify(rule_base, keep=0.5, *, seed=0, pattern="random"):
    """A sparse copy of a two-input rule base, deterministic from `seed`.

    Parameters
    ----------
    rule_base : RuleBase
        Two inputs; complete or already sparse.
    keep : float in (0, 1], default 0.5
        Fraction kept: of the rules (``"random"``), of the table's rows
        (``"rows"``: input-1 terms, the rule file's rows) or columns
        (``"columns"``: input-0 terms); ``round(keep * count)``, at least
        one. ``"checkerboard"`` keeps the cells with ``(k0 + k1) % 2 ==
        seed % 2`` and takes only ``keep = 0.5``.
    seed : int, default 0
        Seed of :func:`numpy.random.default_rng` (the parity of the
        checkerboard).
    pattern : {"random", "rows", "columns", "checkerboard"}

    Returns
    -------
    RuleBase
        The kept rules in their original order (their labels, reliabilities
        and consequents unchanged); its ``source`` names the draw. With
        ``keep = 1`` every array equals the original's.

    Examples
    --------
    >>> from zfl_analysis.fuzzy import load_rule_base
    >>> rb = load_rule_base(scales={"omega_max": 6.0})
    >>> sparsify(rb, keep=0.25, seed=7, pattern="rows").n_rules   # 4 of 17 rows
    36
    """
    if pattern not in PATTERNS:
        raise ValueError(f"sparsify: pattern must be one of {PATTERNS}, got "
                         f"{pattern!r}")
    keep = _check_keep(keep)
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise TypeError(f"sparsify: seed must be an integer, got {seed!r}")
    n0, n1 = _grid_shape(rule_base)
    rng = np.random.default_rng(int(seed))
    a = np.asarray(rule_base.antecedents)
    n = rule_base.n_rules
    what = f"sparsify keep={keep:g} pattern={pattern} seed={int(seed)}"
    if pattern == "random":
        count = max(1, int(round(keep * n)))
        kept = np.sort(rng.permutation(n)[:count])
    elif pattern in ("rows", "columns"):
        j, size = (1, n1) if pattern == "rows" else (0, n0)
        count = max(1, int(round(keep * size)))
        terms = rng.permutation(size)[:count]
        kept = np.flatnonzero(np.isin(a[:, j], terms))
    else:
        if keep != 0.5:
            raise ValueError(f"sparsify: the checkerboard keeps half the "
                             f"cells; keep must be 0.5, got {keep!r}")
        kept = np.flatnonzero((a[:, 0] + a[:, 1]) % 2 == int(seed) % 2)
    if kept.size == 0:
        raise ValueError(f"sparsify: {what} leaves no rule of "
                         f"{rule_base.source}")
    return _subset(rule_base, kept, what)


def _least_reliable(rule_base):
    names = list(rule_base.reliability)
    values = gmir(np.array([rule_base.reliability[k] for k in names]))
    return names[int(np.argmin(values))]


#: Table neighbours of a cell: the cells above, below, left and right.
_NEIGHBOURS = ((-1, 0), (1, 0), (0, -1), (0, 1))


def fill_gaps(rule_base, *, reliability=None):
    """A complete rule base: each absent cell filled from its neighbours.

    Passes over the table: in each, every absent cell with at least one
    known neighbour (the cells above, below, left, right that have a rule
    or were filled in an earlier pass) gets, per output, the term whose
    value (GMIR) is nearest to the mean of the neighbours' values (the
    first such term on a tie). Cells with no known neighbour wait for the
    next pass; a pass depends only on the cells known before it, so the
    result does not depend on any visiting order.

    Parameters
    ----------
    rule_base : RuleBase
        Two inputs, at least one rule.
    reliability : str, optional
        Consequent reliability of a filled rule; default the base's least
        reliable term (lowest GMIR: ``"S"`` for Table 1), because a filled
        rule is a guess. Antecedent reliabilities are the inputs' own.

    Returns
    -------
    RuleBase
        `rule_base` itself if it is complete; else every cell, ordered
        with input 1 slowest (the rule file's rows), filled rules labelled
        ``"... filled from k neighbours"``.

    Examples
    --------
    >>> from zfl_analysis.fuzzy import load_rule_base
    >>> table1 = load_rule_base(scales={"omega_max": 6.0})
    >>> rb = fill_gaps(sparsify(table1, keep=0.5, seed=1))
    >>> sorted(set(rb.consequent_reliability.ravel()))
    ['S', 'U']
    """
    rb = rule_base
    n0, n1 = _grid_shape(rb)
    have = _present(rb)
    if have.all():
        return rb
    rel = _least_reliable(rb) if reliability is None else reliability
    if rel not in rb.reliability:
        raise ValueError(f"fill_gaps: reliability {rel!r} is not a term of "
                         f"{rb.source}; known: " + ", ".join(rb.reliability))
    p = len(rb.outputs)
    cons = np.full((n0, n1, p), -1, dtype=int)
    a = np.asarray(rb.antecedents)
    cons[a[:, 0], a[:, 1]] = rb.consequents
    source = np.full((n0, n1), -1, dtype=int)
    source[a[:, 0], a[:, 1]] = np.arange(rb.n_rules)
    cons, n_from = fill_table(cons, [gmir(o.triangles) for o in rb.outputs])
    in0, in1 = rb.inputs
    ante, cons_out, ante_rel, cons_rel, labels = [], [], [], [], []
    for k1 in range(n1):
        for k0 in range(n0):
            ante.append([k0, k1])
            cons_out.append(cons[k0, k1])
            i = source[k0, k1]
            if i >= 0:
                ante_rel.append(rb.antecedent_reliability[i])
                cons_rel.append(rb.consequent_reliability[i])
                labels.append(rb.labels[i])
            else:
                ante_rel.append([in0.reliability[k0], in1.reliability[k1]])
                cons_rel.append([rel] * p)
                labels.append(f"rule ({in0.name}={in0.term_names[k0]}, "
                              f"{in1.name}={in1.term_names[k1]}) filled from "
                              f"{n_from[k0, k1].max()} neighbours")
    return RuleBase(
        rb.inputs, rb.outputs, np.array(ante), np.array(cons_out),
        rb.reliability, np.array(ante_rel, dtype=object),
        np.array(cons_rel, dtype=object), name=rb.name,
        source=f"{rb.source} [gaps filled]", labels=tuple(labels))


def fill_table(terms, term_values):
    """Fill the absent cells of a table of term indices from neighbours.

    The passes of :func:`fill_gaps` (shared with the Mamdani loader,
    :func:`~.mamdani_file.load_mamdani`).

    Parameters
    ----------
    terms : ndarray of int, shape (n0, n1, p)
        Term index of each output in each cell, -1 in an absent cell (all
        outputs of a cell absent together, or only some).
    term_values : sequence of ndarray
        The value (GMIR) of each term, one array per output.

    Returns
    -------
    terms : ndarray of int, shape (n0, n1, p)
        Every cell filled.
    n_from : ndarray of int, shape (n0, n1, p)
        Neighbours each filled entry was computed from (0: present).
    """
    terms = np.array(terms, dtype=int)
    n0, n1, p = terms.shape
    if (terms < 0).all(axis=(0, 1)).any():
        raise ValueError("fill: an output has no cell to fill from")
    n_from = np.zeros_like(terms)
    for o in range(p):
        known = terms[:, :, o] >= 0
        value = np.where(known, np.asarray(term_values[o])[
            np.maximum(terms[:, :, o], 0)], np.nan)
        while not known.all():
            new = []
            for k0, k1 in zip(*np.nonzero(~known)):
                around = [value[k0 + d0, k1 + d1] for d0, d1 in _NEIGHBOURS
                          if 0 <= k0 + d0 < n0 and 0 <= k1 + d1 < n1
                          and known[k0 + d0, k1 + d1]]
                if around:
                    mean = sum(around) / len(around)
                    t = int(np.argmin(np.abs(term_values[o] - mean)))
                    new.append((k0, k1, t, len(around)))
            for k0, k1, t, count in new:
                terms[k0, k1, o] = t
                value[k0, k1] = term_values[o][t]
                known[k0, k1] = True
                n_from[k0, k1, o] = count
    return terms, n_from

