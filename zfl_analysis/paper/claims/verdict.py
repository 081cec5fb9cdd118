"""Judging the claims: a verdict and a statistic per claim."""
from dataclasses import dataclass
import math
from statistics import median

from ..catalog import display_name
from .context import PAPER_SCENARIOS, BOTH, EVERY_NOISE, CONFIG_NAMES
from .definitions import CLAIMS, Claim
from .outcomes import _versus
from .rule import UNINFORMATIVE, UNTESTABLE, verdict as _rule_verdict


@dataclass
class ClaimResult:
    """A claim's verdict.

    Attributes
    ----------
    holds, total : int
        Comparisons that hold, of those counted (that hold or fail).
    untestable, uninformative : int
        Comparisons left out of the count (:mod:`.rule`).
    """

    claim: Claim
    verdict: str
    holds: int
    total: int
    parts: list            # (part name, list of Outcome)
    statistic: str
    extras_note: str = ""
    untestable: int = 0
    uninformative: int = 0


# --------------------------------------------------------------- summary
def _part_summary(name, outs):
    counted = [o for o in outs if o.counted]
    k = sum(o.holds for o in counted)
    text = f"{name}: {k}/{len(counted)}"
    against = [o for o in counted if not o.holds]
    if counted and counted[0].relation in ("lower", "not_lower", "higher"):
        opp = sum(o.direction > 0 for o in counted) if \
            counted[0].relation == "lower" else sum(
                o.direction < 0 for o in counted)
        if against:
            text += f" ({opp} of the {len(against)} failures established " \
                    f"the other way)"
        ratios = {}
        for o in counted:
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
            better = sum(o.direction > 0 for o in os_)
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
        verdict = _rule_verdict([o.label for o in outs], claim.quantifier)
        counted = [o for o in outs if o.counted]
        total, k = len(counted), sum(o.holds for o in counted)
        untestable = sum(o.label == UNTESTABLE for o in outs)
        uninformative = sum(o.label == UNINFORMATIVE for o in outs)
        if not outs:
            statistic = ("no data (controllers or scenarios missing from "
                         "the run).")
        elif total:
            statistic = (f"holds in {k}/{total} counted comparisons. "
                         + "; ".join(_part_summary(name, os_)
                                     for name, os_ in parts if os_) + ".")
        else:
            statistic = f"none of the {len(outs)} comparisons can count."
        left = []
        if untestable:
            left.append(f"{untestable} untestable (equal by construction: "
                        "both sides the error at t = 0, or an exact tie)")
        if uninformative:
            left.append(f"{uninformative} uninformative (no side tracks: "
                        "path over ground under half the reference's)")
        if left:
            statistic += (f" Left out of the {len(outs)} comparisons: "
                          + "; ".join(left) + ".")
        results.append(ClaimResult(claim, verdict, k, total, parts,
                                   statistic, _extras_note(ctx, claim),
                                   untestable, uninformative))
    return results
