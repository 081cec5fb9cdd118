"""``zfl-analysis reproduce --tuned``: the cross-validated tuned comparison.

Leave one scenario out, every controller tuned under the same budget of
closed-loop runs, tested on the held-out scenario on the kinematic plant
and the MuJoCo Pioneer 3DX (:mod:`zfl_analysis.paper.tuned`); writes
``<out>/tuned``.
"""
import os
import time
from pathlib import Path

from ..paper.tuned import QUICK, TunedDesign, run_tuned_study, write_tuned
from ..paper.tuned.design import tuned_controllers, untuned_controllers
from ..systems.p3dx import check_mujoco
from .common import UserError, check_controllers, check_scenario

__all__ = ["add_arguments", "command", "DEFAULT_BUDGET", "DEFAULT_SEEDS"]

#: Closed-loop runs of every tuning (the issue's 2,000 per controller).
DEFAULT_BUDGET = 2000
#: Test draws (start pose + noise seed) per held-out scenario.
DEFAULT_SEEDS = 10


def add_arguments(p):
    """Add ``--tuned`` and ``--budget`` to the ``reproduce`` parser `p`."""
    p.add_argument("--tuned", action="store_true",
                   help="the leave-one-scenario-out tuned comparison (every "
                   "controller tuned under the same budget, tested on the "
                   "held-out scenario on both plants), files <out>/tuned; "
                   f"--seeds: test draws (default {DEFAULT_SEEDS})")
    p.add_argument("--budget", type=_budget, metavar="RUNS",
                   help="with --tuned: closed-loop runs of every tuning "
                   f"(default {DEFAULT_BUDGET}; --quick {QUICK['budget']})")
    p.add_argument("--train-draws", type=_positive, metavar="N",
                   help="with --tuned: start poses per training scenario "
                   "(default 2)")


def _positive(text):
    try:
        v = int(text)
    except ValueError:
        v = 0
    if v < 1:
        from argparse import ArgumentTypeError
        raise ArgumentTypeError(f"must be a positive integer, got {text!r}")
    return v


_budget = _positive


def _design(args):
    base = dict(QUICK) if args.quick else {}
    if args.controllers:
        names = check_controllers(args.controllers)
        tunable, ref = tuned_controllers(), untuned_controllers()
        bad = [c for c in names if c not in tunable + ref]
        if bad:
            raise UserError(f"--tuned: {', '.join(bad)} has no tunable space;"
                            " tuned: " + ", ".join(tunable))
        base["controllers"] = tuple(c for c in names if c in tunable)
        base["references"] = tuple(c for c in names if c in ref)
    if args.scenarios:
        base["scenarios"] = tuple(dict.fromkeys(check_scenario(s).name
                                                for s in args.scenarios))
    if args.budget:
        base["budget"] = args.budget
    elif not args.quick:
        base["budget"] = DEFAULT_BUDGET
    if args.train_draws:
        base["train_draws"] = args.train_draws
    if args.seeds:
        base["test_draws"] = args.seeds
    elif not args.quick:
        base["test_draws"] = DEFAULT_SEEDS
    try:
        return TunedDesign(**base)
    except ValueError as exc:
        raise UserError(str(exc)) from None


def command(args):
    """Run the study and write it; returns the exit status."""
    for flag in ("scheduler", "batch_size"):
        if getattr(args, flag, None) is not None:
            raise UserError(f"--{flag.replace('_', '-')} does not apply to "
                            "--tuned (it runs on local processes, --jobs)")
    if args.plant != "unicycle":
        raise UserError("--tuned tests on both plants (kinematic and p3dx); "
                        "leave --plant out")
    if not args.tuned:
        raise UserError("--budget and --train-draws apply to --tuned")
    design = _design(args)
    if "p3dx" in design.plants:
        try:
            check_mujoco()
        except ImportError as exc:
            raise UserError(str(exc)) from None
    t0 = time.perf_counter()
    study = run_tuned_study(
        design, jobs=args.jobs or len(os.sched_getaffinity(0)),
        progress=True)
    files = write_tuned(study, Path(args.out) / "tuned")
    cpu = study.cpu_seconds
    print(f"tuned comparison: {len(study.tunes)} tunings of {design.budget} "
          f"runs, {len(study.runs)} test runs; {time.perf_counter() - t0:.1f}"
          f" s wall, CPU tuning {cpu['tuning']:.1f} s, testing "
          f"{cpu['testing']:.1f} s")
    for path in files:
        print(path)
    return 0
