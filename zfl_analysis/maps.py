"""Fuzzy maps in signal units: (D [m], phi_e [rad]) -> (v [m/s], omega [rad/s]).

A :class:`FuzzyMap` wraps an inference engine of :mod:`zfl_analysis.fuzzy`
with everything the robot side needs: conversion of signals to the rule
base's units (phi_e is in degrees in the paper's rule base), validation of
observations, and the guarantee that every command is finite and inside the
stated bounds.

The input domain (docs/method.md §2): an input in an angle unit (``deg`` or
``rad`` in the rule file; the signal is always in rad) is wrapped into
``(-pi, pi]``, because angles are periodic; the distance ``D`` must be
``>= 0``; every observation must be a finite real number (booleans,
strings, complex numbers, datetimes and masked arrays are refused).
"""
import math

import numpy as np

from ._angles import wrap_angle_array, wrap_angle_scalar
from ._checks import (YAW_RATE_LIMIT, as_finite_array, as_real, check_choice,
                      check_positive)
from ._params import ParamCheck, RuntimeParams
from .fuzzy import SugenoInference, ZFLInference, load_rule_base
from .fuzzy.firing import rule_firing
from .fuzzy.fis_engine import DEFAULT_POINTS, FisInference
from .fuzzy.fis_file import read_fis
from .fuzzy.fis_model import FIS
from .fuzzy.reshape import core_warp_key, with_warped_cores
from .fuzzy.sparse import fill_gaps, is_complete
from .fuzzy.type2 import IntervalType2Inference, check_fou
from .fuzzy.type_reduction import TYPE_REDUCERS
from .signals import TRACKING_ERROR as TRACKING_INPUTS

#: Angular-velocity bound presets, rad/s (docs/method.md, "omega_max").
OMEGA_MAX_PRESETS = {"rad_s": 6.0, "rpm": 6.0 * 2.0 * math.pi / 60.0}
#: Largest angular-velocity bound accepted, rad/s: a sanity bound
#: (:data:`zfl_analysis._checks.YAW_RATE_LIMIT`, 16 turns a second); the
#: arithmetic itself would hold far beyond it (docs/method.md §3).
OMEGA_MAX_LIMIT = YAW_RATE_LIMIT
#: Named Z-FL weight exponents (docs/method.md, "weight exponent").
P_PRESETS = {"default": 4.0, "paper-literal": 1.0, "kh-stabilised": 2.0}
#: Z-FL interpolations (``fuzzy_map(interpolation=)``) and the weight
#: exponent each uses when ``p`` is not given: eq. 13 over every rule with
#: the default 4, or Kóczy–Hirota's flanking rules with eq. 14's 1.
INTERPOLATIONS = {"shepard": 4.0, "kh": 1.0}
#: Largest Z-FL weight exponent accepted. Derived, not guessed (method.md
#: §5): the weights ``delta**-p`` of a non-matching observation are below
#: ``EXACT_MATCH_TOL**-p = 1e12**p``, and their sums with the consequents
#: stay finite while ``n_rules * M * 1e12**p <= DBL_MAX``
#: (:func:`~zfl_analysis.fuzzy.zfl.max_weight_exponent`): 25.44 for Table 1
#: at omega_max = 6 rad/s, 25.34 at :data:`OMEGA_MAX_LIMIT`. 25 is that
#: bound rounded down; a rule base whose own bound is lower is refused by
#: the engine with its bound.
P_MAX = 25.0
#: Variants of a fuzzy map kept (:class:`~zfl_analysis._params.RuntimeParams`
#: cache): one tuning population (at most 10 per tuned dimension, 40 for
#: fl2) over all its training scenarios is built once.
VARIANTS_KEPT = 64
#: What a map does with the absent cells of a sparse rule base
#: (``fuzzy_map(gaps=)``, docs/method.md §5b): ``"interpolate"`` from the
#: rules that exist (Z-FL only) or ``"fill"`` them from their neighbours
#: first (:func:`~zfl_analysis.fuzzy.sparse.fill_gaps`).
GAPS = ("interpolate", "fill")
#: Fuzzy maps known to :func:`fuzzy_map`.
FUZZY_MAPS = ("zfl", "fl1", "fl2")
_UNIT_FACTORS = {"deg": 180.0 / math.pi, "rad": 1.0, "m": 1.0, "": 1.0}
#: Rule-file units of an angle input: wrapped into (-pi, pi] (in rad).
_ANGLE_UNITS = ("deg", "rad")
#: The signal that is a distance, m: never negative.
_DISTANCE = "D"


def resolve_omega_max(omega_max):
    """Angular-velocity bound in rad/s from a preset name or a number.

    Parameters
    ----------
    omega_max : {"rad_s", "rpm"} or float
        A key of :data:`OMEGA_MAX_PRESETS` or a bound in rad/s.

    Returns
    -------
    float
        The bound, rad/s.

    Examples
    --------
    >>> resolve_omega_max("rpm")           # 6 rpm in rad/s
    0.6283185307179586
    >>> resolve_omega_max(2.5)
    2.5

    Raises
    ------
    ValueError, TypeError
        Unless a preset or a number in ``(0, OMEGA_MAX_LIMIT]`` rad/s.
    """
    if isinstance(omega_max, str):
        check_choice(omega_max, "omega_max preset", tuple(OMEGA_MAX_PRESETS))
        return OMEGA_MAX_PRESETS[omega_max]
    return check_positive(omega_max, "omega_max", high=OMEGA_MAX_LIMIT,
                          unit="rad/s")


def resolve_p(p):
    """Z-FL weight exponent from a preset name or a number in
    ``(0, P_MAX]``.

    Parameters
    ----------
    p : {"default", "paper-literal", "kh-stabilised"} or float
        A key of :data:`P_PRESETS` or the exponent itself (dimensionless).

    Returns
    -------
    float
        The exponent.

    Raises
    ------
    ValueError, TypeError
        Unless a preset or a number in ``(0, P_MAX]``.

    Examples
    --------
    >>> resolve_p("paper-literal"), resolve_p(3)
    (1.0, 3.0)
    """
    if isinstance(p, str):
        check_choice(p, "weight exponent preset", tuple(P_PRESETS))
        return P_PRESETS[p]
    return check_positive(p, "weight exponent p", high=P_MAX)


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

    Attributes
    ----------
    settings : dict
        The options that can change per call (``omega_max``, ``p``, ...):
        the ``params`` of a controller built on this map. Empty for a map
        built directly (only :func:`fuzzy_map` knows how to rebuild one).
    variants : RuntimeParams or None
        ``variants(params)`` is the map for those settings (this map for
        its own), built once per distinct value and cached; see
        :meth:`variant`.

    Examples
    --------
    >>> m = fuzzy_map("fl1")
    >>> m.input_names, m.output_names
    (('D', 'phi_e'), ('v', 'omega'))
    >>> m(np.array([[0.5, 0.0], [0.5, 0.3]])).round(4)   # (v [m/s], omega [rad/s])
    array([[0.5   , 0.    ],
           [0.    , 5.1566]])
    """

    def __init__(self, name, engine, rule_base, params=None):
        self.name, self.engine, self.rule_base = name, engine, rule_base
        self.params = dict(params or {})
        self.settings = {}
        self.variants = None
        self.input_names = rule_base.input_names
        self.output_names = rule_base.output_names
        self._what = "observations (" + ", ".join(self.input_names) + ")"
        try:
            scale = [_UNIT_FACTORS[v.unit] for v in rule_base.inputs]
        except KeyError as exc:
            raise ValueError(
                f"{rule_base.source}: input unit {exc.args[0]!r} is not one "
                f"of {sorted(_UNIT_FACTORS)}") from None
        self._scale = np.array(scale)
        self._scale_list = scale
        # per input: "angle" (wrapped), "distance" (>= 0) or None
        self._kinds = tuple(
            "angle" if v.unit in _ANGLE_UNITS
            else "distance" if v.name == _DISTANCE else None
            for v in rule_base.inputs)
        self._angle_cols = [j for j, k in enumerate(self._kinds)
                            if k == "angle"]
        self._distance_cols = [j for j, k in enumerate(self._kinds)
                               if k == "distance"]
        self._identity_scale = all(s == 1.0 for s in scale)
        self.bounds = np.array([o.bound for o in rule_base.outputs])  # (p, 2)
        self._lo, self._hi = self.bounds[:, 0], self.bounds[:, 1]
        self._bounds_list = self.bounds.tolist()

    @classmethod
    def from_fis(cls, fis, *, units=None, rename=None, name=None,
                 points=DEFAULT_POINTS, clip=True):
        """A map of a MATLAB FIS (a ``.fis`` path or a read
        :class:`~zfl_analysis.fuzzy.FIS`), in signal units.

        Parameters
        ----------
        fis : str, Path or FIS
        units : dict of str -> str, optional
            Unit of each input the FIS works in (``"m"``, ``"deg"``,
            ``"rad"`` or ``""``): a ``.fis`` file has no units. Default:
            ``D`` in m, ``phi_e`` in deg if its Range reaches beyond
            [-pi, pi], else rad (docs/method.md §20); an angle input is
            wrapped into (-pi, pi] and converted from the rad of the signal.
        rename : dict of str -> str, optional
            FIS variable name -> signal name, e.g. ``{"distance": "D"}``.
        name : str, optional
            The map's name (default the FIS's).
        points : int, default 101
            Samples of a Mamdani output (MATLAB's ``NumSamplePoints``).
        clip : bool, default True
            Clip inputs to their Range before evaluation.

        Returns
        -------
        FuzzyMap
            Inputs and outputs the FIS's variables; each command inside
            its output's Range.

        Examples
        --------
        >>> import zfl_analysis as zfl, tempfile, os
        >>> path = os.path.join(tempfile.mkdtemp(), "fl1.fis")
        >>> _ = zfl.fuzzy.write_fis(zfl.fuzzy_map("fl1"), path)
        >>> fmap = zfl.FuzzyMap.from_fis(path)
        >>> [round(c, 6) for c in fmap.evaluate(0.6, 0.2)]
        [0.0, 3.437747]
        """
        if not isinstance(fis, FIS):
            fis = read_fis(fis)
        if rename:
            fis = fis.renamed(dict(rename))
        default = {}
        for v in fis.inputs:
            if v.name == _DISTANCE:
                default[v.name] = "m"
            elif v.name == "phi_e":
                default[v.name] = ("deg" if max(abs(r) for r in v.range)
                                   > math.pi + 1e-9 else "rad")
        units = dict(default, **(units or {}))
        bad = {k: u for k, u in units.items() if u not in _UNIT_FACTORS}
        if bad:
            raise ValueError(f"{fis.source}: units {bad} are not among "
                             f"{sorted(_UNIT_FACTORS)}")
        fis = fis.with_units(units)
        engine = FisInference(fis, points=points, clip=clip)
        return cls(name or fis.name, engine, fis,
                   {"rule_base": fis.source, "fis_type": fis.type})

    def variant(self, **settings):
        """The same map with some :attr:`settings` changed.

        Parameters
        ----------
        **settings
            E.g. ``omega_max=1.0`` (rad/s, or a preset name) or ``p=2``.

        Returns
        -------
        FuzzyMap
            Built as :func:`fuzzy_map` would with those options (the same
            numbers as a map built that way), once per distinct value;
            this map itself for its own settings.

        Raises
        ------
        ValueError, TypeError
            For a setting the map does not have or an invalid value (the
            message names the key and the valid range).
        """
        if self.variants is None:
            if settings:
                raise ValueError(
                    f"fuzzy map {self.name!r} has no run-time settings (it "
                    "was not built by fuzzy_map); got "
                    f"{sorted(settings)}")
            return self
        unknown = sorted(set(settings) - set(self.settings))
        if unknown:
            raise ValueError(
                f"fuzzy map {self.name!r} has no setting(s) {unknown}; its "
                f"settings are {sorted(self.settings)}")
        return self.variants(dict(self.settings, **settings))

    def __repr__(self):
        return (f"<FuzzyMap {self.name!r}: ({', '.join(self.input_names)}) -> "
                f"({', '.join(self.output_names)}), "
                f"{self.rule_base.n_rules} rules from {self.rule_base.source}>")

    def _checked(self, Y, X):
        # method forms: the same ufuncs as np.all / np.clip without their
        # dispatch, which costs more than the arithmetic on a few rows
        if not np.isfinite(Y).all():
            bad = int(np.argmax(~np.all(np.isfinite(Y), axis=1)))
            raise FloatingPointError(
                f"fuzzy map {self.name!r} produced a non-finite command "
                f"{Y[bad].tolist()} for observation {X[bad].tolist()}")
        return Y.clip(self._lo, self._hi)

    def __call__(self, X):
        """Commands for a batch of observations.

        Parameters
        ----------
        X : array_like, shape (N, m)
            Observations in signal units (``D`` in m, >= 0; ``phi_e`` in
            rad, wrapped into ``(-pi, pi]``).

        Returns
        -------
        ndarray, shape (N, p)
            Commands, each inside its output's bound.
        """
        return self._batch(X, wrap=True)

    def rows(self, X, reliability=None):
        """As :meth:`__call__`, each row bit-identical to :meth:`evaluate`.

        For the lock-step batch simulator: an engine whose batch path
        orders its sums differently from its one-observation path offers
        ``evaluate_rows`` (the Z-FL engine); the others' ``__call__`` is
        already bit-identical row by row. `reliability` (Z-FL only): the
        observations' reliability term, one per row (docs/method.md §5c).
        """
        return self._batch(X, wrap=True, rows=True, reliability=reliability)

    def on_universe(self, X):
        """The rule base's function on its closed universe, for analysis.

        As :meth:`__call__` but angle inputs are not wrapped: ``-pi`` is
        the left edge of the ``phi_e`` universe (the command of the
        ``-180 deg`` terms), not ``+pi``. Control surfaces and slope
        profiles describe the interpolation between the rules this way;
        a controller never sees ``-pi`` (the DH block gives ``(-pi,
        pi]``). Values beyond the universe are clipped to its edge.
        """
        return self._batch(X, wrap=False)

    def _batch(self, X, wrap, rows=False, reliability=None):
        X, Xr = self._prepared(X, wrap)
        engine = (getattr(self.engine, "evaluate_rows", self.engine) if rows
                  else self.engine)
        if reliability is not None:
            return self._checked(engine(Xr, reliability=reliability), X)
        return self._checked(engine(Xr), X)

    def _prepared(self, X, wrap):
        """Checked observations in signal units and in the rule base's."""
        # the small batches of a root search (2-12 rows, thousands of
        # calls) pay these checks on every call: the common case (a finite
        # float64 (N, m) array, no negative distance, angles in range) is
        # decided with a few reductions; anything else takes the full path
        # with its messages (docs/method.md §2)
        m = len(self.input_names)
        if not (type(X) is np.ndarray and X.dtype == np.float64
                and X.ndim == 2 and X.shape[1] == m and np.isfinite(X).all()):
            X = as_finite_array(X, self._what, shape=(None, m))
        for j in self._distance_cols:
            col = X[:, j]
            if (col < 0.0).any():
                i = int(np.flatnonzero(col < 0.0)[0])
                raise ValueError(
                    f"{self._what}: {self.input_names[j]} is a distance and "
                    f"must be >= 0, got {float(X[i, j])!r} at index ({i}, "
                    f"{j})")
        if wrap and self._angle_cols and X.shape[0] and any(
                X[:, j].min() <= -math.pi or X[:, j].max() > math.pi
                for j in self._angle_cols):
            X = X.copy()                # never modify the caller's array
            X[:, self._angle_cols] = wrap_angle_array(X[:, self._angle_cols])
        # a huge finite D may overflow to +inf in a unit conversion; every
        # engine clips it to the universe edge, which is its meaning
        with np.errstate(over="ignore"):
            Xr = X if self._identity_scale else X * self._scale
        return X, Xr

    def in_rule_units(self, X):
        """Observations (N, m) in signal units, checked and wrapped as
        :meth:`__call__` does, in the rule base's units (``phi_e`` in deg
        for Table 1): what the engine sees, e.g. for plots on the terms'
        axes."""
        return self._prepared(X, wrap=True)[1].copy()

    def firing(self, X):
        """Rule activations for observations in signal units.

        Parameters
        ----------
        X : array_like, shape (m,) or (N, m)
            Observations as :meth:`__call__` takes them (``D`` in m, >= 0;
            ``phi_e`` in rad, wrapped into ``(-pi, pi]``).

        Returns
        -------
        RuleFiring
            :class:`~zfl_analysis.fuzzy.firing.RuleFiring`, ``values`` of
            shape ``(n_rules,)`` or ``(N, n_rules)``: Z-FL's normalised
            weights, Sugeno's firing strengths, or the type-2 firing
            intervals (``.lower``, ``.upper``), the rules named by their
            antecedent terms (``("VN", "SP")``); docs/method.md §19.

        Raises
        ------
        ValueError, TypeError
            For observations :meth:`__call__` refuses (same messages).

        Examples
        --------
        >>> import zfl_analysis as zfl
        >>> f = zfl.fuzzy_map("zfl").firing([[0.3, 0.4], [1.0, -0.1]])
        >>> f.values.shape, round(float(f.values[0].sum()), 12)
        ((2, 153), 1.0)
        """
        one = np.ndim(X) == 1
        # one observation as a batch of one, keeping its type for the
        # checks (a masked array stays masked and is refused)
        Xa = (X[None] if isinstance(X, np.ndarray) else [X]) if one else X
        _, Xr = self._prepared(Xa, wrap=True)
        result = rule_firing(self.engine, Xr)
        return result.take(0) if one else result

    def evaluate(self, *x, reliability=None):
        """Commands for one observation, e.g. ``evaluate(D, phi_e)``.

        Parameters
        ----------
        *x : float
            One real number per input, in signal units (``D`` in m, >= 0;
            ``phi_e`` in rad, wrapped into ``(-pi, pi]``).
        reliability : str, optional
            Z-FL only: the observation's reliability term R* for this call
            (default the map's ``observation_reliability``; the reliability
            path, docs/method.md §5c).

        Returns
        -------
        tuple of float
            One command per output (``(v, omega)``), inside the bounds.

        Raises
        ------
        TypeError
            For a value that is not a real number (None, bool, str,
            complex, an array, ...); the message names the observation.
        ValueError
            For a wrong number of values, a non-finite value or a negative
            distance (naming the observation).
        """
        if len(x) != len(self._scale_list):
            raise ValueError(
                f"evaluate() takes {len(self._scale_list)} values ("
                + ", ".join(self.input_names) + f"), got {len(x)}")
        xs = []
        for value, scale, name, kind in zip(x, self._scale_list,
                                            self.input_names, self._kinds):
            # as_real: a float passes on its fast path; anything float()
            # would reinterpret (True, "0.5", 1+0j, 10**400) is refused
            value = as_real(value, f"observation {name}")
            if kind == "angle":
                value = wrap_angle_scalar(value)
            elif kind == "distance" and value < 0.0:
                raise ValueError(f"observation {name} is a distance and must"
                                 f" be >= 0, got {value!r}")
            xs.append(value * scale)
        y = (self.engine.evaluate_one(xs) if reliability is None
             else self.engine.evaluate_one(xs, reliability=reliability))
        out = []
        for value, (lo, hi) in zip(y, self._bounds_list):
            value = float(value)
            if not math.isfinite(value):
                raise FloatingPointError(
                    f"fuzzy map {self.name!r} produced a non-finite command "
                    f"for observation {list(x)}")
            out.append(min(max(value, lo), hi))
        return tuple(out)


def fuzzy_map(name="zfl", *, omega_max="rad_s", p=None, rule_base=None,
              observation_reliability="U", type_reducer="km", fou_shrink=0.25,
              lower_height=0.5, interpolation="shepard", core_warp=None,
              gaps=None):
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
        It is the value of the rule file's ``scale = "omega_max"``; a
        loaded :class:`~zfl_analysis.fuzzy.RuleBase` keeps the scale it
        was loaded with (change it with :meth:`FuzzyMap.variant`).
    p : float or {"default", "paper-literal", "kh-stabilised"}, optional
        Z-FL weight exponent (1 is eq. 14 as printed); default 4, or 1
        with ``interpolation="kh"``. Ignored by ``fl1`` and ``fl2``.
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
    interpolation : {"shepard", "kh"}, default "shepard"
        ``zfl`` only: the rules eq. 13 averages over — ``"shepard"`` every
        rule (the paper's eq. 13, weights delta**-p), ``"kh"`` Kóczy–Hirota's
        original reasoning: only the four rules of the table cell around
        the observation (``docs/method.md`` §5).
    core_warp : dict of str -> float, optional
        Move the term cores of inputs ``"D"``, ``"phi_e"`` by a power warp
        (:func:`zfl_analysis.fuzzy.reshape.with_warped_cores`; 1 keeps
        them). A run-time setting (kept as
        :func:`~zfl_analysis.fuzzy.reshape.core_warp_key`), so that a
        lock-step batch of loops with different warps is one group
        (docs/method.md §16).
    gaps : {"interpolate", "fill"}, optional
        A sparse rule base (absent cells, docs/method.md §5b):
        ``"interpolate"`` evaluates the rules that exist (Z-FL only, its
        default); ``"fill"`` completes the table first with
        :func:`~zfl_analysis.fuzzy.sparse.fill_gaps` (each absent cell
        from its neighbours, the least reliable consequent reliability):
        the only choice, and the default, of ``fl1`` and ``fl2``, whose
        products of grades are 0 where only absent rules would fire. No
        effect on a complete rule base.

    Returns
    -------
    FuzzyMap
        Its :attr:`~FuzzyMap.settings` are the options above that the map
        can change per call (``omega_max`` if the rule base has an output
        scaled by it; ``p`` and ``observation_reliability`` for ``zfl``;
        ``type_reducer``, ``fou_shrink`` and ``lower_height`` for
        ``fl2``): the ``params`` of a controller built on it.

    Examples
    --------
    >>> m = fuzzy_map("zfl", omega_max="rpm")
    >>> float(m(np.array([[0.5, 1.0]]))[0, 1]) <= 2 * np.pi * 6 / 60   # rad/s
    True
    """
    check_choice(name, "fuzzy map", FUZZY_MAPS)
    w_max = resolve_omega_max(omega_max)
    spec = rule_base
    from_file = rule_base is None or not hasattr(rule_base, "n_rules")
    if from_file:
        rule_base = load_rule_base(rule_base, scales={"omega_max": w_max})
    if tuple(rule_base.input_names) != TRACKING_INPUTS:
        # the controllers, the analysis and the loop feed (D, phi_e) in
        # this order; a file declaring them otherwise would be mis-wired
        raise ValueError(
            f"rule base {rule_base.source} has inputs "
            f"{tuple(rule_base.input_names)}; a tracking map takes "
            f"{TRACKING_INPUTS} in this order: declare [inputs.D] before "
            "[inputs.phi_e] (and no other input)")
    if gaps is None:
        gaps = "interpolate" if name == "zfl" else "fill"
    check_choice(gaps, "gaps", GAPS)
    if name != "zfl" and gaps != "fill":
        raise ValueError(f"gaps={gaps!r}: the {name!r} map cannot "
                         "interpolate over absent rules (its grades multiply "
                         "to 0 there); use gaps='fill'")
    sparse = not is_complete(rule_base)
    if gaps == "fill" and sparse:
        rule_base = fill_gaps(rule_base)
    warp = core_warp_key(core_warp)
    base = rule_base                # unwarped: what a variant warps anew
    if warp is not None:
        rule_base = with_warped_cores(base, **dict(warp))
    scales = rule_base.scales
    if "omega_max" not in scales and not (isinstance(omega_max, str)
                                          and omega_max == "rad_s"):
        # the bound would be reported but never applied
        raise ValueError(
            f"omega_max={omega_max!r} has no effect on rule base "
            f"{rule_base.source}: none of its outputs has scale = "
            '"omega_max", so its consequents are absolute (rad/s as '
            "written); add the scale to the omega output or drop omega_max")
    # a loaded RuleBase keeps its own scale: record what it really is;
    # None: the rule base has no output scaled by omega_max
    recorded = scales.get("omega_max")
    if recorded is not None and recorded != w_max and not (
            isinstance(omega_max, str) and omega_max == "rad_s"):
        raise ValueError(
            f"omega_max={omega_max!r} ({w_max} rad/s) differs from the "
            f"omega_max = {recorded} rad/s rule base {rule_base.source} was "
            "loaded with; a loaded RuleBase keeps its scale: pass "
            "rule_base.rescaled(omega_max=...) or the file name")
    params = {"omega_max": recorded, "rule_base": rule_base.source}
    if sparse:
        params["gaps"] = gaps
    settings = {}
    if "omega_max" in scales:
        settings["omega_max"] = recorded
    settings["core_warp"] = warp
    check_choice(interpolation, "interpolation", INTERPOLATIONS)
    if name != "zfl" and interpolation != "shepard":
        raise ValueError(f"interpolation={interpolation!r} is a Z-FL option;"
                         f" the {name!r} map has none")
    if name == "zfl":
        p = resolve_p(INTERPOLATIONS[interpolation] if p is None else p)
        engine = ZFLInference(rule_base, p=p,
                              observation_reliability=observation_reliability,
                              rules="flanking" if interpolation == "kh"
                              else "all")
        params.update(p=p, observation_reliability=observation_reliability,
                      interpolation=interpolation)
        settings.update(p=p, observation_reliability=observation_reliability)
    elif name == "fl2":
        check_choice(type_reducer, "type reducer", TYPE_REDUCERS)
        fou_shrink = _check_fou_shrink(fou_shrink)
        lower_height = _check_lower_height(lower_height)
        engine = IntervalType2Inference(rule_base, type_reducer=type_reducer,
                                        fou_shrink=fou_shrink,
                                        lower_height=lower_height)
        params.update(type_reducer=type_reducer, fou_shrink=engine.fou_shrink,
                      lower_height=engine.lower_height)
        settings.update(type_reducer=type_reducer,
                        fou_shrink=engine.fou_shrink,
                        lower_height=engine.lower_height)
    else:
        engine = SugenoInference(rule_base)
    fmap = FuzzyMap(name, engine, rule_base, params)
    options = dict(p=p, observation_reliability=observation_reliability,
                   type_reducer=type_reducer, fou_shrink=fou_shrink,
                   lower_height=lower_height, interpolation=interpolation,
                   core_warp=warp, gaps=gaps)

    def rebuild(**changed):
        """The map for other settings, as fuzzy_map builds it."""
        opts = dict(options, **changed)
        w = opts.pop("omega_max", "rad_s" if recorded is None else recorded)
        if from_file and w != recorded:   # reload: the numbers of a new map
            return fuzzy_map(name, omega_max=w, rule_base=spec, **opts)
        # the same scale (a file loads to the same numbers every time: no
        # need to parse it again) or a loaded RuleBase
        rb = base.rescaled(omega_max=w) if "omega_max" in scales else base
        return fuzzy_map(name, rule_base=rb, **opts)

    fmap.settings = settings
    fmap.variants = RuntimeParams(
        f"fuzzy map {name!r}", settings,
        {k: _SETTING_CHECKS[k](rule_base) for k in settings}, rebuild,
        default_settings=fmap, maxsize=VARIANTS_KEPT)
    return fmap


def _real_or_nan(value, name):
    """`value` as a float for check_fou: a bool or a string is a TypeError
    here; NaN, inf and 10**400 go on to be refused with the valid range."""
    try:
        return as_real(value, name)
    except ValueError:
        return float(value) if isinstance(value, float) else math.nan


def _check_fou_shrink(value):
    return check_fou(_real_or_nan(value, "fou_shrink (rho)"), 1.0)[0]


def _check_lower_height(value):
    return check_fou(0.0, _real_or_nan(value, "lower_height (h_L)"))[1]


def _check_reliability_term(rule_base):
    terms = tuple(rule_base.reliability)

    def check(value):
        return check_choice(value, "observation reliability term", terms)
    return ParamCheck(check, "a reliability term of the rule base, one of "
                      + ", ".join(repr(t) for t in terms))


#: Run-time checks of the settings of a fuzzy map, given its rule base.
_SETTING_CHECKS = {
    "omega_max": lambda rb: ParamCheck(
        resolve_omega_max, "a positive, finite angular-velocity bound in "
        f"rad/s, at most {OMEGA_MAX_LIMIT:g}, or a preset " + ", ".join(
            f"{k!r} ({v:.4g} rad/s)" for k, v in OMEGA_MAX_PRESETS.items())),
    "p": lambda rb: ParamCheck(
        resolve_p, f"a positive, finite weight exponent, at most {P_MAX:g},"
        " or a preset "
        + ", ".join(f"{k!r} ({v:g})" for k, v in P_PRESETS.items())),
    "observation_reliability": _check_reliability_term,
    "type_reducer": lambda rb: ParamCheck(
        lambda v: check_choice(v, "type reducer", TYPE_REDUCERS),
        "one of " + ", ".join(repr(t) for t in TYPE_REDUCERS)),
    "fou_shrink": lambda rb: ParamCheck(
        _check_fou_shrink, "a number rho with 0 <= rho < 1"),
    "lower_height": lambda rb: ParamCheck(
        _check_lower_height, "a number h_L with 0 < h_L <= 1"),
    "core_warp": lambda rb: ParamCheck(
        core_warp_key, "None or a dict of input name ("
        + ", ".join(repr(v.name) for v in rb.inputs)
        + ") -> warp exponent > 0"),
}
