"""A grid in lock-step chunks equals the grid run task by task.

The oracle is the per-run path (:func:`run_task`, one ``zfl.run`` per
task); whatever the chunking (one run per chunk, a few, whole groups) and
the executor (in process, two local processes), every task gets the same
metrics and, where kept, the same response.
"""
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

from zfl_analysis.paper.reproduce.chunks import (CHUNKS_PER_WORKER, Chunk,
                                                 balanced_cost, chunk_tasks,
                                                 run_grid_chunked)
from zfl_analysis.paper.reproduce.grid import build_tasks, task_cost
from zfl_analysis.paper.reproduce.runner import run_grid

pytestmark = pytest.mark.xdist_group("chunks")


@pytest.fixture(scope="module")
def grid():
    # every lock-step family (fuzzy maps, classic tracker, FL-PID with
    # state) on both configurations that change options (Sec. V presets)
    tasks = []
    for config in ("sim", "real_robot"):
        tasks += build_tasks(["zfl", "kanayama", "flpid"], ["line"], seeds=2,
                             config=config)
    return tasks, run_grid(tasks)


def _equal(a, b):
    assert [r.task for r in a] == [r.task for r in b]
    for x, y in zip(a, b):
        assert x.metrics.keys() == y.metrics.keys(), x.task.label
        np.testing.assert_allclose(list(x.metrics.values()),
                                   list(y.metrics.values()),
                                   rtol=1e-12, atol=1e-12,
                                   err_msg=x.task.label)
        assert (x.result is None) == (y.result is None)
        if x.result is not None:
            np.testing.assert_allclose(x.result.response.outputs,
                                       y.result.response.outputs,
                                       rtol=0, atol=1e-12)


@pytest.mark.parametrize("max_runs", [1, 2, 64])
def test_chunked_grid_equals_the_per_run_grid(grid, max_runs):
    tasks, per_run = grid
    _equal(run_grid_chunked(tasks, max_runs=max_runs), per_run)


def test_chunks_on_worker_processes(grid):
    tasks, per_run = grid
    with ProcessPoolExecutor(2) as pool:
        _equal(run_grid_chunked(tasks, executor=pool, max_runs=3), per_run)


def test_chunks_group_one_closed_loop_each(grid):
    tasks, _ = grid
    groups = chunk_tasks(tasks, max_runs=64)
    # 2 configurations x 3 controllers x 1 scenario, 5 runs each
    assert [len(g) for g in groups] == [5] * 6
    assert sorted(i for g in groups for i in g) == list(range(len(tasks)))
    for g in groups:
        assert len({(tasks[i].config, tasks[i].controller) for i in g}) == 1
    chunk = Chunk(tuple(tasks[i] for i in groups[0]))
    assert chunk.runs == 5 and "5 runs" in chunk.label


def test_progress_counts_runs_not_chunks(grid):
    tasks, _ = grid

    class Count:
        n = 0

        def update(self, n=1, what=""):
            Count.n += n

    run_grid_chunked(tasks[:5], progress=Count(), max_runs=2)
    assert Count.n == 5


@pytest.mark.parametrize("bad", [0, -1, 2.5, True])
def test_max_runs_must_be_a_positive_integer(grid, bad):
    with pytest.raises(ValueError, match="max_runs must be an integer >= 1"):
        chunk_tasks(grid[0], max_runs=bad)


def test_costly_groups_are_split_so_both_workers_share_them():
    # the default grid's shape: NMPC groups (cost 40 a step) next to cheap
    # fuzzy ones; a chunk may cost at most the balanced share
    tasks = build_tasks(["zfl", "nmpc"], ["line", "circle"], seeds=10)
    limit = balanced_cost(tasks, 2)
    total = sum(task_cost(t) for t in tasks)
    assert limit == pytest.approx(total / (CHUNKS_PER_WORKER * 2))
    groups = chunk_tasks(tasks, max_cost=limit)
    assert sorted(i for g in groups for i in g) == list(range(len(tasks)))
    for g in groups:
        assert len({(tasks[i].controller, tasks[i].scenario)
                    for i in g}) == 1
        assert (len(g) == 1
                or sum(task_cost(tasks[i]) for i in g) <= limit)
    for scenario in ("line", "circle"):
        nmpc = [len(g) for g in groups if tasks[g[0]].controller == "nmpc"
                and tasks[g[0]].scenario == scenario]
        assert len(nmpc) >= 2 and max(nmpc) - min(nmpc) <= 1  # equal parts
    # a cheap group stays whole
    assert [len(g) for g in groups if tasks[g[0]].controller == "zfl"] == [
        21, 21]
    assert balanced_cost(tasks, 1) is None
    with pytest.raises(ValueError, match="max_cost must be a positive"):
        chunk_tasks(tasks, max_cost=0)
