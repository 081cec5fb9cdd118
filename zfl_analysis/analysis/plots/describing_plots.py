"""Figures of the describing-function analysis of a heading loop."""
import math

import control as ct
import numpy as np
from matplotlib.figure import Figure

from ..describing import HeadingLoopAnalysis
from .common import _new_axes

__all__ = ["plot_nyquist_df", "plot_describing_gain",
           "plot_heading_simulation", "describing_function_figure"]


def _prediction(obj):
    return obj.prediction if isinstance(obj, HeadingLoopAnalysis) else obj


def plot_nyquist_df(analysis, ax=None, zoom=4.0):
    """Nyquist curve of the heading loop and the ``-1/N(A)`` locus.

    Drawn by :func:`control.describing_function_plot`, zoomed on the
    phase crossover (the integrator's Nyquist curve is unbounded).

    Parameters
    ----------
    analysis : HeadingLoopAnalysis or DFPrediction
    ax : matplotlib.axes.Axes, optional
    zoom : float, default 4
        Half-width of the view in units of ``|H(j w_180)|``.

    Returns
    -------
    matplotlib.figure.Figure
    """
    pred = _prediction(analysis)
    ax = _new_axes(ax)
    ct.describing_function_plot(pred.response, ax=ax, point_label=None,
                                title="", label=None)
    g = pred.gain
    # every intersection lies on the negative real axis at -|H(j w_180)|
    if pred.cycles:
        stable = any(c.stable for c in pred.cycles)
        ax.plot([-g], [0.0], marker="o", markersize=7, color="#2ca02c",
                markerfacecolor="#2ca02c" if stable else "white",
                linestyle="none", zorder=5)
        text = "\n".join(f"{c.stability}: A = {math.degrees(c.amplitude):.3g}"
                         f"\u00b0, T = {c.period:.3g} s" for c in pred.cycles)
    else:
        text = "no intersection:\nno limit cycle predicted"
    ax.annotate(text, (-g, 0.0), xytext=(8, 10), textcoords="offset points",
                fontsize="x-small", bbox=dict(boxstyle="round", fc="white",
                                              alpha=0.85, lw=0.5))
    ax.set_xlim(-zoom * g, 0.5 * zoom * g)
    ax.set_ylim(-zoom * g * 0.75, zoom * g * 0.75)
    ax.set_xlabel("Re H(j\u03c9) (s)")
    ax.set_ylabel("Im H(j\u03c9) (s)")
    ax.set_title("Nyquist of H and \u22121/N(A)", fontsize="medium")
    handles = [ax.lines[0], ax.lines[-1]] if ax.lines else []
    legend = ax.get_legend()
    if legend is not None:
        legend.remove()
    ax.plot([], [], color="C0", label="H(j\u03c9), heading loop "
            "(dashed: \u03c9 < 0)")
    ax.plot([], [], color="C1", label="\u22121/N(A), fuzzy slice")
    ax.legend(handles=ax.lines[-2:], fontsize="x-small", loc="lower left")
    del handles
    return ax.figure


def plot_describing_gain(analysis, ax=None):
    """``N(A)`` against the critical gain ``1/|H(j w_180)|``.

    For a loop without delay or lag also the *exact* period-2 balance of
    the sampled loop, ``N_s(A) = 4 F(pi^2 A / 8) / (pi A)`` (the held
    command's first harmonic over the heading error's first harmonic),
    which meets the same critical gain exactly where a period-2 orbit
    exists.

    Parameters
    ----------
    analysis : HeadingLoopAnalysis
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    pred = analysis.prediction
    ax = _new_axes(ax)
    A = pred.amplitudes
    ax.plot(np.degrees(A), pred.N, color="C1", linewidth=1.5,
            label="N(A), describing function")
    if analysis.exact is not None:
        a = np.minimum(math.pi ** 2 * A / 8, math.pi)
        Ns = 4 * analysis.nonlinearity(a) / (math.pi * A)
        ax.plot(np.degrees(A), Ns, color="C2", linewidth=1.2,
                linestyle="--", label="N_s(A), exact period-2 balance")
    crit = 1.0 / pred.gain
    ax.axhline(crit, color="k", linewidth=1.0, linestyle=":",
               label=f"1/|H(j\u03c9\u2081\u2088\u2080)| = {crit:.3g} 1/s")
    for c in pred.cycles:
        ax.plot([math.degrees(c.amplitude)], [crit], marker="o",
                color="#2ca02c" if c.stable else "#d62728",
                markerfacecolor="#2ca02c" if c.stable else "white",
                linestyle="none", markersize=7, zorder=5)
    for c in analysis.exact or []:
        ax.plot([math.degrees(c.amplitude)], [crit], marker="s",
                color="C2", markerfacecolor="C2" if c.stable else "white",
                linestyle="none", markersize=6, zorder=6)
    ax.set_xscale("log")
    ax.set_xlabel("amplitude A of \u03c6_e, first harmonic (deg)")
    ax.set_ylabel("gain (1/s)")
    top = max(float(np.nanmax(pred.N)), crit) * 1.25
    ax.set_ylim(0, top)
    ax.grid(True, alpha=0.3, which="both")
    ax.legend(fontsize="x-small")
    ax.set_title("Describing function vs critical gain", fontsize="medium")
    return ax.figure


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
        label = (f"from {math.degrees(p0):.3g}\u00b0: "
                 + ("settles" if cyc.kind == "equilibrium" else
                    f"{cyc.kind}, A = {math.degrees(cyc.amplitude):.3g}\u00b0,"
                    f" T = {cyc.period:.3g} s"))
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
                label="mean \u00b1 A predicted (describing function)")
    ax.set_xlabel(f"t (s), last {n_show} samples (h = {h:g} s)")
    ax.set_ylabel("\u03c6_e (deg)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="x-small", loc="upper right")
    ax.set_title("Sampled heading loop, simulated", fontsize="medium")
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
    ax.legend(fontsize="x-small", loc="upper right")
    ax.set_title("Sampled heading loop, simulated: every start settles",
                 fontsize="medium")
    return ax.figure


def wrap_display(phi):
    """Continuous heading error shifted by whole turns so it starts in (-pi, pi]."""
    phi = np.asarray(phi, dtype=float)
    return phi - 2 * math.pi * np.round(phi[0] / (2 * math.pi))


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
        fig = Figure(figsize=(16, 4.3 * len(analyses)), layout="constrained")
    axes = fig.subplots(len(analyses), 3, squeeze=False)
    for row, an in zip(axes, analyses):
        plot_nyquist_df(an, ax=row[0])
        plot_describing_gain(an, ax=row[1])
        plot_heading_simulation(an, ax=row[2])
        row[0].set_title(f"{an.nonlinearity.name}\nNyquist of H and "
                         "\u22121/N(A)", fontsize="medium")
    if title is None:
        lp = analyses[0].loop
        title = (f"Heading loop, h = {lp.h:g} s, computation delay "
                 f"{lp.delay} sample(s)"
                 + (f", actuator lag {lp.lag:g} s" if lp.lag else ""))
    fig.suptitle(title)
    return fig
