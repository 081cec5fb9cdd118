"""``zfl-analysis robustness``: controllers under perturbation, the grid.

Controllers (the paper's four and the rivals) x perturbation kinds x
levels x scenarios x seeds, lock-step (:mod:`zfl_analysis.paper.robustness`);
writes ``<out>`` (default ``paper_figures/robustness``): ``runs.csv``,
``curves.csv``, ``paired.csv``, ``degradation_<kind>.png``,
``summary.md``. Staged and moved in when complete: Ctrl-C or a failure
leaves the folder as it was.
"""
import os
import time

from ..paper.robustness import (QUICK, RobustnessDesign, available_kinds,
                                run_robustness, write_robustness)
from ..paper.robustness.grid import tasks
from .common import (UserError, check_controllers, check_scenario,
                     grid_errors, name_list, positive_int)

__all__ = ["add_parser", "command", "DEFAULT_SEEDS"]

#: Seeds per cell unless ``--seeds`` says otherwise.
DEFAULT_SEEDS = 20


def add_parser(sub):
    """Add ``robustness`` to the subparsers `sub`."""
    p = sub.add_parser(
        "robustness", help="controllers under pose noise, lost updates, "
        "delay and wheel faults: degradation curves, paired statistics, "
        "a summary (paper_figures/robustness)")
    p.add_argument("--out", default="paper_figures/robustness", metavar="DIR",
                   help="output folder (default paper_figures/robustness)")
    p.add_argument("--controllers", type=name_list, metavar="A,B",
                   help="controllers (default the paper's four and the "
                   "rivals; Z-FL is compared with each other one)")
    p.add_argument("--scenarios", type=name_list, metavar="A,B",
                   help="scenarios (default the paper's five)")
    p.add_argument("--kinds", type=name_list, metavar="A,B",
                   help="perturbation kinds (default all: "
                   + ", ".join(available_kinds()) + ")")
    p.add_argument("--seeds", type=positive_int, metavar="N",
                   help=f"seeds per cell, >= 2 (default {DEFAULT_SEEDS}; "
                   f"--quick {QUICK['seeds']})")
    p.add_argument("--jobs", type=positive_int, metavar="N",
                   help="local worker processes (default: the CPUs "
                   "available; 1 runs in this process)")
    p.add_argument("--quick", action="store_true",
                   help="a small grid (Z-FL and FL, the circle cut to "
                   "4 s, 2 levels, 3 seeds), for tests")
    p.set_defaults(command=command)


def _design(args):
    base = dict(QUICK) if args.quick else {}
    if args.controllers:
        base["controllers"] = tuple(check_controllers(args.controllers))
    if args.scenarios:
        base["scenarios"] = tuple(dict.fromkeys(
            check_scenario(s).name for s in args.scenarios))
    if args.kinds:
        bad = [k for k in args.kinds if k not in available_kinds()]
        if bad:
            raise UserError(f"unknown perturbation kind {bad[0]!r}; choose "
                            "from " + ", ".join(available_kinds()))
        base["kinds"] = tuple(dict.fromkeys(args.kinds))
    base["seeds"] = args.seeds or base.get("seeds", DEFAULT_SEEDS)
    try:
        return RobustnessDesign(**base)
    except ValueError as exc:
        raise UserError(str(exc)) from None


def command(args):
    """Run the grid and write it; returns the exit status."""
    design = _design(args)
    jobs = args.jobs or len(os.sched_getaffinity(0))
    n = design.n_runs
    print(f"robustness grid: {n} runs in {len(tasks(design))} lock-step "
          f"tasks on {jobs} process(es)")
    t0 = time.perf_counter()
    with grid_errors(args.out):
        table, cpu = run_robustness(design, jobs=jobs, progress=True)
        wall = time.perf_counter() - t0
        files = write_robustness(table, design, args.out)
    print(f"{n} runs: {wall:.1f} s wall, {cpu:.1f} CPU-s in the runs "
          f"({n / max(wall, 1e-9):.1f} runs/s)")
    for path in files:
        print(path)
    return 0
