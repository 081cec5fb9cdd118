"""Fuzzy maps and fuzzy controllers as python-control systems.

Run-time parameters: a fuzzy controller's ``params`` are its map's
:attr:`~zfl_analysis.maps.FuzzyMap.settings` (``omega_max`` in rad/s and,
for ``zfl``, ``p`` and ``observation_reliability``; for ``fl2``
``type_reducer``, ``fou_shrink`` and ``lower_height``), and a value given
at run time (``control.input_output_response(..., params={"omega_max":
1.0})``) selects the map built with it, once per distinct value
(:meth:`~zfl_analysis.maps.FuzzyMap.variant`): the same numbers as a
controller built with that option.
"""
import control as ct
import numpy as np

from .._checks import check_timebase
from ..fuzzy.reshape import core_warp_key
from ..maps_rows import stacked_map
from ..signals import COMMAND, CONTROLLER_INPUTS, TRACKING_ERROR
from .batch import dh_rows, group_rows, resolve_rows
from .tracking_error import tracking_error_in_block

__all__ = ["FuzzyController", "FuzzyBatch", "fuzzy_map_system",
           "fuzzy_controller"]


def _variants(fmap):
    """``params -> FuzzyMap`` for a map (the map itself if it has none)."""
    variants = getattr(fmap, "variants", None)
    if variants is None:
        return lambda params: fmap
    return variants


class FuzzyController(ct.NonlinearIOSystem):
    """A static fuzzy tracking controller: DH block then fuzzy map.

    A :class:`control.NonlinearIOSystem` with inputs ``xr, yr, x, y, theta``
    (m, m, m, m, rad) and outputs ``v`` (m/s) and ``omega`` (rad/s). Its
    output function is the composition of the same two functions as
    :func:`~zfl_analysis.systems.tracking_error_system` and
    :func:`fuzzy_map_system`, evaluated once per call, with the map chosen
    by the call's ``params``.

    Attributes
    ----------
    fuzzy_map : FuzzyMap
        The map for the controller's own settings, for inspection (control
        surfaces, describing functions).
    params : dict
        The map's run-time settings (see the module docstring).
    """

    def __init__(self, fmap, name=None, dt=None):
        block = name or fmap.name
        variants = _variants(fmap)

        def outfcn(t, state, u, params):
            return variants(params).evaluate(
                *tracking_error_in_block(u, block, t))

        super().__init__(None, outfcn, inputs=CONTROLLER_INPUTS,
                         outputs=COMMAND, name=block, dt=dt,
                         params=getattr(fmap, "settings", None))
        self.fuzzy_map = fmap
        self._variants = variants

    def batch(self, n, params):
        """Lock-step evaluator for `n` loops (:class:`FuzzyBatch`).

        The map of each loop is chosen by its params once, here; loops
        with equal settings share one map and one ``(N, 2)`` call, loops
        with different settings (core warps, ``p``) one stacked map
        (:func:`~zfl_analysis.maps_rows.stacked_map`) where the engines
        stack.
        """
        variants = self._variants
        return FuzzyBatch(self.name, resolve_rows(
            lambda p: variants(_hashable(p)), params))

    def __str__(self):
        return super().__str__() + f"\nFuzzy map: {self.fuzzy_map!r}"


class FuzzyBatch:
    """N fuzzy controllers in lock-step: the DH block on ``(N, 5)`` inputs,
    then each map's ``(N, 2)`` path on the rows that use it.

    Parameters
    ----------
    name : str
        Controller name, for error messages.
    maps : sequence of FuzzyMap
        The map of each loop (its settings resolved).

    Notes
    -----
    The DH block is bit-identical to the per-run path
    (:func:`~zfl_analysis.systems.tracking_error.tracking_error`); the
    maps' row path (:meth:`~zfl_analysis.maps.FuzzyMap.rows`) is
    bit-identical to :meth:`~zfl_analysis.maps.FuzzyMap.evaluate` row by
    row (docs/method.md).
    """

    def __init__(self, name, maps):
        self.name = name
        self.maps = list(maps)
        self.groups = group_rows(maps)
        self.n = len(maps)
        self.stacked = None
        if len(self.groups) > 1:
            self.stacked = stacked_map(maps)

    def row_info(self, i):
        """What loop i's map was built with (its ``params``: the rule base
        with its warp, ``p``, ...), as the per-run path records it."""
        return dict(self.maps[i].params)

    def output(self, t, X, U):
        """Commands ``(n, 2)`` (``v`` m/s, ``omega`` rad/s) for inputs
        ``U`` ``(n, 5)``; raises naming the run for a bad input."""
        D, phi = dh_rows(U, self.name, t)
        obs = np.column_stack([D, phi])
        if len(self.groups) == 1:
            return self.groups[0][0].rows(obs)
        if self.stacked is not None:
            return self.stacked.rows(obs)
        out = np.empty((self.n, 2))
        for fmap, rows in self.groups:
            out[rows] = fmap.rows(obs[rows])
        return out


def _hashable(params):
    """`params` with a ``core_warp`` dict in its hashable form
    (:func:`~zfl_analysis.fuzzy.reshape.core_warp_key`), so that the map
    cache serves equal warps with one map."""
    warp = params.get("core_warp") if params else None
    if isinstance(warp, dict):
        params = dict(params, core_warp=core_warp_key(warp))
    return params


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
        Inputs ``D, phi_e``; outputs ``v, omega``; ``params`` the map's
        run-time settings, honoured per call.

    Examples
    --------
    >>> from zfl_analysis import fuzzy_map
    >>> sys = fuzzy_map_system(fuzzy_map("fl1"))
    >>> sys.name, sys.input_labels, sys.output_labels
    ('fl1_map', ['D', 'phi_e'], ['v', 'omega'])
    >>> sys.output(0, [], [0.5, 0.3]).round(4)    # (v [m/s], omega [rad/s])
    array([0.    , 5.1566])
    """
    variants = _variants(fmap)

    def outfcn(t, state, u, params):
        return variants(params).evaluate(*u.tolist())

    return ct.nlsys(None, outfcn, inputs=TRACKING_ERROR, outputs=COMMAND,
                    name=name or f"{fmap.name}_map", dt=dt,
                    params=getattr(fmap, "settings", None))


def fuzzy_controller(fmap="zfl", name=None, dt=None, composed=False,
                     **map_options):
    """A fuzzy tracking controller from a fuzzy map or a map name.

    Parameters
    ----------
    fmap : FuzzyMap or {"zfl", "fl1", "fl2"}, default "zfl"
        The map, or its name for :func:`~zfl_analysis.maps.fuzzy_map`.
    name : str, optional
        System name (default the map's name).
    dt : None, 0, True or float, optional
        Time base; ``None`` adopts the loop's.
    composed : bool, default False
        If True, return the explicit ``control.interconnect`` of the DH block
        and the fuzzy-map block (the paper's Fig. 3, with ``D`` and ``phi_e``
        as internal signals) instead of the single fused-output system.
    **map_options
        With a map name: options of :func:`~zfl_analysis.maps.fuzzy_map`
        (``omega_max``, ``p``, ``rule_base``, ...).

    Returns
    -------
    FuzzyController or control.InterconnectedSystem
        Inputs ``xr, yr, x, y, theta``; outputs ``v, omega``; ``params`` the
        map's run-time settings.

    Examples
    --------
    >>> ctrl = fuzzy_controller("fl1")
    >>> ctrl.input_labels, ctrl.output_labels
    (['xr', 'yr', 'x', 'y', 'theta'], ['v', 'omega'])
    >>> ctrl.output(0, [], [1.0, 0.0, 0.5, 0.0, 0.0]).round(4)  # 0.5 m ahead
    array([0.5, 0. ])
    """
    from ..maps import fuzzy_map
    from .tracking_error import tracking_error_system

    dt = check_timebase(dt)
    if name is not None and not isinstance(name, str):
        raise TypeError(f"name must be a string or None, got {name!r}")
    if isinstance(fmap, str):
        fmap = fuzzy_map(fmap, **map_options)
    elif map_options:
        raise TypeError(
            f"map options {sorted(map_options)} need a map name, not a "
            "FuzzyMap")
    elif not callable(getattr(fmap, "evaluate", None)):
        raise TypeError(
            "fmap must be a FuzzyMap or a map name ('zfl', 'fl1', 'fl2'), "
            f"got {type(fmap).__name__}")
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
