"""Other fuzzy libraries' systems, and MATLAB ``.fis`` files, as controllers.

Each function returns a static python-control system with inputs ``xr, yr,
x, y, theta`` (m, m, m, m, rad) and outputs ``v`` (m/s), ``omega``
(rad/s): the DH block (eqs. 9-10) feeding the library's fuzzy system with
``D`` (m) and ``phi_e`` (rad, converted to the library's unit), each command
clipped to its bound and refused if not finite — a
:class:`~zfl_analysis.systems.fuzzy_map.FuzzyController`, so ``zfl.run``,
``zfl.run_batch`` and ``zfl.closed_loop`` take it like a built-in
controller (docs/method.md §20). The library is imported only when its
adapter is called; a missing one is an ImportError naming the extra.

>>> import zfl_analysis as zfl, tempfile, os
>>> path = os.path.join(tempfile.mkdtemp(), "fl1.fis")
>>> _ = zfl.fuzzy.write_fis(zfl.fuzzy_map("fl1"), path)
>>> ctrl = zfl.fis_controller(path)
>>> ctrl.input_labels, ctrl.output_labels
(['xr', 'yr', 'x', 'y', 'theta'], ['v', 'omega'])
"""
import importlib

import numpy as np

from ..fuzzy.fis_engine import DEFAULT_POINTS
from ..fuzzy.fis_model import FisVariable
from ..maps import FuzzyMap
from ..signals import COMMAND, TRACKING_ERROR
from .fuzzy_map import fuzzy_controller

__all__ = ["fis_controller", "from_skfuzzy", "from_simpful", "from_fuzzylite"]

#: The unit of each tracking-error signal a library works in, by default.
_DEFAULT_UNITS = {"D": "m", "phi_e": "rad"}


def _library(module, extra, what):
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise ImportError(
            f"{what} needs the optional package {extra!r} (pip install "
            f"{extra}); importing {module!r} failed: {exc}") from None


def _check_signals(names, want, source, what):
    if tuple(names) != tuple(want):
        raise ValueError(
            f"{source}: a tracking controller's {what} are {want} in this "
            f"order, got {tuple(names)}; map the system's variables to them "
            "(rename= / inputs= / outputs=)")


def fis_controller(fis, *, units=None, rename=None, name=None, dt=None,
                   points=DEFAULT_POINTS, composed=False):
    """A tracking controller from a MATLAB ``.fis`` file.

    Parameters
    ----------
    fis : str, Path or FIS
        Inputs ``D`` (m) and ``phi_e`` (deg or rad), outputs ``v`` (m/s),
        ``omega`` (rad/s), in this order (after `rename`).
    units : dict, optional
        Input units of the FIS (see :meth:`zfl_analysis.FuzzyMap.from_fis`).
    rename : dict, optional
        FIS variable name -> signal name.
    name : str, optional
        System name (default the FIS's ``Name``).
    dt : float, optional
        Sample time, s (default: adopt the loop's).
    points : int, default 101
        Samples of a Mamdani output.
    composed : bool, default False
        The explicit DH + map interconnect instead of one block.

    Returns
    -------
    FuzzyController
        Static; inputs ``xr, yr, x, y, theta``, outputs ``v, omega``.

    Examples
    --------
    >>> ctrl = fis_controller("my_tracker.fis")                 # doctest: +SKIP
    >>> zfl.run(ctrl, "circle", T=5.0).metrics["IAE_D"]         # doctest: +SKIP
    """
    fmap = FuzzyMap.from_fis(fis, units=units, rename=rename, name=name,
                             points=points)
    _check_signals(fmap.input_names, TRACKING_ERROR, fmap.rule_base.source,
                   "inputs")
    _check_signals(fmap.output_names, COMMAND, fmap.rule_base.source,
                   "outputs")
    return fuzzy_controller(fmap, name=name or _system_name(fmap.name),
                            dt=dt, composed=composed)


def _system_name(name):
    return "".join(c if c.isalnum() or c == "_" else "_" for c in name)


class _Signals:
    """What a :class:`FuzzyMap` reads of a rule base, for a library's
    system: inputs with units, outputs with bounds, a source."""

    def __init__(self, source, units, bounds):
        self.source = source
        self.inputs = tuple(FisVariable(s, (0.0, 0.0), (), units[s])
                            for s in TRACKING_ERROR)
        self.outputs = tuple(FisVariable(s, tuple(bounds[s]), ())
                             for s in COMMAND)
        self.input_names, self.output_names = TRACKING_ERROR, COMMAND
        self.n_rules = "?"


class _PointwiseEngine:
    """An engine from a one-observation function ``f(x) -> outputs``
    (inputs in the library's units); batches are evaluated row by row."""

    def __init__(self, function):
        self.function = function

    def evaluate_one(self, x):
        return [float(v) for v in self.function(x)]

    def __call__(self, X):
        X = np.asarray(X, dtype=float)
        return np.array([self.evaluate_one(row) for row in X.tolist()],
                        dtype=float).reshape(len(X), len(COMMAND))


def _names(mapping, default, what, source):
    mapping = dict(mapping or {s: s for s in default})
    missing = [s for s in default if s not in mapping]
    extra = sorted(set(mapping) - set(default))
    if missing or extra:
        raise ValueError(f"{source}: {what} must map each of {default} to "
                         f"the library's variable name; missing {missing}, "
                         f"unknown {extra}")
    return [mapping[s] for s in default]


def _controller(function, source, units, bounds, name, dt):
    units = dict(_DEFAULT_UNITS, **(units or {}))
    unknown = sorted(set(units) - set(TRACKING_ERROR))
    if unknown:
        raise ValueError(f"{source}: units for unknown signal(s) {unknown}; "
                         f"signals: {TRACKING_ERROR}")
    for s in COMMAND:
        lo, hi = (float(b) for b in bounds[s])
        if not (np.isfinite(lo) and np.isfinite(hi) and lo <= hi):
            raise ValueError(f"{source}: bound of {s!r} must be finite with "
                             f"low <= high, got {bounds[s]!r}")
    fmap = FuzzyMap(name, _PointwiseEngine(function),
                    _Signals(source, units, bounds), {"rule_base": source})
    return fuzzy_controller(fmap, name=name, dt=dt)


def _bounds(given, found, source):
    bounds = dict(found)
    bounds.update(given or {})
    missing = [s for s in COMMAND if s not in bounds]
    if missing:
        raise ValueError(f"{source}: give bounds= for {missing} (the range "
                         "every command is clipped to, e.g. {'v': (0, 0.5), "
                         "'omega': (-6, 6)}): the library does not state it")
    return bounds


def from_skfuzzy(control_system, inputs=None, outputs=None, *, units=None,
                 bounds=None, name="skfuzzy", dt=None):
    """A scikit-fuzzy ``ControlSystem`` as a tracking controller.

    Parameters
    ----------
    control_system : skfuzzy.control.ControlSystem
    inputs : dict, optional
        ``{"D": label, "phi_e": label}``: the Antecedent of each signal
        (default the signal names).
    outputs : dict, optional
        ``{"v": label, "omega": label}``: the Consequent of each command.
    units : dict, optional
        Units of the antecedents, default ``{"D": "m", "phi_e": "rad"}``
        (``"deg"``: phi_e is converted to degrees).
    bounds : dict, optional
        ``{"v": (lo, hi), "omega": (lo, hi)}`` in m/s and rad/s; default
        each Consequent's universe.
    name : str, default "skfuzzy"
    dt : float, optional

    Returns
    -------
    FuzzyController
        Inputs ``xr, yr, x, y, theta``, outputs ``v`` (m/s), ``omega``
        (rad/s); ``.fuzzy_map`` evaluates scikit-fuzzy's
        ``ControlSystemSimulation.compute`` (no cache) per observation.

    Examples
    --------
    >>> ctrl = zfl.from_skfuzzy(system, units={"phi_e": "deg"})  # doctest: +SKIP
    >>> zfl.run(ctrl, "circle", T=5.0)                            # doctest: +SKIP
    """
    control = _library("skfuzzy.control", "scikit-fuzzy", "from_skfuzzy")
    source = f"scikit-fuzzy ControlSystem {name!r}"
    in_labels = _names(inputs, TRACKING_ERROR, "inputs", source)
    out_labels = _names(outputs, COMMAND, "outputs", source)
    universes = {c.label: c.universe for c in control_system.consequents}
    missing = [lbl for lbl in out_labels if lbl not in universes]
    if missing:
        raise ValueError(f"{source}: no Consequent {missing}; consequents: "
                         f"{sorted(universes)}")
    found = {s: (float(np.min(universes[lbl])), float(np.max(universes[lbl])))
             for s, lbl in zip(COMMAND, out_labels)}
    sim = control.ControlSystemSimulation(control_system, cache=False)

    def function(x):
        for label, value in zip(in_labels, x):
            sim.input[label] = value
        sim.compute()
        return [sim.output[label] for label in out_labels]

    return _controller(function, source, units,
                       _bounds(bounds, found, source), name, dt)


def from_simpful(fuzzy_system, inputs=None, outputs=None, *,
                 inference="sugeno", units=None, bounds=None, name="simpful",
                 dt=None):
    """A simpful ``FuzzySystem`` as a tracking controller.

    Parameters
    ----------
    fuzzy_system : simpful.FuzzySystem
    inputs, outputs : dict, optional
        Signal -> simpful variable name (default the signal names).
    inference : {"sugeno", "mamdani"}, default "sugeno"
        ``Sugeno_inference`` or ``Mamdani_inference``.
    units : dict, optional
        As :func:`from_skfuzzy`.
    bounds : dict
        ``{"v": (lo, hi), "omega": (lo, hi)}`` (m/s, rad/s): simpful does
        not state its outputs' ranges.
    name : str, default "simpful"
    dt : float, optional

    Returns
    -------
    FuzzyController

    Examples
    --------
    >>> ctrl = zfl.from_simpful(fs, bounds={"v": (0, .5), "omega": (-6, 6)},
    ...                         units={"phi_e": "deg"})       # doctest: +SKIP
    """
    _library("simpful", "simpful", "from_simpful")
    source = f"simpful FuzzySystem {name!r}"
    if inference not in ("sugeno", "mamdani"):
        raise ValueError(f"{source}: inference must be 'sugeno' or "
                         f"'mamdani', got {inference!r}")
    in_labels = _names(inputs, TRACKING_ERROR, "inputs", source)
    out_labels = _names(outputs, COMMAND, "outputs", source)
    infer = (fuzzy_system.Sugeno_inference if inference == "sugeno"
             else fuzzy_system.Mamdani_inference)

    def function(x):
        for label, value in zip(in_labels, x):
            fuzzy_system.set_variable(label, value, verbose=False)
        result = infer(out_labels)
        return [result[label] for label in out_labels]

    return _controller(function, source, units,
                       _bounds(bounds, {}, source), name, dt)


def from_fuzzylite(engine, inputs=None, outputs=None, *, units=None,
                   bounds=None, name=None, dt=None):
    """A pyfuzzylite ``Engine`` as a tracking controller.

    Parameters
    ----------
    engine : fuzzylite.Engine
    inputs, outputs : dict, optional
        Signal -> fuzzylite variable name (default the signal names).
    units : dict, optional
        As :func:`from_skfuzzy`.
    bounds : dict, optional
        Default each output variable's ``[minimum, maximum]``.
    name : str, optional
        Default the engine's name.
    dt : float, optional

    Returns
    -------
    FuzzyController

    Notes
    -----
    pyfuzzylite pins numpy < 2, so it is not in this package's test
    environment; ``benchmarks/fuzzylite_fis.py`` checks this adapter in
    its own.
    """
    _library("fuzzylite", "pyfuzzylite", "from_fuzzylite")
    name = _system_name(name or engine.name or "fuzzylite")
    source = f"fuzzylite Engine {name!r}"
    in_vars = [engine.input_variable(n)
               for n in _names(inputs, TRACKING_ERROR, "inputs", source)]
    out_vars = [engine.output_variable(n)
                for n in _names(outputs, COMMAND, "outputs", source)]
    found = {s: (float(v.minimum), float(v.maximum))
             for s, v in zip(COMMAND, out_vars)}

    def function(x):
        for var, value in zip(in_vars, x):
            var.value = value
        engine.process()
        return [float(np.asarray(v.value).reshape(-1)[0]) for v in out_vars]

    return _controller(function, source, units,
                       _bounds(bounds, found, source), name, dt)
