"""Entry point :func:`reproduce_p3dx` (the command is in :mod:`zfl_analysis.cli`)."""
import time
from pathlib import Path

from ...scenarios import scenario as make_scenario
from ..reproduce.interruption import sigint_at_next_line
from ..reproduce.runner import RunFailed
from ..reproduce.staging import StagedOutput
from .grids import _SIM_SECONDS, _comparison, _sec_v


# ------------------------------------------------------------------ entry
def reproduce_p3dx(out, controllers, scenarios, seeds, log=None):
    """Run the physics-plant experiments and write their files into `out`.

    Parameters
    ----------
    out : str or Path
        Output directory (created if needed). The files are written into a
        staging folder beside it and moved in only when all are written
        (:class:`~zfl_analysis.paper.reproduce.staging.StagedOutput`);
        other files in `out` (``reproduce``'s) are kept.
    controllers, scenarios : sequence of str
        Names (validated by the caller).
    seeds : int
        Number of seeds of each noisy level.
    log : callable, optional
        Called with one progress line per run (and a line for each
        leftover of a killed run found in `out`).

    Returns
    -------
    dict
        ``runs``, ``rows`` (metric rows of the Sec. V grid), ``files``
        (paths written) and ``seconds`` (simulation and total time), like
        :func:`zfl_analysis.paper.reproduce.reproduce`.

    Raises
    ------
    Interrupted
        On Ctrl-C, saying what was running; `out` is untouched.
    RunFailed
        If a run raises (a :class:`RuntimeError` naming it).
    OSError
        If `out` cannot be created or written (checked first).
    """
    log = log or (lambda msg: None)
    out = Path(out)
    for s in scenarios:
        make_scenario(s)                         # refuse unknown names early
    start = time.perf_counter()
    _SIM_SECONDS[0] = 0.0
    # Written into stage.dir, moved into `out` only when complete: an
    # interrupted or failed run leaves `out` (and its other files) as it was.
    with StagedOutput(out, log, "zfl-analysis reproduce --plant p3dx") \
            as stage:
        def progress(msg):
            stage.phase = f"during the p3dx grids (last started: {msg})"
            log(msg)

        # In-process runs: a Ctrl-C inside a CasADi solve (NMPC) would be
        # swallowed; this raises it at the next line of Python instead.
        with sigint_at_next_line() as interrupted:
            try:
                runs_v, rows, files_v = _sec_v(
                    stage.dir, list(controllers), list(scenarios), seeds,
                    progress)
                runs_c, files_c = _comparison(
                    stage.dir, list(controllers), list(scenarios), seeds,
                    progress)
            except RunFailed:
                if interrupted.is_set():     # C code made it an error
                    raise KeyboardInterrupt from None
                raise
            if interrupted.is_set():         # swallowed to the end
                raise KeyboardInterrupt
        stage.phase = "while moving the files into place"
        files = stage.commit(files_v + files_c)
    total = time.perf_counter() - start
    return {"runs": runs_v + runs_c, "rows": len(rows), "files": files,
            "seconds": {"simulation": _SIM_SECONDS[0], "total": total}}
