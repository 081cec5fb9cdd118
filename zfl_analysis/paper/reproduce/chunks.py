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
from dataclasses import dataclass

from .batch_runner import batch_key, run_tasks_batched
from .grid import task_cost
from .runner import run_grid

__all__ = ["chunk_key", "chunk_tasks", "balanced_cost", "Chunk",
           "run_chunk", "run_grid_chunked", "MAX_RUNS", "CHUNKS_PER_WORKER"]

#: Largest chunk by default: large enough to amortise the per-step Python
#: of the lock-step loop, small enough that two workers share a grid's
#: last groups.
MAX_RUNS = 64


def chunk_key(task):
    """What tasks of one chunk share: grid, controller, scenario and run
    configuration (:func:`~.batch_runner.batch_key`); controller options
    that differ become per-run parameters of the batch."""
    return (task.config, batch_key(task))


#: Chunks per worker the costliest groups are split into at most
#: (:func:`balanced_cost`): a chunk then costs no more than 1/4 of a
#: worker's share of the grid, so each NMPC group of the default grid
#: (~10 % of its cost) is shared by both workers instead of one.
CHUNKS_PER_WORKER = 4


def balanced_cost(tasks, jobs):
    """Largest cost of one chunk for `jobs` workers: the grid's total cost
    (:func:`~.grid.task_cost`) over ``CHUNKS_PER_WORKER * jobs``; None (no
    limit) for one worker."""
    if jobs <= 1:
        return None
    return sum(task_cost(t) for t in tasks) / (CHUNKS_PER_WORKER * jobs)


def chunk_tasks(tasks, max_runs=MAX_RUNS, max_cost=None):
    """Group `tasks` into lock-step chunks.

    Parameters
    ----------
    tasks : sequence of Task
    max_runs : int, default :data:`MAX_RUNS`
        Largest number of runs in a chunk (>= 1).
    max_cost : float, optional
        Largest cost of a chunk (:func:`~.grid.task_cost` summed; a chunk
        keeps at least one run): a costly group is split into equal
        parts that fit (e.g. :func:`balanced_cost`), so it is spread over
        the workers. Default: no limit.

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
    if max_cost is not None and not max_cost > 0:
        raise ValueError(f"max_cost must be a positive number, got "
                         f"{max_cost!r}")
    groups = {}
    for i, task in enumerate(tasks):
        groups.setdefault(chunk_key(task), []).append(i)
    chunks = []
    for members in groups.values():
        size = min(max_runs, len(members))
        if max_cost is not None:
            cost = sum(task_cost(tasks[i]) for i in members)
            if cost > max_cost:         # (so cost > 0)
                size = min(size, max(1, int(len(members) * max_cost
                                            // cost)))
        # equal parts of at most `size` runs (21 runs, size 8: 7, 7, 7)
        parts = -(-len(members) // size)
        step, extra = divmod(len(members), parts)
        at = 0
        for j in range(parts):
            n = step + (j < extra)
            chunks.append(members[at:at + n])
            at += n
    return chunks


@dataclass(frozen=True)
class Chunk:
    """Tasks run as one lock-step batch: what an executor receives.

    Attributes
    ----------
    tasks : tuple of Task
    """

    tasks: tuple

    @property
    def runs(self):
        """Number of runs (the grid's progress counts runs, not chunks)."""
        return len(self.tasks)

    @property
    def label(self):
        first, last = self.tasks[0], self.tasks[-1]
        span = (f"seed {first.seed}" if len(self.tasks) == 1 else
                f"{len(self.tasks)} runs, {first.noise} seed {first.seed} "
                f"... {last.noise} seed {last.seed}")
        return (f"{first.config} {first.controller} {first.scenario} "
                f"({span})")

    def cost(self):
        return sum(task_cost(t) for t in self.tasks)


def run_chunk(chunk):
    """Run a :class:`Chunk` (a top-level function, so executors ship it).

    Returns
    -------
    list of TaskResult
        In the order of ``chunk.tasks``.
    """
    return run_tasks_batched(chunk.tasks)


def run_grid_chunked(tasks, executor=None, jobs=1, progress=None,
                     max_runs=MAX_RUNS):
    """:func:`~.runner.run_grid` of lock-step chunks; results per task.

    Parameters
    ----------
    tasks : sequence of Task
    executor, jobs, progress
        As :func:`~.runner.run_grid` (the progress counts runs).
    max_runs : int, default :data:`MAX_RUNS`

    Returns
    -------
    list of TaskResult
        In the order of `tasks`, equal to ``run_grid(tasks)``'s whatever
        the chunking (every run of a batch equals its per-run simulation).
    """
    tasks = list(tasks)
    groups = chunk_tasks(tasks, max_runs,
                         balanced_cost(tasks, 1 if executor is None and
                                       jobs <= 1 else max(jobs, 2)))
    chunks = [Chunk(tuple(tasks[i] for i in g)) for g in groups]
    done = run_grid(chunks, executor=executor, jobs=jobs, progress=progress,
                    runner=run_chunk, cost=Chunk.cost)
    results = [None] * len(tasks)
    for members, chunk_results in zip(groups, done):
        for i, result in zip(members, chunk_results):
            results[i] = result
    return results
