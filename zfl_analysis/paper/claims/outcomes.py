"""The comparisons a claim is read as, each an :class:`Outcome` that holds."""
from dataclasses import dataclass
import math

from ...statistics import ALPHA
from ..catalog import display_name
from .context import (MARGIN, PAPER_FOUR, is_initial)


@dataclass
class Outcome:
    """One comparison of a claim."""

    cfg: str
    scenario: str
    noise: str
    metric: str
    a: str
    b: str
    relation: str          # lower | higher | not_lower | equal | rank
    holds: bool
    status: str
    mean_a: float = math.nan
    mean_b: float = math.nan
    rel: float = math.nan
    p_holm: float = math.nan
    r: float = math.nan


def _compare_outcome(ctx, cfg, s, noise, metric, rival, relation):
    """Z-FL (a) against `rival` (b) for one metric in one cell."""
    c = ctx.comparison(cfg, s, noise, metric, rival)
    if c is None:
        return None
    rel, p = c["rel_diff"], c["p_holm"]
    deterministic = c["n"] < 2 or not math.isfinite(p)
    diff = c["mean_diff"]
    if deterministic:
        lower = (rel < -MARGIN) if math.isfinite(rel) else diff < 0
        higher = (rel > MARGIN) if math.isfinite(rel) else diff > 0
        status = ("Z-FL lower" if lower else "Z-FL higher" if higher
                  else f"within ±{100 * MARGIN:.0f} %")
    else:
        sig = p < ALPHA
        lower, higher = sig and diff < 0, sig and diff > 0
        status = ("Z-FL lower (sig.)" if lower else
                  "Z-FL higher (sig.)" if higher else "n.s.")
    if relation == "lower":
        holds = lower
    elif relation == "higher":
        holds = higher
    elif relation == "not_lower":
        holds = not lower
    elif relation == "equal":
        holds = math.isfinite(rel) and abs(rel) <= MARGIN or diff == 0
        status = (f"within ±{100 * MARGIN:.0f} %" if holds
                  else f"differs by {100 * rel:+.0f} %")
    else:
        raise ValueError(relation)
    if is_initial(ctx, cfg, s, metric, c["mean_a"], c["mean_b"]):
        status += "; both = the error at t = 0"
    return Outcome(cfg, s, noise, metric, "zfl", rival, relation, bool(holds),
                   status, c["mean_a"], c["mean_b"], rel, p,
                   c["rank_biserial"])


def _versus(ctx, cfg, scenarios, noises, metrics, relation, rivals=None):
    out = []
    for s in ctx.scen(scenarios):
        for noise in noises:
            for m in metrics:
                for b in (ctx.rivals if rivals is None else rivals):
                    o = _compare_outcome(ctx, cfg, s, noise, m, b, relation)
                    if o is not None:
                        out.append(o)
    return out


def _equal_pairs(ctx, cfg, scenarios, noises, metrics, among):
    among = [c for c in among if c in ctx.controllers]
    out = []
    for s in ctx.scen(scenarios):
        for noise in noises:
            for m in metrics:
                for i, a in enumerate(among):
                    for b in among[i + 1:]:
                        ma = ctx.mean(cfg, s, a, noise, m)
                        mb = ctx.mean(cfg, s, b, noise, m)
                        if ma is None or mb is None:
                            continue
                        rel = ma / mb - 1 if mb else (0.0 if ma == mb
                                                      else math.inf)
                        holds = abs(rel) <= MARGIN
                        c = (ctx.comparison(cfg, s, noise, m, b)
                             if a == "zfl" else None)
                        status = (f"within ±{100 * MARGIN:.0f} %" if holds
                                  else f"differs by {100 * rel:+.0f} %")
                        if is_initial(ctx, cfg, s, m, ma, mb):
                            status += "; both = the error at t = 0"
                        out.append(Outcome(
                            cfg, s, noise, m, a, b, "equal", holds,
                            status, ma, mb, rel,
                            c["p_holm"] if c else math.nan,
                            c["rank_biserial"] if c else math.nan))
    return out


def _rank_min(ctx, cfg, scenarios, noises, metrics):
    """Z-FL has the lowest mean among the paper's four (ties count)."""
    four = [c for c in PAPER_FOUR if c in ctx.controllers]
    out = []
    for s in ctx.scen(scenarios):
        for noise in noises:
            for m in metrics:
                means = {c: ctx.mean(cfg, s, c, noise, m) for c in four}
                if any(v is None for v in means.values()):
                    continue
                best = min(means.values())
                z = means["zfl"]
                holds = z <= best * (1 + 1e-9) + 1e-12
                tie = holds and sum(abs(v - z) <= 1e-9 * max(abs(z), 1e-12)
                                    for v in means.values()) > 1
                winner = min(means, key=means.get)
                status = ("Z-FL lowest (tie)" if tie else "Z-FL lowest"
                          if holds else f"{display_name(winner)} lowest")
                if is_initial(ctx, cfg, s, m, *means.values()):
                    status += "; all = the error at t = 0"
                out.append(Outcome(cfg, s, noise, m, "zfl", winner, "rank",
                                   holds, status, z, best,
                                   z / best - 1 if best else math.nan))
    return out


def _rank_two_smoothest(ctx, cfg, scenarios, noises, metric, pair):
    four = [c for c in PAPER_FOUR if c in ctx.controllers]
    if not all(c in four for c in pair):
        return []
    out = []
    for s in ctx.scen(scenarios):
        for noise in noises:
            means = {c: ctx.mean(cfg, s, c, noise, metric) for c in four}
            if any(v is None for v in means.values()):
                continue
            order = sorted(four, key=means.get)
            holds = set(order[:2]) == set(pair)
            out.append(Outcome(cfg, s, noise, metric, pair[0], pair[1],
                               "rank", holds,
                               "order " + " < ".join(display_name(c) for c in order),
                               means[pair[0]], means[pair[1]]))
    return out


def _robustness(ctx, cfg, scenarios, metric="IAE_D"):
    """Z-FL's metric grows least from noise-free to high noise."""
    four = [c for c in PAPER_FOUR if c in ctx.controllers]
    out = []
    for s in ctx.scen(scenarios):
        growth = {}
        for c in four:
            a = ctx.mean(cfg, s, c, "none", metric)
            b = ctx.mean(cfg, s, c, "high", metric)
            if a and b is not None:
                growth[c] = b / a
        if "zfl" not in growth or len(growth) < 2:
            continue
        best = min(growth, key=growth.get)
        holds = growth["zfl"] <= growth[best] * (1 + 1e-9)
        out.append(Outcome(cfg, s, "none→high", metric, "zfl", best, "rank",
                           holds, ", ".join(f"{display_name(c)} ×{g:.2f}" for c, g in
                                            sorted(growth.items(),
                                                   key=lambda kv: kv[1])),
                           growth["zfl"], growth[best]))
    return out
