"""Controller factories, reachable by name through :func:`controller`.

Every controller is a python-control ``NonlinearIOSystem`` with inputs
``xr, yr, x, y, theta`` and outputs ``v, omega``. New controllers register
a factory with :func:`register_controller`.
"""
from ..._checks import check_choice

_FACTORIES = {}
_DESCRIPTIONS = {}
_NEEDS_SCENARIO = set()


def register_controller(name, factory, description="", needs_scenario=False):
    """Make `factory(**options)` available as ``controller(name, ...)``.

    Parameters
    ----------
    name : str
    factory : callable
        Returns a system with inputs ``xr, yr, x, y, theta`` and outputs
        ``v, omega``.
    description : str
        One line for listings.
    needs_scenario : bool, default False
        If True, :func:`zfl_analysis.run` passes ``scenario=`` (the
        :class:`~zfl_analysis.scenarios.Scenario`, e.g. for a preview of the
        reference or its derivatives) and ``dt=`` (its sample time, s) to
        the factory.
    """
    _FACTORIES[name] = factory
    _DESCRIPTIONS[name] = description
    if needs_scenario:
        _NEEDS_SCENARIO.add(name)
    else:
        _NEEDS_SCENARIO.discard(name)


def needs_scenario(name):
    """True if the controller's factory takes ``scenario=`` and ``dt=``."""
    return name in _NEEDS_SCENARIO


def available_controllers():
    """Names of the registered controllers, with one-line descriptions."""
    return dict(_DESCRIPTIONS)


def controller(name="zfl", **options):
    """Build a tracking controller by name.

    Parameters
    ----------
    name : str
        ``"zfl"`` (Z-number fuzzy logic, the paper's controller) or
        ``"fl1"`` (type-1 Sugeno baseline); see
        :func:`available_controllers` for all.
    **options
        Passed to the controller's factory. The fuzzy controllers take
        ``omega_max`` (``"rad_s"`` default, ``"rpm"`` or rad/s), ``p``
        (Z-FL weight exponent, default 4), ``rule_base`` (a file or
        RuleBase), ``observation_reliability``, ``composed``, ``name``
        and ``dt``.

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``xr, yr, x, y, theta``; outputs ``v, omega``.
    """
    check_choice(name, "controller", tuple(_FACTORIES))
    return _FACTORIES[name](**options)


def _fuzzy_factory(map_name):
    # options each map understands beyond the common ones
    specific = {"zfl": ("p", "observation_reliability"),
                "fl2": ("type_reducer", "fou_shrink", "lower_height")}

    def factory(*, omega_max="rad_s", rule_base=None, composed=False,
                name=None, dt=None, **map_options):
        from ...maps import fuzzy_map
        from ..fuzzy_map import fuzzy_controller

        unknown = sorted(set(map_options) - set(specific.get(map_name, ())))
        if unknown:
            raise TypeError(
                f"controller {map_name!r} got unexpected option(s) {unknown};"
                " it takes omega_max, rule_base, composed, name, dt"
                + "".join(f", {o}" for o in specific.get(map_name, ())))
        fmap = fuzzy_map(map_name, omega_max=omega_max, rule_base=rule_base,
                         **map_options)
        return fuzzy_controller(fmap, name=name, dt=dt, composed=composed)

    return factory


register_controller("zfl", _fuzzy_factory("zfl"),
                    "Z-number fuzzy logic: alpha-cut interpolation + GMIR (the paper)")
register_controller("fl1", _fuzzy_factory("fl1"),
                    "type-1 zero-order Sugeno fuzzy logic on the same rules")
register_controller("fl2", _fuzzy_factory("fl2"),
                    "interval type-2 Sugeno fuzzy logic (FOU, Karnik-Mendel) on the same rules")

from .classic import kanayama as _kanayama, purepursuit as _purepursuit  # noqa: E402

register_controller("kanayama", _kanayama,
                    "Kanayama et al. (1990) tracking law (reference heading, "
                    "speed, turn rate)", needs_scenario=True)
register_controller("purepursuit", _purepursuit,
                    "pure pursuit of the reference 0.5 s ahead, arc-time speed law",
                    needs_scenario=True)
from .fuzzy_pid import fuzzy_pid_controller as _flpid  # noqa: E402
register_controller("flpid", _flpid, "Zhao fuzzy gain-scheduled PID, two loops (Mamdani min-max, centroid)", needs_scenario=True)

from .nmpc import nmpc as _nmpc  # noqa: E402
register_controller("nmpc", _nmpc, "nonlinear MPC (CasADi multiple shooting; IPOPT, FATROP, GN-SQP / RTI), 1 s preview", needs_scenario=True)

__all__ = ["controller", "register_controller", "available_controllers",
           "needs_scenario"]
