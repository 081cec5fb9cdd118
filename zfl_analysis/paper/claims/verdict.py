"""Judging the claims: a verdict and a statistic per claim."""
from dataclasses import dataclass
import math
from statistics import median

from ..catalog import display_name
from .context import (PAPER_SCENARIOS, BOTH, EVERY_NOISE, MARGIN, CONFIG_NAMES)
from .definitions import CLAIMS, Claim
from .outcomes import _versus


@dataclass
class ClaimResult:
    claim: Claim
    verdict: str
    holds: int
    total: int
    parts: list            # (part name, list of Outcome)
    statistic: str
    extras_note: str = ""


def _verdict(q, quantifier, total):
    if total == 0:
        return "not tested"
    if quantifier == "all":
        return ("reproduced" if q == 1 else "mixed" if q >= 0.5
                else "not reproduced")
    return ("reproduced" if q > 0.5 else "mixed" if q >= 0.25
            else "not reproduced")


# --------------------------------------------------------------- summary
def _part_summary(name, outs):
    n = len(outs)
    k = sum(o.holds for o in outs)
    text = f"{name}: {k}/{n}"
    against = [o for o in outs if not o.holds]
    if outs and outs[0].relation in ("lower", "not_lower", "higher"):
        opp = sum(o.status.startswith("Z-FL higher") for o in outs) if \
            outs[0].relation == "lower" else sum(
                o.status.startswith("Z-FL lower") for o in outs)
        if against:
            text += f" ({opp} of the {len(against)} failures significantly " \
                    f"or by >{100 * MARGIN:.0f} % the other way)"
        ratios = {}
        for o in outs:
            if o.mean_b and math.isfinite(o.mean_a / o.mean_b):
                ratios.setdefault(o.b, []).append(o.mean_a / o.mean_b)
        if ratios:
            text += "; median Z-FL/rival " + ", ".join(
                f"{display_name(b)} {median(v):.2f}×" for b, v in ratios.items())
    return text


def _extras_note(ctx, claim):
    if not claim.extras_metric or not ctx.extras:
        return ""
    bits = []
    for cfg in BOTH:
        if not ctx.has(cfg):
            continue
        outs = _versus(ctx, cfg, PAPER_SCENARIOS, EVERY_NOISE,
                       claim.extras_metric, "lower", rivals=ctx.extras)
        by = {}
        for o in outs:
            by.setdefault(o.b, []).append(o)
        for b, os_ in by.items():
            better = sum(o.status.startswith("Z-FL higher") for o in os_)
            ratios = [o.mean_a / o.mean_b for o in os_
                      if o.mean_b and math.isfinite(o.mean_a / o.mean_b)]
            bits.append(f"{display_name(b)}, {CONFIG_NAMES[cfg]}: median Z-FL/"
                        f"{display_name(b)} {median(ratios):.2f}×, {display_name(b)} "
                        f"better in {better}/{len(os_)} cells"
                        if ratios else "")
    bits = [b for b in bits if b]
    return ("Extras (not in the paper) on " + ", ".join(claim.extras_metric)
            + ": " + "; ".join(bits) + ".") if bits else ""


def evaluate(ctx, claims=CLAIMS):
    """Judge every claim on `ctx`; a list of :class:`ClaimResult`."""
    results = []
    for claim in claims:
        parts = claim.outcomes(ctx)
        outs = [o for _, os_ in parts for o in os_]
        total, k = len(outs), sum(o.holds for o in outs)
        q = k / total if total else 0.0
        verdict = _verdict(q, claim.quantifier, total)
        statistic = (f"holds in {k}/{total} comparisons. " + "; ".join(
            _part_summary(name, os_) for name, os_ in parts if os_) + "."
                     if total else "no data (controllers or scenarios "
                     "missing from the run).")
        trivial = sum("the error at t = 0" in o.status for o in outs)
        if trivial:
            statistic += (
                f" Caution: in {trivial} of the {total} comparisons the "
                "maximum is the start error itself (D and |X_e|, |Y_e| are "
                "largest at t = 0, the same for every controller), so they "
                "say nothing about the controllers.")
        results.append(ClaimResult(claim, verdict, k, total, parts,
                                   statistic, _extras_note(ctx, claim)))
    return results
