"""The ``zfl-analysis`` command.

::

    zfl-analysis run --controller zfl --scenario circle --noise high --seed 3
    zfl-analysis run ... --json            # one JSON object
    zfl-analysis run ... --plot run.png    # paper-style tracking figure
    zfl-analysis reproduce [--out paper_figures] [--seeds 10] [--jobs N]
                           [--controllers A,B] [--scenarios A,B] [--quick]
                           [--scheduler tcp://host:8786] [--plant p3dx]
    zfl-analysis bench [--json] [--quick]  # benchmarks/run.py (source checkout)
    zfl-analysis surface --controller zfl [--vs fl1] [--output omega] [--out surface.png]
    zfl-analysis describe --controller zfl --h 1.0 [--out df.png]   # limit cycles

Each subcommand is a module of this package (:mod:`.run`,
:mod:`.reproduce`, :mod:`.reproduce_p3dx`, :mod:`.analysis`,
:mod:`.bench`) that owns its parser; :mod:`.common` holds what they
share. User errors (an unknown controller or scenario, a bad rule-base
file, a bad number) print one line ``zfl-analysis: error: ...`` on stderr
and exit with status 2; so does a run that fails for a reason the user
can act on (a controller diverging for the options given). Ctrl-C prints
one line saying what it interrupted and exits with status 130;
``reproduce`` leaves its output folder as it was unless the run completed.
:func:`main` returns the exit status instead of raising, so it can be
called in-process.
"""
import os
import sys
from importlib.metadata import PackageNotFoundError, version

from ..paper.reproduce import Interrupted
from . import (analysis, bench, reproduce, robustness, run, sensitivity,
               tune)
from .common import PROG, Parser, UserError

__all__ = ["main", "build_parser", "UserError"]


def _version():
    try:
        return version("zfl_analysis")
    except PackageNotFoundError:          # pragma: no cover - not installed
        return "unknown"


def build_parser():
    """The argument parser of ``zfl-analysis`` (with subcommands)."""
    ap = Parser(prog=PROG, description="Z-number fuzzy trajectory "
                "tracking: run, reproduce the paper, analyse, benchmark.")
    ap.add_argument("--version", action="version",
                    version=f"%(prog)s {_version()}")
    sub = ap.add_subparsers(dest="command_name", required=True,
                            metavar="COMMAND", parser_class=Parser)
    run.add_parser(sub)
    reproduce.add_parser(sub)
    bench.add_parser(sub)
    tune.add_parser(sub)
    sensitivity.add_parser(sub)
    robustness.add_parser(sub)
    analysis.add_parsers(sub)          # surface, describe
    return ap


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
        130 on Ctrl-C (one line saying what was interrupted), or the
        status of the benchmark suite.
    """
    try:
        args = build_parser().parse_args(argv)
        return args.command(args)
    except UserError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        return 2
    except SystemExit as exc:            # --help, --version
        return exc.code if isinstance(exc.code, int) else 0
    except KeyboardInterrupt as exc:
        # Ctrl-C: one line saying what stopped (an Interrupted says what
        # and what became of the output folder), status 128 + SIGINT as a
        # shell reports it, no traceback.
        if getattr(sys.stderr, "isatty", lambda: False)():
            print(file=sys.stderr)       # end a progress bar's line
        what = str(exc) if isinstance(exc, Interrupted) else "interrupted"
        print(f"{PROG}: {what}", file=sys.stderr, flush=True)
        return 130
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
