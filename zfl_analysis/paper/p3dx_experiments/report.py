"""Tables and figures of the physics-plant experiments (Markdown, figures)."""
import numpy as np

from ..._numbers import format_number
from ...noise import NOISE_LEVELS
from .settings import COMPARISON_METRICS, CONFIGURATIONS


def _tracking(results, title, speed_limit):
    """The tracking figure, the velocity panel cut at what the wheels reach.

    An unbounded controller's commands (FL-PID's reach tens of m/s at
    h = 1 s) would flatten everyone else's; the wheel clip caps the real
    speed at ``speed_limit`` (m/s) anyway.
    """
    from ...figures import controller_label, tracking_figure
    from ...plotstyle import publication_style

    fig = tracking_figure(results, title=title)
    ax_v = fig.axes[3]
    v = np.concatenate([r.signal("v") for r in results])
    cap = 1.08 * speed_limit
    off = np.abs(v) > cap
    with publication_style():
        if off.any():
            ax_v.set_ylim(max(v.min(), -cap) - 0.05,
                          min(v.max(), cap) + 0.05)
            names = sorted({controller_label(r.controller) for r in results
                            if np.any(np.abs(r.signal("v")) > cap)})
            # two lines: one would run past the panel's right edge
            ax_v.set_title(f"axis cut at ±{cap:.2f} m/s (wheels: "
                           f"{speed_limit:.2f} m/s);\nbeyond: "
                           f"{', '.join(names)}", loc="left")
        ax_v.set_ylabel("v command (m/s)")
    return fig


def sec_v_summary_figure(rows, noise, seeds):
    """The Sec. V metric bars of one noise level (``p3dx_fig_summary_*``).

    Parameters
    ----------
    rows : iterable of mapping
        ``p3dx_metrics.csv`` rows (values as written).
    noise : str
    seeds : int
        Seeds per cell (in the title).

    Returns
    -------
    matplotlib.figure.Figure
    """
    from ...figures import metrics_bar_figure

    return metrics_bar_figure(rows, noise=noise, spread="ci", title=(
        f"MuJoCo Pioneer 3DX, Sec. V settings (h = 1 s, omega_max = 6 rpm)"
        f": tracking metrics, noise {noise}"
        + (f"\nmean and 95 % CI (t) over {seeds} seeds (start pose in the "
           "box" + ("" if noise == "none" else "; wheel noise") + ")"
           if seeds > 1 else "")))


def kendall_tau(a, b):
    """Kendall's tau between two orderings of the same names (-1 .. 1)."""
    pos_a = {n: i for i, n in enumerate(a)}
    pos_b = {n: i for i, n in enumerate(b)}
    names = list(a)
    pairs = [(p, q) for i, p in enumerate(names) for q in names[i + 1:]]
    if not pairs:
        return 1.0
    agree = sum(np.sign(pos_a[p] - pos_a[q]) == np.sign(pos_b[p] - pos_b[q])
                for p, q in pairs)
    return float(2 * agree / len(pairs) - 1)


# ------------------------------------------------------------- reporting
def _ci(cell):
    """``mean [low, high]`` of a summary row, 3 significant digits."""
    return (f"{format_number(cell['mean'])} [{format_number(cell['ci_low'])}"
            f", {format_number(cell['ci_high'])}]")


def _index(summary):
    return {(r["configuration"], r["plant"], r["scenario"], r["controller"],
             r["noise"], r["metric"]): r for r in summary}


def _ranking(index, config, plant, scenario, controllers, noise,
             metric="IAE_D"):
    return sorted(controllers, key=lambda c: (
        index[config, plant, scenario, c, noise, metric]["mean"], c))


def _sign(verdicts, plant, scenario, noise, rival, metric="IAE_D"):
    got = verdicts[plant].get((scenario, noise, metric, rival))
    return "–" if got is None else {-1: "lower", 1: "higher",
                                    0: "n.e."}[got[0]]


def intro_md(seeds, box, confidence, geometry):
    """The opening of ``p3dx_kinematic_vs_physics.md``: what a cell is."""
    dx, dy, dth = box
    return [
        "# Kinematic vs physics plant (MuJoCo Pioneer 3DX)", "",
        "Written by `zfl-analysis reproduce --plant p3dx`. Every controller "
        "(at h = 0.05 s with its default options), the paper's five "
        "references, noise none/low/high. *kinematic*: the exact unicycle; "
        "*physics*: `zfl.p3dx_plant` (MuJoCo: 10 kg robot, velocity servos "
        "kv = 2.5 N m s/rad, torque limit 2 N m per wheel, tyre friction 1, "
        "RK4 at 10 ms). Both use the Pioneer's wheels (track "
        f"{geometry.track} m, radius {geometry.wheel_radius} m, wheel-speed "
        f"clip ±{geometry.wheel_speed_limit:g} rad/s), so the difference is "
        "the physics alone. At h = 1 s both plants run the Sec. V options "
        "(`omega_max=\"rpm\"` wherever a controller takes it, Kanayama's "
        "h = 1 s gains; docs/method.md §3, §11), as `p3dx_metrics.csv`.", "",
        f"**Every cell is a distribution over {seeds} seeds**, never one "
        "run: seed 0 starts at the paper's pose, seed k ≥ 1 at the paper's "
        f"pose plus an offset drawn uniformly from the box ±{dx:g} m in x, "
        f"±{dy:g} m in y, ±{np.degrees(dth):.0f}° in θ "
        "(`p3dx_start_poses.csv`); at low/high noise seed k also draws the "
        "wheel noise. Seed k is the same for every controller and plant, so "
        "comparisons are paired. A number is the mean over the seeds; "
        f"[low, high] its {confidence:.0%} Student-t confidence interval "
        "(`p3dx_summary.csv`; per run: `p3dx_runs.csv`). Z-FL against a "
        "rival is judged by the claims' one rule "
        "(`paper/claims/rule.py`): **lower**/**higher** when the means "
        "differ by ≥ 5 % and the paired Wilcoxon p, Holm-adjusted over "
        "the rivals of its family (paper controllers; extras), is < 0.05; "
        "otherwise **n.e.** (no established difference). With "
        f"{seeds} seeds the smallest possible p is "
        f"{format_number(2 / 2 ** seeds)}. Rankings order the means; Rank "
        "1 = smallest mean IAE_D.", ""]


def comparison_md(summary, verdicts, controllers, scenarios, seeds, box,
                  confidence, geometry):
    """``p3dx_kinematic_vs_physics.md`` (without its sensitivity part).

    `summary`: rows of :func:`~.summary.summary_rows` (per reference and
    ``scenario="sum"``); `verdicts`: ``{configuration: {plant:
    zfl_verdicts}}``.
    """
    index = _index(summary)
    lines = intro_md(seeds, box, confidence, geometry)
    for config, _ in CONFIGURATIONS:
        ver = verdicts[config]
        lines += [f"## {config}", "", "### Summary over the five "
                  "references", "", "ΣIAE_D (m·s): per seed the sum over "
                  "the references, then mean [CI] over the seeds. *Z-FL vs "
                  "this*: the rule on the per-seed sums.", "",
                  "| controller | noise | ΣIAE_D kinematic | ΣIAE_D physics "
                  "| physics / kinematic | Z-FL vs this, kinematic | Z-FL vs "
                  "this, physics |", "|---|---|---|---|---|---|---|"]
        for c in controllers:
            for noise in NOISE_LEVELS:
                kin = index[config, "unicycle", "sum", c, noise, "IAE_D"]
                phy = index[config, "p3dx", "sum", c, noise, "IAE_D"]
                signs = ["–" if c == "zfl" else
                         _sign(ver, plant, "sum", noise, c)
                         for plant in ("unicycle", "p3dx")]
                lines.append(
                    f"| {c} | {noise} | {_ci(kin)} | {_ci(phy)} | "
                    f"{phy['mean'] / kin['mean']:.2f} | {signs[0]} | "
                    f"{signs[1]} |")
        lines += ["", "### Z-FL against each rival, counted over the "
                  "references and noise levels (IAE_D)", "",
                  "| rival | kinematic: Z-FL lower / higher / n.e. | "
                  "physics: Z-FL lower / higher / n.e. |", "|---|---|---|"]
        for c in controllers:
            if c == "zfl":
                continue
            cells = []
            for plant in ("unicycle", "p3dx"):
                got = [_sign(ver, plant, s, noise, c) for s in scenarios
                       for noise in NOISE_LEVELS]
                cells.append(" / ".join(str(got.count(w)) for w in
                                        ("lower", "higher", "n.e.")))
            lines.append(f"| {c} | {cells[0]} | {cells[1]} |")
        lines += ["", "### Rankings by mean IAE_D (best first)", "",
                  "| scenario | noise | kinematic | physics | Kendall τ | "
                  "Z-FL vs FL kin | Z-FL vs FL phys |",
                  "|---|---|---|---|---|---|---|"]
        for s in scenarios:
            for noise in NOISE_LEVELS:
                a = _ranking(index, config, "unicycle", s, controllers,
                             noise)
                b = _ranking(index, config, "p3dx", s, controllers, noise)
                fl = [_sign(ver, plant, s, noise, "fl1")
                      for plant in ("unicycle", "p3dx")]
                lines.append(f"| {s} | {noise} | {', '.join(a)} | "
                             f"{', '.join(b)} | {kendall_tau(a, b):.2f} | "
                             f"{fl[0]} | {fl[1]} |")
        lines += ["", "### Noise-free metrics per reference (mean [CI])", "",
                  "| scenario | controller | "
                  + " | ".join(f"{m} kin | {m} phys" for m in
                               COMPARISON_METRICS)
                  + " | rank kin | rank phys |",
                  "|---|---|" + "---|---|" * len(COMPARISON_METRICS)
                  + "---|---|"]
        for s in scenarios:
            rk = _ranking(index, config, "unicycle", s, controllers, "none")
            rp = _ranking(index, config, "p3dx", s, controllers, "none")
            for c in controllers:
                cells = [_ci(index[config, plant, s, c, "none", m])
                         for m in COMPARISON_METRICS
                         for plant in ("unicycle", "p3dx")]
                lines.append(f"| {s} | {c} | " + " | ".join(cells)
                             + f" | {rk.index(c) + 1} | {rp.index(c) + 1} |")
        lines.append("")
    return "\n".join(lines)


def sensitivity_md(table, controllers, scenarios, seeds):
    """The sensitivity part of the Markdown: `table` is ``{variant:
    {controller: summary row of the per-seed sums}}``."""
    lines = ["", "## Sensitivity to the physical parameters", "",
             "Noise-free, h = 0.05 s, each controller with its defaults: "
             f"IAE_D (m·s) summed over {', '.join(scenarios)} per seed, mean "
             f"[CI] over the first {seeds} seeds' start poses (the seeds of "
             "the grids above), for one plant "
             "parameter changed at a time (the others at their defaults); "
             "the kinematic row is the exact unicycle with the same wheels. "
             "In brackets after the interval: the rank of the mean among "
             "the controllers. The last row moves every start by a further "
             "1 µm along x: a single run can move as much under it as under "
             "a physical parameter (the loops hunt about the heading and "
             "amplify a last-bit change), the mean over the box should not "
             "move beyond its interval.", "",
             "| plant | " + " | ".join(controllers) + " |",
             "|---|" + "---|" * len(controllers)]
    for label, row in table.items():
        order = sorted(controllers, key=lambda c: (row[c]["mean"], c))
        lines.append(f"| {label} | " + " | ".join(
            f"{_ci(row[c])} ({order.index(c) + 1})" for c in controllers)
            + " |")
    lines.append("")
    return "\n".join(lines)


def comparison_figure(summary, controllers, scenarios, seeds, fig=None):
    """Mean noise-free IAE_D at h = 0.05 s per controller, both plants, with
    the confidence intervals as error bars (on the log axis a lower bound
    under a tenth of the mean, or negative, is drawn at a tenth).

    Parameters
    ----------
    summary : list of mapping
        ``p3dx_summary.csv`` rows (``configuration, plant, scenario,
        controller, noise, metric, mean, ci_low, ci_high``; numbers or
        their text).
    controllers, scenarios : sequence of str
    seeds : int
    fig : matplotlib.figure.Figure, optional
        Figure to draw into (empty); default 7.16 in wide.

    Returns
    -------
    matplotlib.figure.Figure
        Pyplot-managed, in the publication style; controllers by their
        display names (rivals marked †).
    """
    from matplotlib.patches import Patch

    from ...figures import controller_color, controller_label
    from ...plotstyle import TWO_COLUMN, new_figure, publication_style
    from ..catalog import scenario_title

    index = _index(summary)
    config = CONFIGURATIONS[0][0]
    with publication_style():
        fig = new_figure(3.2, TWO_COLUMN, fig)
        axes = fig.subplots(1, len(scenarios), sharey=True,
                            squeeze=False)[0]
        pos = np.arange(len(controllers))
        for ax, s in zip(axes, scenarios):
            for k, c in enumerate(controllers):
                color = controller_color(c, controllers)
                for dx, plant, style in ((-0.2, "unicycle", {
                        "alpha": 0.35, "hatch": "//", "edgecolor": color}),
                        (0.2, "p3dx", {})):
                    r = index[config, plant, s, c, "none", "IAE_D"]
                    mean, lo, hi = (float(r[k]) for k in (
                        "mean", "ci_low", "ci_high"))
                    err = [[mean - max(lo, 0.1 * mean)], [hi - mean]]
                    ax.bar(k + dx, mean, 0.4, color=color, yerr=err,
                           capsize=1.5, error_kw={"elinewidth": 0.6},
                           linewidth=0.5, **style)
            ax.set_xticks(pos, [controller_label(c) for c in controllers],
                          rotation=60, ha="right", rotation_mode="anchor")
            ax.set_title(scenario_title(s))
            ax.set_yscale("log")
            ax.grid(True, axis="y", which="both", alpha=0.3)
        axes[0].set_ylabel("IAE_D (m·s), log scale")
        fig.legend(handles=[Patch(facecolor="0.6", alpha=0.35, hatch="//",
                                  edgecolor="0.4",
                                  label="kinematic unicycle"),
                            Patch(facecolor="0.4",
                                  label="MuJoCo Pioneer 3DX")],
                   loc="outside lower center", ncol=2, frameon=False)
        fig.suptitle("Kinematic vs physics plant, h = 0.05 s, noise none: "
                     f"mean IAE_D over {seeds} start poses, 95 % CI (t)\n"
                     "(log scale: a lower bound under a tenth of the mean "
                     "is drawn at a tenth)")
    return fig
