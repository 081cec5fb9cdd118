"""The paper's fuzzy controllers: Z-FL, type-1 FL and interval type-2 FL.

Each is a static fuzzy map of ``(D, phi_e)`` behind the DH block
(:func:`~zfl_analysis.systems.fuzzy_map.fuzzy_controller`); the three
differ only in the map (:func:`zfl_analysis.fuzzy_map`). Their specs are
declared here and registered by :mod:`zfl_analysis.systems.controllers`.
"""
from ...maps import (GAPS, INTERPOLATIONS, OMEGA_MAX_LIMIT,
                     OMEGA_MAX_PRESETS, P_MAX, P_PRESETS, fuzzy_map)
from ..fuzzy_map import fuzzy_controller
from .spec import ControllerSpec, Option, Tunable

__all__ = ["zfl_controller", "fl1_controller", "fl2_controller", "SPECS"]


def _build(map_name, omega_max, rule_base, composed, name, dt, map_options,
           core_warp=None, reliability_by_age=None):
    if core_warp is not None and not isinstance(core_warp, dict):
        raise TypeError(f"core_warp must be a dict of input name -> warp "
                        f"exponent, e.g. {{'phi_e': 1.3}}, got {core_warp!r}")
    # the warp is a run-time setting of the map (a lock-step batch of
    # different warps is one group); {} is no warp, as before
    fmap = fuzzy_map(map_name, omega_max=omega_max, rule_base=rule_base,
                     core_warp=core_warp or None, **map_options)
    return fuzzy_controller(fmap, name=name, dt=dt, composed=composed,
                            reliability_by_age=reliability_by_age)


def zfl_controller(*, omega_max="rad_s", rule_base=None, composed=False,
                   name=None, dt=None, core_warp=None, reliability_by_age=None,
                   **map_options):
    """The paper's Z-FL controller (alpha-cut interpolation, GMIR).

    Parameters
    ----------
    omega_max : {"rad_s", "rpm"} or float, default "rad_s"
        Angular-velocity bound: 6 rad/s, 6 rpm, or rad/s.
    rule_base : str, Path or RuleBase, optional
        Default the paper's Table 1.
    composed : bool, default False
        Build the explicit DH + map interconnect instead of one block.
    name : str, optional
        System name (default the map's).
    dt : float, optional
        Sample time, s (default: adopt the loop's).
    core_warp : dict of str -> float, optional
        Move the term cores of inputs ``"D"``, ``"phi_e"`` by a power warp
        (:func:`zfl_analysis.fuzzy.reshape.warped_cores`: ordered,
        symmetric, same universe; 1 = unchanged); what tuning and the
        sensitivity sweep vary.
    reliability_by_age : sequence of str, optional
        The reliability path (docs/method.md §5c): the observation's
        reliability term by measurement age, e.g. ``("A", "U", "S")``
        ("A" for a fresh measurement, "U" after one missed update, "S"
        when older). Adds the input ``meas_age`` (samples since the last
        received measurement); replaces ``observation_reliability``.
    **map_options
        ``p`` (weight exponent, default 4; 1 with ``interpolation="kh"``),
        ``observation_reliability``, ``interpolation`` (``"shepard"`` or
        ``"kh"``) and ``gaps`` (``"interpolate"`` or ``"fill"``, a sparse
        rule base) of :func:`zfl_analysis.fuzzy_map`.

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``xr, yr, x, y, theta`` (m, rad), and ``meas_age``
        (samples) with `reliability_by_age`; outputs ``v`` (m/s),
        ``omega`` (rad/s).

    Examples
    --------
    >>> import zfl_analysis as zfl
    >>> ctrl = zfl.controller("zfl", reliability_by_age=("A", "U", "S"))
    >>> ctrl.input_labels
    ['xr', 'yr', 'x', 'y', 'theta', 'meas_age']
    """
    return _build("zfl", omega_max, rule_base, composed, name, dt,
                  map_options, core_warp, reliability_by_age)


def fl1_controller(*, omega_max="rad_s", rule_base=None, composed=False,
                   name=None, dt=None, core_warp=None):
    """Type-1 zero-order Sugeno controller on the same rules (the paper's FL).

    Parameters as :func:`zfl_controller`, without map options.
    """
    return _build("fl1", omega_max, rule_base, composed, name, dt, {},
                  core_warp)


def fl2_controller(*, omega_max="rad_s", rule_base=None, composed=False,
                   name=None, dt=None, core_warp=None, **map_options):
    """Interval type-2 Sugeno controller (FOU, Karnik-Mendel): FL-Type 2.

    Parameters as :func:`zfl_controller`; `map_options` are
    ``type_reducer``, ``fou_shrink`` and ``lower_height`` of
    :func:`zfl_analysis.fuzzy_map`.
    """
    return _build("fl2", omega_max, rule_base, composed, name, dt,
                  map_options, core_warp)


# The ranges are the maps' own (maps.OMEGA_MAX_LIMIT, maps.P_MAX, the FOU
# parameters), so zfl.controller refuses what fuzzy_map would, before
# building anything.
_COMMON = (
    Option("omega_max", "angular-velocity bound, rad/s, or a preset",
           kind="float", low=0.0, high=OMEGA_MAX_LIMIT, open_low=True,
           presets=tuple(OMEGA_MAX_PRESETS)),
    Option("rule_base", "TOML rule-base file or RuleBase (default Table 1)"),
    Option("composed", "explicit DH + map interconnect", kind="bool"),
    Option("name", "system name", kind="str"),
    Option("dt", "sample time, s (None: the loop's; 0: continuous)",
           kind="float", low=0.0, allow_none=True),
    Option("core_warp", "power warp of the term cores by input, e.g. "
           "{'phi_e': 1.3} (1: unchanged)"),
)
#: The cores the paper leaves open, as one warp exponent per input; 0.5
#: and 2 move the innermost phi_e core from 5 deg to 17 deg and 0.8 deg.
_CORE_WARPS = (Tunable("core_warp.D", 0.5, 2.0, "log",
                       "distance cores, power warp"),
               Tunable("core_warp.phi_e", 0.5, 2.0, "log",
                       "heading cores, power warp"))
#: The real robot's wheel-speed reading of the paper (6 rpm, docs/method.md §3).
_SEC_V = {"real_robot": {"omega_max": "rpm"}}

SPECS = (
    ControllerSpec(
        "zfl", zfl_controller, "Z-FL",
        "Z-number fuzzy logic: alpha-cut interpolation + GMIR (the paper)",
        group="paper", order=0, cost=1.5, presets=_SEC_V,
        options=_COMMON + (
            Option("p", "weight exponent of the interpolation, or a preset "
                   "(at most P_MAX: beyond, the weights overflow)",
                   kind="float", low=0.0, high=P_MAX, open_low=True,
                   presets=tuple(P_PRESETS)),
            Option("observation_reliability",
                   "reliability term of the observation", kind="str"),
            Option("interpolation", "shepard (eq. 13 over every rule) or kh "
                   "(Koczy-Hirota: the four rules flanking the observation)",
                   kind="str", presets=tuple(INTERPOLATIONS)),
            Option("gaps", "a sparse rule base: interpolate over the rules "
                   "that exist, or fill the absent cells from their "
                   "neighbours", kind="str", presets=GAPS),
            Option("reliability_by_age", "observation reliability term by "
                   "measurement age, e.g. ('A', 'U', 'S'); adds the input "
                   "meas_age")),
        tunable=(Tunable("p", 1.0, 8.0, doc="interpolation weight exponent"),)
        + _CORE_WARPS),
    ControllerSpec(
        "fl1", fl1_controller, "FL",
        "type-1 zero-order Sugeno fuzzy logic on the same rules",
        group="paper", order=1, presets=_SEC_V, options=_COMMON,
        tunable=_CORE_WARPS),
    ControllerSpec(
        "fl2", fl2_controller, "FL-Type 2",
        "interval type-2 Sugeno fuzzy logic (FOU, Karnik-Mendel) on the "
        "same rules",
        group="paper", order=2, presets=_SEC_V,
        options=_COMMON + (
            Option("type_reducer", "km, ekm or exhaustive", kind="str",
                   presets=("km", "ekm", "exhaustive")),
            Option("fou_shrink", "inward shift of the lower feet (rho)",
                   kind="float", low=0.0, high=1.0, open_high=True),
            Option("lower_height", "height of the lower membership (h_L)",
                   kind="float", low=0.0, high=1.0, open_low=True)),
        tunable=(Tunable("fou_shrink", 0.0, 0.9, doc="FOU width"),
                 Tunable("lower_height", 0.1, 1.0, doc="lower height"))
        + _CORE_WARPS),
)
