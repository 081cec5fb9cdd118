"""Statistics and verdicts of the tuned comparison.

- :func:`cells` — every (plant, held-out scenario, controller, setting)
  as a distribution over the M test draws: its mean and the 95 %
  Student-t confidence interval of the mean
  (:func:`zfl_analysis.statistics.mean_ci`);
- :func:`default_vs_tuned` — per controller and plant, the paired
  comparison tuned vs default on each held-out scenario (the same draws:
  Wilcoxon signed-rank, BCa bootstrap CI of the mean difference), Holm
  over the held-out scenarios of that controller and plant;
- :func:`zfl_vs_rivals` — Z-FL tuned against each rival tuned (the
  untuned references at their defaults, marked so), paired over the same
  draws, Holm within (scenario, metric, group) as ``reproduce`` does
  (:func:`zfl_analysis.statistics.compare`), each comparison labelled by
  THE rule of :mod:`zfl_analysis.paper.claims.rule` (≥ 5 % and Holm
  p < 0.05; exact ties untestable; neither tracking uninformative);
- :func:`verdicts` — per plant and rival, the claim "tuned Z-FL has a
  lower metric than the tuned rival on every held-out scenario", by
  :func:`~zfl_analysis.paper.claims.rule.verdict`.
"""
import math

import numpy as np

from ...statistics import compare, holm, mean_ci, paired_comparisons
from ..catalog import is_extra
from ..claims.rule import (FAILS, HOLDS, UNINFORMATIVE, UNTESTABLE,
                           established, tracks, verdict)
from .design import held_out_scenario

__all__ = ["cells", "default_vs_tuned", "zfl_vs_rivals", "verdicts",
           "reference_length", "CONFIDENCE", "DIRECTION_WORDS"]

#: Confidence level of every interval.
CONFIDENCE = 0.95
#: Words of :func:`~zfl_analysis.paper.claims.rule.established`'s result
#: for "A against B".
DIRECTION_WORDS = {-1: "lower", 0: "no established difference",
                   1: "higher"}


def reference_length(design, scenario):
    """Path length of the reference over the run's samples, m."""
    sc = held_out_scenario(design, scenario)
    xs, ys = sc.reference(np.asarray(sc.timepts, dtype=float))
    return float(np.hypot(np.diff(xs), np.diff(ys)).sum())


def _groups(runs):
    return runs.groupby(["plant", "scenario", "controller", "setting"],
                        sort=False)


def cells(study, metric=None):
    """One row per (plant, scenario, controller, setting): ``n, mean,
    ci_low, ci_high`` of `metric` (default the design's objective) over
    the test draws, ``tracks`` (the mean path over ground against the
    reference's, :func:`~zfl_analysis.paper.claims.rule.tracks`) and
    ``tuned`` (whether the controller was tuned at all).

    Returns
    -------
    pandas.DataFrame
    """
    import pandas as pd
    d = study.design
    metric = metric or d.objective
    out = []
    for (p, s, c, st), g in _groups(study.runs):
        mean, half = mean_ci(g[metric].to_numpy(float), CONFIDENCE)
        out.append({"plant": p, "scenario": s, "controller": c,
                    "setting": st, "tuned": c in d.controllers,
                    "metric": metric, "n": len(g), "mean": mean,
                    "ci_low": mean - half, "ci_high": mean + half,
                    "path": float(g["path"].mean()),
                    "tracks": tracks(float(g["path"].mean()),
                                     reference_length(d, s))})
    return pd.DataFrame(out)


def _values(runs, plant, scenario, controller, setting, metric):
    g = runs[(runs["plant"] == plant) & (runs["scenario"] == scenario)
             & (runs["controller"] == controller)
             & (runs["setting"] == setting)].sort_values("draw")
    return g[metric].to_numpy(float), g["draw"].to_numpy(int)


def default_vs_tuned(study, metric=None):
    """Paired tuned − default per (plant, controller, held-out scenario).

    Returns
    -------
    pandas.DataFrame
        ``plant, controller, scenario, metric, n, mean_default,
        mean_tuned, mean_diff, rel_diff, ci_low, ci_high`` (BCa bootstrap
        CI of the mean paired difference), ``p`` (Wilcoxon), ``p_holm``
        (Holm over the held-out scenarios of the controller and plant),
        ``tuned_vs_default`` (-1 lower, 0 none, +1 higher, by the rule).
    """
    import pandas as pd
    d = study.design
    metric = metric or d.objective
    keys, a, b = [], [], []
    for p in d.plants:
        for c in d.controllers:
            for s in d.scenarios:
                ta, da = _values(study.runs, p, s, c, "tuned", metric)
                tb, db = _values(study.runs, p, s, c, "default", metric)
                if len(ta) == 0 or not np.array_equal(da, db):
                    continue
                keys.append((p, c, s))
                a.append(ta)
                b.append(tb)
    if not keys:
        return pd.DataFrame()
    res = paired_comparisons(a, b)
    rows = []
    for (p, c, s), r in zip(keys, res):
        rows.append({"plant": p, "controller": c, "scenario": s,
                     "metric": metric, "n": r.n, "mean_default": r.mean_b,
                     "mean_tuned": r.mean_a, "mean_diff": r.mean_diff,
                     "rel_diff": r.rel_diff, "ci_low": r.ci_low,
                     "ci_high": r.ci_high, "p": r.p})
    table = pd.DataFrame(rows)
    table["p_holm"] = math.nan
    for _, g in table.groupby(["plant", "controller"], sort=False):
        table.loc[g.index, "p_holm"] = holm(g["p"].tolist())
    table["tuned_vs_default"] = [
        established(r.mean_tuned, r.mean_default, r.p_holm, r.n >= 2)
        for r in table.itertuples()]
    return table


def _long_rows(runs, plant, metric, references):
    """Long-form rows of one plant for :func:`~zfl_analysis.statistics.
    compare`: the tuned setting of tuned controllers, the default of the
    references."""
    g = runs[runs["plant"] == plant]
    keep = ((g["setting"] == "tuned")
            | (g["controller"].isin(references) & (g["setting"] == "default")))
    return [{"scenario": r.scenario, "controller": r.controller,
             "noise": "test", "seed": r.draw, "metric": metric,
             "value": getattr(r, metric)} for r in g[keep].itertuples()]


def zfl_vs_rivals(study, metric=None, a="zfl"):
    """Tuned Z-FL against every other controller on each plant and
    held-out scenario, labelled by the claims' rule.

    Returns
    -------
    pandas.DataFrame
        ``plant, scenario, metric, a, b, b_tuned, group, n, mean_a,
        mean_b, rel_diff, ci_low, ci_high, p, p_holm, direction`` (-1:
        Z-FL established lower, +1 higher, 0 neither; by
        :func:`~zfl_analysis.paper.claims.rule.established`) and
        ``label`` (holds: Z-FL established lower; fails; untestable;
        uninformative) and ``note``.
    """
    import pandas as pd
    d = study.design
    metric = metric or d.objective
    if a not in d.controllers:
        return pd.DataFrame()
    rivals = [c for c in d.controllers + d.references if c != a]
    groups = {c: ("extra" if is_extra(c) else "paper") for c in rivals}
    track = {(r.plant, r.scenario, r.controller): r.tracks
             for r in cells(study, metric).itertuples()
             if r.setting == ("tuned" if r.tuned else "default")}
    out = []
    for p in d.plants:
        rows = _long_rows(study.runs, p, metric, d.references)
        for c in compare(rows, a, rivals, groups):
            direction = established(c["mean_a"], c["mean_b"], c["p_holm"],
                                    c["n"] >= 2)
            if c["mean_a"] == c["mean_b"]:
                label, note = UNTESTABLE, "exact tie"
            elif (track.get((p, c["scenario"], a)) is False
                  and track.get((p, c["scenario"], c["b"])) is False):
                label, note = UNINFORMATIVE, "neither tracks"
            else:
                label, note = (HOLDS if direction < 0 else FAILS), ""
            out.append({"plant": p, **{k: c[k] for k in (
                "scenario", "metric", "a", "b", "group", "n", "mean_a",
                "mean_b", "rel_diff", "ci_low", "ci_high", "p", "p_holm")},
                "b_tuned": c["b"] in d.controllers, "direction": direction,
                "label": label, "note": note})
    return pd.DataFrame(out)


def verdicts(comparisons):
    """Per (plant, rival): the verdict of "tuned Z-FL lower than the rival
    on every held-out scenario" (quantifier ``"all"``), the counts of
    holds, of the rival established lower, and of uncounted comparisons.

    Returns
    -------
    pandas.DataFrame
    """
    import pandas as pd
    rows = []
    if comparisons.empty:
        return pd.DataFrame()
    for (p, b), g in comparisons.groupby(["plant", "b"], sort=False):
        labels = g["label"].tolist()
        rows.append({"plant": p, "b": b, "b_tuned": bool(g["b_tuned"].iloc[0]),
                     "verdict": verdict(labels, "all"),
                     "zfl_lower": int((g["label"] == HOLDS).sum()),
                     "rival_lower": int(((g["direction"] > 0)
                                         & (g["label"] == FAILS)).sum()),
                     "counted": int(g["label"].isin([HOLDS, FAILS]).sum()),
                     "not_counted": int((~g["label"].isin(
                         [HOLDS, FAILS])).sum())})
    return pd.DataFrame(rows)
