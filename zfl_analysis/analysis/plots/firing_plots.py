"""Figures of rule activations: a run on the rule grid, one observation's rules.

Both only draw what :mod:`~zfl_analysis.analysis.firing` computed
(:func:`~zfl_analysis.analysis.activation_grid`,
:func:`~zfl_analysis.analysis.rule_view`).
"""
import numpy as np
from matplotlib.figure import Figure

from ..firing import activation_grid, rule_view
from .common import _new_axes, output_label

__all__ = ["plot_firing_heatmap", "ruleview_figure"]

_STATISTIC_LABELS = {"mean": "mean activation over the run",
                     "max": "largest activation over the run",
                     "share": "share of steps as the most active rule"}
_KIND_LABELS = {"weights": "normalised weight", "strengths":
                "firing strength", "intervals": "upper firing strength"}


def plot_firing_heatmap(result, statistic="mean", ax=None, cmap="magma_r",
                        annotate=True, colorbar=True, title=True, loop=None):
    """A run's rule activations on the rule table (Table 1's grid).

    Parameters
    ----------
    result : RunResult, RuleFiring or ActivationGrid
        A run of ``zfl.run(..., record_firing=True)``, its activations, or
        their :func:`~zfl_analysis.analysis.activation_grid`.
    statistic : {"mean", "max", "share"}, default "mean"
        Per rule: the mean or largest activation over the run, or the
        share of steps at which it is the most active rule (ignored for an
        ActivationGrid).
    ax : matplotlib.axes.Axes, optional
    cmap : str, default "magma_r"
    annotate : bool, default True
        Write the value in every cell of at least 0.005.
    colorbar, title : bool (title: or str), default True
    loop : {"v", "omega"}, optional
        FL-PID: which loop's gain scheduler.

    Returns
    -------
    matplotlib.figure.Figure
        Rows: the terms of the first input (``D``, nearest at the bottom);
        columns: those of the second (``phi_e``).

    Examples
    --------
    >>> import zfl_analysis as zfl
    >>> res = zfl.run("zfl", "circle", record_firing=True)
    >>> fig = zfl.analysis.plot_firing_heatmap(res, "share")
    >>> fig.savefig("rules.png")                          # doctest: +SKIP
    """
    grid = (result if hasattr(result, "statistic")
            else activation_grid(result, statistic, loop=loop))
    ax = _new_axes(ax, size=(9.0, 4.4))
    v = grid.values
    mesh = ax.imshow(v, origin="lower", aspect="auto", cmap=cmap,
                     vmin=0.0, vmax=max(float(np.nanmax(v)), 1e-12),
                     interpolation="nearest")
    rows, cols = grid.terms
    ax.set_xticks(range(len(cols)), cols, rotation=90, fontsize="small")
    ax.set_yticks(range(len(rows)), rows, fontsize="small")
    ax.set_xlabel(f"{grid.input_names[1]} term")
    ax.set_ylabel(f"{grid.input_names[0]} term")
    if annotate:
        top = float(np.nanmax(v)) or 1.0
        for (a, b), value in np.ndenumerate(v):
            if np.isfinite(value) and value >= 0.005:
                ax.text(b, a, f"{value:.2f}".lstrip("0"), ha="center",
                        va="center", fontsize=6,
                        color="white" if value > 0.55 * top else "black")
    if colorbar:
        ax.figure.colorbar(mesh, ax=ax, label=(
            _STATISTIC_LABELS[grid.statistic] if grid.statistic == "share"
            else f"{grid.statistic} {_KIND_LABELS[grid.kind]}"))
    if title:
        ax.set_title(title if isinstance(title, str) else
                     "rule activations" + (f" ({loop} loop)" if loop else "")
                     + f": {_STATISTIC_LABELS[grid.statistic]}",
                     fontsize="medium")
    return ax.figure


def _axis_label(name, unit):
    return f"{name} ({unit})" if unit else name


def _activation_text(firing, i):
    if firing.kind == "intervals":
        return f"[{firing.lower[i]:.3f}, {firing.upper[i]:.3f}]"
    return f"{firing.values[i]:.3f}"


def ruleview_figure(fmap, x=None, top=6, fig=None, view=None):
    """The rules behind one command, as MATLAB's ``ruleview`` shows them.

    One row per rule shown (the most active first): its antecedent term of
    each input with the observation (red line) and the term's grade
    (shaded up to it), and its consequent term of each output, shaded by
    the rule's activation, with the crisp consequent marked; the last row
    aggregates: every rule's crisp consequent as a stem as high as its
    share of the activations, and the map's command (red) with how it
    follows from them. Type 2 draws the lower MFs dashed. Z-FL's weights
    come from alpha-cut distances, not from the grades shown (these are
    the restrictions' membership, for orientation).

    Parameters
    ----------
    fmap : FuzzyMap
    x : array_like, shape (m,)
        The observation in signal units (``D`` m, ``phi_e`` rad).
    top : int, default 6
        Rules shown.
    fig : matplotlib.figure.Figure, optional
        Drawn into (a new figure when omitted).
    view : RuleView, optional
        A computed :func:`~zfl_analysis.analysis.rule_view` (then `fmap`
        and `x` may be None).

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import zfl_analysis as zfl
    >>> fig = zfl.analysis.ruleview_figure(zfl.fuzzy_map("zfl"), [0.3, 0.4])
    >>> fig.savefig("ruleview.png")                       # doctest: +SKIP
    """
    view = view or rule_view(fmap, x, top=top)
    f = view.firing
    k, m, p = len(view.rules), len(view.input_names), len(view.output_names)
    if fig is None:
        fig = Figure(figsize=(2.6 * (m + p), 0.9 * (k + 1) + 1.2),
                     layout="constrained")
    axes = fig.subplots(k + 1, m + p, sharex="col", squeeze=False)
    lows = [min(t[:, 0].min() for t in [view.antecedent_triangles[:, j]])
            for j in range(m)]
    his = [max(t[:, 2].max() for t in [view.antecedent_triangles[:, j]])
           for j in range(m)]
    shares = f.values / f.values.sum()
    crisp = f.consequents
    for r, i in enumerate(view.rules):
        for j in range(m):
            ax = axes[r, j]
            tri = view.antecedent_triangles[r, j]
            g = view.grades[r, j]
            ax.plot(tri, [0, 1, 0], color="0.3", lw=0.8)
            if view.lower_triangles is not None:
                h = view.lower_height
                ax.plot(view.lower_triangles[r, j], [0, h, 0], color="0.3",
                        lw=0.8, ls="--")
            ys = np.linspace(tri[0], tri[2], 50)
            mu = np.interp(ys, tri, [0, 1, 0]) if tri[2] > tri[0] else \
                np.ones_like(ys)
            ax.fill_between(ys, np.minimum(mu, g), color="tab:blue",
                            alpha=0.5, lw=0)
            ax.axvline(view.observation_rb[j], color="tab:red", lw=0.9)
            ax.text(0.02, 0.92, f"{view.input_names[j]} = {f.rules[i][j]}  "
                    f"\u03bc = {g:.2f}", transform=ax.transAxes, va="top",
                    fontsize=6.5)
        for o in range(p):
            ax = axes[r, m + o]
            tri = view.consequent_triangles[r, o]
            ax.plot(tri, [0, 1, 0], color="0.3", lw=0.8)
            ax.fill(tri, [0, 1, 0], color="tab:green",
                    alpha=0.15 + 0.7 * float(shares[i] / shares.max()),
                    lw=0)
            if crisp is not None:
                ax.axvline(crisp[i, o], color="tab:green", lw=0.9, ls="--")
            ax.text(0.02, 0.92, f"{view.output_names[o]} = "
                    f"{f.consequent_terms[i][o]}", transform=ax.transAxes,
                    va="top", fontsize=6.5)
        axes[r, -1].text(1.03, 0.5, f"rule {f.rules[i]}\n"
                         f"{_activation_text(f, i)}",
                         transform=axes[r, -1].transAxes, va="center",
                         fontsize=6.5)
    last = k
    for j in range(m):
        ax = axes[last, j]
        ax.axvline(view.observation_rb[j], color="tab:red", lw=1.2)
        ax.set_xlim(lows[j], his[j])
        ax.set_yticks([])
        ax.set_xlabel(_axis_label(view.input_names[j], view.input_units[j]),
                      fontsize="small")
        ax.text(0.02, 0.9, f"observation {view.observation_rb[j]:.4g}",
                transform=ax.transAxes, va="top", fontsize=6.5)
    for o in range(p):
        ax = axes[last, m + o]
        for tri in view.output_triangles[o]:
            ax.plot(tri, [0, 1, 0], color="0.8", lw=0.6)
        if crisp is not None:
            order = np.argsort(crisp[:, o])
            c = crisp[order, o]
            uniq, inverse = np.unique(c, return_inverse=True)
            heights = np.bincount(inverse, weights=shares[order])
            ax.vlines(uniq, 0, heights, color="tab:green", lw=2.5)
        ax.axvline(view.output[o], color="tab:red", lw=1.5)
        ax.text(0.02, 0.9, f"command {view.output[o]:.4g}"
                + (f"\n= {view.aggregation[o]}" if view.aggregation else ""),
                transform=ax.transAxes, va="top", fontsize=6.5)
        ax.set_xlabel(output_label(view.output_names[o]), fontsize="small")
    for ax in axes.ravel():
        ax.set_ylim(0, 1.08)
        ax.tick_params(labelsize=6)
        ax.set_yticks([])
    kind = {"weights": "normalised weight", "strengths": "firing strength",
            "intervals": "firing interval"}[f.kind]
    units = {"deg": "rad"}          # the signal of a deg input is in rad
    fig.suptitle(f"{view.map_name}: the {k} most active rules at "
                 + ", ".join(f"{n} = {v:.4g} {units.get(u, u)}" for n, v, u
                             in zip(view.input_names, view.observation,
                                    view.input_units))
                 + f"; right: rule, {kind}", fontsize="medium")
    return fig
