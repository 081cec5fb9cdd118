"""``zfl-analysis tune``: equal-budget tuning of one controller."""
import json
from pathlib import Path

from ..noise import NOISE_LEVELS
from ..scenarios import available_scenarios
from ..systems.controllers import available_controllers
from ..tuning import tune
from .common import (UserError, check_controller, check_scenario, json_safe,
                     name_list, positive_int)

__all__ = ["add_parser", "command"]


def add_parser(sub):
    """Add ``tune`` to the subparsers `sub`."""
    t = sub.add_parser("tune", help="tune a controller's declared parameters "
                       "under a budget of closed-loop runs")
    t.add_argument("--controller", default="zfl",
                   help="controller name: " + ", ".join(available_controllers())
                   + " (default zfl)")
    t.add_argument("--scenarios", type=name_list,
                   default=["line", "circle", "lemniscate", "bspline1"],
                   help="training scenarios, comma-separated (default "
                   "line,circle,lemniscate,bspline1; available: "
                   + ", ".join(available_scenarios()) + ")")
    t.add_argument("--budget", type=positive_int, default=2000,
                   help="closed-loop runs (default 2000)")
    t.add_argument("--seeds", type=positive_int, default=1,
                   help="noise seeds 0..N-1 per candidate and scenario "
                   "(default 1)")
    t.add_argument("--noise", default="low", choices=tuple(NOISE_LEVELS),
                   help="wheel-speed noise level (default low)")
    t.add_argument("--objective", default="IAE_D",
                   help="metric to minimise, summed over the scenarios "
                   "(default IAE_D)")
    t.add_argument("--seed", type=int, default=0,
                   help="optimizer seed (default 0)")
    t.add_argument("--out", metavar="DIR", default="tuned",
                   help="folder for best.json, history.csv and, for a fuzzy "
                   "controller, rule_base.toml (default tuned)")
    t.set_defaults(command=command)


def command(args):
    """Tune, write the results; returns the exit status."""
    check_controller(args.controller)
    for s in args.scenarios:
        check_scenario(s)
    try:
        res = tune(args.controller, scenarios=args.scenarios,
                   budget=args.budget, seeds=range(args.seeds),
                   noise=args.noise, objective=args.objective, seed=args.seed,
                   progress=lambda done, total: print(
                       f"  {done}/{total} runs", flush=True))
    except (KeyError, ValueError, RuntimeError) as exc:
        raise UserError(str(exc).strip("'\"")) from None
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    best = {"controller": res.controller, "options": res.options,
            "objective": res.objective, "default_options": res.default_options,
            "default_objective": res.default_objective, "runs": res.runs,
            "settings": res.settings}
    (out / "best.json").write_text(json.dumps(json_safe(best), indent=2)
                                   + "\n", encoding="utf-8")
    res.history.to_csv(out / "history.csv", index=False)
    files = ["best.json", "history.csv"]
    if res.rule_base() is not None:
        res.write_rule_base(out / "rule_base.toml")
        files.append("rule_base.toml")
    print(f"{res.controller}: {args.objective} over {', '.join(args.scenarios)}"
          f" {res.default_objective:.6g} (default) -> {res.objective:.6g} "
          f"(tuned) in {res.runs} runs; options {json_safe(res.options)}")
    print(f"wrote {', '.join(str(out / f) for f in files)}")
    return 0
