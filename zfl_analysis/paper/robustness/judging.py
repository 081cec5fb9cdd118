"""Degradation curves and paired statistics of the robustness grid.

- :func:`curves`: per kind, level (0 = unperturbed) and controller, the
  mean IAE_D over every scenario and seed with its 95 % Student-t
  interval, and the share of runs that lost track (``track_lost``,
  :func:`zfl_analysis.metrics.tracking_failure_rows`) with its 95 %
  Wilson interval;
- :func:`paired`: Z-FL against each rival in every (kind, level,
  scenario) cell, paired by seed, on IAE_D and on its *growth* (the run's
  IAE_D minus the same seed's unperturbed IAE_D: robustness is how little
  a controller degrades), Holm-adjusted within each kind and metric, and
  judged by the package's one rule
  (:func:`zfl_analysis.paper.claims.rule.established`);
- :func:`robustness_verdict`: "Z-FL degrades less than FL under
  unreliable data" as a claim over those cells
  (:func:`~zfl_analysis.paper.claims.rule.verdict`, quantifier "most").
"""
import math

import numpy as np

from ...statistics import holm, mean_ci, paired_comparisons
from ..claims.rule import (FAILS, HOLDS, UNINFORMATIVE, established,
                           verdict)
from .grid import NOMINAL
from .kinds import kind

__all__ = ["curves", "paired", "robustness_verdict", "wilson", "REFERENCE",
           "reliability_path"]

#: The controller every rival is compared with.
REFERENCE = "zfl"


def wilson(k, n, z=1.959963984540054):
    """95 % Wilson interval ``(low, high)`` of a share k/n."""
    if n == 0:
        return math.nan, math.nan
    p = k / n
    den = 1 + z * z / n
    mid = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return max(0.0, mid - half), min(1.0, mid + half)


def _with_nominal(table, kinds):
    """Rows of each kind, with the unperturbed rows as its level 0."""
    import pandas as pd
    nominal = table[table["kind"] == NOMINAL]
    parts = []
    for k in kinds:
        applies = nominal["controller"].map(kind(k).applies_to).astype(bool)
        parts.append(nominal[applies].assign(kind=k))
        parts.append(table[table["kind"] == k])
    return pd.concat(parts, ignore_index=True)


def curves(table, kinds):
    """One row per (kind, level, controller): ``n, IAE_D, IAE_D_low,
    IAE_D_high, lost_share, lost_low, lost_high``."""
    import pandas as pd
    rows = []
    full = _with_nominal(table, kinds)
    for (k, lv, c), g in full.groupby(["kind", "level", "controller"],
                                      sort=False):
        mean, half = mean_ci(g["IAE_D"].to_numpy())
        lost = int(g["track_lost"].sum())
        lo, hi = wilson(lost, len(g))
        rows.append({"kind": k, "level": lv, "controller": c, "n": len(g),
                     "IAE_D": mean, "IAE_D_low": mean - half,
                     "IAE_D_high": mean + half,
                     "lost_share": lost / len(g), "lost_low": lo,
                     "lost_high": hi})
    return pd.DataFrame(rows)


def paired(table, kinds, rivals, reference=REFERENCE):
    """Z-FL against each rival per (kind, level, scenario) cell.

    Returns
    -------
    pandas.DataFrame
        ``kind, level, scenario, rival, metric`` (``IAE_D`` or
        ``IAE_D_growth``), ``n, mean_zfl, mean_rival, rel_diff, ci_low,
        ci_high, p, p_holm, direction`` (-1: Z-FL established lower, +1
        higher, 0 neither) and ``label`` (``holds`` when Z-FL is
        established lower, ``fails`` otherwise; ``uninformative`` when
        both lost track in more than half of the seeds).
    """
    import pandas as pd
    idx = table.set_index(["kind", "level", "scenario", "controller",
                           "seed"]).sort_index()
    nominal = idx.loc[NOMINAL]
    out = []
    for k in kinds:
        cells = table[(table["kind"] == k)][["level", "scenario"]]
        cells = cells.drop_duplicates().itertuples(index=False)
        keys, A, B, lostA, lostB = [], [], [], [], []
        for lv, sc in cells:
            for r in rivals:
                if r == reference:
                    continue
                try:            # a kind need not apply to every controller
                    a = idx.loc[(k, lv, sc, reference)]
                    b = idx.loc[(k, lv, sc, r)]
                except KeyError:
                    continue
                a0 = nominal.loc[(0.0, sc, reference)]
                b0 = nominal.loc[(0.0, sc, r)]
                keys.append((lv, sc, r))
                A.append((a["IAE_D"].to_numpy(),
                          a["IAE_D"].to_numpy() - a0["IAE_D"].to_numpy()))
                B.append((b["IAE_D"].to_numpy(),
                          b["IAE_D"].to_numpy() - b0["IAE_D"].to_numpy()))
                lostA.append(a["track_lost"].mean())
                lostB.append(b["track_lost"].mean())
        if not keys:
            continue
        for m, metric in enumerate(("IAE_D", "IAE_D_growth")):
            a = np.array([x[m] for x in A])
            b = np.array([x[m] for x in B])
            res = paired_comparisons(a, b)
            p_holm = holm([c.p for c in res])
            for (lv, sc, r), c, ph, la, lb in zip(keys, res, p_holm, lostA,
                                                  lostB):
                d = established(c.mean_a, c.mean_b, ph, varied=True)
                label = (UNINFORMATIVE if la > 0.5 and lb > 0.5
                         else HOLDS if d < 0 else FAILS)
                out.append({"kind": k, "level": lv, "scenario": sc,
                            "rival": r, "metric": metric, "n": c.n,
                            "mean_zfl": c.mean_a, "mean_rival": c.mean_b,
                            "rel_diff": (c.mean_a - c.mean_b) / abs(c.mean_b)
                            if c.mean_b != 0 else math.nan,
                            "ci_low": c.ci_low, "ci_high": c.ci_high,
                            "p": c.p, "p_holm": ph, "direction": d,
                            "label": label})
    return pd.DataFrame(out)


def robustness_verdict(stats, kinds, rival="fl1", metric="IAE_D_growth"):
    """The verdict of "Z-FL degrades less than `rival`" over the cells of
    `kinds`, and the counts: ``(verdict, {"lower": n, "higher": n,
    "neither": n, "uninformative": n})``."""
    s = stats[(stats["rival"] == rival) & (stats["metric"] == metric)
              & stats["kind"].isin(kinds)]
    counts = {"lower": int(((s["direction"] < 0)
                            & (s["label"] != UNINFORMATIVE)).sum()),
              "higher": int(((s["direction"] > 0)
                             & (s["label"] != UNINFORMATIVE)).sum()),
              "neither": int(((s["direction"] == 0)
                              & (s["label"] != UNINFORMATIVE)).sum()),
              "uninformative": int((s["label"] == UNINFORMATIVE).sum())}
    return verdict(s["label"].tolist(), "most"), counts


def reliability_path(table, with_path="dropout_reliability",
                     without="dropout", controller=REFERENCE):
    """Does Z-FL's reliability by the measurement's age help?

    Z-FL with it (kind `with_path`) against Z-FL without it (kind
    `without`: the same dropouts, the same draws) per (level, scenario),
    paired by seed, on IAE_D, Holm-adjusted over the cells and judged by
    the package's one rule.

    Returns
    -------
    rows : pandas.DataFrame or None
        ``level, scenario, n, mean_with, mean_without, rel_diff, p,
        p_holm, direction`` (-1: established lower with the path); None
        when either kind is missing.
    verdict : str or None
        "The path lowers IAE_D" over the cells (quantifier "most").
    """
    import pandas as pd
    sub = table[table["controller"] == controller]
    if not {with_path, without} <= set(sub["kind"]):
        return None, None
    idx = sub.set_index(["kind", "level", "scenario", "seed"]).sort_index()
    cells = (sub[sub["kind"] == with_path][["level", "scenario"]]
             .drop_duplicates().itertuples(index=False))
    keys, A, B = [], [], []
    for lv, sc in cells:
        try:
            a = idx.loc[(with_path, lv, sc)]["IAE_D"].to_numpy()
            b = idx.loc[(without, lv, sc)]["IAE_D"].to_numpy()
        except KeyError:
            continue
        keys.append((lv, sc)); A.append(a); B.append(b)
    if not keys:
        return None, None
    res = paired_comparisons(np.array(A), np.array(B))
    p_holm = holm([c.p for c in res])
    rows, labels = [], []
    for (lv, sc), c, ph in zip(keys, res, p_holm):
        d = established(c.mean_a, c.mean_b, ph, varied=True)
        labels.append(HOLDS if d < 0 else FAILS)
        rows.append({"level": lv, "scenario": sc, "n": c.n,
                     "mean_with": c.mean_a, "mean_without": c.mean_b,
                     "rel_diff": (c.mean_a - c.mean_b) / abs(c.mean_b)
                     if c.mean_b != 0 else math.nan,
                     "p": c.p, "p_holm": ph, "direction": d})
    return pd.DataFrame(rows), verdict(labels, "most")
