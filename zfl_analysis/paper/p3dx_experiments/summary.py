"""Every physics cell as a distribution over seeds: means, intervals, verdicts.

A *cell* is one configuration (h = 0.05 s or h = 1 s), plant, scenario,
controller, noise level and metric; its sample is the value of each seed
(seed k: start pose :func:`~.poses.start_pose` ``(pose, k)`` and, when
noisy, wheel noise k). :func:`summary_rows` gives each cell's n, mean,
standard deviation and Student-t confidence interval of the mean
(:func:`zfl_analysis.statistics.mean_ci`, confidence
:data:`~.settings.CONFIDENCE`), computed from the values *as the per-run
table writes them*, so the committed summary is a function of the
committed per-run table.

Comparisons are judged by the one rule of
:func:`zfl_analysis.paper.claims.rule.established`: Z-FL against a rival
is a difference when the means differ by at least 5 % and the paired
Wilcoxon p (pairs: the seeds, which both controllers share), Holm-adjusted
over the rivals of one family (the paper's controllers; the extras), is
under 0.05 (:func:`zfl_analysis.statistics.compare`).
"""
from collections import defaultdict

from ...statistics import compare, mean_ci
from ..catalog import is_extra
from ..claims.rule import established
from .settings import CONFIDENCE

__all__ = ["SUMMARY_HEADER", "summary_rows", "seed_sums", "zfl_verdicts",
           "verdict_text"]

#: Columns of ``p3dx_summary.csv``.
SUMMARY_HEADER = ("configuration", "plant", "scenario", "controller",
                  "noise", "metric", "n", "mean", "sd", "ci_low", "ci_high")
_CELL = SUMMARY_HEADER[:6]


def summary_rows(rows, confidence=CONFIDENCE):
    """One summary per cell of long-form per-run `rows`.

    Parameters
    ----------
    rows : iterable of mapping
        Keys ``configuration, plant, scenario, controller, noise, seed,
        metric, value`` (``value`` a float or its CSV text).
    confidence : float, default :data:`~.settings.CONFIDENCE`

    Returns
    -------
    list of dict
        Keys :data:`SUMMARY_HEADER`, cells in the order the rows list
        them; ``sd`` with ddof 1; ``ci_low = ci_high = mean`` for a
        constant sample, nan for n = 1.

    Examples
    --------
    >>> r = summary_rows([{"configuration": "c", "plant": "p3dx",
    ...     "scenario": "line", "controller": "zfl", "noise": "none",
    ...     "seed": k, "metric": "IAE_D", "value": v}
    ...     for k, v in enumerate([1.0, 2.0, 3.0])])[0]
    >>> r["n"], r["mean"], round(r["ci_high"] - r["mean"], 4)
    (3, 2.0, 2.4841)
    """
    values = defaultdict(list)
    for r in rows:
        values[tuple(r[k] for k in _CELL)].append(float(r["value"]))
    out = []
    for key, v in values.items():
        mean, half = mean_ci(v, confidence)
        sd = (sum((x - mean) ** 2 for x in v) / (len(v) - 1)) ** 0.5 \
            if len(v) > 1 else float("nan")
        out.append({**dict(zip(_CELL, key)), "n": len(v), "mean": mean,
                    "sd": sd, "ci_low": mean - half, "ci_high": mean + half})
    return out


def seed_sums(rows, scenarios, metric="IAE_D"):
    """Per seed, `metric` summed over `scenarios`, as long-form rows.

    The sum of seed k adds the scenarios' values of seed k (each started
    from its own pose plus seed k's offset), so it is a sample of the
    sum's distribution, paired across controllers by seed. Cells missing a
    scenario are left out.

    Returns
    -------
    list of dict
        Keys of `rows` with ``scenario = "sum"``.
    """
    scenarios = tuple(scenarios)
    acc = defaultdict(dict)
    for r in rows:
        if r["metric"] != metric or r["scenario"] not in scenarios:
            continue
        key = (r["configuration"], r["plant"], r["controller"], r["noise"],
               int(r["seed"]))
        acc[key][r["scenario"]] = float(r["value"])
    return [{"configuration": k[0], "plant": k[1], "scenario": "sum",
             "controller": k[2], "noise": k[3], "seed": k[4],
             "metric": metric, "value": sum(v[s] for s in scenarios)}
            for k, v in acc.items() if len(v) == len(scenarios)]


def zfl_verdicts(rows, controllers, a="zfl"):
    """Z-FL against every other controller in each cell, by the one rule.

    Parameters
    ----------
    rows : iterable of mapping
        Long-form per-run rows of one configuration and plant (keys
        ``scenario, controller, noise, seed, metric, value``).
    controllers : sequence of str
    a : str, default "zfl"

    Returns
    -------
    dict
        ``(scenario, noise, metric, rival) -> (sign, comparison)``: sign -1
        when `a` is established lower (better), +1 higher, 0 no established
        difference (:func:`~zfl_analysis.paper.claims.rule.established`
        with ``varied`` = two or more seeds); the comparison's dict of
        :func:`zfl_analysis.statistics.compare` (means, p, p_holm, n).
    """
    rivals = [c for c in controllers if c != a]
    groups = {c: "extra" if is_extra(c) else "paper" for c in rivals}
    out = {}
    for cmp in compare(list(rows), a=a, rivals=rivals, groups=groups):
        sign = established(cmp["mean_a"], cmp["mean_b"], cmp["p_holm"],
                           varied=cmp["n"] >= 2)
        out[cmp["scenario"], cmp["noise"], cmp["metric"], cmp["b"]] = (
            sign, cmp)
    return out


def verdict_text(sign, a="Z-FL"):
    """``"Z-FL lower"``, ``"Z-FL higher"`` or ``"no established
    difference"`` for a sign of :func:`zfl_verdicts`."""
    return {-1: f"{a} lower", 1: f"{a} higher",
            0: "no established difference"}[sign]
