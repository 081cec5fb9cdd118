"""Entry point :func:`reproduce_p3dx` (the command is in :mod:`zfl_analysis.cli`)."""
import time
from pathlib import Path

from ...scenarios import scenario as make_scenario
from .grids import _SIM_SECONDS, _comparison, _sec_v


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
        :func:`zfl_analysis.paper.reproduce.reproduce`.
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
