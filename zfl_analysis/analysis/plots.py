"""Figures of the analysis: control surfaces and describing functions.

Every function only draws what :mod:`.surfaces` and :mod:`.describing`
computed. Axes-level functions take ``ax=`` (a new figure is made when it
is omitted) and return the matplotlib :class:`~matplotlib.figure.Figure`;
the ``*_figure`` functions lay out several panels. Figures are built with
the object API (no ``pyplot``), so they work headless.

>>> import zfl_analysis as zfl
>>> from zfl_analysis.analysis import plots
>>> s = zfl.analysis.control_surface("zfl")
>>> fig = plots.plot_surface_heatmap(s)
>>> fig.savefig("omega.png")                              # doctest: +SKIP
"""
import math

import control as ct
import numpy as np
from matplotlib.colors import TwoSlopeNorm
from matplotlib.figure import Figure

from .describing import HeadingLoopAnalysis
from .surfaces import OUTPUT_UNITS, as_fuzzy_map

__all__ = ["plot_surface_3d", "plot_surface_heatmap", "plot_slices",
           "surface_figure", "reliability_figure", "plot_nyquist_df",
           "plot_describing_gain", "plot_heading_simulation",
           "describing_function_figure", "output_label"]

_SYMBOLS = {"omega": "\u03c9", "v": "v"}
_PHI_LABEL = "heading error \u03c6_e (deg)"
_D_LABEL = "distance D (m)"


def output_label(output, difference=False):
    """Axis label of a map output with its unit, e.g. ``"ω (rad/s)"``."""
    sym = _SYMBOLS.get(output, output)
    unit = OUTPUT_UNITS.get(output, "")
    return (f"\u0394{sym}" if difference else sym) + (f" ({unit})" if unit
                                                      else "")


def _new_axes(ax, projection=None, size=(6.4, 4.4)):
    if ax is not None:
        return ax
    fig = Figure(figsize=size, layout="constrained")
    return fig.add_subplot(projection=projection)


def _title(surface):
    what = "difference" if surface.kind == "difference" else "surface"
    return f"{surface.name}: {_SYMBOLS.get(surface.output, surface.output)} {what}"


def _norm_cmap(surface, cmap):
    if surface.kind == "difference":
        m = float(np.max(np.abs(surface.values))) or 1.0
        return TwoSlopeNorm(0.0, -m, m), cmap or "RdBu_r"
    return None, cmap or "viridis"


# ------------------------------------------------------------ surfaces
def plot_surface_3d(surface, ax=None, cmap=None, title=True):
    """A control surface as a 3-D surface over (phi_e [deg], D [m]).

    Parameters
    ----------
    surface : ControlSurface
    ax : mpl_toolkits.mplot3d.Axes3D, optional
        A 3-D axes (``fig.add_subplot(projection="3d")``).
    cmap : str, optional
    title : bool or str, default True

    Returns
    -------
    matplotlib.figure.Figure
    """
    ax = _new_axes(ax, projection="3d")
    P, Dg = np.meshgrid(surface.phi_e_deg, surface.D)
    norm, cmap = _norm_cmap(surface, cmap)
    ax.plot_surface(P, Dg, surface.values, cmap=cmap, norm=norm,
                    rstride=1, cstride=2, linewidth=0, antialiased=True)
    ax.set_xlabel(_PHI_LABEL, fontsize="small")
    ax.set_ylabel(_D_LABEL, fontsize="small")
    ax.set_zlabel(output_label(surface.output,
                               surface.kind == "difference"),
                  fontsize="small")
    ax.view_init(elev=28, azim=-60)
    if title:
        ax.set_title(title if isinstance(title, str) else _title(surface),
                     fontsize="medium")
    return ax.figure


def plot_surface_heatmap(surface, ax=None, contours=True, levels=None,
                         cmap=None, colorbar=True, title=True,
                         D_scale="sqrt"):
    """A control surface as a heat map with labelled contour lines.

    Parameters
    ----------
    surface : ControlSurface
    ax : matplotlib.axes.Axes, optional
    contours : bool, default True
    levels : int or sequence, optional
        Contour levels (default 11 for a surface, 9 for a difference).
    cmap : str, optional
        Default "viridis"; "RdBu_r" centred on 0 for a difference.
    colorbar : bool, default True
    title : bool or str, default True
    D_scale : {"sqrt", "linear"}, default "sqrt"
        The D cores crowd near 0 (0, 0.05, 0.1, 0.2 m); a square-root
        axis spreads them.

    Returns
    -------
    matplotlib.figure.Figure
    """
    ax = _new_axes(ax)
    norm, cmap = _norm_cmap(surface, cmap)
    mesh = ax.pcolormesh(surface.phi_e_deg, surface.D, surface.values,
                         shading="nearest", cmap=cmap, norm=norm,
                         rasterized=True)
    if contours and np.ptp(surface.values) > 0:
        if levels is None:
            # Never at a plateau's exact value (a saturated output, a
            # consequent level, or 0 of a difference): such a contour
            # traces rounding noise. Half-step offsets of 12 intervals miss
            # every quarter of the range; a difference gets +-1/8..7/8.
            lo, hi = surface.values.min(), surface.values.max()
            if surface.kind == "difference":
                m = max(abs(lo), abs(hi))
                half = m * np.array([1, 3, 5, 7]) / 8
                levels = np.concatenate([-half[::-1], half])
            else:
                levels = lo + (np.arange(12) + 0.5) * (hi - lo) / 12
        cs = ax.contour(surface.phi_e_deg, surface.D, surface.values,
                        levels=levels, colors="k", linewidths=0.6)
        ax.clabel(cs, fontsize=6, fmt="%.3g")
    if D_scale == "sqrt":
        ax.set_yscale("function", functions=(
            lambda d: np.sqrt(np.maximum(d, 0)), lambda r: r ** 2))
        ticks = [t for t in (0, 0.05, 0.1, 0.2, 0.4, 0.8, 1.2, 1.8, 2.5)
                 if surface.D[0] <= t <= surface.D[-1]]
        ax.set_yticks(ticks, [f"{t:g}" for t in ticks])
    ax.set_xlabel(_PHI_LABEL)
    ax.set_ylabel(_D_LABEL)
    ax.set_xlim(surface.phi_e_deg[0], surface.phi_e_deg[-1])
    if colorbar:
        ax.figure.colorbar(mesh, ax=ax, label=output_label(
            surface.output, surface.kind == "difference"))
    if title:
        ax.set_title(title if isinstance(title, str) else _title(surface),
                     fontsize="medium")
    return ax.figure


def plot_slices(maps, D=(0.1, 0.15), output="omega", phi_e_deg=(-25, 25),
                ax=None, n=1001, **map_options):
    """Slices ``output(phi_e)`` of one or more maps at fixed distances.

    The clearest view of terraces: type-1 is piecewise linear between the
    cores, Z-FL flat at the cores (at a D core) and steep in between.

    Parameters
    ----------
    maps : str, FuzzyMap or sequence of them
    D : sequence of float, default (0.1, 0.15)
        Distances, m (a D core and a mid-cell by default).
    output : {"omega", "v"}, default "omega"
    phi_e_deg : (float, float), default (-25, 25)
        Range, deg.
    ax : matplotlib.axes.Axes, optional
    n : int, default 1001
        Points per slice.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if isinstance(maps, (str,)) or hasattr(maps, "rule_base"):
        maps = [maps]
    ax = _new_axes(ax)
    phi = np.radians(np.linspace(*phi_e_deg, n))
    styles = ("-", "--", ":", "-.")
    colors = ("#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd")
    cores = None
    for k, m in enumerate(maps):
        fmap = as_fuzzy_map(m, **map_options)
        col = fmap.output_names.index(output)
        for j, d in enumerate(np.atleast_1d(D)):
            y = fmap(np.column_stack([np.full(n, d), phi]))[:, col]
            ax.plot(np.degrees(phi), y, color=colors[k % len(colors)],
                    linestyle=styles[j % len(styles)], linewidth=1.3,
                    label=f"{fmap.name}, D = {d:g} m")
        if cores is None:
            var = fmap.rule_base.inputs[fmap.input_names.index("phi_e")]
            cores = [c for c in var.cores
                     if phi_e_deg[0] <= c <= phi_e_deg[1]]
    for c in cores or []:
        ax.axvline(c, color="0.75", linewidth=0.7, zorder=0)
    ax.set_xlabel(_PHI_LABEL + "; grey: rule cores")
    ax.set_ylabel(output_label(output))
    ax.set_xlim(*phi_e_deg)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    return ax.figure


def surface_figure(surface, vs=None, fig=None):
    """3-D view and heat map of a surface; with `vs`, also its difference.

    Parameters
    ----------
    surface : ControlSurface
    vs : ControlSurface, optional
        A second surface on the same grid: adds its heat map and the
        difference ``surface - vs``.
    fig : matplotlib.figure.Figure, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    from .surfaces import surface_difference

    rows = 1 if vs is None else 2
    if fig is None:
        fig = Figure(figsize=(12, 4.6 * rows), layout="constrained")
    ax3 = fig.add_subplot(rows, 2, 1, projection="3d")
    plot_surface_3d(surface, ax=ax3)
    plot_surface_heatmap(surface, ax=fig.add_subplot(rows, 2, 2))
    if vs is not None:
        plot_surface_heatmap(vs, ax=fig.add_subplot(rows, 2, 3))
        plot_surface_heatmap(surface_difference(surface, vs),
                             ax=fig.add_subplot(rows, 2, 4))
    fig.suptitle(f"Control surface {output_label(surface.output)}: "
                 f"{surface.name}" + (f" vs {vs.name}" if vs is not None
                                      else ""))
    return fig


def reliability_figure(effect, fig=None):
    """Base, modified and difference heat maps of a reliability change.

    Parameters
    ----------
    effect : ReliabilityEffect
    fig : matplotlib.figure.Figure, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    if fig is None:
        fig = Figure(figsize=(15, 4.4), layout="constrained")
    axes = fig.subplots(1, 3)
    lo = min(effect.base.values.min(), effect.modified.values.min())
    hi = max(effect.base.values.max(), effect.modified.values.max())
    for ax, s, t in ((axes[0], effect.base, "all reliabilities U"),
                     (axes[1], effect.modified, "modified reliabilities"),
                     (axes[2], effect.difference, "modified - base")):
        plot_surface_heatmap(s, ax=ax, title=t)
        if s.kind != "difference":
            for coll in ax.collections[:1]:
                coll.set_clim(lo, hi)
    changes = {**{i: r for i, r in effect.consequent.items()},
               **{i: r for i, r in effect.antecedent.items()}}
    kinds = (["consequent"] if effect.consequent else []) + (
        ["antecedent"] if effect.antecedent else [])
    rel = ", ".join(sorted(set(changes.values())))
    fig.suptitle(f"Z-FL {output_label(effect.base.output)}: {len(changes)} "
                 f"rule(s) with {' and '.join(kinds)} reliability {rel}")
    return fig


# ---------------------------------------------------- describing function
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
        key = [a for a in analysis.attractors if a.kind == cyc.kind and
               a.samples == cyc.samples and abs(a.amplitude - cyc.amplitude)
               <= 1e-3 * max(a.amplitude, 1e-9) + 1e-9 and
               (cyc.kind != "equilibrium" or abs(a.mean - cyc.mean) < 1e-4)]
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
