"""The one rule every comparison of a claim is judged by.

A comparison sets controller A against controller B on one metric in one
cell (grid, scenario, noise level). Its **label** is one of

- ``"untestable"`` — the two sides are equal *by construction*: both are
  the error at t = 0 (``MAE_xy``, ``max_D`` and the displacement maxima
  are attained at the start pose, which every controller shares), or an
  exact tie of the means. Such a comparison cannot fail, so it never
  counts, for or against;
- ``"uninformative"`` — neither side tracks in that cell
  (:func:`tracks`: a path over ground under :data:`TRACKING_SHARE` of
  the reference's). Ranking two controllers that stand still says
  nothing about tracking, so it does not count either; one that tracks
  against one that does not is a real difference and counts;
- ``"holds"`` / ``"fails"`` — by :func:`established`: a difference is
  *established* when it is at least :data:`MARGIN` of B's value **and**,
  in a cell with variation (noise, two or more paired seeds), the
  Holm-adjusted Wilcoxon p < :data:`~zfl_analysis.statistics.ALPHA`.
  One rule for noise-free and noisy cells alike: a 3 % difference is no
  difference, however small its p-value. "A lower than B" holds when A is
  established lower; "no significant difference" holds when no difference
  is established either way.

A claim's verdict counts only the comparisons that hold or fail
(:func:`verdict`).

>>> established(0.9, 1.0, p_holm=0.001, varied=True)
-1
>>> established(0.97, 1.0, p_holm=0.001, varied=True)   # under 5 %
0
>>> established(0.9, 1.0, p_holm=0.2, varied=True)      # not significant
0
>>> established(0.9, 1.0, p_holm=float("nan"), varied=False)
-1
"""
import math

from ...statistics import ALPHA

__all__ = ["MARGIN", "TRACKING_SHARE", "HOLDS", "FAILS", "UNTESTABLE",
           "UNINFORMATIVE", "LABELS", "VERDICTS", "established",
           "relative_difference", "tracks", "verdict"]

#: Smallest relative difference that can count as a difference (of B's
#: value), in every cell.
MARGIN = 0.05
#: A controller tracks in a cell when its path over ground is at least
#: this share of the reference's path over the same samples.
TRACKING_SHARE = 0.5

HOLDS, FAILS = "holds", "fails"
UNTESTABLE, UNINFORMATIVE = "untestable", "uninformative"
#: Every label of a comparison.
LABELS = (HOLDS, FAILS, UNTESTABLE, UNINFORMATIVE)
#: Every verdict of a claim.
VERDICTS = ("reproduced", "mixed", "not reproduced", UNTESTABLE,
            UNINFORMATIVE, "not tested")


def relative_difference(mean_a, mean_b):
    """``(mean_a - mean_b) / |mean_b|``; ±inf when B is 0 and A is not,
    0 for two zeros."""
    diff = mean_a - mean_b
    if diff == 0:
        return 0.0
    if mean_b == 0:
        return math.copysign(math.inf, diff)
    return diff / abs(mean_b)


def established(mean_a, mean_b, p_holm, varied):
    """Which way a difference between A and B is established, if any.

    Parameters
    ----------
    mean_a, mean_b : float
        The two means (over the cell's seeds).
    p_holm : float
        Holm-adjusted two-sided p-value of the paired test (nan when there
        is none).
    varied : bool
        Whether the cell has variation to test (two or more paired seeds
        of a noisy level). Then the difference must also be significant;
        a missing p-value establishes nothing.

    Returns
    -------
    int
        -1 when A is established lower, +1 when higher, 0 otherwise.
    """
    rel = relative_difference(mean_a, mean_b)
    if not abs(rel) >= MARGIN:
        return 0
    if varied and not p_holm < ALPHA:
        return 0
    return -1 if rel < 0 else 1


def tracks(path_length, reference_length):
    """Whether a controller tracks: its path over ground (m) is at least
    :data:`TRACKING_SHARE` of the reference's (m). None when either length
    is unknown (the comparison is then judged as informative)."""
    if path_length is None or reference_length is None:
        return None
    return path_length >= TRACKING_SHARE * reference_length


def verdict(labels, quantifier):
    """A claim's verdict from the labels of its comparisons.

    Parameters
    ----------
    labels : sequence of str
        One of :data:`LABELS` per comparison.
    quantifier : {"all", "most"}
        "all"-claims are **reproduced** when every counted comparison
        holds, **mixed** when at least half do; "most"/"overall" claims
        are reproduced when more than half hold, mixed from a quarter.

    Returns
    -------
    str
        One of :data:`VERDICTS`: ``"not tested"`` without comparisons,
        ``"untestable"`` when every comparison is untestable,
        ``"uninformative"`` when none counts and some are uninformative.

    Examples
    --------
    >>> verdict(["holds", "holds", "untestable"], "all")
    'reproduced'
    >>> verdict(["untestable", "untestable"], "all")
    'untestable'
    >>> verdict(["untestable", "uninformative"], "most")
    'uninformative'
    """
    labels = list(labels)
    bad = sorted(set(labels) - set(LABELS))
    if bad:
        raise ValueError(f"unknown comparison labels {bad}; expected "
                         f"{LABELS}")
    if quantifier not in ("all", "most"):
        raise ValueError(f"quantifier must be 'all' or 'most', got "
                         f"{quantifier!r}")
    if not labels:
        return "not tested"
    counted = [lab for lab in labels if lab in (HOLDS, FAILS)]
    if not counted:
        return UNINFORMATIVE if UNINFORMATIVE in labels else UNTESTABLE
    q = counted.count(HOLDS) / len(counted)
    if quantifier == "all":
        return ("reproduced" if q == 1 else "mixed" if q >= 0.5
                else "not reproduced")
    return ("reproduced" if q > 0.5 else "mixed" if q >= 0.25
            else "not reproduced")
