"""The names of the paper's experiments, read from the specs.

This is the one place where the application asks "which controllers are
the paper's, what is a controller called in a figure, which figure shows
a scenario": every answer comes from a
:class:`~zfl_analysis.systems.controllers.ControllerSpec` or a
:class:`~zfl_analysis.scenarios.ScenarioSpec`, declared once where the
controller or scenario lives. A controller or scenario registered later
appears here (and so in every grid, table and figure) with no other
change.
"""
from .._numbers import TABLE_DIGITS
from ..scenarios import available_scenarios, scenario_spec
from ..systems.controllers import (CONFIGURATIONS, controller_spec,
                                   controller_specs)

__all__ = ["CONFIGURATIONS", "paper_controllers", "rival_controllers",
           "default_controllers", "is_extra", "display_name",
           "marked_name", "paper_scenarios", "default_scenarios",
           "scenario_title", "tracking_figure_number", "step_cost",
           "table_digits", "run_options", "controller_table"]


# ------------------------------------------------------------ controllers
def _spec(name):
    try:
        return controller_spec(name)
    except ValueError:                    # a system that is not registered
        return None


def paper_controllers():
    """The paper's four controllers, in its order (Z-FL, FL, FL-Type 2, FL-PID)."""
    return tuple(s.name for s in controller_specs() if s.is_paper)


def rival_controllers():
    """Registered controllers the paper did not compare (drawn as extras)."""
    return tuple(s.name for s in controller_specs() if not s.is_paper)


def default_controllers(available=None):
    """Registered controllers, the paper's four first; restricted to
    `available` (names) if given."""
    names = [s.name for s in controller_specs()]
    if available is None:
        return names
    available = list(available)
    return [c for c in names if c in available] + [
        c for c in available if c not in names]


def is_extra(name):
    """True for a controller the paper did not compare."""
    spec = _spec(name)
    return spec is None or not spec.is_paper


def display_name(name):
    """The controller's label (its name if it is not registered)."""
    spec = _spec(name)
    return name if spec is None else spec.label


def marked_name(name):
    """:func:`display_name`, with a dagger for a controller the paper did
    not compare."""
    return display_name(name) + ("†" if is_extra(name) else "")


def step_cost(name):
    """Relative cost of one closed-loop step of controller `name`."""
    spec = _spec(name)
    return 1.0 if spec is None else spec.cost


def table_digits(*names):
    """Significant digits of a table row about controllers `names`: the
    fewest any of them declares (``ControllerSpec.table_digits``; an
    unregistered name: :data:`~zfl_analysis._numbers.TABLE_DIGITS`).

    >>> table_digits("zfl"), table_digits("zfl", "nmpc")
    (6, 4)
    """
    specs = [_spec(n) for n in names]
    return min([TABLE_DIGITS] + [s.table_digits for s in specs
                                 if s is not None])


def run_options(name, configuration, omega_max=None):
    """``zfl.run`` options of controller `name` in a grid.

    Parameters
    ----------
    name : str
        Registered controller.
    configuration : {"sim", "real_robot"}
        The controller's preset for it (e.g. the Sec. V gains at h = 1 s).
    omega_max : str or float, optional
        A yaw-rate bound imposed on every controller that takes one (the
        omega_max ablation), after the preset.

    Returns
    -------
    dict
    """
    spec = controller_spec(name)
    options = spec.preset(configuration)
    if omega_max is not None and spec.takes("omega_max"):
        options["omega_max"] = omega_max
    return options


def controller_table():
    """The registered controllers as a Markdown table (the README's)."""
    lines = ["| name | label | group | options | tunable |",
             "|---|---|---|---|---|"]
    for s in controller_specs():
        options = ", ".join(f"`{o}`" for o in s.option_names
                            if o not in ("scenario", "dt", "name"))
        tunable = ", ".join(f"`{t.name}`" for t in s.tunable) or "—"
        group = "paper" if s.is_paper else "rival†"
        lines.append(f"| `{s.name}` | {s.label} | {group} | {options} | "
                     f"{tunable} |")
    return "\n".join(lines)


# -------------------------------------------------------------- scenarios
def paper_scenarios():
    """The paper's five scenarios, in its order."""
    return tuple(s for s in available_scenarios() if scenario_spec(s).is_paper)


def default_scenarios():
    """Every registered scenario: the paper's five, then others."""
    return list(available_scenarios())


def scenario_title(name):
    """Title of a scenario in figures (``"B-Spline 1"``)."""
    try:
        return scenario_spec(name).title
    except (TypeError, ValueError):
        return str(name)


def tracking_figure_number(name):
    """Number of the paper's tracking figure of scenario `name` (8-12),
    or None for a scenario the paper does not have."""
    try:
        return scenario_spec(name).figure
    except (TypeError, ValueError):
        return None
