"""Entry points: :func:`reproduce_p3dx` and ``reproduce --plant p3dx``."""
import time
from pathlib import Path

from ..scenarios import SCENARIOS, scenario as make_scenario
from .grids import _SIM_SECONDS, _comparison, _sec_v
from .settings import DEFAULT_SEEDS, QUICK_SCENARIOS, QUICK_SEEDS


# ------------------------------------------------------------------ entry
def reproduce_p3dx(out, controllers, scenarios, seeds, log=None):
    """Run the physics-plant experiments and write their files into `out`.

    Parameters
    ----------
    out : str or Path
        Output directory (created if needed).
    controllers, scenarios : sequence of str
        Names (validated by the caller).
    seeds : int
        Number of seeds of each noisy level.
    log : callable, optional
        Called with one progress line per run.

    Returns
    -------
    dict
        ``runs``, ``rows`` (metric rows of the Sec. V grid), ``files``
        (paths written) and ``seconds`` (simulation and total time), like
        :func:`zfl_analysis.cli.reproduce`.
    """
    log = log or (lambda msg: None)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    for s in scenarios:
        make_scenario(s)                         # refuse unknown names early
    start = time.perf_counter()
    _SIM_SECONDS[0] = 0.0
    runs_v, rows, files_v = _sec_v(out, list(controllers), list(scenarios),
                                   seeds, log)
    runs_c, files_c = _comparison(out, list(controllers), list(scenarios),
                                  seeds, log)
    total = time.perf_counter() - start
    return {"runs": runs_v + runs_c, "rows": len(rows),
            "files": files_v + files_c,
            "seconds": {"simulation": _SIM_SECONDS[0], "total": total}}



def cmd_reproduce_p3dx(args):
    """``zfl-analysis reproduce --plant p3dx``: validate, run, report.

    `args` is the ``reproduce`` namespace (``out``, ``controllers``,
    ``scenarios``, ``seeds``, ``quick``); other options of ``reproduce``
    are ignored.  Returns the exit status.
    """
    import sys

    from ..cli import UserError, _check_controller, _check_scenario
    from ..systems.controllers import available_controllers

    controllers = args.controllers or list(available_controllers())
    for c in controllers:
        _check_controller(c)
    scenarios = args.scenarios or (
        list(QUICK_SCENARIOS) if args.quick else list(SCENARIOS))
    scenarios = list(dict.fromkeys(_check_scenario(s).name
                                   for s in scenarios))
    seeds = args.seeds or (QUICK_SEEDS if args.quick else DEFAULT_SEEDS)
    try:
        from ..systems.p3dx import _mujoco
        _mujoco()
    except ImportError as exc:
        raise UserError(str(exc)) from None

    def log(msg):
        print(msg, file=sys.stderr, flush=True)

    try:
        summary = reproduce_p3dx(args.out, controllers, scenarios, seeds,
                                 log=log)
    except OSError as exc:
        raise UserError(f"cannot write to {args.out!r}: {exc}") from None
    t = summary["seconds"]
    print(f"{summary['runs']} runs on the MuJoCo Pioneer 3DX and the "
          f"unicycle ({len(controllers)} controllers x {len(scenarios)} "
          f"scenarios x noise none/low/high, {seeds} seed(s)); simulation "
          f"{t['simulation']:.1f} s, total {t['total']:.1f} s")
    for path in summary["files"]:
        print(path)
    return 0
