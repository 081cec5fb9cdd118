"""``zfl-analysis reproduce``: the paper's experiment grids, tables, claims, figures."""
import argparse

from ..paper.reproduce import QUICK, SchedulerError, reproduce
from ..paper.reproduce.chunks import MAX_RUNS
from ..paper.reproduce.figure_files import FIGURE_FORMATS
from ..plotstyle import FIGURE_FORMATS as ALL_FORMATS, check_formats
from .common import (UserError, check_controllers, check_scenario,
                     grid_errors, name_list, positive_int, print_json)
from . import reproduce_p3dx, reproduce_tuned

__all__ = ["add_parser", "command", "verdict_counts", "json_summary"]

#: Seeds of every noisy level unless ``--seeds`` says otherwise.
DEFAULT_SEEDS = 10


def figure_formats(text):
    """``--format``: comma-separated figure formats (png, pdf, svg)."""
    try:
        return check_formats(text, "--format")
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def add_parser(sub):
    """Add ``reproduce`` to the subparsers `sub`."""
    p = sub.add_parser("reproduce", help="run the paper's experiment grids; "
                       "write metrics, summary, paired statistics, claim "
                       "verdicts and Figs. 5, 7-15")
    p.add_argument("--out", default="paper_figures", metavar="DIR",
                   help="output directory (default paper_figures)")
    p.add_argument("--seeds", type=positive_int, metavar="N",
                   help=f"noisy runs use seeds 0..N-1 (default {DEFAULT_SEEDS}"
                   f"; --quick: {QUICK['seeds']}; --plant p3dx: every cell, "
                   "noise-free too, seed k drawing the start pose and the "
                   f"noise, default {reproduce_p3dx.DEFAULT_SEEDS})")
    p.add_argument("--controllers", type=name_list, metavar="A,B",
                   help="comma-separated controllers (default all registered,"
                   " the paper's four first)")
    p.add_argument("--scenarios", type=name_list, metavar="A,B",
                   help="comma-separated scenarios (default all registered; "
                   "--quick: " + ",".join(QUICK["scenarios"]) + ")")
    p.add_argument("--jobs", type=positive_int, metavar="N",
                   help="local worker processes (default: the CPUs "
                   "available; 1 runs in this process)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run the grid on a Dask distributed cluster, e.g. "
                   "tcp://host:8786 (needs zfl_analysis[dask])")
    p.add_argument("--batch-size", type=positive_int, metavar="N",
                   help="most runs stepped together in one lock-step batch "
                   f"(default {MAX_RUNS}; results do not depend on it)")
    p.add_argument("--format", type=figure_formats, metavar="A,B",
                   dest="formats",
                   help="figure formats, comma-separated, of "
                   f"{','.join(ALL_FORMATS)} (default "
                   f"{','.join(FIGURE_FORMATS)}: the committed ones; PNG at "
                   "300 dpi, PDF with embedded TrueType fonts, SVG with "
                   "editable text)")
    p.add_argument("--quick", action="store_true",
                   help="a small grid, for smoke tests and CI")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object (files written, runs per "
                   "grid, verdict counts, wall and CPU seconds) instead of "
                   "the text summary")
    p.add_argument("--plant", default="unicycle", choices=("unicycle", "p3dx"),
                   help="p3dx: the paper's Sec. V on the MuJoCo Pioneer 3DX "
                   "and a kinematic-vs-physics table, files p3dx_* "
                   "(zfl_analysis.paper.p3dx_experiments; default unicycle)")
    reproduce_tuned.add_arguments(p)
    p.set_defaults(command=command)


def command(args):
    """Run the grids and print where the time went; returns the exit status."""
    if args.json and (args.tuned or args.budget is not None
                      or args.train_draws is not None
                      or args.plant == "p3dx"):
        raise UserError("--json applies to the kinematic grid; --tuned and "
                        "--plant p3dx print their text summary")
    if args.formats is not None and (
            args.tuned or args.budget is not None
            or args.train_draws is not None or args.plant == "p3dx"):
        raise UserError("--format applies to the kinematic grid's figures; "
                        "--plant p3dx and --tuned write theirs as PNG (and "
                        "SVG)")
    if args.tuned or args.budget is not None \
            or args.train_draws is not None:
        return reproduce_tuned.command(args)
    if args.plant == "p3dx":
        if args.batch_size is not None:
            raise UserError("--batch-size applies to the kinematic grid; "
                            "--plant p3dx runs one task per run")
        return reproduce_p3dx.command(args)
    controllers = check_controllers(args.controllers) if args.controllers else None
    scenarios = None
    if args.scenarios:
        scenarios = list(dict.fromkeys(check_scenario(s).name
                                       for s in args.scenarios))
    seeds = args.seeds or (QUICK["seeds"] if args.quick else DEFAULT_SEEDS)
    try:
        with grid_errors(args.out):
            summary = reproduce(args.out, controllers, scenarios, seeds,
                                jobs=args.jobs, scheduler=args.scheduler,
                                quick=args.quick,
                                formats=args.formats or FIGURE_FORMATS,
                                batch_size=args.batch_size or MAX_RUNS)
    except ImportError as exc:
        raise UserError(str(exc)) from None
    except SchedulerError as exc:
        raise UserError(str(exc)) from None
    if args.json:
        print_json(json_summary(summary))
        return 0
    t = summary["seconds"]
    runs = summary["runs"]
    grids = ", ".join(f"{k} {v}" for k, v in runs.items())
    print(f"{sum(runs.values())} runs ({grids}) on {summary['executor']}: "
          f"grid {t['grid']:.1f} s ({summary['runs_per_s']:.1f} runs/s), "
          f"statistics {t['statistics']:.1f} s, figures {t['figures']:.1f} s, "
          f"total {t['total']:.1f} s")
    cpu = summary["cpu_seconds"]
    print(f"CPU time (this process and its workers): grid "
          f"{cpu['grid']:.1f} s, statistics {cpu['statistics']:.1f} s, "
          f"figures {cpu['figures']:.1f} s, total {cpu['total']:.1f} s")
    by = sorted(summary["run_seconds_by_controller"].items(),
                key=lambda kv: -kv[1])
    cpu_by = summary["run_cpu_seconds_by_controller"]
    print("run time by controller (summed over workers, wall / CPU): "
          + ", ".join(f"{c} {sec:.1f} / {cpu_by.get(c, 0.0):.1f} s"
                      for c, sec in by))
    verdicts = verdict_counts(summary["claims"])
    if verdicts:
        print("claims: " + ", ".join(f"{n} {v}" for v, n in
                                     sorted(verdicts.items())))
    for path in summary["files"]:
        print(path)
    return 0


def verdict_counts(claims):
    """Number of claims per verdict, sorted by verdict.

    Parameters
    ----------
    claims : dict
        Claim id -> verdict (``reproduce``'s ``summary["claims"]``).

    Returns
    -------
    dict
        Verdict -> count, keys in alphabetical order.

    Examples
    --------
    >>> verdict_counts({"IV-C.1": "reproduced", "IV-C.2": "untestable",
    ...                 "V.1": "reproduced"})
    {'reproduced': 2, 'untestable': 1}
    """
    counts = {}
    for v in claims.values():
        counts[v] = counts.get(v, 0) + 1
    return dict(sorted(counts.items()))


def json_summary(summary):
    """The ``reproduce --json`` object of a :func:`reproduce` summary.

    Parameters
    ----------
    summary : dict
        What :func:`zfl_analysis.paper.reproduce.reproduce` returns.

    Returns
    -------
    dict
        ``files`` (paths written, as strings, in order), ``runs`` (per
        grid), ``runs_total``, ``verdicts`` (verdict -> count),
        ``claims`` (claim id -> verdict), ``executor``, ``jobs``,
        ``seconds`` and ``cpu_seconds`` (grid, statistics, figures, total;
        s). The times are measurements and change from run to run.

    Examples
    --------
    >>> s = {"files": ["out/a.csv"], "runs": {"sim": 3}, "jobs": 1,
    ...      "executor": "this process", "claims": {"V.1": "reproduced"},
    ...      "seconds": {"total": 1.5}, "cpu_seconds": {"total": 1.2}}
    >>> json_summary(s)["verdicts"], json_summary(s)["runs_total"]
    ({'reproduced': 1}, 3)
    """
    return {"files": [str(f) for f in summary["files"]],
            "runs": dict(summary["runs"]),
            "runs_total": sum(summary["runs"].values()),
            "verdicts": verdict_counts(summary["claims"]),
            "claims": dict(summary["claims"]),
            "executor": summary["executor"], "jobs": summary["jobs"],
            "seconds": dict(summary["seconds"]),
            "cpu_seconds": dict(summary["cpu_seconds"])}
