"""What the subcommands of ``zfl-analysis`` share: errors, option types, output.

Every user error is a :class:`UserError`; :func:`zfl_analysis.cli.main`
prints it as one line ``zfl-analysis: error: ...`` on stderr and exits
with status 2.
"""
import argparse
from concurrent.futures import BrokenExecutor
from contextlib import contextmanager
import json
import math
import warnings
from pathlib import Path

from .._numbers import format_value
from ..fuzzy import RuleBaseError
from ..maps import OMEGA_MAX_PRESETS, P_PRESETS
from ..paper.reproduce import RunFailed, SchedulerError
from ..metrics import METRIC_UNITS, PAPER_METRICS
from ..scenarios import scenario as make_scenario
from ..systems.controllers import available_controllers
from ..systems.controllers.nmpc_stats import STATISTICS_UNITS

__all__ = ["PROG", "UserError", "Parser", "number_or_name", "positive_int",
           "name_list", "check_controller", "check_scenario",
           "check_controllers", "controller_options", "add_map_options",
           "check_rule_base", "RUN_ERRORS", "failed_run_error", "grid_errors",
           "given_options", "diverging_as_user_error",
           "run_error", "save_figure", "json_safe", "print_json",
           "format_metrics"]

PROG = "zfl-analysis"


class UserError(Exception):
    """A problem with the command line or its inputs (exit status 2)."""


class Parser(argparse.ArgumentParser):
    """An ``ArgumentParser`` that raises :class:`UserError` instead of exiting."""

    def error(self, message):
        raise UserError(f"{message} (see '{self.prog} --help')")


# ------------------------------------------------------------ option types
def number_or_name(text):
    """A float if `text` parses as a finite one, else the text (a preset)."""
    try:
        value = float(text)
    except ValueError:
        return text
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be finite, got {text!r}")
    return value


def positive_int(text):
    """A whole number >= 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"must be a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def name_list(text):
    """Comma-separated names; an empty list is an error."""
    names = [part.strip() for part in text.split(",") if part.strip()]
    if not names:
        raise argparse.ArgumentTypeError(
            f"needs at least one name, got {text!r}")
    return names


def _presets(presets, unit=""):
    """``name = value unit`` for each preset, e.g. ``rad_s = 6 rad/s``."""
    return ", ".join(f"{k} = {v:.4g}{unit}" for k, v in presets.items())


def add_map_options(parser, p_help):
    """``--omega-max``, ``--p`` and ``--rule-base`` of the fuzzy controllers.

    The presets and their values are listed in ``--help`` from
    :data:`~zfl_analysis.maps.OMEGA_MAX_PRESETS` and
    :data:`~zfl_analysis.maps.P_PRESETS`.
    """
    parser.add_argument("--omega-max", type=number_or_name,
                        metavar="|".join(OMEGA_MAX_PRESETS) + "|FLOAT",
                        help="angular-velocity bound: a preset ("
                        + _presets(OMEGA_MAX_PRESETS, " rad/s")
                        + "; rpm is 6 rpm) or rad/s (default rad_s)")
    parser.add_argument("--p", type=number_or_name,
                        metavar="|".join(P_PRESETS) + "|FLOAT",
                        help=f"{p_help}: a preset ({_presets(P_PRESETS)}) "
                        "or a number")
    parser.add_argument("--rule-base", metavar="FILE",
                        help="TOML rule-base file (default the paper's "
                        "Table 1)")


# ------------------------------------------------------------- validation
def check_controller(name):
    """`name` if it is a registered controller, else a :class:`UserError`."""
    if name not in available_controllers():
        raise UserError(f"unknown controller {name!r}; choose one of "
                        + ", ".join(repr(c) for c in available_controllers()))
    return name


def check_controllers(names):
    """Each of `names` checked, duplicates dropped (order kept)."""
    return [check_controller(c) for c in dict.fromkeys(names)]


def check_scenario(name, real_robot=False):
    """The :class:`~zfl_analysis.Scenario` called `name`, or a :class:`UserError`."""
    try:
        return make_scenario(name, real_robot=real_robot)
    except (TypeError, ValueError) as exc:
        raise UserError(str(exc)) from None


def controller_options(args):
    """Controller options given on the command line (others left default)."""
    options = {}
    if args.omega_max is not None:
        options["omega_max"] = args.omega_max
    if args.p is not None:
        options["p"] = args.p
    if args.rule_base is not None:
        path = Path(args.rule_base)
        if not path.exists():
            raise UserError(f"rule-base file {args.rule_base!r} not found")
        if not path.is_file():
            raise UserError(f"rule-base file {args.rule_base!r} is not a file")
        check_rule_base(path)
        options["rule_base"] = str(path)
    return options


def check_rule_base(path):
    """Load the rule-base file `path` once, so that any problem with it is
    reported as one :class:`UserError` naming the file.

    Its ``omega_max`` scale gets the default preset: the structure of the
    file, not the bound, is what is checked (a bad bound is reported by
    the run).
    """
    from ..fuzzy import default_rule_base_path, load_rule_base
    from ..maps import OMEGA_MAX_PRESETS

    try:
        load_rule_base(path, scales={"omega_max": OMEGA_MAX_PRESETS["rad_s"]})
    except RuleBaseError as exc:
        raise UserError(f"bad rule-base file: {exc}") from None
    except UnicodeDecodeError as exc:
        raise UserError(f"bad rule-base file {str(path)!r}: not UTF-8 text "
                        f"({exc.reason})") from None
    except OSError as exc:
        raise UserError(f"cannot read rule-base file {str(path)!r}: "
                        f"{exc.strerror or exc}") from None
    except (AttributeError, TypeError, KeyError, IndexError,
            ValueError) as exc:
        # The loader met a shape it does not check for (e.g. a number
        # where a table belongs: `D = 5` under [inputs]). The shipped file
        # loads, so the cause is this file's layout; name it and the file.
        raise UserError(
            f"bad rule-base file {str(path)!r}: not the layout of a rule "
            f"base ({type(exc).__name__}: {exc}); compare "
            f"{str(default_rule_base_path())!r}") from None


#: What a run raises for a reason its user can act on: a controller that
#: diverges for the options given (FloatingPointError from a fuzzy map),
#: a bad option value or file, a worker process that died. Anything else
#: is a bug and keeps its traceback.
RUN_ERRORS = (ArithmeticError, ValueError, TypeError, OSError, RuleBaseError,
              BrokenExecutor)


def failed_run_error(exc, what):
    """The :class:`UserError` for `exc`, raised by the run `what`, if it is
    one of :data:`RUN_ERRORS`; else None (let it show its traceback)."""
    if isinstance(exc, RUN_ERRORS):
        return UserError(f"{what} failed: {type(exc).__name__}: {exc}")
    return None


@contextmanager
def grid_errors(out):
    """Run a grid command's block; a failed run the user can act on
    (:func:`failed_run_error`) and an unwritable output folder `out` become
    one :class:`UserError`; any other failure keeps its traceback."""
    try:
        yield
    except RunFailed as exc:
        error = failed_run_error(exc.error, f"run {exc.label}")
        if error is None:
            raise                    # looks like a bug: keep the traceback
        raise error from None
    except SchedulerError:
        raise                        # an OSError, but about the scheduler
    except OSError as exc:
        raise UserError(f"cannot write to {out!r}: {exc}") from None


def given_options(options):
    """``" (p=300.0)"``: the options given on the command line, or ``""``."""
    given = ", ".join(f"{k}={v}" for k, v in options.items())
    return f" ({given})" if given else ""


@contextmanager
def diverging_as_user_error(what):
    """Run the block; an :class:`ArithmeticError` in it (a fuzzy map's
    FloatingPointError: a non-finite command for the options given) is
    raised as one :class:`UserError` naming `what`.

    Warnings (NumPy's RuntimeWarnings, the symptoms of such a failure) are
    held back and shown only if the block succeeds, so that an error is
    one line.
    """
    with warnings.catch_warnings(record=True) as caught:
        try:
            yield
        except ArithmeticError as exc:
            raise failed_run_error(exc, what) from None
    for w in caught:
        warnings.showwarning(w.message, w.category, w.filename, w.lineno)


def run_error(exc, args):
    """The :class:`UserError` for an exception raised while building or running."""
    if isinstance(exc, RuleBaseError):
        return UserError(f"bad rule-base file: {exc}")
    if isinstance(exc, UnicodeDecodeError):
        return UserError(f"bad rule-base file {args.rule_base!r}: not UTF-8 "
                         f"text ({exc.reason})")
    if isinstance(exc, OSError):
        return UserError(f"cannot read rule-base file {args.rule_base!r}: "
                         f"{exc.strerror or exc}")
    return UserError(str(exc))


# ----------------------------------------------------------------- output
def save_figure(fig, path):
    """Write `fig` to `path` (parents created; the format from its suffix:
    png, pdf or svg, in the publication style's settings) and close it;
    a :class:`UserError` if it fails."""
    import matplotlib.pyplot as plt

    from ..plotstyle import FIGURE_FORMATS, save_figure as save

    path = Path(path)
    fmt = path.suffix.lower().lstrip(".")
    try:
        if fmt not in FIGURE_FORMATS:
            raise ValueError(f"unknown figure format {fmt or path.name!r}; "
                             f"choose from {', '.join(FIGURE_FORMATS)}")
        path.parent.mkdir(parents=True, exist_ok=True)
        save(fig, path.parent, path.stem, (fmt,))
    except (OSError, ValueError) as exc:
        raise UserError(f"cannot write figure {str(path)!r}: {exc}") from None
    finally:
        plt.close(fig)
    return path


def json_safe(value):
    """`value` with NumPy scalars and other objects turned into JSON types."""
    if isinstance(value, dict):
        return {str(k): json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    if isinstance(value, (str, int, float, bool)) or value is None:
        return value
    if hasattr(value, "item"):               # NumPy scalar
        return value.item()
    return str(value)


#: Units of the numeric fields of the ``--json`` reports that are not
#: metrics, by field name (a nested field by its dotted path where the
#: name alone is ambiguous): each report's ``units`` mapping takes its
#: fields' units from here and the metrics' from METRIC_UNITS.
FIELD_UNITS = {"h": "s", "T": "s", "omega_max": "rad/s", "D": "m",
               "lag": "s", "phi0_deg": "deg", "delay": "samples",
               "amplitude": "rad", "frequency": "rad/s", "period": "s",
               "peak": "rad", "mean": "rad", "sampled_amplitude": "rad",
               "samples": "samples", "exact_orbit.samples": "rad", "multiplier": "1", "spectral_radius": "1",
               "local_gain": "1/s", "max_slope": "1/s",
               "max_slope_at": "rad", "dead_band": "rad"}


def metric_units(metrics):
    """``{metric: unit}`` for a run's metrics (None for a number of a
    controller's own that declares no unit)."""
    known = {**METRIC_UNITS, **STATISTICS_UNITS}
    return {m: known.get(m) for m in metrics}


def field_units(*names):
    """``{field: unit}`` of :data:`FIELD_UNITS` for the names given."""
    return {n: FIELD_UNITS[n] for n in names}


def print_json(value):
    """Print `value` as one JSON object."""
    print(json.dumps(json_safe(value)))


def format_metrics(metrics, header=None):
    """Metrics as an aligned text table (paper metrics first) with units."""
    names = [m for m in PAPER_METRICS if m in metrics]
    names += [m for m in metrics if m not in names]
    width = max(len(m) for m in names + ["metric"])
    lines = [header] if header else []
    lines.append(f"{'metric':<{width}}  {'value':>12}  unit")
    lines.append(f"{'-' * width}  {'-' * 12}  ----")
    for m in names:
        lines.append(f"{m:<{width}}  {format_value(metrics[m]):>12}  "
                     f"{METRIC_UNITS.get(m, '')}")
    return "\n".join(lines)
