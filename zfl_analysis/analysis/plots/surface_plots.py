"""Figures of control surfaces: 3-D views, heat maps, slices, differences."""
import numpy as np
from matplotlib.colors import TwoSlopeNorm

from ...plotstyle import TWO_COLUMN, new_figure, styled
from ..surfaces import as_fuzzy_map
from .common import (_D_LABEL, _PHI_LABEL, _SYMBOLS, _new_axes, map_label,
                     output_label)

__all__ = ["plot_surface_3d", "plot_surface_heatmap", "plot_slices",
           "surface_figure", "reliability_figure"]


def _title(surface):
    what = "difference" if surface.kind == "difference" else "surface"
    return (f"{map_label(surface.name)}: "
            f"{_SYMBOLS.get(surface.output, surface.output)} {what}")


def _norm_cmap(surface, cmap):
    if surface.kind == "difference":
        m = float(np.max(np.abs(surface.values))) or 1.0
        return TwoSlopeNorm(0.0, -m, m), cmap or "RdBu_r"
    return None, cmap or "viridis"


@styled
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
    ax.set_xlabel(_PHI_LABEL)
    ax.set_ylabel(_D_LABEL)
    ax.set_zlabel(output_label(surface.output,
                               surface.kind == "difference"))
    ax.view_init(elev=28, azim=-60)
    if title:
        ax.set_title(title if isinstance(title, str) else _title(surface))
    return ax.figure


@styled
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
        ax.clabel(cs, fontsize=7, fmt="%.3g")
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
        ax.set_title(title if isinstance(title, str) else _title(surface))
    return ax.figure


@styled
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
            y = fmap.on_universe(
                np.column_stack([np.full(n, d), phi]))[:, col]
            ax.plot(np.degrees(phi), y, color=colors[k % len(colors)],
                    linestyle=styles[j % len(styles)], linewidth=1.3,
                    label=f"{map_label(fmap.name)}, D = {d:g} m")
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
    ax.legend()
    return ax.figure


@styled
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
    from ..surfaces import surface_difference

    rows = 1 if vs is None else 2
    if fig is None:
        fig = new_figure(3.0 * rows + 0.3, TWO_COLUMN)
    ax3 = fig.add_subplot(rows, 2, 1, projection="3d")
    plot_surface_3d(surface, ax=ax3)
    plot_surface_heatmap(surface, ax=fig.add_subplot(rows, 2, 2))
    if vs is not None:
        plot_surface_heatmap(vs, ax=fig.add_subplot(rows, 2, 3))
        plot_surface_heatmap(surface_difference(surface, vs),
                             ax=fig.add_subplot(rows, 2, 4))
    fig.suptitle(f"Control surface {output_label(surface.output)}: "
                 f"{map_label(surface.name)}"
                 + (f" vs {map_label(vs.name)}" if vs is not None else ""))
    return fig


@styled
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
        fig = new_figure(2.6, TWO_COLUMN)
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
