"""``zfl-analysis bench``: the benchmark suite of a source checkout.

The suite lives in ``benchmarks/`` beside the package, not in it; this
command runs ``benchmarks/run.py`` in a child interpreter (the package
never imports it).
"""
import subprocess
import sys
from pathlib import Path

from .common import UserError

__all__ = ["add_parser", "command", "BENCH_SCRIPT"]

#: The suite's entry script in a source checkout.
BENCH_SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "run.py"


def add_parser(sub):
    """Add ``bench`` to the subparsers `sub`."""
    b = sub.add_parser("bench", help="run the benchmark suite "
                       "(benchmarks/run.py, source checkout only)")
    b.add_argument("--json", action="store_true", help="print one JSON object")
    b.add_argument("--quick", action="store_true", help="small sizes, few repeats")
    b.add_argument("--no-anchor-venv", action="store_true",
                   help="skip the pyfuzzylite anchor and its virtualenv")
    b.add_argument("--strict", action="store_true",
                   help="exit 1 if a measurable target is missed")
    b.set_defaults(command=command)


def command(args):
    """Run the suite; returns its exit status."""
    if not BENCH_SCRIPT.is_file():
        raise UserError("benchmarks are only available from a source "
                        f"checkout (no {BENCH_SCRIPT})")
    argv = [flag for flag, on in (("--json", args.json), ("--quick", args.quick),
                                  ("--no-anchor-venv", args.no_anchor_venv),
                                  ("--strict", args.strict)) if on]
    return subprocess.call([sys.executable, str(BENCH_SCRIPT), *argv])
