"""The ``zfl-analysis`` command.

::

    zfl-analysis run --controller zfl --scenario circle --noise high --seed 3
    zfl-analysis run ... --json            # one JSON object
    zfl-analysis run ... --plot run.png    # paper-style tracking figure
    zfl-analysis reproduce [--out paper_figures] [--seeds 10] [--jobs N]
                           [--controllers A,B] [--scenarios A,B] [--quick]
                           [--scheduler tcp://host:8786]
    zfl-analysis bench [--json] [--quick]  # benchmarks/run.py (source checkout)
    zfl-analysis surface --controller zfl [--vs fl1] [--output omega] [--out surface.png]
    zfl-analysis describe --controller zfl --h 1.0 [--out df.png]   # limit cycles

User errors (an unknown controller or scenario, a bad rule-base file, a bad
number) print one line ``zfl-analysis: error: ...`` on stderr and exit with
status 2. :func:`main` returns the exit status instead of raising, so it
can be called in-process.
"""
import argparse
import importlib.util
import json
import math
import os
import sys
from pathlib import Path

from .experiment import run as run_experiment
from .fuzzy import RuleBaseError
from .metrics import METRIC_UNITS, PAPER_METRICS
from .noise import NOISE_LEVELS
from .reproduce import CSV_HEADER, QUICK as REPRODUCE_QUICK, reproduce
from .scenarios import SCENARIOS, scenario as make_scenario
from .systems.controllers import available_controllers

__all__ = ["main", "reproduce", "CSV_HEADER"]

PROG = "zfl-analysis"
#: Scenarios and seeds of ``reproduce --quick``.
QUICK_SCENARIOS = REPRODUCE_QUICK["scenarios"]
QUICK_SEEDS = REPRODUCE_QUICK["seeds"]
BENCH_SCRIPT = Path(__file__).resolve().parents[1] / "benchmarks" / "run.py"


class UserError(Exception):
    """A problem with the command line or its inputs (exit status 2)."""


class _Parser(argparse.ArgumentParser):
    # argparse prints usage and exits; raise instead so main() prints one line.
    def error(self, message):
        raise UserError(f"{message} (see '{self.prog} --help')")


# ------------------------------------------------------------- parsing
def _number_or_name(text):
    """A float if `text` parses as a finite one, else the text (a preset)."""
    try:
        value = float(text)
    except ValueError:
        return text
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be finite, got {text!r}")
    return value


def _positive_int(text):
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"must be a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def _name_list(text):
    return [part.strip() for part in text.split(",") if part.strip()]


def build_parser():
    """The argument parser of ``zfl-analysis`` (with subcommands)."""
    ap = _Parser(prog=PROG, description="Z-number fuzzy trajectory "
                 "tracking: run, reproduce the paper, benchmark.")
    sub = ap.add_subparsers(dest="command", required=True, metavar="COMMAND",
                            parser_class=_Parser)

    r = sub.add_parser("run", help="simulate one run and print its metrics")
    r.add_argument("--controller", default="zfl",
                   help="controller name: " + ", ".join(available_controllers())
                   + " (default zfl)")
    r.add_argument("--scenario", default="circle",
                   help="scenario: " + ", ".join(SCENARIOS) + " (default circle)")
    r.add_argument("--noise", default="none", choices=tuple(NOISE_LEVELS),
                   help="wheel-speed noise level (default none)")
    r.add_argument("--seed", type=int, default=0, help="noise seed (default 0)")
    r.add_argument("--omega-max", type=_number_or_name, metavar="rad_s|rpm|FLOAT",
                   help="angular-velocity bound: preset or rad/s "
                   "(controller default rad_s = 6 rad/s)")
    r.add_argument("--p", type=_number_or_name, metavar="P",
                   help="Z-FL weight exponent or preset (controller default 4)")
    r.add_argument("--rule-base", metavar="FILE",
                   help="TOML rule-base file (default the paper's Table 1)")
    r.add_argument("--real-robot", action="store_true",
                   help="real-robot settings: h = 1 s, initial heading 0")
    r.add_argument("--method", default="fused", choices=("fused", "interconnect"),
                   help="simulator (default fused)")
    r.add_argument("--plot", metavar="FILE.png",
                   help="write the tracking figure of the run to this file")
    r.add_argument("--json", action="store_true",
                   help="print one JSON object instead of a table")

    p = sub.add_parser("reproduce", help="run the paper's experiment grids; "
                       "write metrics, summary, paired statistics, claim "
                       "verdicts and Figs. 5, 7-15")
    p.add_argument("--out", default="paper_figures", metavar="DIR",
                   help="output directory (default paper_figures)")
    p.add_argument("--seeds", type=_positive_int, metavar="N",
                   help="noisy runs use seeds 0..N-1 (default 10; --quick: "
                   f"{QUICK_SEEDS})")
    p.add_argument("--controllers", type=_name_list, metavar="A,B",
                   help="comma-separated controllers (default all registered,"
                   " the paper's four first)")
    p.add_argument("--scenarios", type=_name_list, metavar="A,B",
                   help="comma-separated scenarios (default all five; "
                   "--quick: " + ",".join(QUICK_SCENARIOS) + ")")
    p.add_argument("--jobs", type=_positive_int, metavar="N",
                   help="local worker processes (default: the CPUs "
                   "available; 1 runs in this process)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run the grid on a Dask distributed cluster, e.g. "
                   "tcp://host:8786 (needs zfl_analysis[dask])")
    p.add_argument("--quick", action="store_true",
                   help="a small grid, for smoke tests and CI")
    p.add_argument("--plant", default="unicycle", choices=("unicycle", "p3dx"),
                   help="p3dx: the paper's Sec. V on the MuJoCo Pioneer 3DX "
                   "and a kinematic-vs-physics table, files p3dx_* "
                   "(zfl_analysis.p3dx_experiments; default unicycle)")

    b = sub.add_parser("bench", help="run the benchmark suite "
                       "(benchmarks/run.py, source checkout only)")
    b.add_argument("--json", action="store_true", help="print one JSON object")
    b.add_argument("--quick", action="store_true", help="small sizes, few repeats")
    b.add_argument("--no-anchor-venv", action="store_true",
                   help="skip the pyfuzzylite anchor and its virtualenv")
    b.add_argument("--strict", action="store_true",
                   help="exit 1 if a measurable target is missed")

    from .analysis.commands import add_parsers as add_analysis_parsers
    add_analysis_parsers(sub)          # surface, describe
    return ap


# ---------------------------------------------------------- validation
def _check_controller(name):
    if name not in available_controllers():
        raise UserError(f"unknown controller {name!r}; choose one of "
                        + ", ".join(repr(c) for c in available_controllers()))
    return name


def _check_scenario(name, real_robot=False):
    try:
        return make_scenario(name, real_robot=real_robot)
    except (TypeError, ValueError) as exc:
        raise UserError(str(exc)) from None


def _controller_options(args):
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
        options["rule_base"] = str(path)
    return options


def _run_error(exc, args):
    """The UserError for an exception raised while building or running."""
    if isinstance(exc, RuleBaseError):
        return UserError(f"bad rule-base file: {exc}")
    if isinstance(exc, UnicodeDecodeError):
        return UserError(f"bad rule-base file {args.rule_base!r}: not UTF-8 "
                         f"text ({exc.reason})")
    if isinstance(exc, OSError):
        return UserError(f"cannot read rule-base file {args.rule_base!r}: "
                         f"{exc.strerror or exc}")
    return UserError(str(exc))


def _save(fig, path):
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=110)
    except (OSError, ValueError) as exc:
        raise UserError(f"cannot write figure {str(path)!r}: {exc}") from None
    return path


# ---------------------------------------------------------------- run
def format_metrics(metrics, header=None):
    """Metrics as an aligned text table (paper metrics first) with units."""
    names = [m for m in PAPER_METRICS if m in metrics]
    names += [m for m in metrics if m not in names]
    width = max(len(m) for m in names + ["metric"])
    lines = [header] if header else []
    lines.append(f"{'metric':<{width}}  {'value':>12}  unit")
    lines.append(f"{'-' * width}  {'-' * 12}  ----")
    for m in names:
        lines.append(f"{m:<{width}}  {metrics[m]:>12.6g}  "
                     f"{METRIC_UNITS.get(m, '')}")
    return "\n".join(lines)


def _json_safe(value):
    if isinstance(value, dict):
        return {str(k): _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    if isinstance(value, (str, int, float, bool)) or value is None:
        return value
    if hasattr(value, "item"):               # NumPy scalar
        return value.item()
    return str(value)


def cmd_run(args):
    _check_controller(args.controller)
    sc = _check_scenario(args.scenario, args.real_robot)
    options = _controller_options(args)
    try:
        res = run_experiment(args.controller, sc.name, noise=args.noise,
                             seed=args.seed, real_robot=args.real_robot,
                             method=args.method, **options)
    except (RuleBaseError, OSError, TypeError, ValueError) as exc:
        # A bad option value or rule file (the library names it); the
        # controller is built inside run(), which knows the scenario.
        raise _run_error(exc, args) from None
    if args.plot:
        from .figures import tracking_figure
        _save(tracking_figure([res]), args.plot)
    if args.json:
        print(json.dumps(_json_safe({
            "controller": args.controller, "scenario": sc.name,
            "noise": args.noise, "seed": args.seed,
            "options": {**options, "real_robot": args.real_robot,
                        "method": args.method},
            "info": res.info, "metrics": res.metrics})))
    else:
        robot = ", real-robot settings" if sc.real_robot else ""
        print(format_metrics(res.metrics, header=(
            f"{args.controller} on {sc.name}, noise {args.noise}, seed "
            f"{args.seed} (h = {sc.h:g} s, T = {sc.T:g} s{robot}, "
            f"{args.method})")))
        if args.plot:
            print(f"figure: {args.plot}")
    return 0


# ---------------------------------------------------------- reproduce
def cmd_reproduce(args):
    if getattr(args, "plant", "unicycle") == "p3dx":
        from .p3dx_experiments import cmd_reproduce_p3dx
        return cmd_reproduce_p3dx(args)
    controllers = args.controllers or None
    for c in controllers or ():
        _check_controller(c)
    scenarios = None
    if args.scenarios:
        scenarios = list(dict.fromkeys(_check_scenario(s).name
                                       for s in args.scenarios))
    seeds = args.seeds or (QUICK_SEEDS if args.quick else 10)
    try:
        summary = reproduce(args.out, controllers, scenarios, seeds,
                            jobs=args.jobs, scheduler=args.scheduler,
                            quick=args.quick)
    except ImportError as exc:
        raise UserError(str(exc)) from None
    except OSError as exc:
        where = (f"the scheduler {args.scheduler!r}" if args.scheduler
                 else repr(args.out))
        raise UserError(f"cannot use {where}: {exc}") from None
    t = summary["seconds"]
    runs = summary["runs"]
    grids = ", ".join(f"{k} {v}" for k, v in runs.items())
    print(f"{sum(runs.values())} runs ({grids}) on {summary['executor']}: "
          f"grid {t['grid']:.1f} s ({summary['runs_per_s']:.1f} runs/s), "
          f"statistics {t['statistics']:.1f} s, figures {t['figures']:.1f} s, "
          f"total {t['total']:.1f} s")
    by = sorted(summary["run_seconds_by_controller"].items(),
                key=lambda kv: -kv[1])
    print("run time by controller (summed over workers): " + ", ".join(
        f"{c} {sec:.1f} s" for c, sec in by))
    verdicts = {}
    for v in summary["claims"].values():
        verdicts[v] = verdicts.get(v, 0) + 1
    if verdicts:
        print("claims: " + ", ".join(f"{n} {v}" for v, n in
                                     sorted(verdicts.items())))
    for path in summary["files"]:
        print(path)
    return 0


# -------------------------------------------------------------- bench
def cmd_bench(args):
    if not BENCH_SCRIPT.is_file():
        raise UserError("benchmarks are only available from a source "
                        f"checkout (no {BENCH_SCRIPT})")
    spec = importlib.util.spec_from_file_location("zfl_bench_run", BENCH_SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    argv = [flag for flag, on in (("--json", args.json), ("--quick", args.quick),
                                  ("--no-anchor-venv", args.no_anchor_venv),
                                  ("--strict", args.strict)) if on]
    return module.main(argv)


COMMANDS = {"run": cmd_run, "reproduce": cmd_reproduce, "bench": cmd_bench}


def _analysis_command(name):
    def command(args):
        from .analysis import commands
        return getattr(commands, f"cmd_{name}")(args)
    return command


COMMANDS.update(surface=_analysis_command("surface"),
                describe=_analysis_command("describe"))


def main(argv=None):
    """Entry point of ``zfl-analysis``; returns the exit status.

    Parameters
    ----------
    argv : list of str, optional
        Arguments without the program name; default ``sys.argv[1:]``.

    Returns
    -------
    int
        0 on success, 2 on a user error (reported as one line on stderr),
        or the status of the benchmark suite.
    """
    try:
        args = build_parser().parse_args(argv)
        return COMMANDS[args.command](args)
    except UserError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 2
    except SystemExit as exc:            # --help, --version
        return exc.code if isinstance(exc.code, int) else 0
    except BrokenPipeError:
        # Output piped into e.g. `head`, which closed early: not an error
        # worth a traceback. Point stdout at devnull so the interpreter's
        # final flush does not fail again.
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
        except (OSError, ValueError):
            pass
        return 1


if __name__ == "__main__":
    sys.exit(main())
