"""What the package knows about a controller, declared once: :class:`ControllerSpec`.

A controller module declares its spec beside its factory and registers it
(:func:`~zfl_analysis.systems.controllers.register_controller`). Every
other part of the package — the reproduce grids, the claims, figure labels,
the command line, the README's controller table — reads the spec instead
of repeating the controller's name, label or settings.

>>> from zfl_analysis.systems.controllers import controller_spec
>>> spec = controller_spec("kanayama")
>>> spec.label, spec.group, spec.preset("real_robot")["K_y"]
('Kanayama', 'rival', 4.0)
"""
from dataclasses import dataclass, field
import math
import numbers

import numpy as np

from ..._numbers import TABLE_DIGITS, check_digits

__all__ = ["Option", "Tunable", "ControllerSpec", "GROUPS", "CONFIGURATIONS"]

#: Groups of controllers: the paper's four, and what a user would pick
#: instead (drawn as marked extras, never in a verdict on the paper).
GROUPS = ("paper", "rival")
#: Configurations a preset can name: ``"sim"`` (the paper's Sec. IV, h =
#: 0.05 s) and ``"real_robot"`` (Sec. V, h = 1 s, start heading 0).
CONFIGURATIONS = ("sim", "real_robot")
_TRANSFORMS = ("linear", "log")


@dataclass(frozen=True)
class Option:
    """One keyword option of a controller's factory.

    Parameters
    ----------
    name : str
        Keyword of the factory.
    doc : str
        One line, with the unit.
    kind : {"float", "int", "bool", "str", "any"}, default "any"
        Type checked by :meth:`validate` (``"any"``: left to the factory).
    low, high : float, optional
        Bounds of a number (inclusive unless `open_low` / `open_high`).
    open_low : bool, default False
        `low` itself is excluded (e.g. a gain that must be positive).
    presets : tuple of str
        Names accepted besides a number (e.g. ``("rad_s", "rpm")``).
    open_high : bool, default False
        `high` itself is excluded (e.g. a fraction that must stay below 1).
    allow_none : bool, default False
        None is accepted too (e.g. "the loop's time base", "the default").
    """

    name: str
    doc: str = ""
    kind: str = "any"
    low: float = None
    high: float = None
    open_low: bool = False
    presets: tuple = ()
    open_high: bool = False
    allow_none: bool = False

    def __post_init__(self):
        if self.kind not in ("float", "int", "bool", "str", "any"):
            raise ValueError(f"option {self.name!r}: unknown kind {self.kind!r}")

    @property
    def range_text(self):
        """The valid values, for messages and help."""
        parts = []
        if self.kind in ("float", "int"):
            lo = "-inf" if self.low is None else f"{self.low:g}"
            hi = "inf" if self.high is None else f"{self.high:g}"
            parts.append(f"a{'n integer' if self.kind == 'int' else ' number'}"
                         f" in {'(' if self.open_low else '['}{lo}, {hi}"
                         f"{')' if self.open_high else ']'}")
        elif self.kind == "bool":
            parts.append("True or False")
        elif self.kind == "str" and not self.presets:
            parts.append("a string")
        if self.presets:
            parts.append("one of " + ", ".join(repr(p) for p in self.presets))
        if self.allow_none:
            parts.append("None")
        return " or ".join(parts) or "any value"

    def validate(self, value, controller):
        """Return `value` if valid.

        Raises
        ------
        TypeError
            If `value` has the wrong type (naming controller and option).
        ValueError
            If it is out of range or not one of the presets.
        """
        if value is None and self.allow_none:
            return value
        if isinstance(value, str) and value in self.presets:
            return value
        if self.kind == "any":
            return value
        numeric = self.kind in ("float", "int")
        if self.kind == "bool":
            typed = isinstance(value, (bool, np.bool_))
        elif self.kind == "str":
            typed = isinstance(value, str)
        else:
            # numbers.Real excludes complex and strings; bool is an int
            # but True is not 1 of anything
            typed = (isinstance(value, numbers.Real)
                     and not isinstance(value, (bool, np.bool_)))
        shown = repr(value) if len(repr(value)) <= 60 \
            else repr(value)[:57] + "..."
        if not typed and not (numeric and isinstance(value, str)
                              and self.presets):
            raise TypeError(f"controller {controller!r}: option {self.name}"
                            f" must be {self.range_text}, got {shown}")
        ok = typed
        if ok and self.kind == "str":
            ok = not self.presets or value in self.presets
        elif ok and numeric:
            try:
                x = float(value)
            except OverflowError:           # an int beyond any float
                x = math.inf
            integral = self.kind != "int" or x.is_integer()
            ok = (math.isfinite(x) and integral
                  and (self.low is None or x > self.low
                       or (x == self.low and not self.open_low))
                  and (self.high is None or x < self.high
                       or (x == self.high and not self.open_high)))
        if not ok:
            raise ValueError(f"controller {controller!r}: option {self.name}"
                             f" must be {self.range_text}, got {shown}")
        return value


@dataclass(frozen=True)
class Tunable:
    """One dimension of a controller's tunable parameter space.

    Parameters
    ----------
    name : str
        Factory option it sets; ``"option.key"`` names one entry of a
        mapping option (e.g. ``"weights.position"``).
    low, high : float
        Bounds (inclusive), in the option's unit.
    transform : {"linear", "log"}, default "linear"
        Scale on which an optimizer should search (``"log"`` for gains
        spanning decades).
    doc : str
    """

    name: str
    low: float
    high: float
    transform: str = "linear"
    doc: str = ""

    def __post_init__(self):
        if self.transform not in _TRANSFORMS:
            raise ValueError(f"tunable {self.name!r}: transform must be one "
                             f"of {_TRANSFORMS}, got {self.transform!r}")
        if not (math.isfinite(self.low) and math.isfinite(self.high)
                and self.low < self.high):
            raise ValueError(f"tunable {self.name!r}: need finite low < high,"
                             f" got [{self.low}, {self.high}]")
        if self.transform == "log" and self.low <= 0:
            raise ValueError(f"tunable {self.name!r}: a log scale needs "
                             f"low > 0, got {self.low}")


def _copied(mapping):
    # a private copy (specs pickle, so no MappingProxyType); read through
    # ControllerSpec.preset(), which returns a copy again
    return {k: dict(v) for k, v in dict(mapping).items()}


@dataclass(frozen=True, eq=False)
class ControllerSpec:
    """A controller as the package knows it.

    Parameters
    ----------
    name : str
        Registry name (``zfl.controller(name)``, ``--controller name``).
    factory : callable
        ``factory(**options)`` returns a system with inputs ``xr, yr, x,
        y, theta`` and outputs ``v, omega``. A module-level function, so
        that a spec can be sent to a worker process by reference.
    label : str
        Name in figures and tables (``"Z-FL"``).
    description : str
        One line for listings and ``--help``.
    group : {"paper", "rival"}
        The paper's four controllers, or one the paper did not compare.
    options : tuple of Option or None
        The factory's keyword options; only these are accepted. None
        (a controller registered without a declaration) passes every
        option to the factory unchecked and takes part in no grid that
        needs a particular option.
    presets : mapping of str -> mapping
        Options per configuration (a key of :data:`CONFIGURATIONS`), e.g.
        the Sec. V settings at h = 1 s.
    needs_scenario : bool
        The factory takes ``scenario=`` (the reference, for a preview or
        its derivatives) and ``dt=``; ``zfl.run`` passes both.
    cost : float
        Relative cost of one closed-loop step (1 = a type-1 fuzzy map),
        for scheduling the slow runs first.
    tunable : tuple of Tunable
        The parameter space a tuner may search (the robot's limits, such
        as ``omega_max``, are never in it).
    order : int
        Position among the controllers of its group (the paper's order).
    table_digits : int, default :data:`~zfl_analysis._numbers.TABLE_DIGITS`
        Significant digits of this controller's numbers in the tables of
        ``reproduce`` (its metric rows and the paired comparisons that
        involve it): the precision its results are known to. Fewer than
        the default for a controller whose results depend on a solver
        tolerance (NMPC solved by FATROP to 1e-6: 4).
    """

    name: str
    factory: object
    label: str
    description: str = ""
    group: str = "rival"
    options: tuple = None
    presets: object = field(default_factory=dict)
    needs_scenario: bool = False
    cost: float = 1.0
    tunable: tuple = ()
    order: int = 100
    table_digits: int = TABLE_DIGITS

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name.isidentifier():
            raise ValueError(f"controller name must be an identifier, got "
                             f"{self.name!r}")
        if not callable(self.factory):
            raise TypeError(f"controller {self.name!r}: factory must be "
                            f"callable, got {self.factory!r}")
        if self.group not in GROUPS:
            raise ValueError(f"controller {self.name!r}: group must be one of"
                             f" {GROUPS}, got {self.group!r}")
        check_digits(self.table_digits,
                     f"controller {self.name!r}: table_digits")
        if self.options is not None:
            object.__setattr__(self, "options", tuple(self.options))
        object.__setattr__(self, "tunable", tuple(self.tunable))
        names = list(self.option_names)
        if len(set(names)) != len(names):
            raise ValueError(f"controller {self.name!r}: options {names} "
                             "repeat a name")
        presets = _copied(self.presets)
        for config, values in presets.items():
            if config not in CONFIGURATIONS:
                raise ValueError(f"controller {self.name!r}: preset for "
                                 f"unknown configuration {config!r}; "
                                 f"choose one of {CONFIGURATIONS}")
            self.check_options(values, where=f"preset {config!r}")
        object.__setattr__(self, "presets", presets)
        for t in self.tunable:
            # "weights.position": one entry of a mapping option
            if not self.takes(t.name.split(".")[0]):
                raise ValueError(f"controller {self.name!r}: tunable "
                                 f"{t.name!r} is not one of its options")

    # ---------------------------------------------------------------- options
    @property
    def option_names(self):
        """Names of the declared options, in order (empty if undeclared)."""
        return tuple(o.name for o in self.options or ())

    def takes(self, option):
        """True if the factory takes keyword `option`."""
        return option in self.option_names

    def check_options(self, options, where="options"):
        """Validate `options` against the declared ones; return them as a dict.

        Raises
        ------
        TypeError
            For an option the controller does not take (the message lists
            the ones it does).
        ValueError
            For a value out of range (the message gives the range).
        """
        options = dict(options)
        if self.options is None:
            return options
        unknown = [k for k in options if not self.takes(k)]
        if unknown:
            raise TypeError(
                f"controller {self.name!r} got unexpected option(s) "
                f"{sorted(unknown)} in {where}; it takes "
                + ", ".join(self.option_names))
        by_name = {o.name: o for o in self.options}
        return {k: by_name[k].validate(v, self.name) for k, v in options.items()}

    def preset(self, configuration):
        """The options of `configuration` (empty if it has none)."""
        if configuration not in CONFIGURATIONS:
            raise ValueError(f"unknown configuration {configuration!r}; "
                             f"choose one of {CONFIGURATIONS}")
        return dict(self.presets.get(configuration, {}))

    def build(self, **options):
        """The controller system: ``factory(**options)`` after validation."""
        return self.factory(**self.check_options(options))

    # ----------------------------------------------------------------- names
    @property
    def is_paper(self):
        """True for one of the paper's four controllers."""
        return self.group == "paper"

    @property
    def marked_label(self):
        """:attr:`label`, with a dagger for a controller the paper did not
        compare."""
        return self.label if self.is_paper else self.label + "†"

    def __repr__(self):
        return (f"ControllerSpec({self.name!r}, label={self.label!r}, "
                f"group={self.group!r})")
