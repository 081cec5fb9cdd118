"""The paper's figures (Figs. 5, 7-15), each returned as a matplotlib Figure.

Like :mod:`zfl_analysis.figures` (whose panels the tracking figures reuse),
these functions only draw: they take a rule base, scenarios, runs or
metric rows computed elsewhere, use the object API (no ``pyplot``) and
never show or save. ``zfl-analysis reproduce`` saves them as
``paper_figures/figNN_*.png`` and ``.svg``.

================================  ==========================================
function                          paper
================================  ==========================================
:func:`membership_figure`         Fig. 5 — MFs of D, phi_e and the
                                  reliability terms S, U, A
:func:`scenarios_figure`          Fig. 7 — the five references, start poses
:func:`paper_tracking_figure`     Figs. 8-12 — trajectories, X/Y errors,
                                  linear velocity of every controller
:func:`metric_summary_figure`     Figs. 13-15 — the five metrics per
                                  scenario and controller (noise-free, low,
                                  high; spread over seeds)
================================  ==========================================

The paper's four controllers (Z-FL, FL, FL-Type 2, FL-PID) come first and
in full colour; controllers it did not compare (NMPC, Kanayama, pure
pursuit) are marked "extra": dash-dotted lines in the tracking figures,
hatched bars on a grey band in the summaries.

>>> import zfl_analysis as zfl
>>> from zfl_analysis.paper import figures as fp
>>> fig = fp.membership_figure()                      # doctest: +SKIP
>>> fig = fp.paper_tracking_figure([zfl.run(c, "circle")
...                                 for c in ("zfl", "fl1")])  # doctest: +SKIP
"""
from collections import defaultdict

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from .. import figures as _figures
from ..metrics import PAPER_METRICS
from ..noise import NOISE_LEVELS
from ..scenarios import scenario as make_scenario
from .catalog import (default_controllers, display_name, is_extra, marked_name,
                      paper_scenarios, scenario_title,
                      tracking_figure_number)
from .reproduce.transient import UNITS

__all__ = ["membership_figure", "scenarios_figure", "paper_tracking_figure",
           "metric_summary_figure", "METRIC_COLORS"]

#: Colours of the five metrics in the paper's summary figures ("IAE_xy
#: (blue), IAE_D (orange), MAE_xy (yellow), max(D) (purple) and RMSE_D
#: (green)" — MATLAB's default colour order).
METRIC_COLORS = {"IAE_xy": "#0072BD", "IAE_D": "#D95319",
                 "MAE_xy": "#EDB120", "max_D": "#7E2F8E",
                 "RMSE_D": "#77AC30"}
#: Metric names as the paper prints them.
METRIC_LABELS = {"IAE_xy": "IAE$_{xy}$", "IAE_D": "IAE$_D$",
                 "MAE_xy": "MAE$_{xy}$", "max_D": "max$_D$",
                 "RMSE_D": "RMSE$_D$"}
_NOISE_TITLES = {"none": "noise-free", "low": "low noise", "high": "high noise"}
_TERM_COLORS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e",
                "#17becf", "#8c564b", "#e377c2")


def _title(name):
    return scenario_title(name)


# ------------------------------------------------------------------ Fig. 5
def _triangle_polyline(a, b, c):
    """Vertices of a triangular MF (exact: it is piecewise linear)."""
    return ([a, b, c], [0.0 if b > a else 1.0, 1.0, 0.0 if c > b else 1.0])


def _draw_terms(ax, names, triangles, lo, hi, label_y=1.04):
    for k, (name, (a, b, c)) in enumerate(zip(names, triangles)):
        color = _TERM_COLORS[k % len(_TERM_COLORS)]
        xs, ys = _triangle_polyline(a, b, c)
        ax.plot(xs, ys, color=color, linewidth=1.4)
        ax.fill_between(xs, ys, color=color, alpha=0.06, linewidth=0)
        ax.text(b, label_y, name, rotation=90, ha="center", va="bottom",
                fontsize=7.5, color=color, clip_on=False)
    ax.set_xlim(lo, hi)
    ax.set_ylim(0, 1.0)
    ax.set_ylabel("membership μ")
    ax.grid(True, alpha=0.25)


def membership_figure(rule_base=None):
    """Fig. 5: membership functions of D, phi_e and the reliability terms.

    Parameters
    ----------
    rule_base : RuleBase or path, optional
        Default the paper's Table 1 (``data/paper_table1.toml``; the paper
        gives no numbers, docs/method.md §2 lists ours).

    Returns
    -------
    matplotlib.figure.Figure
        (a) the nine terms of D (m), (b) the seventeen of phi_e (deg),
        (c) the reliability terms on [0, 1] with their GMIRs P(.)
        (Table 1 uses U throughout).
    """
    from ..fuzzy import load_rule_base
    from ..fuzzy.sets import gmir

    from ..maps import OMEGA_MAX_PRESETS

    rb = rule_base if hasattr(rule_base, "inputs") else load_rule_base(
        rule_base, scales={"omega_max": OMEGA_MAX_PRESETS["rad_s"]})
    fig = Figure(figsize=(10, 9.2), layout="constrained")
    axes = fig.subplots(3, 1, height_ratios=(1, 1, 0.9))
    letters = "abc"
    for k, var in enumerate(rb.inputs[:2]):
        ax = axes[k]
        tri = np.asarray(var.triangles)
        _draw_terms(ax, var.term_names, tri, tri[:, 1].min(),
                    tri[:, 1].max())
        unit = {"deg": "deg"}.get(var.unit, var.unit)
        what = {"D": "distance D", "phi_e": "heading error φ$_e$"}.get(
            var.name, var.name)
        ax.set_xlabel(f"{what} ({unit})")
        ax.set_title(f"({letters[k]}) {what}: {var.n_terms} terms "
                     f"(antecedent reliability {', '.join(sorted(set(var.reliability)))})",
                     fontsize="medium", loc="left", pad=34)
        if var.unit == "deg":
            ax.set_xticks(np.arange(-180, 181, 45))
    ax = axes[2]
    names = list(rb.reliability)
    tris = np.array([rb.reliability[n] for n in names])
    full = {"S": "S (sometimes)", "U": "U (usually)", "A": "A (always)"}
    for k, (name, (a, b, c)) in enumerate(zip(names, tris)):
        color = ("#2ca02c", "#1f77b4", "#d62728")[k % 3]
        xs, ys = _triangle_polyline(a, b, c)
        P = float(gmir(np.array([a, b, c])))
        ax.plot(xs, ys, color=color, linewidth=1.8,
                label=f"{full.get(name, name)} = ({a:g}, {b:g}, {c:g}), "
                      f"P = {P:.3f}")
        ax.axvline(P, color=color, linestyle=":", linewidth=1)
    ax.set_xlim(0, 1.0)
    ax.set_ylim(0, 1.05)
    ax.set_xlabel("probability (dimensionless)")
    ax.set_ylabel("membership μ")
    ax.set_title("(c) reliability terms (dotted: GMIR P, eq. 17)",
                 fontsize="medium", loc="left")
    ax.legend(loc="upper left", fontsize="small")
    ax.grid(True, alpha=0.25)
    fig.suptitle("Fig. 5 — membership functions of the Z-FL rule base "
                 f"({rb.n_rules} rules; {rb.source.split('/')[-1]})")
    return fig


# ------------------------------------------------------------------ Fig. 7
def _arrow(ax, x, y, dx, dy, color, lw=1.2, scale=12):
    ax.annotate("", xy=(x + dx, y + dy), xytext=(x, y),
                arrowprops=dict(arrowstyle="-|>", color=color, lw=lw,
                                mutation_scale=scale), zorder=5)


def scenarios_figure(scenarios=None, real_robot=False):
    """Fig. 7: the reference paths with their start poses.

    Parameters
    ----------
    scenarios : sequence of str
        Default the paper's five, in its order.
    real_robot : bool
        Draw the Sec. V start heading (0 rad) instead of -pi.

    Returns
    -------
    matplotlib.figure.Figure
        One panel per scenario: the reference over [0, T] (arrows: its
        direction of travel every T/6), its point at t = 0 (square) and
        at t = T (triangle), and the robot's start pose (dot, heading
        arrow).
    """
    scenarios = paper_scenarios() if scenarios is None else scenarios
    scs = [make_scenario(s, real_robot=real_robot) for s in scenarios]
    ncols = 3
    nrows = -(-(len(scs) + 1) // ncols)
    fig = Figure(figsize=(12, 4.2 * nrows), layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False).ravel()
    for k, (ax, sc) in enumerate(zip(axes, scs)):
        t = np.linspace(0, sc.T, 1501)
        x, y = sc.reference(t)
        ax.plot(x, y, color="#1f77b4", linewidth=1.8)
        span = max(np.ptp(x), np.ptp(y), 0.5)
        for tk in np.linspace(0, sc.T, 7)[:-1] + sc.T / 12:
            px, py = sc.reference(tk)
            vx, vy = sc.reference_velocity(tk)
            sp = np.hypot(vx, vy)
            if sp > 1e-9:
                L = 0.06 * span
                _arrow(ax, float(px), float(py), L * vx / sp, L * vy / sp,
                       "#1f77b4")
        ax.plot(*sc.reference(0.0), marker="s", color="#1f77b4",
                markerfacecolor="white", markersize=8, linestyle="none")
        ax.plot(*sc.reference(sc.T), marker="^", color="#1f77b4",
                markersize=8, linestyle="none")
        x0, y0, th0 = sc.initial_pose
        ax.plot([x0], [y0], marker="o", color="black", markersize=7,
                linestyle="none")
        L = 0.15 * span
        _arrow(ax, x0, y0, L * np.cos(th0), L * np.sin(th0), "black",
               lw=1.8, scale=16)
        right = x0 > 0.5 * (x.min() + x.max())
        heading = {0.0: "0", -np.pi: "−π", np.pi: "π"}.get(
            float(th0), f"{th0:.2f}")
        ax.annotate(f"start ({x0:g} m, {y0:g} m, {heading} rad)",
                    (x0, y0), xytext=(6 if right else -6, 9),
                    textcoords="offset points",
                    ha="right" if right else "left", va="bottom",
                    fontsize=8, bbox=dict(boxstyle="round,pad=0.2",
                                          fc="white", ec="none", alpha=0.8))
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.grid(True, alpha=0.3)
        speed = sc.reference_speed(t)
        v_text = (f"v$_r$ = {speed.mean():.2f} m/s"
                  if np.ptp(speed) < 1e-6 else
                  f"v$_r$ {speed.min():.2f}–{speed.max():.2f} m/s")
        ax.set_title(f"({'abcde'[k] if k < 5 else k}) {_title(sc.name)}: "
                     f"T = {sc.T:g} s, {v_text}", fontsize="medium")
    legend_ax = axes[len(scs)]
    legend_ax.axis("off")
    handles = [
        legend_ax.plot([], [], color="#1f77b4", lw=1.8,
                       label="reference path (arrows: direction)")[0],
        legend_ax.plot([], [], marker="s", color="#1f77b4",
                       markerfacecolor="white", linestyle="none",
                       label="reference at t = 0")[0],
        legend_ax.plot([], [], marker="^", color="#1f77b4", linestyle="none",
                       label="reference at t = T")[0],
        legend_ax.plot([], [], marker="o", color="black", linestyle="none",
                       label="robot start (arrow: heading)")[0]]
    legend_ax.legend(handles=handles, loc="center", fontsize="medium",
                     frameon=False)
    for ax in axes[len(scs) + 1:]:
        ax.axis("off")
    h = scs[0].h
    fig.suptitle("Fig. 7 — reference scenarios and start poses "
                 f"(h = {h:g} s{', real-robot start heading' if real_robot else ''})")
    return fig


# -------------------------------------------------------------- Figs. 8-12
def _paper_order(names):
    return default_controllers(dict.fromkeys(names))


def paper_tracking_figure(results, title=None, speed="ground"):
    """Figs. 8-12: trajectories, X/Y errors and linear velocity.

    Parameters
    ----------
    results : sequence of RunResult
        Runs of one scenario (the paper: noise-free, one per controller).
    title : str, optional
    speed : {"ground", "command"}, default "ground"
        Bottom panel: the speed the robot achieved (the paper's "achieved
        linear velocity") or the commanded ``v``.

    Returns
    -------
    matplotlib.figure.Figure
        :func:`zfl_analysis.figures.tracking_figure` with the paper's four
        controllers first, under their paper names, and the others drawn
        dash-dotted and labelled "extra".
    """
    results = list(results)
    order = _paper_order(r.controller for r in results)
    results.sort(key=lambda r: order.index(r.controller))
    sc = results[0].scenario
    extras = [c for c in order if is_extra(c)]
    if title is None:
        number = tracking_figure_number(sc.name)
        n = f"Fig. {number} — " if number else ""
        noises = ", ".join(dict.fromkeys(str(r.noise) for r in results))
        title = (f"{n}{_title(sc.name)} trajectory tracking (noise {noises}, "
                 f"h = {sc.h:g} s)")
    fig = _figures.tracking_figure(results, title=title, extras=extras,
                                   names={c: display_name(c) for c in order},
                                   speed=speed)
    fig.axes[-1].set_title("Linear velocity" + (
        " achieved (speed over ground |Δp|/h)" if speed == "ground"
        else " commanded"), fontsize="medium")
    # Z-FL on top, then the paper's order; the extras underneath.
    labels = {}
    for rank, c in enumerate(order):
        labels[display_name(c)] = rank
        labels[display_name(c) + " (extra)"] = rank
    for ax in fig.axes:
        for line in ax.get_lines():
            rank = labels.get(line.get_label())
            if rank is not None:
                line.set_zorder(3.0 - rank / (len(order) + 1))
    return fig


# ------------------------------------------------------------- Figs. 13-15
def _collect(rows, noise, metrics):
    values = defaultdict(list)
    for r in rows:
        if str(r["noise"]) == str(noise) and r["metric"] in metrics:
            values[r["scenario"], r["controller"], r["metric"]].append(
                float(r["value"]))
    return values


def metric_summary_figure(rows, noise="none", controllers=None,
                          scenarios=None, metrics=PAPER_METRICS, title=None):
    """Figs. 13-15: the paper's five metrics per scenario and controller.

    The paper's layout: one panel per scenario, a group of bars per
    controller, one bar per metric in the paper's colours (IAE_xy blue,
    IAE_D orange, MAE_xy yellow, max_D purple, RMSE_D green). Because the
    integral metrics (m·s) are an order of magnitude larger than the
    others (m), each scenario has two panels, one per unit.

    Parameters
    ----------
    rows : iterable of mapping
        Long-form metric rows (e.g. ``metrics.csv``).
    noise : {"none", "low", "high"}
    controllers, scenarios : sequence of str, optional
        Default: those in `rows`, the paper's controllers first.
    metrics : sequence of str
    title : str, optional

    Returns
    -------
    matplotlib.figure.Figure
        Bars: mean over seeds; whiskers (noisy levels): the range over
        seeds (min to max); dots: the individual seeds. Extras: hatched
        bars on a grey band, names marked †.

    Raises
    ------
    ValueError
        If no row has noise level `noise`.
    """
    rows = list(rows)
    values = _collect(rows, noise, set(metrics))
    if not values:
        raise ValueError(f"no metric rows with noise {noise!r}")
    if controllers is None:
        controllers = _paper_order(c for (_, c, _) in values)
    controllers = [c for c in controllers
                   if any(k[1] == c for k in values)]
    if scenarios is None:
        scenarios = [s for s in paper_scenarios() + tuple(
            sorted({k[0] for k in values} - set(paper_scenarios())))
            if any(k[0] == s for k in values)]
    scenarios = [s for s in scenarios if any(k[0] == s for k in values)]
    groups = [[m for m in metrics if UNITS.get(m) == "m·s"],
              [m for m in metrics if UNITS.get(m) != "m·s"]]
    groups = [g for g in groups if g]
    n_seeds = max(len(v) for v in values.values())
    paper = [c for c in controllers if not is_extra(c)]
    extra = [c for c in controllers if is_extra(c)]
    # x positions: paper controllers, a gap, the extras
    xpos = {c: float(i) for i, c in enumerate(paper)}
    xpos.update({c: len(paper) + 0.5 + i for i, c in enumerate(extra)})
    fig = Figure(figsize=(3.3 * len(scenarios) + 1.0, 7.4),
                 layout="constrained")
    axes = fig.subplots(len(groups), len(scenarios), squeeze=False)
    rng = np.random.default_rng(0)
    for j, s in enumerate(scenarios):
        for i, group in enumerate(groups):
            ax = axes[i, j]
            width = 0.8 / len(group)
            if extra:
                lo = xpos[extra[0]] - 0.5
                hi = xpos[extra[-1]] + 0.5
                ax.axvspan(lo, hi, color="0.92", zorder=0, linewidth=0)
            # One bar, one error-bar and one dot artist per panel and
            # metric (not per bar): the same picture, far fewer artists.
            bar_x, bar_h, bar_c, hatched = [], [], [], []
            err_x, err_y, err_lo, err_hi, dot_x, dot_y = [], [], [], [], [], []
            for k, m in enumerate(group):
                for c in controllers:
                    v = values.get((s, c, m))
                    if not v:
                        continue
                    x = xpos[c] + (k - (len(group) - 1) / 2) * width
                    mean = float(np.mean(v))
                    bar_x.append(x)
                    bar_h.append(mean)
                    bar_c.append(METRIC_COLORS.get(m))
                    hatched.append(is_extra(c))
                    if len(v) > 1:
                        err_x.append(x)
                        err_y.append(mean)
                        err_lo.append(max(0.0, mean - min(v)))
                        err_hi.append(max(0.0, max(v) - mean))
                        jitter = (rng.random(len(v)) - 0.5) * width * 0.5
                        dot_x += list(x + jitter)
                        dot_y += list(v)
            bars = ax.bar(bar_x, bar_h, width * 0.95, color=bar_c,
                          linewidth=0, zorder=2)
            for patch, extra_bar in zip(bars, hatched):
                if extra_bar:
                    patch.set_hatch("///")
                    patch.set_edgecolor("white")
            if err_x:
                ax.errorbar(err_x, err_y, yerr=[err_lo, err_hi],
                            color="black", capsize=2, linewidth=0.9,
                            linestyle="none", zorder=4)
                ax.plot(dot_x, dot_y, linestyle="none", marker=".",
                        markersize=2.2, color="black", alpha=0.55, zorder=5)
            ax.set_xticks([xpos[c] for c in controllers],
                          [marked_name(c)
                           for c in controllers],
                          rotation=55, ha="right", fontsize=8,
                          rotation_mode="anchor")
            ax.set_xlim(-0.6, max(xpos.values()) + 0.6)
            ax.grid(True, axis="y", alpha=0.3, zorder=0)
            ax.set_axisbelow(True)
            unit = UNITS.get(group[0], "")
            if j == 0:
                ax.set_ylabel(", ".join(METRIC_LABELS.get(m, m)
                                        for m in group) + f" ({unit})")
            if i == 0:
                ax.set_title(_title(s), fontsize="medium")
    handles = [Patch(color=METRIC_COLORS.get(m), label=METRIC_LABELS.get(m, m)
                     + f" ({UNITS.get(m, '')})") for m in metrics]
    if extra:
        handles.append(Patch(facecolor="0.6", hatch="///", edgecolor="white",
                             label="† extra: not in the paper"))
    fig.legend(handles=handles, loc="outside lower center",
               ncol=len(handles), fontsize="small", frameon=False)
    if title is None:
        number = {"none": 13, "low": 14, "high": 15}.get(str(noise))
        delta = NOISE_LEVELS.get(str(noise))
        spread = (f"\nbars: mean over {n_seeds} seeds, whiskers: min–max, "
                  "dots: the seeds" if n_seeds > 1
                  else "\none deterministic run per controller")
        title = ((f"Fig. {number} — " if number else "")
                 + f"tracking metrics, {_NOISE_TITLES.get(noise, noise)}"
                 + (f" (δ = {delta:g} rad/s)" if delta else "") + spread)
    fig.suptitle(title)
    return fig
