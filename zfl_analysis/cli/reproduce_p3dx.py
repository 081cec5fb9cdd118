"""``zfl-analysis reproduce --plant p3dx``: the paper's Sec. V on the MuJoCo Pioneer 3DX."""
from ..paper.p3dx_experiments import (DEFAULT_SEEDS, QUICK_SCENARIOS,
                                      QUICK_SEEDS, reproduce_p3dx)
from ..paper.catalog import default_controllers, default_scenarios
from ..systems.p3dx import check_mujoco
from ..paper.reproduce import SchedulerError
from .common import (UserError, check_controllers, check_scenario,
                     grid_errors)

__all__ = ["command", "DEFAULT_SEEDS"]


def command(args):
    """Validate, run, report. `args` is the ``reproduce`` namespace
    (``out``, ``controllers``, ``scenarios``, ``seeds``, ``quick``,
    ``jobs``, ``scheduler``). Returns the exit status."""
    controllers = check_controllers(args.controllers or default_controllers())
    scenarios = args.scenarios or (
        list(QUICK_SCENARIOS) if args.quick else default_scenarios())
    scenarios = list(dict.fromkeys(check_scenario(s).name
                                   for s in scenarios))
    seeds = args.seeds or (QUICK_SEEDS if args.quick else DEFAULT_SEEDS)
    try:
        check_mujoco()
    except ImportError as exc:
        raise UserError(str(exc)) from None

    try:
        with grid_errors(args.out):
            summary = reproduce_p3dx(args.out, controllers, scenarios, seeds,
                                     jobs=args.jobs, scheduler=args.scheduler)
    except ImportError as exc:
        raise UserError(str(exc)) from None
    except SchedulerError as exc:
        raise UserError(str(exc)) from None
    t = summary["seconds"]
    print(f"{summary['runs']} runs on the MuJoCo Pioneer 3DX and the "
          f"unicycle ({len(controllers)} controllers x {len(scenarios)} "
          f"scenarios x noise none/low/high, {seeds} seed(s); "
          f"{summary['distinct']} distinct, each simulated once) on "
          f"{summary['executor']}: grid {t['grid']:.1f} s (simulation "
          f"{t['simulation']:.1f} s wall, {t['cpu']:.1f} s CPU summed over "
          f"workers), total {t['total']:.1f} s")
    for path in summary["files"]:
        print(path)
    return 0
