"""Fuzzy maps and fuzzy controllers as python-control systems."""
import control as ct

from ..signals import COMMAND, CONTROLLER_INPUTS, TRACKING_ERROR
from .tracking_error import tracking_error_in_block

__all__ = ["FuzzyController", "fuzzy_map_system", "fuzzy_controller"]


class FuzzyController(ct.NonlinearIOSystem):
    """A static fuzzy tracking controller: DH block then fuzzy map.

    A :class:`control.NonlinearIOSystem` with inputs ``xr, yr, x, y, theta``
    (m, m, m, m, rad) and outputs ``v`` (m/s) and ``omega`` (rad/s). Its
    output function is the composition of the same two functions as
    :func:`~zfl_analysis.systems.tracking_error_system` and
    :func:`fuzzy_map_system`, evaluated once per call.

    Attributes
    ----------
    fuzzy_map : FuzzyMap
        The map, for inspection (control surfaces, describing functions).
    """

    def __init__(self, fmap, name=None, dt=None):
        evaluate = fmap.evaluate
        block = name or fmap.name

        def outfcn(t, state, u, params):
            return evaluate(*tracking_error_in_block(u, block, t))

        super().__init__(None, outfcn, inputs=CONTROLLER_INPUTS,
                         outputs=COMMAND, name=name or fmap.name, dt=dt)
        self.fuzzy_map = fmap

    def __str__(self):
        return super().__str__() + f"\nFuzzy map: {self.fuzzy_map!r}"


def fuzzy_map_system(fmap, name=None, dt=None):
    """A fuzzy map as a static python-control system.

    Parameters
    ----------
    fmap : FuzzyMap
        Map with inputs ``D`` (m), ``phi_e`` (rad).
    name : str, optional
        System name (default ``"<map>_map"``).
    dt : None, 0, True or float, optional
        Time base; ``None`` adopts the loop's.

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``D, phi_e``; outputs ``v, omega``.
    """
    evaluate = fmap.evaluate

    def outfcn(t, state, u, params):
        return evaluate(*u.tolist())

    return ct.nlsys(None, outfcn, inputs=TRACKING_ERROR, outputs=COMMAND,
                    name=name or f"{fmap.name}_map", dt=dt)


def fuzzy_controller(fmap, name=None, dt=None, composed=False):
    """A fuzzy tracking controller from a fuzzy map.

    Parameters
    ----------
    fmap : FuzzyMap
    name : str, optional
        System name (default the map's name).
    dt : None, 0, True or float, optional
        Time base; ``None`` adopts the loop's.
    composed : bool, default False
        If True, return the explicit ``control.interconnect`` of the DH block
        and the fuzzy-map block (the paper's Fig. 3, with ``D`` and ``phi_e``
        as internal signals) instead of the single fused-output system.

    Returns
    -------
    FuzzyController or control.InterconnectedSystem
        Inputs ``xr, yr, x, y, theta``; outputs ``v, omega``.
    """
    from .tracking_error import tracking_error_system

    if not composed:
        return FuzzyController(fmap, name=name, dt=dt)
    name = name or fmap.name
    dh = tracking_error_system(name=f"{name}_dh", dt=dt)
    block = fuzzy_map_system(fmap, name=f"{name}_map", dt=dt)
    return ct.interconnect(
        [dh, block], inputs=CONTROLLER_INPUTS, outputs=COMMAND,
        connections=[[f"{name}_map.{s}", f"{name}_dh.{s}"]
                     for s in TRACKING_ERROR],
        inplist=[f"{name}_dh.{s}" for s in CONTROLLER_INPUTS],
        outlist=[f"{name}_map.{s}" for s in COMMAND], name=name, dt=dt)
