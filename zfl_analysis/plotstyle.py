"""The publication style of every figure: sizes, fonts, file formats.

Figures are drawn at the size they are printed: IEEE's column widths
(:data:`ONE_COLUMN` 3.5 in, :data:`TWO_COLUMN` 7.16 in) with every font at
least :data:`MIN_FONT_PT` (7 pt). The style is a set of matplotlib
``rcParams`` applied through a context (:func:`publication_style`), never
set globally: a user's own settings are untouched outside a figure
function. Files: PNG at :data:`DPI` (300 dpi), PDF with embedded TrueType
fonts (``pdf.fonttype = 42``, the fonts a journal's checker accepts), SVG
with its text as ``<text>`` elements (``svg.fonttype = "none"``, editable),
all without a time stamp, so saving twice gives the same bytes
(:func:`save_figure`).

Figures are made by :func:`new_figure`, through ``pyplot``, so that
``fig.show()`` and ``plt.show()`` work; close them with
``plt.close(fig)`` when they are saved (``zfl-analysis`` does).

>>> from zfl_analysis.plotstyle import new_figure, publication_style
>>> with publication_style():
...     fig = new_figure(height=2.0, width=ONE_COLUMN)
...     _ = fig.add_subplot().plot([0, 1], [0, 1])
>>> tuple(round(float(v), 2) for v in fig.get_size_inches())
(3.5, 2.0)
>>> import matplotlib.pyplot as plt; plt.close(fig)
"""
import functools
from pathlib import Path

import matplotlib
import matplotlib.pyplot as plt
from matplotlib.text import Text

__all__ = ["ONE_COLUMN", "TWO_COLUMN", "DPI", "MIN_FONT_PT",
           "PUBLICATION_RC", "FIGURE_FORMATS", "publication_style",
           "styled", "new_figure", "save_figure", "check_formats",
           "small_texts"]

#: IEEE single-column width, in.
ONE_COLUMN = 3.5
#: IEEE double-column (full page) width, in.
TWO_COLUMN = 7.16
#: Resolution of saved PNGs, dots per inch.
DPI = 300
#: The smallest font at print size, pt.
MIN_FONT_PT = 7.0
#: Formats :func:`save_figure` writes.
FIGURE_FORMATS = ("png", "pdf", "svg")

#: The style's rcParams (fonts in pt at print size; line widths in pt).
PUBLICATION_RC = {
    "font.size": 8.0,
    "axes.titlesize": 8.0,
    "axes.labelsize": 8.0,
    "xtick.labelsize": 7.0,
    "ytick.labelsize": 7.0,
    "legend.fontsize": 7.0,
    "legend.title_fontsize": 7.0,
    "figure.titlesize": 9.0,
    "figure.labelsize": 8.0,
    "axes.linewidth": 0.6,
    "grid.linewidth": 0.4,
    "lines.linewidth": 1.0,
    "lines.markersize": 4.0,
    "xtick.major.width": 0.6,
    "ytick.major.width": 0.6,
    "xtick.major.size": 2.5,
    "ytick.major.size": 2.5,
    "legend.handlelength": 1.8,
    "legend.borderaxespad": 0.3,
    "figure.constrained_layout.h_pad": 0.02,
    "figure.constrained_layout.w_pad": 0.02,
    "savefig.dpi": DPI,
    "pdf.fonttype": 42,
    "ps.fonttype": 42,
    "svg.fonttype": "none",
    "svg.hashsalt": "zfl_analysis",
}

#: What each format's metadata drops (a time stamp differs run to run).
_NO_DATE = {"png": {}, "svg": {"Date": None}, "pdf": {"CreationDate": None}}


def publication_style(**rc):
    """A context in which figures get the publication style.

    Parameters
    ----------
    **rc
        rcParams overriding :data:`PUBLICATION_RC` (dots in keys as
        underscores are not accepted: pass a dict, ``**{"font.size": 9}``).

    Returns
    -------
    contextlib.AbstractContextManager
        :func:`matplotlib.rc_context` of the style; rcParams are restored
        on exit.

    Examples
    --------
    >>> import matplotlib
    >>> with publication_style():
    ...     matplotlib.rcParams["pdf.fonttype"]
    42
    """
    return matplotlib.rc_context({**PUBLICATION_RC, **rc})


def styled(func):
    """Decorator: run a figure function inside :func:`publication_style`
    (fonts are set when artists are made, so the style must hold while
    the figure is drawn)."""
    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        with publication_style():
            return func(*args, **kwargs)
    return wrapper


def new_figure(height, width=TWO_COLUMN, fig=None):
    """A pyplot-managed figure of the given size (or `fig` itself).

    Parameters
    ----------
    height : float
        Height, in.
    width : float, default :data:`TWO_COLUMN`
        Width, in (:data:`ONE_COLUMN` or :data:`TWO_COLUMN` for a paper).
    fig : matplotlib.figure.Figure, optional
        A figure of yours: returned as it is (nothing resized).

    Returns
    -------
    matplotlib.figure.Figure
        With constrained layout, registered with ``pyplot`` (so
        ``fig.show()`` and ``plt.show()`` work).
    """
    if fig is not None:
        return fig
    return plt.figure(figsize=(width, height), layout="constrained")


def check_formats(formats, where="formats"):
    """`formats` as a tuple of known figure formats, lower case.

    Raises
    ------
    ValueError
        Naming the unknown format and where it came from.
    """
    if isinstance(formats, str):
        formats = [f for f in formats.split(",") if f.strip()]
    got = tuple(dict.fromkeys(str(f).strip().lower().lstrip(".")
                              for f in formats))
    bad = [f for f in got if f not in FIGURE_FORMATS]
    if bad or not got:
        raise ValueError(f"{where}: unknown figure format {bad[0]!r}"
                         if bad else f"{where}: no figure format given"
                         f"; choose from {', '.join(FIGURE_FORMATS)}")
    return got


def save_figure(fig, out, stem, formats=("png", "svg"), dpi=DPI):
    """Save `fig` as ``out/stem.<format>`` for each format; the paths.

    The files carry no run-dependent metadata, so regenerating them gives
    the same bytes: SVGs get a fixed hash salt and no date, PDFs no
    creation date, PNGs only the ``Software`` key (no time stamp). Fonts:
    TrueType embedded in PDFs, ``<text>`` elements in SVGs.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    out : str or Path
        Folder (it must exist).
    stem : str
        File name without its suffix.
    formats : sequence of {"png", "pdf", "svg"}, default ("png", "svg")
    dpi : float, default :data:`DPI`
        Resolution of the PNG.

    Returns
    -------
    list of Path
    """
    paths = []
    formats = check_formats(formats)
    # The layout is computed for the first file and kept for the others
    # (it is in inches: the same for every format), then given back.
    engine = fig.get_layout_engine()
    try:
        with matplotlib.rc_context({k: PUBLICATION_RC[k] for k in (
                "pdf.fonttype", "ps.fonttype", "svg.fonttype",
                "svg.hashsalt")}):
            for fmt in formats:
                path = Path(out) / f"{stem}.{fmt}"
                fig.savefig(path, dpi=dpi, metadata=_NO_DATE[fmt])
                paths.append(path)
                if engine is not None:
                    fig.set_layout_engine("none")
    finally:
        if engine is not None:
            fig.set_layout_engine(engine)
    return paths


def small_texts(fig, minimum=MIN_FONT_PT):
    """Visible, non-empty texts of `fig` smaller than `minimum` pt.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    minimum : float, default :data:`MIN_FONT_PT`

    Returns
    -------
    list of (str, float)
        Each text and its size, pt (empty when every text is legible).
    """
    fig.draw_without_rendering()      # tick labels exist once drawn
    return [(t.get_text(), t.get_fontsize()) for t in fig.findobj(Text)
            if t.get_visible() and t.get_text().strip()
            and t.get_fontsize() < minimum - 1e-9]
