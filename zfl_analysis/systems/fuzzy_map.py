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
from ..signals import (COMMAND, CONTROLLER_INPUTS, MEASUREMENT_AGE,
                       TRACKING_ERROR)
from .batch import dh_rows, group_rows, resolve_rows
from .tracking_error import tracking_error_in_block

__all__ = ["FuzzyController", "FuzzyBatch", "fuzzy_map_system",
           "fuzzy_controller", "firing_map", "recorded_firing"]


def check_reliability_by_age(by_age, fmap):
    """`by_age` as a tuple of reliability terms of `fmap`'s rule base.

    Raises
    ------
    ValueError, TypeError
        For a map that is not Z-FL, an empty sequence, or a term the rule
        base does not have (naming it and the known terms).
    """
    if isinstance(by_age, str) or not hasattr(by_age, "__iter__"):
        raise TypeError("reliability_by_age must be a sequence of reliability"
                        f" terms, e.g. ('A', 'U', 'S'), got {by_age!r}")
    by_age = tuple(by_age)
    if fmap.name != "zfl":
        raise ValueError(f"reliability_by_age is a Z-FL option (the "
                         f"observation's reliability); the {fmap.name!r} map "
                         "has none")
    known = tuple(fmap.rule_base.reliability)
    if not by_age or any(not isinstance(r, str) or r not in known
                         for r in by_age):
        raise ValueError(f"reliability_by_age {by_age!r} must list one or "
                         "more reliability terms of the rule base; known: "
                         + ", ".join(known))
    return by_age


def _age_index(age, n_terms, block, t):
    """Index into ``reliability_by_age`` of a measurement age (samples):
    the age itself, the last term from ``n_terms - 1`` on."""
    if not (age >= 0.0 and age == age // 1 and age < float("inf")):
        raise ValueError(
            f"{block}: at t = {t} s, input {MEASUREMENT_AGE} must be a "
            f"whole number of samples >= 0, got {age!r}")
    return min(int(age), n_terms - 1)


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

    With ``reliability_by_age`` (Z-FL), a sixth input ``meas_age``
    (samples since the last received measurement, 0 = fresh) selects the
    observation's reliability term per step: ``reliability_by_age[age]``,
    the last term for every older age (docs/method.md §5c). It then
    replaces the ``observation_reliability`` setting.

    Attributes
    ----------
    fuzzy_map : FuzzyMap
        The map for the controller's own settings, for inspection (control
        surfaces, describing functions).
    params : dict
        The map's run-time settings (see the module docstring).
    reliability_by_age : tuple of str or None
    """

    def __init__(self, fmap, name=None, dt=None, reliability_by_age=None):
        block = name or fmap.name
        variants = _variants(fmap)
        by_age = (None if reliability_by_age is None
                  else check_reliability_by_age(reliability_by_age, fmap))

        if by_age is None:
            def outfcn(t, state, u, params):
                return variants(params).evaluate(
                    *tracking_error_in_block(u, block, t))
            inputs = CONTROLLER_INPUTS
        else:
            n_terms = len(by_age)

            def outfcn(t, state, u, params):
                term = by_age[_age_index(float(u[5]), n_terms, block, t)]
                return variants(params).evaluate(
                    *tracking_error_in_block(u[:5], block, t),
                    reliability=term)
            inputs = CONTROLLER_INPUTS + (MEASUREMENT_AGE,)

        super().__init__(None, outfcn, inputs=inputs,
                         outputs=COMMAND, name=block, dt=dt,
                         params=getattr(fmap, "settings", None))
        self.fuzzy_map = fmap
        self.reliability_by_age = by_age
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
            lambda p: variants(_hashable(p)), params),
            reliability_by_age=self.reliability_by_age)

    def recorded_firing(self, response, params=None):
        """The map's rule activations at every step of a run.

        Parameters
        ----------
        response : control.TimeResponseData
            A closed loop's response with outputs ``D, phi_e`` (every loop
            of :func:`zfl_analysis.closed_loop` records them).
        params : dict, optional
            The run's params (those of the map select its variant).

        Returns
        -------
        RuleFiring
            ``values`` of shape ``(T, n_rules)`` (:func:`recorded_firing`).
        """
        labels = list(response.output_labels)
        missing = [s for s in TRACKING_ERROR if s not in labels]
        if missing:
            raise ValueError(
                f"{self.name}: the response has no output(s) {missing} to "
                "recompute the rule activations from (outputs: "
                f"{labels})")
        out = response.outputs
        return recorded_firing(self, out[labels.index("D")],
                               out[labels.index("phi_e")], response.time,
                               params)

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
    reliability_by_age : tuple of str, optional
        As :class:`FuzzyController`'s: the inputs then have a sixth
        column ``meas_age``, and each row's reliability term is looked up
        per step.

    Notes
    -----
    The DH block is bit-identical to the per-run path
    (:func:`~zfl_analysis.systems.tracking_error.tracking_error`); the
    maps' row path (:meth:`~zfl_analysis.maps.FuzzyMap.rows`) is
    bit-identical to :meth:`~zfl_analysis.maps.FuzzyMap.evaluate` row by
    row (docs/method.md).
    """

    def __init__(self, name, maps, reliability_by_age=None):
        self.name = name
        self.maps = list(maps)
        self.groups = group_rows(maps)
        self.n = len(maps)
        self.stacked = None
        self.by_age = (None if reliability_by_age is None
                       else np.array(reliability_by_age, dtype=object))
        if len(self.groups) > 1 and self.by_age is None:
            self.stacked = stacked_map(maps)

    def row_info(self, i):
        """What loop i's map was built with (its ``params``: the rule base
        with its warp, ``p``, ...), as the per-run path records it."""
        return dict(self.maps[i].params)

    def output(self, t, X, U):
        """Commands ``(n, 2)`` (``v`` m/s, ``omega`` rad/s) for inputs
        ``U`` ``(n, 5)``; raises naming the run for a bad input."""
        if self.by_age is not None:
            return self._output_by_age(t, U)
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

    def _output_by_age(self, t, U):
        """:meth:`output` with a reliability term per row from ``meas_age``
        (column 5): one lookup per row, then each map on its rows."""
        D, phi = dh_rows(U[:, :5], self.name, t)
        age = U[:, 5]
        bad = ~((age >= 0.0) & (age == np.floor(age)) & np.isfinite(age))
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise ValueError(
                f"run {i}: {self.name}: at t = {t} s, input "
                f"{MEASUREMENT_AGE} must be a whole number of samples >= 0,"
                f" got {float(age[i])!r}")
        last = len(self.by_age) - 1
        terms = self.by_age[np.minimum(age, last).astype(int)]
        obs = np.column_stack([D, phi])
        out = np.empty((self.n, 2))
        for fmap, rows in self.groups:
            out[rows] = fmap.rows(obs[rows], reliability=terms[rows])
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
                     reliability_by_age=None, **map_options):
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
    reliability_by_age : sequence of str, optional
        Z-FL only: the observation's reliability term by measurement age,
        e.g. ``("A", "U", "S")`` ("A" fresh, "U" one missed update, "S"
        older); adds the input ``meas_age`` (see :class:`FuzzyController`,
        docs/method.md §5c). Not with ``composed=True``.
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
        return FuzzyController(fmap, name=name, dt=dt,
                               reliability_by_age=reliability_by_age)
    if reliability_by_age is not None:
        raise ValueError("reliability_by_age needs the one-block controller "
                         "(composed=False): the map block has no meas_age "
                         "input")
    name = name or fmap.name
    dh = tracking_error_system(name=f"{name}_dh", dt=dt)
    block = fuzzy_map_system(fmap, name=f"{name}_map", dt=dt)
    return ct.interconnect(
        [dh, block], inputs=CONTROLLER_INPUTS, outputs=COMMAND,
        connections=[[f"{name}_map.{s}", f"{name}_dh.{s}"]
                     for s in TRACKING_ERROR],
        inplist=[f"{name}_dh.{s}" for s in CONTROLLER_INPUTS],
        outlist=[f"{name}_map.{s}" for s in COMMAND], name=name, dt=dt)


def firing_map(controller):
    """The fuzzy map whose rule activations a run of `controller` records.

    Raises
    ------
    ValueError
        Naming the controller, for one that is not a static fuzzy
        controller (:class:`FuzzyController`).
    """
    fmap = getattr(controller, "fuzzy_map", None)
    if not isinstance(controller, FuzzyController) or not callable(
            getattr(fmap, "firing", None)):
        raise ValueError(
            f"controller {getattr(controller, 'name', controller)!r} is not "
            "a static fuzzy controller (zfl, fl1, fl2 or "
            "zfl.fuzzy_controller(...)): it has no fuzzy map of (D, phi_e)")
    return fmap


def recorded_firing(controller, D, phi_e, time, params=None):
    """The rule activations of a fuzzy controller over a recorded run.

    The controller is static: its map sees ``(D, phi_e)`` of each step,
    the same numbers the loop's monitor records (the same DH function on
    the same inputs), so the activations are recomputed after the run
    from the response, with the map of the run's ``params``
    (docs/method.md §19). The simulation itself is not touched.

    Parameters
    ----------
    controller : FuzzyController
    D, phi_e : array_like, shape (T,) or (N, T)
        The recorded distance (m) and heading error (rad).
    time : array_like, shape (T,)
        Sample times, s.
    params : dict, optional
        The run's params (keys that are not the map's settings, e.g. the
        plant's, are ignored).

    Returns
    -------
    RuleFiring
        ``values`` of shape ``(T, n_rules)`` (``(N, T, n_rules)`` for
        ``(N, T)`` inputs), ``time`` set.
    """
    import dataclasses

    fmap = firing_map(controller)
    settings = {k: v for k, v in (params or {}).items()
                if k in fmap.settings}
    if settings:
        fmap = fmap.variant(**settings)
    D, phi_e = np.asarray(D, dtype=float), np.asarray(phi_e, dtype=float)
    shape = D.shape
    firing = fmap.firing(np.column_stack([D.ravel(), phi_e.ravel()]))
    n = firing.n_rules

    def back(a):
        return None if a is None else a.reshape(shape + (n,))
    return dataclasses.replace(
        firing, values=back(firing.values), lower=back(firing.lower),
        upper=back(firing.upper), time=np.asarray(time, dtype=float))
