"""Fuzzy maps in signal units: (D [m], phi_e [rad]) -> (v [m/s], omega [rad/s]).

A :class:`FuzzyMap` wraps an inference engine of :mod:`zfl_analysis.fuzzy`
with everything the robot side needs: conversion of signals to the rule
base's units (phi_e is in degrees in the paper's rule base), validation of
observations, and the guarantee that every command is finite and inside the
stated bounds.
"""
import math

import numpy as np

from ._checks import as_finite_array, check_choice, check_positive
from .fuzzy import SugenoInference, ZFLInference, load_rule_base
from .fuzzy.type2 import IntervalType2Inference

#: Angular-velocity bound presets, rad/s (docs/method.md, "omega_max").
OMEGA_MAX_PRESETS = {"rad_s": 6.0, "rpm": 6.0 * 2.0 * math.pi / 60.0}
#: Named Z-FL weight exponents (docs/method.md, "weight exponent").
P_PRESETS = {"default": 4.0, "paper-literal": 1.0, "kh-stabilised": 2.0}
#: Fuzzy maps known to :func:`fuzzy_map`.
FUZZY_MAPS = ("zfl", "fl1", "fl2")
_UNIT_FACTORS = {"deg": 180.0 / math.pi, "rad": 1.0, "m": 1.0, "": 1.0}


def resolve_omega_max(omega_max):
    """Angular-velocity bound in rad/s from a preset name or a number."""
    if isinstance(omega_max, str):
        check_choice(omega_max, "omega_max preset", tuple(OMEGA_MAX_PRESETS))
        return OMEGA_MAX_PRESETS[omega_max]
    return check_positive(omega_max, "omega_max")


def resolve_p(p):
    """Z-FL weight exponent from a preset name or a positive number."""
    if isinstance(p, str):
        check_choice(p, "weight exponent preset", tuple(P_PRESETS))
        return P_PRESETS[p]
    return check_positive(p, "weight exponent p")


class FuzzyMap:
    """A fuzzy controller's static map from tracking error to commands.

    Call it with an (N, m) array of observations in signal units (columns
    in the order of :attr:`input_names`, by default ``(D [m], phi_e [rad])``)
    to get an (N, p) array of commands (``(v [m/s], omega [rad/s])``), or
    use :meth:`evaluate` for one observation on the per-step path.

    Parameters
    ----------
    name : str
        Label of the map (``"zfl"``, ``"fl1"``, ...).
    engine : object
        Inference engine with ``__call__(X)`` and ``evaluate_one(x)`` in the
        rule base's units.
    rule_base : RuleBase
    params : dict, optional
        The choices the map was built with (for records and plots).
    """

    def __init__(self, name, engine, rule_base, params=None):
        self.name, self.engine, self.rule_base = name, engine, rule_base
        self.params = dict(params or {})
        self.input_names = rule_base.input_names
        self.output_names = rule_base.output_names
        try:
            scale = [_UNIT_FACTORS[v.unit] for v in rule_base.inputs]
        except KeyError as exc:
            raise ValueError(
                f"{rule_base.source}: input unit {exc.args[0]!r} is not one "
                f"of {sorted(_UNIT_FACTORS)}") from None
        self._scale = np.array(scale)
        self._scale_list = scale
        self._identity_scale = all(s == 1.0 for s in scale)
        self.bounds = np.array([o.bound for o in rule_base.outputs])  # (p, 2)
        self._lo, self._hi = self.bounds[:, 0], self.bounds[:, 1]
        self._bounds_list = self.bounds.tolist()

    def __repr__(self):
        return (f"<FuzzyMap {self.name!r}: ({', '.join(self.input_names)}) -> "
                f"({', '.join(self.output_names)}), "
                f"{self.rule_base.n_rules} rules from {self.rule_base.source}>")

    def _checked(self, Y, X):
        if not np.all(np.isfinite(Y)):
            bad = int(np.argmax(~np.all(np.isfinite(Y), axis=1)))
            raise FloatingPointError(
                f"fuzzy map {self.name!r} produced a non-finite command "
                f"{Y[bad].tolist()} for observation {X[bad].tolist()}")
        return np.clip(Y, self._lo, self._hi)

    def __call__(self, X):
        """Commands for a batch of observations.

        Parameters
        ----------
        X : array_like, shape (N, m)
            Observations in signal units (``D`` in m, ``phi_e`` in rad).

        Returns
        -------
        ndarray, shape (N, p)
            Commands, each inside its output's bound.
        """
        X = as_finite_array(X, "observations (" + ", ".join(self.input_names)
                            + ")", shape=(None, len(self.input_names)))
        # a huge finite value may overflow to +-inf in the unit conversion;
        # every engine clips it to the universe edge, which is its meaning
        with np.errstate(over="ignore"):
            Xr = X if self._identity_scale else X * self._scale
        return self._checked(self.engine(Xr), X)

    def evaluate(self, *x):
        """Commands for one observation, e.g. ``evaluate(D, phi_e)``.

        Returns
        -------
        tuple of float
            One command per output (``(v, omega)``), inside the bounds.
        """
        if len(x) != len(self._scale_list):
            raise ValueError(
                f"evaluate() takes {len(self._scale_list)} values ("
                + ", ".join(self.input_names) + f"), got {len(x)}")
        xs = []
        for value, scale, name in zip(x, self._scale_list, self.input_names):
            value = float(value)
            if not math.isfinite(value):
                raise ValueError(f"observation {name} must be finite, "
                                 f"got {value!r}")
            xs.append(value * scale)
        y = self.engine.evaluate_one(xs)
        out = []
        for value, (lo, hi) in zip(y, self._bounds_list):
            value = float(value)
            if not math.isfinite(value):
                raise FloatingPointError(
                    f"fuzzy map {self.name!r} produced a non-finite command "
                    f"for observation {list(x)}")
            out.append(min(max(value, lo), hi))
        return tuple(out)


def fuzzy_map(name="zfl", *, omega_max="rad_s", p=4, rule_base=None,
              observation_reliability="U", type_reducer="km", fou_shrink=0.25,
              lower_height=0.5):
    """Build a fuzzy map by name.

    Parameters
    ----------
    name : {"zfl", "fl1", "fl2"}
        ``"zfl"``: the paper's Z-number fuzzy logic (alpha-cut interpolation
        and GMIR). ``"fl1"``: the type-1 zero-order Sugeno baseline on the
        same rules and membership functions, reliabilities neglected.
        ``"fl2"``: the interval type-2 Sugeno baseline (FOU around the same
        MFs, Karnik-Mendel type reduction).
    omega_max : {"rad_s", "rpm"} or float, default "rad_s"
        Angular-velocity bound: preset ``"rad_s"`` = 6 rad/s, ``"rpm"`` =
        6 rpm = 0.628 rad/s (the paper's letter), or a value in rad/s.
    p : float or {"default", "paper-literal", "kh-stabilised"}, default 4
        Z-FL weight exponent (1 is eq. 14 as printed). Ignored by ``fl1``.
    rule_base : str, Path or RuleBase, optional
        A rule-base file (TOML, see ``zfl_analysis/data/paper_table1.toml``)
        or a loaded :class:`~zfl_analysis.fuzzy.RuleBase`; default the
        paper's Table 1.
    observation_reliability : str, default "U"
        Reliability term R* of every observation (Z-FL only).
    type_reducer : {"km", "ekm", "exhaustive"}, default "km"
        ``fl2`` only: Karnik-Mendel, enhanced KM, or the exhaustive
        switch-point formula (all exact).
    fou_shrink : float in [0, 1), default 0.25
        ``fl2`` only: rho, each lower-MF foot moves inward by this fraction
        of its side's width.
    lower_height : float in (0, 1], default 0.5
        ``fl2`` only: h_L, the height of the lower MFs.

    Returns
    -------
    FuzzyMap
    """
    check_choice(name, "fuzzy map", FUZZY_MAPS)
    w_max = resolve_omega_max(omega_max)
    if rule_base is None or not hasattr(rule_base, "n_rules"):
        rule_base = load_rule_base(rule_base, scales={"omega_max": w_max})
    params = {"omega_max": w_max, "rule_base": rule_base.source}
    if name == "zfl":
        p = resolve_p(p)
        engine = ZFLInference(rule_base, p=p,
                              observation_reliability=observation_reliability)
        params.update(p=p, observation_reliability=observation_reliability)
    elif name == "fl2":
        engine = IntervalType2Inference(rule_base, type_reducer=type_reducer,
                                        fou_shrink=fou_shrink,
                                        lower_height=lower_height)
        params.update(type_reducer=type_reducer, fou_shrink=engine.fou_shrink,
                      lower_height=engine.lower_height)
    else:
        engine = SugenoInference(rule_base)
    return FuzzyMap(name, engine, rule_base, params)
