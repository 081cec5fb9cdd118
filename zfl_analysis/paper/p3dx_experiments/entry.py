"""Entry point :func:`reproduce_p3dx` (the command is in :mod:`zfl_analysis.cli`)."""
import os
import time
from pathlib import Path

from ...scenarios import scenario as make_scenario
from ..reproduce.runner import make_progress, run_grid
from ..reproduce.execution import grid_on_executor
from ..reproduce.staging import StagedOutput
from .grids import comparison_files, sec_v_files
from .tasks import build_p3dx_tasks, p3dx_task_cost, run_p3dx_task


# ------------------------------------------------------------------ entry
def reproduce_p3dx(out, controllers, scenarios, seeds, log=None, *,
                   jobs=None, executor=None, scheduler=None, progress=None):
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
        Called with one line for each phase (and for each leftover of a
        killed run found in `out`).
    jobs : int, optional
        Local worker processes (default: the CPUs available; 1 runs in
        this process). Ignored when `executor` or `scheduler` is given.
    executor : concurrent.futures.Executor, optional
        Where to run the grid.
    scheduler : str, optional
        Address of a Dask scheduler; needs ``dask.distributed``.
    progress : bool or Progress-like, optional
        As in :func:`~zfl_analysis.paper.reproduce.reproduce`: a bar on a
        terminal, a few lines elsewhere, False silent.

    Returns
    -------
    dict
        ``runs``, ``rows`` (metric rows of the Sec. V grid), ``files``
        (paths written), ``executor`` and ``seconds`` (``simulation``: run
        time summed over workers; ``grid``: its wall time; ``total``).
        The files do not depend on `jobs`, `executor` or `scheduler`.

    Raises
    ------
    Interrupted
        On Ctrl-C, saying what was running; `out` is untouched.
    RunFailed
        If a run raises (a :class:`RuntimeError` naming it).
    SchedulerError
        If `scheduler` is not a usable address.
    OSError
        If `out` cannot be created or written (checked first).
    """
    log = log or (lambda msg: None)
    out = Path(out)
    for s in scenarios:
        make_scenario(s)                         # refuse unknown names early
    if jobs is None:
        try:
            jobs = len(os.sched_getaffinity(0))
        except AttributeError:                   # pragma: no cover - macOS
            jobs = os.cpu_count() or 1
    start = time.perf_counter()
    grids = build_p3dx_tasks(list(controllers), list(scenarios), seeds)
    flat = [t for tasks in grids.values() for t in tasks]
    bar = make_progress(progress, len(flat))

    def note(text):
        log(text)
        if bar is not None:
            bar.message(text)
    # Written into stage.dir, moved into `out` only when complete: an
    # interrupted or failed run leaves `out` (and its other files) as it was.
    with StagedOutput(out, note, "zfl-analysis reproduce --plant p3dx") \
            as stage:
        results, where, grid_seconds = grid_on_executor(
            stage, lambda ex: run_grid(
                flat, executor=ex, jobs=jobs, progress=bar,
                runner=run_p3dx_task, cost=p3dx_task_cost),
            n_runs=len(flat), executor=executor, scheduler=scheduler,
            jobs=jobs, bar=bar, note=note, phase="during the p3dx grids",
            label="p3dx grids")
        by_grid, k = {}, 0
        for name, tasks in grids.items():
            by_grid[name] = results[k:k + len(tasks)]
            k += len(tasks)
        stage.phase = "while writing the p3dx tables and figures"
        rows, files_v = sec_v_files(stage.dir, by_grid["sec_v"], seeds)
        files_c = comparison_files(stage.dir, list(controllers),
                                   list(scenarios), seeds,
                                   by_grid["comparison"],
                                   by_grid["sensitivity"])
        stage.phase = "while moving the files into place"
        files = stage.commit(files_v + files_c)
    total = time.perf_counter() - start
    return {"runs": len(flat), "rows": len(rows), "files": files,
            "executor": where,
            "seconds": {"simulation": sum(r.seconds for r in results),
                        "grid": grid_seconds, "total": total}}
