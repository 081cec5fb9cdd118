"""``claims.md``: the verdict table and every claim with its comparisons."""
import math
from pathlib import Path
from statistics import median

from ..catalog import display_name
from .context import (PAPER_SCENARIOS, BOTH, EVERY_NOISE, MARGIN, PAPER_FOUR)
from .outcomes import _versus
from .rule import FAILS, HOLDS, TRACKING_SHARE, UNINFORMATIVE, UNTESTABLE

#: How a comparison's label is marked in the tables.
MARKS = {HOLDS: "✓", FAILS: "✗", UNTESTABLE: "∅", UNINFORMATIVE: "○"}


def _fmt(v):
    if v is None or not isinstance(v, (int, float)) or not math.isfinite(v):
        return "–"
    if v == 0:
        return "0"
    return f"{v:.3g}" if abs(v) < 1000 else f"{v:.0f}"


def _headline(ctx, metrics=("IAE_D", "IAE_xy", "RMSE_D")):
    """Where Z-FL wins and where it does not, per rival, on the error
    integrals: the table at the top of claims.md."""
    rivals = [c for c in ctx.controllers if c != "zfl"]
    cols = [(cfg, n) for cfg in BOTH if ctx.has(cfg) for n in EVERY_NOISE]
    if not rivals or not cols:
        return []
    lines = ["## Where Z-FL wins and where it does not", "",
             "Per rival and condition, over the five scenarios and "
             f"{', '.join(metrics)}: in how many cells the rival is "
             "established better than Z-FL (the rule below) / Z-FL is / "
             "neither / left out (neither tracks), and the median "
             "ratio of means Z-FL / rival (> 1: Z-FL worse).",
             "", "| rival | " + " | ".join(
                 f"{'Sec. IV' if cfg == 'sim' else 'Sec. V stand-in'}, "
                 f"{n}" for cfg, n in cols) + " |",
             "|---|" + "---:|" * len(cols)]
    for b in rivals:
        cells = []
        for cfg, n in cols:
            outs = _versus(ctx, cfg, PAPER_SCENARIOS, (n,), metrics, "lower",
                           rivals=[b])
            if not outs:
                cells.append("–")
                continue
            counted = [o for o in outs if o.counted]
            z_better = sum(o.direction < 0 for o in counted)
            r_better = sum(o.direction > 0 for o in counted)
            ratios = [o.mean_a / o.mean_b for o in outs if o.mean_b]
            cells.append(f"{r_better}/{z_better}/"
                         f"{len(counted) - r_better - z_better}/"
                         f"{len(outs) - len(counted)}, "
                         f"{median(ratios):.2f}×")
        name = display_name(b) + ("" if b in PAPER_FOUR else " (extra)")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    lines.append("")
    return lines


def findings_lines(results, ctx, robustness=None):
    """A short, generated "What the reproduction finds" for the index of
    the output folder: the verdicts by label, each reproduced or mixed
    claim with its robustness, and where the details are.

    Parameters
    ----------
    results : list of ClaimResult
    ctx : Context
    robustness : dict of str -> str, optional
        As :func:`write_markdown`.

    Returns
    -------
    list of str
        Markdown lines.
    """
    by_verdict = {}
    for r in results:
        by_verdict.setdefault(r.verdict, []).append(r)
    rob = robustness or {}
    lines = ["## What the reproduction finds", "",
             "The paper publishes no numbers (its results are bar charts "
             "and sentences) and no membership-function parameters, so "
             f"what is tested is each of its {len(results)} claims, read as "
             "comparisons that can fail (`claims.md`: a difference of at "
             f"least {100 * MARGIN:.0f} % and, with noise, a Holm-adjusted "
             "p < 0.05; comparisons equal by construction are untestable, "
             "those between controllers that do not track uninformative; "
             "neither counts).", "",
             "Verdicts with the shipped settings: "
             + "; ".join(f"{v} {len(rs)}" for v, rs in
                         sorted(by_verdict.items())) + "."]
    for verdict in ("reproduced", "mixed"):
        for r in by_verdict.get(verdict, ()):
            extra = f"; {rob[r.claim.id]}" if r.claim.id in rob else ""
            quote = r.claim.text if len(r.claim.text) < 90 else (
                r.claim.text[:87].rsplit(" ", 1)[0] + " …")
            lines.append(f"- {verdict}: **{r.claim.id}** “{quote}” — "
                         f"{r.holds}/{r.total} comparisons hold{extra}")
    if robustness is not None:
        never = [r.claim.id for r in results
                 if rob.get(r.claim.id, "").startswith("reproduced in 0 ")]
        lines += ["", f"Over the settings of `sensitivity/` (what the paper "
                  f"leaves open, one change at a time), {len(never)} of "
                  f"{len(results)} claims are reproduced in none."]
    lines += ["", "Where Z-FL wins and where it does not, per rival: the "
              "table at the top of `claims.md`; the physics plant: "
              "`p3dx_*`; tuned under one budget: `tuned/` (when "
              "present).", ""]
    return lines


def robustness_note(robustness):
    """The sentence above the verdict table that says where the
    robustness column comes from."""
    if robustness is None:
        return ("*Robustness* (in how many settings of the sensitivity "
                "sweep a verdict is reproduced): not available — run "
                "`zfl-analysis sensitivity` into `sensitivity/` beside "
                "this file, then `reproduce` again.")
    return ("*Robustness*: in how many of the settings of the sensitivity "
            "sweep (`sensitivity/sensitivity.md`: core shapes, p, "
            "interpolation, ω_max, h, the plant, tuned parameters; one "
            "change at a time) "
            "where the claim can be judged it is reproduced — read from "
            "`sensitivity/verdicts.csv`, written by `zfl-analysis "
            "sensitivity`.")


def write_markdown(path, results, ctx, robustness=None):
    """``claims.md``: a verdict table, then every claim with its statistic.

    Parameters
    ----------
    path : str or Path
    results : list of ClaimResult
    ctx : Context
    robustness : dict of str -> str, optional
        Claim id -> its robustness over the sensitivity sweep
        (:func:`~.robustness.read_robustness`); without it the column says
        that the sweep was not run.
    """
    missing = [c for c in PAPER_FOUR if c not in ctx.controllers]
    counts = {}
    for r in results:
        counts[r.verdict] = counts.get(r.verdict, 0) + 1
    lines = [
        "# The paper's claims, tested", "",
        "Abdelwahab et al. (IEEE Access 8, 2020), Secs. IV-C, IV-D and V. "
        f"Our runs: {', '.join(ctx.scenarios)}; controllers "
        f"{', '.join(display_name(c) for c in ctx.controllers)}; noise-free "
        f"(deterministic, one run) and low/high noise with {ctx.seeds} "
        "paired seeds.", "",
        "**The paper publishes no numbers**: its results are bar charts "
        "(Figs. 13–15) and sentences, and it gives no membership-function "
        "parameters. What is tested here is therefore each *claim* — a "
        "sentence read as a set of comparisons — on our runs, never a "
        "match of values.", "",
        "**How a comparison is judged** (`zfl_analysis/paper/claims/rule.py`, "
        "one rule for every comparison): a difference between two "
        f"controllers is *established* when it is at least {100 * MARGIN:.0f} % "
        "of the rival's mean **and**, where there is noise (paired seeds), "
        "the Holm-adjusted two-sided Wilcoxon signed-rank p < 0.05. \"A "
        "lower than B\" holds when A is established lower; \"no significant "
        "difference\" holds when no difference is established; a ranking "
        "(\"the minimum\", \"smoothest\") holds when the controller is "
        "established lower than each other one. A comparison is "
        "**untestable** (∅) when its sides are equal by construction — both "
        "the error at t = 0 (MAE_xy and max_D are attained at the start "
        "pose, the same for every controller) or an exact tie — and "
        f"**uninformative** (○) when neither side tracks: a path over "
        f"ground under {100 * TRACKING_SHARE:.0f} % of the reference's. Neither "
        "counts. Claims about the noise-free figures are also tested at "
        "low noise, where a p-value exists.", "",
        "**Verdicts**, over the counted comparisons: \"all\"-claims are "
        "reproduced if every one holds, mixed if at least half do, else not "
        "reproduced; \"overall/most\"-claims reproduced above half, mixed "
        "from a quarter. A claim none of whose comparisons counts is "
        "*untestable* (all equal by construction) or *uninformative*. Only "
        "the paper's four controllers enter a verdict; the extras are "
        "reported beside it. Sec. V is a kinematic stand-in for the real "
        "robot (h = 1 s, start heading 0, ω_max = 6 rpm, wheel-speed "
        "noise), not a Pioneer 3DX.",
        ""]
    if missing:
        lines += [f"**Missing from this run:** {', '.join(map(display_name, missing))}"
                  " — claims are judged against the controllers present.", ""]
    lines += _headline(ctx)
    lines += ["Verdicts: " + ", ".join(f"{v} {n}" for v, n in
                                       sorted(counts.items())) + ".", "",
              robustness_note(robustness), "",
              "| claim | paper says | verdict | holds | left out (∅ / ○) "
              "| robustness |",
              "|---|---|---|---:|---:|---|"]
    for r in results:
        quote = r.claim.text if len(r.claim.text) < 110 else (
            r.claim.text[:107].rsplit(" ", 1)[0] + " …")
        lines.append(f"| [{r.claim.id}](#{r.claim.id.lower().replace('.', '')})"
                     f" | {quote} | **{r.verdict}** | {r.holds}/{r.total} | "
                     f"{r.untestable} / {r.uninformative} | "
                     f"{(robustness or {}).get(r.claim.id, '–')} |")
    lines.append("")
    for r in results:
        c = r.claim
        lines += [f"## {c.id}", "", f"> {c.text}", "",
                  f"**Verdict: {r.verdict}** — {r.statistic}", "",
                  f"*Reading:* {c.reading}", ""]
        if r.extras_note:
            lines += [r.extras_note, ""]
        outs = [o for _, os_ in r.parts for o in os_]
        if not outs:
            continue
        lines += ["<details><summary>every comparison</summary>", "",
                  "| grid | scenario | noise | metric | A | B | mean A | "
                  "mean B | A/B − 1 | p (Holm) | r | result |",
                  "|---|---|---|---|---|---|---:|---:|---:|---:|---:|---|"]
        for o in outs:
            rel = (f"{100 * o.rel:+.1f} %" if isinstance(o.rel, float)
                   and math.isfinite(o.rel) else "–")
            mark = MARKS[o.label]
            lines.append(
                f"| {o.cfg} | {o.scenario} | {o.noise} | {o.metric} | "
                f"{display_name(o.a)} | {display_name(o.b)} | {_fmt(o.mean_a)} | "
                f"{_fmt(o.mean_b)} | {rel} | {_fmt(o.p_holm)} | "
                f"{_fmt(o.r)} | {mark} {o.status} |")
        lines += ["", "</details>", ""]
    Path(path).write_text("\n".join(lines), encoding="utf-8")
    return Path(path)
