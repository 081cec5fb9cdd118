"""The comparisons a claim is read as, each an :class:`Outcome` labelled by
the one rule of :mod:`.rule`."""
from dataclasses import dataclass
import math

from ..catalog import display_name
from .context import MARGIN, PAPER_FOUR, is_initial
from .rule import (FAILS, HOLDS, UNINFORMATIVE, UNTESTABLE, established,
                   relative_difference)


@dataclass
class Outcome:
    """One comparison of a claim.

    Attributes
    ----------
    label : str
        ``"holds"``, ``"fails"``, ``"untestable"`` or ``"uninformative"``
        (:mod:`.rule`).
    direction : int
        -1 when A is established lower than B, +1 higher, 0 neither
        (:func:`.rule.established`; 0 for rankings).
    """

    cfg: str
    scenario: str
    noise: str
    metric: str
    a: str
    b: str
    relation: str          # lower | higher | not_lower | equal | rank
    label: str
    status: str
    mean_a: float = math.nan
    mean_b: float = math.nan
    rel: float = math.nan
    p_holm: float = math.nan
    r: float = math.nan
    direction: int = 0

    @property
    def holds(self):
        return self.label == HOLDS

    @property
    def counted(self):
        """Whether the comparison enters the verdict (holds or fails)."""
        return self.label in (HOLDS, FAILS)


def _label(ctx, cfg, s, noise, metric, controllers, means, holds):
    """(label, note) of a comparison whose outcome by the rule is `holds`.

    Untestable when every mean is the start error or the means tie
    exactly; uninformative when none of `controllers` tracks (a controller
    that tracks against one that does not is a real difference)."""
    if is_initial(ctx, cfg, s, metric, *means):
        return UNTESTABLE, "both = the error at t = 0"
    if len(means) > 1 and all(m == means[0] for m in means):
        return UNTESTABLE, "exact tie"
    still = [c for c in controllers if ctx.tracks(cfg, s, c, noise) is False]
    if still and len(still) == len(controllers):
        return UNINFORMATIVE, ("neither " if len(still) == 2 else "none of ") \
            + ", ".join(map(display_name, still)) + " tracks"
    return (HOLDS if holds else FAILS), ""


def _difference_words(direction, rel, varied, subject="Z-FL"):
    if direction < 0:
        return f"{subject} lower" + (" (sig.)" if varied else "")
    if direction > 0:
        return f"{subject} higher" + (" (sig.)" if varied else "")
    if not abs(rel) >= MARGIN:
        return f"within ±{100 * MARGIN:.0f} %"
    return "n.s."


def _compare_outcome(ctx, cfg, s, noise, metric, rival, relation):
    """Z-FL (a) against `rival` (b) for one metric in one cell."""
    c = ctx.comparison(cfg, s, noise, metric, rival)
    if c is None:
        return None
    varied = ctx.varied(cfg, s, noise, metric, "zfl", rival)
    rel = relative_difference(c["mean_a"], c["mean_b"])
    d = established(c["mean_a"], c["mean_b"], c["p_holm"], varied)
    status = _difference_words(d, rel, varied)
    if relation == "lower":
        holds = d < 0
    elif relation == "higher":
        holds = d > 0
    elif relation == "not_lower":
        holds = d >= 0
    elif relation == "equal":
        holds = d == 0
        status = ("no difference (" + status + ")" if holds
                  else f"differs by {100 * rel:+.0f} %")
    else:
        raise ValueError(relation)
    label, note = _label(ctx, cfg, s, noise, metric, ("zfl", rival),
                         (c["mean_a"], c["mean_b"]), holds)
    return Outcome(cfg, s, noise, metric, "zfl", rival, relation, label,
                   status + (f"; {note}" if note else ""), c["mean_a"],
                   c["mean_b"], rel, c["p_holm"], c["rank_biserial"], d)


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
    """Every pair of `among` with no established difference; the pairs of
    a cell are one Holm family."""
    among = [c for c in among if c in ctx.controllers]
    pairs = [(a, b) for i, a in enumerate(among) for b in among[i + 1:]]
    out = []
    for s in ctx.scen(scenarios):
        for noise in noises:
            for m in metrics:
                for (a, b), c in zip(pairs, ctx.pair_comparisons(
                        cfg, s, noise, m, pairs)):
                    if c is None:
                        continue
                    ma, mb = c["mean_a"], c["mean_b"]
                    varied = ctx.varied(cfg, s, noise, m, a, b)
                    rel = relative_difference(ma, mb)
                    d = established(ma, mb, c["p_holm"], varied)
                    status = ("no difference ("
                              + _difference_words(d, rel, varied) + ")"
                              if d == 0 else f"differs by {100 * rel:+.0f} %")
                    label, note = _label(ctx, cfg, s, noise, m, (a, b),
                                         (ma, mb), d == 0)
                    out.append(Outcome(
                        cfg, s, noise, m, a, b, "equal", label,
                        status + (f"; {note}" if note else ""), ma, mb, rel,
                        c["p_holm"], c["rank_biserial"], d))
    return out


def _rank_min(ctx, cfg, scenarios, noises, metrics):
    """Z-FL has the minimum among the paper's four: established lower than
    each of the other three."""
    four = [c for c in PAPER_FOUR if c in ctx.controllers]
    rivals = [c for c in four if c != "zfl"]
    out = []
    for s in ctx.scen(scenarios):
        for noise in noises:
            for m in metrics:
                means = {c: ctx.mean(cfg, s, c, noise, m) for c in four}
                cmps = {b: ctx.comparison(cfg, s, noise, m, b) for b in rivals}
                if any(v is None for v in means.values()) or any(
                        v is None for v in cmps.values()):
                    continue
                z = means["zfl"]
                dirs = {b: established(z, means[b], cmps[b]["p_holm"],
                                       ctx.varied(cfg, s, noise, m, "zfl", b))
                        for b in rivals}
                holds = all(d < 0 for d in dirs.values())
                winner = min(means, key=means.get)
                best_rival = min(rivals, key=means.get)
                if holds:
                    status = "Z-FL lowest"
                elif winner != "zfl":
                    status = f"{display_name(winner)} lowest"
                else:
                    status = "Z-FL lowest, not by the rule against " + ", ".join(
                        display_name(b) for b, d in dirs.items() if d >= 0)
                label, note = _label(ctx, cfg, s, noise, m,
                                     ("zfl", best_rival),
                                     (z, means[best_rival]), holds)
                if is_initial(ctx, cfg, s, m, *means.values()):
                    label, note = UNTESTABLE, "all = the error at t = 0"
                out.append(Outcome(cfg, s, noise, m, "zfl", winner, "rank",
                                   label, status + (f"; {note}" if note
                                                    else ""),
                                   z, means[best_rival],
                                   relative_difference(z, means[best_rival])))
    return out


def _rank_two_smoothest(ctx, cfg, scenarios, noises, metric, pair):
    """Both controllers of `pair` established lower than each of the
    paper's other controllers (the four comparisons one Holm family)."""
    four = [c for c in PAPER_FOUR if c in ctx.controllers]
    if not all(c in four for c in pair):
        return []
    others = [c for c in four if c not in pair]
    pairs = [(p, q) for p in pair for q in others]
    out = []
    for s in ctx.scen(scenarios):
        for noise in noises:
            means = {c: ctx.mean(cfg, s, c, noise, metric) for c in four}
            cmps = ctx.pair_comparisons(cfg, s, noise, metric, pairs)
            if any(v is None for v in means.values()) or None in cmps:
                continue
            failed = [(p, q) for (p, q), c in zip(pairs, cmps)
                      if established(c["mean_a"], c["mean_b"], c["p_holm"],
                                     ctx.varied(cfg, s, noise, metric, p, q))
                      >= 0]
            order = sorted(four, key=means.get)
            status = "order " + " < ".join(display_name(c) for c in order)
            if failed:
                status += "; not lower by the rule: " + ", ".join(
                    f"{display_name(p)} vs {display_name(q)}"
                    for p, q in failed)
            label, note = _label(ctx, cfg, s, noise, metric, four,
                                 [means[c] for c in four], not failed)
            out.append(Outcome(cfg, s, noise, metric, pair[0], pair[1],
                               "rank", label,
                               status + (f"; {note}" if note else ""),
                               means[pair[0]], means[pair[1]]))
    return out


def _robustness(ctx, cfg, scenarios, metric="IAE_D"):
    """Z-FL's metric grows least from noise-free to high noise: its growth
    (ratio of the means) lower than each rival's by the margin. A ratio of
    means over different runs has no paired test."""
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
        rivals = [c for c in growth if c != "zfl"]
        holds = all(established(growth["zfl"], growth[b], math.nan, False) < 0
                    for b in rivals)
        best = min(rivals, key=growth.get)
        status = ", ".join(f"{display_name(c)} ×{g:.2f}" for c, g in
                           sorted(growth.items(), key=lambda kv: kv[1]))
        label, note = _label(ctx, cfg, s, "none", metric, (), (
            growth["zfl"], growth[best]), holds)
        still = [c for c in ("zfl", best) if any(
            ctx.tracks(cfg, s, c, n) is False for n in ("none", "high"))]
        if label != UNTESTABLE and len(still) == 2:
            label, note = UNINFORMATIVE, ("neither " + ", ".join(
                map(display_name, still)) + " tracks")
        out.append(Outcome(cfg, s, "none→high", metric, "zfl", best, "rank",
                           label, status + (f"; {note}" if note else ""),
                           growth["zfl"], growth[best],
                           relative_difference(growth["zfl"], growth[best])))
    return out
