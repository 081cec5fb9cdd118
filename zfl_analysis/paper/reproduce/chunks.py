"""Lock-step chunks of a grid: the tasks that can share one batch run.

Tasks of one grid that differ only in noise level, seed and whether the
full run is kept build the same closed loop (same controller, options,
scenario and plant), so :func:`zfl_analysis.run_batch` steps them
together. :func:`chunk_tasks` groups them, in task order, and splits a
group that is larger than `max_runs`. A chunk is the unit an executor
receives (a local process or a Dask worker), so a grid of 1,500 runs
travels as about a hundred tasks, not 1,500.

Every run of a batch equals its per-run simulation
(``tests/test_batch.py``), so results do not depend on the chunking.
"""
__all__ = ["chunk_key", "chunk_tasks"]

#: Largest chunk by default: large enough to amortise the per-step Python
#: of the lock-step loop, small enough that two workers share a grid's
#: last groups.
MAX_RUNS = 64


def chunk_key(task):
    """What tasks of one chunk share: grid, controller, scenario, options."""
    return (task.config, task.controller, task.scenario, task.extra)


def chunk_tasks(tasks, max_runs=MAX_RUNS):
    """Group `tasks` into lock-step chunks.

    Parameters
    ----------
    tasks : sequence of Task
    max_runs : int, default :data:`MAX_RUNS`
        Largest number of runs in a chunk (>= 1).

    Returns
    -------
    list of list of int
        Indices into `tasks`; each chunk's tasks share :func:`chunk_key`,
        chunks and their members in the order of `tasks`; every index
        appears once.

    Examples
    --------
    >>> from zfl_analysis.paper.reproduce.grid import build_tasks
    >>> tasks = build_tasks(["zfl", "fl1"], ["line"], seeds=2)
    >>> chunk_tasks(tasks)
    [[0, 1, 2, 3, 4], [5, 6, 7, 8, 9]]
    >>> chunk_tasks(tasks, max_runs=3)
    [[0, 1, 2], [3, 4], [5, 6, 7], [8, 9]]
    """
    if isinstance(max_runs, bool) or not isinstance(max_runs, int) \
            or max_runs < 1:
        raise ValueError(f"max_runs must be an integer >= 1, got {max_runs!r}")
    groups = {}
    for i, task in enumerate(tasks):
        groups.setdefault(chunk_key(task), []).append(i)
    return [members[at:at + max_runs] for members in groups.values()
            for at in range(0, len(members), max_runs)]
