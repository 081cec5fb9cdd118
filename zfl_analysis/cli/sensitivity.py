"""``zfl-analysis sensitivity``: every verdict under what the paper leaves open."""
from ..paper.sensitivity import (SETTINGS, default_settings,
                                 run_sensitivity, setting, write_sensitivity)
from .common import UserError, name_list, positive_int

__all__ = ["add_parser", "command"]


def add_parser(sub):
    """Add ``sensitivity`` to the subparsers `sub`."""
    s = sub.add_parser("sensitivity", help="judge every claim again under "
                       "the settings the paper leaves open (cores, p, "
                       "omega_max, h, the plant, tuned parameters)")
    s.add_argument("--settings", type=name_list, metavar="NAME,...",
                   help="settings to run (default all: "
                   + ", ".join(x.name for x in SETTINGS)
                   + ", and tuned when paper_figures/tuned exists)")
    s.add_argument("--seeds", type=positive_int, default=10,
                   help="seeds per noisy level (default 10)")
    s.add_argument("--jobs", type=positive_int, default=1,
                   help="local worker processes (default 1)")
    s.add_argument("--out", metavar="DIR",
                   default="paper_figures/sensitivity",
                   help="output folder (default paper_figures/sensitivity)")
    s.set_defaults(command=command)


def command(args):
    """Run the sweep and write it; returns the exit status."""
    try:
        chosen = (tuple(setting(n) for n in args.settings) if args.settings
                  else default_settings())
    except ValueError as exc:
        raise UserError(str(exc)) from None
    res = run_sensitivity(chosen, seeds=args.seeds, jobs=args.jobs,
                          progress=True)
    files = write_sensitivity(res, args.out)
    rob = res.robustness()
    for cid, row in rob.iterrows():
        print(f"  {cid:8s} {row['text']}")
    print("wrote " + ", ".join(str(f) for f in files))
    return 0
