"""Where a grid runs: a Dask scheduler, an executor, local processes or here.

:func:`grid_on_executor` is the part ``reproduce`` and ``reproduce --plant
p3dx`` share around their grids: connect to a scheduler if one is named,
say where the runs go, run them, and close the client whatever happens
(muting distributed's noise when the grid was abandoned).
"""
import time

from .runner import close_client, dask_executor

__all__ = ["grid_on_executor", "where_it_runs"]


def where_it_runs(executor, scheduler, jobs):
    """A few words saying where the grid runs (for the log and the index)."""
    return ("dask " + scheduler if scheduler else
            type(executor).__name__ if executor else
            f"{jobs} local process(es)" if jobs > 1 else "in-process")


def grid_on_executor(stage, grid, *, n_runs, executor, scheduler, jobs, bar,
                     note, phase, label):
    """Run `grid` on the executor the options name.

    Parameters
    ----------
    stage : StagedOutput
        Its ``phase`` says what an interruption interrupted.
    grid : callable
        ``grid(executor) -> results`` (``executor`` None: local processes
        or in-process, as `jobs` says).
    n_runs : int
    executor : concurrent.futures.Executor or None
    scheduler : str or None
        A Dask scheduler address (used when `executor` is None).
    jobs : int
    bar : Progress or None
        Closed on an error, so the message starts on its own line.
    note : callable
        ``note(text)``: a line for the user.
    phase, label : str
        The stage's phase while the grid runs (``"during the grid"``), and
        the word the line starts with (``"grid"``).

    Returns
    -------
    results, where, seconds
        What `grid` returned, :func:`where_it_runs` and its wall time, s.
    """
    client = None
    try:
        if executor is None and scheduler:
            stage.phase = f"while connecting to the scheduler {scheduler}"
            client, executor = dask_executor(scheduler)
        where = where_it_runs(executor, scheduler, jobs)
        stage.phase = phase
        note(f"{label}: {n_runs} runs on {where}")
        t0 = time.perf_counter()
        results = grid(executor)
        seconds = time.perf_counter() - t0
    except BaseException:
        getattr(bar, "close", lambda: None)()
        if client is not None:
            close_client(client, abandoned=True)
        raise
    if client is not None:
        close_client(client)
    return results, where, seconds
