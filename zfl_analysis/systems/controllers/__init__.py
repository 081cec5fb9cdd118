"""Controllers by name: the registry of :class:`~.spec.ControllerSpec`.

Every controller is a python-control ``NonlinearIOSystem`` with inputs
``xr, yr, x, y, theta`` and outputs ``v, omega``. Each controller module
declares its :class:`~.spec.ControllerSpec` (label, group, options,
presets, tunable space) beside its factory; this module registers them.
A controller of your own is one call::

    import zfl_analysis as zfl
    from zfl_analysis.systems.controllers import ControllerSpec, Option

    def my_controller(*, gain=1.0, name="mine"):
        ...                                     # returns an nlsys

    zfl.register_controller(ControllerSpec(
        "mine", my_controller, "Mine", "my tracking law",
        options=(Option("gain", "a gain, 1/s", kind="float", low=0),)))

after which ``zfl.controller("mine")``, ``zfl.run("mine", ...)``, the
reproduce grids (also on worker processes and Dask clusters: a grid task
carries the spec) and ``zfl-analysis run --controller mine`` know it.
"""
from ..._checks import check_choice
from . import classic, fuzzy, fuzzy_pid, nmpc
from .spec import CONFIGURATIONS, GROUPS, ControllerSpec, Option, Tunable

__all__ = ["controller", "register_controller", "available_controllers",
           "controller_spec", "controller_specs", "needs_scenario",
           "ensure_registered", "ControllerSpec", "Option", "Tunable",
           "GROUPS", "CONFIGURATIONS"]

_SPECS = {}


def register_controller(spec, factory=None, description="",
                        needs_scenario=False, **fields):
    """Make a controller available by name.

    Parameters
    ----------
    spec : ControllerSpec or str
        The controller's spec; or, for a quick registration, its name,
        with `factory`, `description`, `needs_scenario` and any further
        :class:`ControllerSpec` fields (``label`` defaults to the name,
        and undeclared options are passed to the factory unchecked).
    factory : callable, optional
        Only with a name: returns a system with inputs ``xr, yr, x, y,
        theta`` and outputs ``v, omega``.

    Returns
    -------
    ControllerSpec
        The registered spec (a later registration of the same name
        replaces it).
    """
    if not isinstance(spec, ControllerSpec):
        fields.setdefault("label", spec)
        spec = ControllerSpec(spec, factory, description=description,
                              needs_scenario=needs_scenario, **fields)
    elif factory is not None or fields:
        raise TypeError("register_controller(spec) takes no other arguments")
    _SPECS[spec.name] = spec
    return spec


def ensure_registered(spec):
    """Register `spec` unless a controller of that name is registered.

    Used by workers that receive a spec with a grid task; returns the
    registered spec of that name.
    """
    return _SPECS.setdefault(spec.name, spec)


def controller_spec(name):
    """The :class:`ControllerSpec` registered as `name`.

    Raises
    ------
    ValueError
        If `name` is not registered (the message lists the names).
    """
    check_choice(name, "controller", tuple(_SPECS))
    return _SPECS[name]


def controller_specs():
    """All registered specs: the paper's four in the paper's order, then
    the rest by their ``order`` and registration."""
    ranked = sorted(enumerate(_SPECS.values()),
                    key=lambda kv: (not kv[1].is_paper, kv[1].order, kv[0]))
    return tuple(spec for _, spec in ranked)


def needs_scenario(name):
    """True if the controller's factory takes ``scenario=`` and ``dt=``."""
    return controller_spec(name).needs_scenario


def available_controllers():
    """Names of the registered controllers, in registration order, with
    one-line descriptions (:func:`controller_specs` gives the paper's
    order)."""
    return {s.name: s.description for s in _SPECS.values()}


def controller(name="zfl", /, **options):
    """Build a tracking controller by name.

    Parameters
    ----------
    name : str
        ``"zfl"`` (Z-number fuzzy logic, the paper's controller) or
        ``"fl1"`` (type-1 Sugeno baseline); see
        :func:`available_controllers` for all. Positional only, so that
        ``name=`` is the system-name option of the controller.
    **options
        Options declared by the controller's spec
        (``controller_spec(name).options``). The fuzzy controllers take
        ``omega_max`` (``"rad_s"`` default, ``"rpm"`` or rad/s), ``p``
        (Z-FL weight exponent, default 4), ``rule_base`` (a file or
        RuleBase), ``observation_reliability``, ``composed``, ``name``
        (the system's name) and ``dt``.

    Returns
    -------
    control.NonlinearIOSystem
        Inputs ``xr, yr, x, y, theta``; outputs ``v, omega``.

    Raises
    ------
    TypeError
        For an option the controller does not take.
    ValueError
        For an unknown name or an option value out of its range.

    Examples
    --------
    >>> import zfl_analysis as zfl
    >>> zfl.controller("fl1").output_labels
    ['v', 'omega']
    """
    return controller_spec(name).build(**options)


for _module in (fuzzy, classic, fuzzy_pid, nmpc):
    for _spec in _module.SPECS:
        register_controller(_spec)
del _module, _spec
