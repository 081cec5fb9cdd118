"""Figures of the describing-function analysis of a heading loop."""
import math

import control as ct
import numpy as np

from ...plotstyle import TWO_COLUMN, new_figure, styled
from ..describing import HeadingLoopAnalysis
from .common import _new_axes

__all__ = ["plot_nyquist_df", "plot_describing_gain",
           "plot_heading_simulation", "describing_function_figure"]


def _prediction(obj):
    return obj.prediction if isinstance(obj, HeadingLoopAnalysis) else obj


_BRANCH_STYLE = {"crest": ("C1", "-"), "straddle": ("C4", "-"),
                 "averaged": ("C1", "-"), "continuous": ("0.45", "--")}


_LOCKED_COLORS = ("C2", "C5", "C6", "C8", "C9")


def _branch_label(pred, branch):
    if pred.method == "continuous":
        return "N(A), describing function"
    nl = branch.nonlinearity
    if branch.pattern == "locked":
        return (f"N_d(A), sampled DF, locked to {nl.n_samples} samples, "
                f"\u03c8 = {math.degrees(nl.phase):.3g}\u00b0")
    return f"N_d(A), sampled DF, {branch.pattern} samples"


def _branch_style(pred, branch):
    if pred.method == "continuous":
        return _BRANCH_STYLE["continuous"]
    if branch.pattern == "locked":
        k = [b for b in pred.branches if b.pattern == "locked"].index(branch)
        return _LOCKED_COLORS[k % len(_LOCKED_COLORS)], "-"
    return _BRANCH_STYLE.get(branch.pattern, ("C1", "-"))


@styled
def plot_nyquist_df(analysis, ax=None, zoom=3.0):
    """Nyquist curve of the heading loop and the ``-1/N(A)`` loci.

    Drawn by :func:`control.describing_function_plot` on the loop
    normalised to unit gain at the phase crossover (as the prediction
    searched it): ``H(j omega) / g`` against ``-1 / (g N(A))``, one locus
    per sampling pattern, zoomed on the crossover (the integrator's
    Nyquist curve is unbounded).

    Parameters
    ----------
    analysis : HeadingLoopAnalysis or DFPrediction
    ax : matplotlib.axes.Axes, optional
    zoom : float, default 3
        Half-width of the view, in units of the normalised gain.

    Returns
    -------
    matplotlib.figure.Figure
    """
    pred = _prediction(analysis)
    ax = _new_axes(ax)
    first = pred.branches[0]
    ct.describing_function_plot(first.response, ax=ax, point_label=None,
                                title="", label=None)
    legend = ax.get_legend()
    if legend is not None:
        legend.remove()
    handles = [ax.plot([], [], color="C0", label="H(jω) / g, heading "
                       "loop (dashed: ω < 0)")[0]]
    for b in pred.branches:
        color, style = _branch_style(pred, b)
        if pred.method == "continuous":
            color, style = "C1", "-"
        with np.errstate(divide="ignore", invalid="ignore"):
            locus = np.asarray(b.response.N_vals)
        ok = np.isfinite(locus)
        handles.append(ax.plot(locus.real[ok], locus.imag[ok], color=color,
                               linestyle=style, linewidth=1.6,
                               label="−1/(g N), " + _branch_label(pred, b)
                               .split(", ", 1)[-1])[0])
    lines = []
    for c in pred.cycles:
        x = -1.0 / abs(complex(pred.gain * _n_at(pred, c)))
        ax.plot([x], [0.0], marker="o", markersize=7, linestyle="none",
                color="#2ca02c" if c.stable else "#d62728",
                markerfacecolor="#2ca02c" if c.stable else "white",
                zorder=6 if c.stable else 5)
        lines.append(f"{c.stability}"
                     + (f" [{c.pattern}]" if c.pattern else "")
                     + f": A = {math.degrees(c.amplitude):.3g}°, "
                     f"T = {c.period:.3g} s")
    text = "\n".join(lines) or "no intersection:\nno limit cycle predicted"
    ax.annotate(text, (0.03, 0.97), xycoords="axes fraction", va="top", bbox=dict(boxstyle="round", fc="white",
                                              alpha=0.85, lw=0.5))
    ax.set_xlim(-zoom, 0.5 * zoom)
    ax.set_ylim(-0.75 * zoom, 0.75 * zoom)
    ax.set_xlabel("Re H(jω) / g")
    ax.set_ylabel("Im H(jω) / g")
    ax.set_title(f"Nyquist of H and −1/N(A), g = {pred.gain:.3g} s")
    ax.legend(handles=handles, loc="lower left")
    return ax.figure


def _n_at(pred, cycle):
    """The describing function python-control balanced for `cycle`."""
    for b in pred.branches:
        if pred.method == "continuous" or b.pattern == cycle.pattern:
            return complex(np.ravel(ct.describing_function(
                b.nonlinearity, [cycle.amplitude]))[0])
    raise ValueError(f"no branch for pattern {cycle.pattern!r}")


@styled
def plot_describing_gain(analysis, ax=None):
    """Loop gain ``g N(A)`` of every branch against the critical value 1.

    A cycle exists where a branch crosses 1 (stable, by the exact orbit's
    multipliers, or by Loeb's criterion where it falls through 1). With a
    sampled prediction the classical describing function of the same
    loop (``|H(j w_180)| N(A)``) is drawn dashed for reference: it is
    what misses the sampled cycles near the Nyquist frequency.

    Parameters
    ----------
    analysis : HeadingLoopAnalysis or DFPrediction
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    pred = _prediction(analysis)
    ax = _new_axes(ax)
    A = np.degrees(pred.amplitudes)
    preds = [pred]
    classical = getattr(analysis, "classical", None)
    if classical is not None:
        preds.append(classical)
    top = 1.0
    for p in preds:
        for b in p.branches:
            color, style = _branch_style(p, b)
            if p is pred and p.method == "continuous":
                color, style = "C1", "-"
            y = b.N * p.gain
            top = max(top, float(np.nanmax(y)))
            ax.plot(A, y, color=color, linestyle=style, linewidth=1.4,
                    label=_branch_label(p, b) + (" (reference)" if p is not
                                                 pred else ""))
    ax.axhline(1.0, color="k", linewidth=1.0, linestyle=":",
               label="critical: N(A) g = 1")
    for c in pred.cycles:
        ax.plot([math.degrees(c.amplitude)], [1.0], marker="o",
                color="#2ca02c" if c.stable else "#d62728",
                markerfacecolor="#2ca02c" if c.stable else "white",
                linestyle="none", markersize=7, zorder=6 if c.stable else 5)
    ax.set_xscale("log")
    ax.set_xlabel("amplitude A of φ_e (deg)")
    ax.set_ylabel("loop gain N(A) g at the phase crossover")
    if top > 8.0:
        # a steep slice (h = 1 s): log scale keeps the crossing at 1 and
        # the peak both in view
        ax.set_yscale("log")
        ax.set_ylim(1e-2, top * 1.5)
    else:
        ax.set_ylim(0, top * 1.15)
    ax.grid(True, alpha=0.3, which="both")
    ax.legend()
    ax.set_title("Describing function vs critical gain")
    return ax.figure


@styled
def plot_heading_simulation(analysis, ax=None, periods=6):
    """The simulated heading loop from every distinct outcome's start.

    Shows the last few periods of ``phi_e(t)`` (continuous line) and its
    samples (dots) for one simulation per attractor, with the predicted
    first-harmonic amplitude of each stable cycle as dashed lines.

    Parameters
    ----------
    analysis : HeadingLoopAnalysis
    ax : matplotlib.axes.Axes, optional
    periods : int, default 6
        Periods of the longest cycle shown.

    Returns
    -------
    matplotlib.figure.Figure
    """
    ax = _new_axes(ax)
    h = analysis.loop.h
    if not any(c.sustained for c in analysis.attractors):
        return _plot_transients(analysis, ax)
    longest = max([c.samples or 2 for c in analysis.attractors] + [2])
    n_show = max(periods * longest, 8)
    shown, centre = [], None
    colors = ("C0", "C3", "C4", "C5", "C6", "C8")
    for p0, resp, cyc in analysis.simulations:
        if any(cyc is a for a in shown):
            continue
        key = [a for a in analysis.attractors if cyc.same_outcome(a)]
        if not key or any(key[0] is s for s in shown):
            continue
        shown.append(key[0])
        color = colors[(len(shown) - 1) % len(colors)]
        t0 = resp.t_k[-n_show]
        sel = resp.t >= t0
        phi = resp.phi_e[sel]
        # show the continuous heading error in its principal range where
        # the samples are wrapped (same offset for the whole window)
        shift = 2 * math.pi * np.round((phi[0] - resp.phi_k[-n_show]) /
                                       (2 * math.pi))
        measure = (analysis.prediction.cycles[0].measure
                   if analysis.prediction.cycles else "sampled")
        label = (f"from {math.degrees(p0):.3g}\u00b0: "
                 + ("settles" if cyc.kind == "equilibrium" else
                    f"{cyc.kind}, A = "
                    f"{math.degrees(cyc.amplitude_of(measure)):.3g}\u00b0 "
                    f"({'samples' if measure == 'sampled' else 'continuous'}"
                    f"), T = {cyc.period:.3g} s"))
        ax.plot(resp.t[sel] - t0, np.degrees(phi - shift), color=color,
                linewidth=1.0, label=label)
        if cyc.sustained and centre is None:
            centre = float(np.degrees(np.mean(phi - shift)))
        ax.plot(resp.t_k[-n_show:] - t0, np.degrees(resp.phi_k[-n_show:]),
                marker=".", linestyle="none", color=color, markersize=5)
    # predicted amplitudes about the simulated cycle's mean (a neutral
    # orbit may sit anywhere in its offset family)
    if centre is None:
        centre = math.degrees(analysis.nonlinearity.phi0)
    for c in analysis.prediction.stable_cycles:
        for sgn in (1, -1):
            ax.axhline(centre + sgn * math.degrees(c.amplitude),
                       color="#2ca02c", linestyle="--", linewidth=0.9)
    if analysis.prediction.stable_cycles:
        ax.plot([], [], color="#2ca02c", linestyle="--",
                label="mean \u00b1 A predicted ("
                + analysis.prediction.source + ")")
    ax.set_xlabel(f"t (s), last {n_show} samples (h = {h:g} s)")
    ax.set_ylabel("\u03c6_e (deg)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right")
    ax.set_title("Sampled heading loop, simulated")
    return ax.figure


def _plot_transients(analysis, ax, n_show=40):
    """Every simulation from t = 0 (when all of them settle)."""
    h = analysis.loop.h
    for k, (p0, resp, cyc) in enumerate(analysis.simulations):
        n = min(n_show, resp.phi_k.size)
        sel = resp.t <= resp.t_k[n - 1]
        ax.plot(resp.t[sel], np.degrees(wrap_display(resp.phi_e[sel])),
                linewidth=1.0, color=f"C{k % 10}",
                label=f"from {math.degrees(p0):.3g}\u00b0: settles at "
                f"{math.degrees(cyc.mean):.2g}\u00b0")
        ax.plot(resp.t_k[:n], np.degrees(resp.phi_k[:n]), marker=".",
                linestyle="none", color=f"C{k % 10}", markersize=4)
    ax.set_xlabel(f"t (s), first {n_show} samples (h = {h:g} s)")
    ax.set_ylabel("\u03c6_e (deg)")
    ax.set_yscale("symlog", linthresh=1.0)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right")
    ax.set_title("Sampled heading loop, simulated: every start settles")
    return ax.figure


def wrap_display(phi):
    """Continuous heading error shifted by whole turns so it starts in (-pi, pi]."""
    phi = np.asarray(phi, dtype=float)
    return phi - 2 * math.pi * np.round(phi[0] / (2 * math.pi))


@styled
def describing_function_figure(analyses, fig=None, title=None):
    """One row per analysis: Nyquist/DF plot, N(A) and the simulation.

    Parameters
    ----------
    analyses : HeadingLoopAnalysis or sequence of them
    fig : matplotlib.figure.Figure, optional
    title : str, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    if isinstance(analyses, HeadingLoopAnalysis):
        analyses = [analyses]
    analyses = list(analyses)
    if not analyses:
        raise ValueError("need at least one analysis to plot")
    if fig is None:
        fig = new_figure(2.5 * len(analyses) + 0.4, TWO_COLUMN)
    axes = fig.subplots(len(analyses), 3, squeeze=False)
    for row, an in zip(axes, analyses):
        plot_nyquist_df(an, ax=row[0])
        plot_describing_gain(an, ax=row[1])
        plot_heading_simulation(an, ax=row[2])
        row[0].set_title(f"{an.nonlinearity.name}\nNyquist of H and "
                         f"\u22121/N(A), g = {an.prediction.gain:.3g} s")
    if title is None:
        lp = analyses[0].loop
        title = (f"Heading loop, h = {lp.h:g} s, computation delay "
                 f"{lp.delay} sample(s)"
                 + (f", actuator lag {lp.lag:g} s" if lp.lag else ""))
    fig.suptitle(title)
    return fig
