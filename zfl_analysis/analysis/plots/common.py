"""Labels and axes shared by the analysis figures."""
from ...figures import controller_label
from ...plotstyle import ONE_COLUMN, new_figure

from ..surfaces import OUTPUT_UNITS

__all__ = ["output_label", "map_label"]

_SYMBOLS = {"omega": "\u03c9", "v": "v"}
_PHI_LABEL = "heading error \u03c6_e (deg)"
_D_LABEL = "distance D (m)"


def output_label(output, difference=False):
    """Axis label of a map output with its unit, e.g. ``"ω (rad/s)"``."""
    sym = _SYMBOLS.get(output, output)
    unit = OUTPUT_UNITS.get(output, "")
    return (f"\u0394{sym}" if difference else sym) + (f" ({unit})" if unit
                                                      else "")


def map_label(name):
    """A map's or a difference's name with controller display names
    (``"zfl - fl1"`` -> ``"Z-FL - FL"``); other names unchanged."""
    return " - ".join(controller_label(part) for part in str(name).split(" - "))


def _new_axes(ax, projection=None, size=(ONE_COLUMN, 2.8)):
    """`ax`, or the axes of a new pyplot-managed figure (3.5 in wide)."""
    if ax is not None:
        return ax
    return new_figure(size[1], size[0]).add_subplot(projection=projection)
