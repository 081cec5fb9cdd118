"""Plant perturbations: changes of the physics itself.

:class:`GroundFriction` -- the tyre-floor friction of the MuJoCo Pioneer
3DX changed for a time window (wheel slip on a slippery patch). It is not
a block of the loop but an option of the plant
(``p3dx_plant(friction_window=...)``): ``zfl.run`` and ``zfl.run_batch``
build the plant with it when ``plant="p3dx"``; the plant is then named
``p3dx_slip`` in ``print(loop.system)``.
"""
import math
from dataclasses import dataclass

from .base import PLANT, Perturbation, check_number, check_window

__all__ = ["GroundFriction", "plant_options", "SLIP_PLANT_NAME"]

#: Name of a p3dx plant built with a friction window.
SLIP_PLANT_NAME = "p3dx_slip"


@dataclass(frozen=True)
class GroundFriction(Perturbation):
    """The p3dx plant's tyre-floor friction is `friction` in a window.

    Parameters
    ----------
    friction : float
        Sliding friction coefficient inside the window, > 0 (the plant's
        default outside it is 1.0).
    start, stop : float
        The window, s (default: the whole run).

    Examples
    --------
    >>> import zfl_analysis as zfl
    >>> ice = zfl.perturbations.GroundFriction(friction=0.05, start=1, stop=3)
    >>> res = zfl.run("kanayama", "circle", plant="p3dx", perturbations=[ice])
    ... # doctest: +SKIP
    """

    friction: float = 0.1
    start: float = 0.0
    stop: float = math.inf
    kind = "ground_friction"
    stage = PLANT

    def __post_init__(self):
        object.__setattr__(self, "friction", check_number(
            self.friction, "GroundFriction.friction", low=0.0,
            open_low=True))
        start, stop = check_window("GroundFriction", self.start, self.stop)
        object.__setattr__(self, "start", start)
        object.__setattr__(self, "stop", stop)


def plant_options(perturbations, plant):
    """The loop perturbations and the plant options of `perturbations`.

    Returns
    -------
    loop : tuple
        The declarations that are blocks of the loop.
    options : dict
        ``{"friction_window": (friction, start, stop)}`` for
        a :class:`GroundFriction` (at most one), else ``{}``.

    Raises
    ------
    ValueError
        For a plant perturbation with a plant other than ``"p3dx"``, or
        two of them.
    """
    loop = tuple(p for p in perturbations if p.stage != PLANT)
    on_plant = [p for p in perturbations if p.stage == PLANT]
    if not on_plant:
        return loop, {}
    if len(on_plant) > 1:
        raise ValueError(f"at most one GroundFriction per run, got "
                         f"{len(on_plant)}")
    if plant != "p3dx":
        raise ValueError(
            f"{on_plant[0].describe()} changes the MuJoCo plant's friction: "
            f"it needs plant='p3dx', got plant={plant!r} (a plant system: "
            "build it with zfl.p3dx_plant(friction_window=(friction, start,"
            " stop)))")
    g = on_plant[0]
    return loop, {"friction_window": (g.friction, g.start, g.stop)}
