"""Entry point :func:`reproduce_p3dx` (the command is in :mod:`zfl_analysis.cli`)."""
import os
import time
from pathlib import Path

from ...scenarios import scenario as make_scenario
from ..reproduce.grid import TaskResult
from ..reproduce.runner import make_progress, run_grid
from ..reproduce.execution import grid_on_executor
from ..reproduce.staging import StagedOutput
from .grids import comparison_files, sec_v_files, timings_file
from .runs import MAX_RUNS, RunChunk, chunk_specs, run_chunk, run_spec
from .tasks import build_p3dx_tasks


# ------------------------------------------------------------------ entry
def reproduce_p3dx(out, controllers, scenarios, seeds, log=None, *,
                   jobs=None, executor=None, scheduler=None, progress=None,
                   max_runs=None):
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
        Seeds of every cell (start pose and, when noisy, wheel noise).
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
        terminal, a few lines elsewhere, False silent. It counts distinct
        runs.
    max_runs : int, optional
        Largest number of runs an executor receives at once (one
        :class:`~.runs.RunChunk`: one controller build). Default
        :data:`~.runs.MAX_RUNS` (every run of one controller, scenario and
        configuration in one chunk, whatever `jobs`). With the default the files
        are the same bits for every `jobs`; other chunkings agree to
        1e-12 on the well-conditioned loops only (the h = 0.05 s physics
        loops amplify a last-bit change: docs/method.md, "Every physics
        cell is a distribution").

    Returns
    -------
    dict
        ``runs`` (results: tasks of the three grids), ``distinct`` (runs
        simulated: tasks that are the same run share one, :mod:`.runs`),
        ``rows`` (metric rows of the Sec. V grid), ``files`` (paths
        written), ``executor`` and ``seconds`` (``simulation``: run time
        summed over workers; ``cpu``: their CPU time; ``grid``: its wall
        time; ``total``). The files do not depend on `jobs`, `executor`,
        `scheduler` or `max_runs`, except the wall-clock record
        ``p3dx_timings.csv`` (not committed).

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
    # each distinct run once (first occurrence order), kept if any of its
    # tasks keeps it
    specs = [run_spec(t) for t in flat]
    keep = {}
    for spec, task in zip(specs, flat):
        keep[spec] = keep.get(spec, False) or task.keep
    if max_runs is None:
        max_runs = MAX_RUNS                      # not of `jobs`: same files
    chunks = chunk_specs(list(keep), list(keep.values()), max_runs)
    bar = make_progress(progress, len(keep))

    def note(text):
        log(text)
        if bar is not None:
            bar.message(text)
    # Written into stage.dir, moved into `out` only when complete: an
    # interrupted or failed run leaves `out` (and its other files) as it was.
    with StagedOutput(out, note, "zfl-analysis reproduce --plant p3dx") \
            as stage:
        done, where, grid_seconds = grid_on_executor(
            stage, lambda ex: run_grid(
                chunks, executor=ex, jobs=jobs, progress=bar,
                runner=run_chunk, cost=RunChunk.cost),
            n_runs=len(keep), executor=executor, scheduler=scheduler,
            jobs=jobs, bar=bar, note=note, phase="during the p3dx grids",
            label="p3dx grids")
        outcome = {s: o for chunk, outs in zip(chunks, done)
                   for s, o in zip(chunk.specs, outs)}
        results, first = [], set()
        for spec, task in zip(specs, flat):
            o = outcome[spec]
            results.append(TaskResult(
                task, o.metrics, o.timings, o.result if task.keep else None,
                0.0 if spec in first else o.seconds, o.worker))
            first.add(spec)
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
        files_t = [timings_file(stage.dir, list(outcome.items()))]
        stage.phase = "while moving the files into place"
        files = stage.commit(files_v + files_c + files_t)
    total = time.perf_counter() - start
    return {"runs": len(flat), "distinct": len(keep), "rows": len(rows),
            "files": files, "executor": where,
            "seconds": {"simulation": sum(o.seconds
                                          for o in outcome.values()),
                        "cpu": sum(o.cpu_seconds for o in outcome.values()),
                        "grid": grid_seconds, "total": total}}
