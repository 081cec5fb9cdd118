"""``claims.md``: the verdict table and every claim with its comparisons."""
import math
from pathlib import Path
from statistics import median

from ..catalog import display_name
from .context import (PAPER_SCENARIOS, BOTH, EVERY_NOISE, MARGIN, PAPER_FOUR)
from .outcomes import _versus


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
             "better than Z-FL (noisy: Holm p < 0.05; noise-free: by more "
             f"than {100 * MARGIN:.0f} %) / Z-FL is better / neither, and "
             "the median ratio of means Z-FL / rival (> 1: Z-FL worse).",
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
            z_better = sum(o.holds for o in outs)
            r_better = sum(o.status.startswith("Z-FL higher") for o in outs)
            ratios = [o.mean_a / o.mean_b for o in outs if o.mean_b]
            cells.append(f"{r_better}/{z_better}/"
                         f"{len(outs) - r_better - z_better}, "
                         f"{median(ratios):.2f}×")
        name = display_name(b) + ("" if b in PAPER_FOUR else " (extra)")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    lines.append("")
    return lines


def write_markdown(path, results, ctx):
    """``claims.md``: a verdict table, then every claim with its statistic."""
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
        "**How a claim is judged** (`zfl_analysis/paper/claims/`): a noisy "
        "comparison holds when the Holm-adjusted two-sided Wilcoxon "
        "signed-rank p < 0.05 in the claimed direction; a noise-free one "
        f"(deterministic — no test exists) when the difference exceeds "
        f"{100 * MARGIN:.0f} %; \"no significant difference\" when the means "
        f"are within ±{100 * MARGIN:.0f} %. Claims about the noise-free "
        "figures are also tested at low noise, where a p-value exists. "
        "\"All\"-claims: reproduced if every comparison holds, mixed if at "
        "least half do, else not reproduced; \"overall/most\"-claims: "
        "reproduced above half, mixed from a quarter. Only the paper's four "
        "controllers enter a verdict; the extras are reported beside it. "
        "Sec. V is a kinematic stand-in for the real robot (h = 1 s, start "
        "heading 0, ω_max = 6 rpm, wheel-speed noise), not a Pioneer 3DX.",
        ""]
    if missing:
        lines += [f"**Missing from this run:** {', '.join(map(display_name, missing))}"
                  " — claims are judged against the controllers present.", ""]
    lines += _headline(ctx)
    lines += ["Verdicts: " + ", ".join(f"{v} {n}" for v, n in
                                       sorted(counts.items())) + ".", "",
              "| claim | paper says | verdict | holds |",
              "|---|---|---|---:|"]
    for r in results:
        quote = r.claim.text if len(r.claim.text) < 110 else (
            r.claim.text[:107].rsplit(" ", 1)[0] + " …")
        lines.append(f"| [{r.claim.id}](#{r.claim.id.lower().replace('.', '')})"
                     f" | {quote} | **{r.verdict}** | {r.holds}/{r.total} |")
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
            mark = "✓" if o.holds else "✗"
            lines.append(
                f"| {o.cfg} | {o.scenario} | {o.noise} | {o.metric} | "
                f"{display_name(o.a)} | {display_name(o.b)} | {_fmt(o.mean_a)} | "
                f"{_fmt(o.mean_b)} | {rel} | {_fmt(o.p_holm)} | "
                f"{_fmt(o.r)} | {mark} {o.status} |")
        lines += ["", "</details>", ""]
    Path(path).write_text("\n".join(lines), encoding="utf-8")
    return Path(path)
