"""Grid tasks in lock-step: :func:`run_tasks_batched`, for the grid runner.

Tasks that share controller, scenario and run configuration (plant, real
robot, h) and differ in seed, noise or controller options are run as one
:func:`zfl_analysis.run_batch`; each gets the :class:`TaskResult` that
:func:`~.runner.run_task` would return (the same metrics, transient and
ground-speed metrics included, to 1e-12: the batch's runs equal
``zfl.run``'s).
"""
import time

from ...batch import run_batch
from .runner import run_task, task_result

__all__ = ["run_tasks_batched", "batch_key"]

#: ``zfl.run`` keywords that configure the run rather than the controller;
#: tasks batched together must agree on them.
_RUN_KEYS = ("real_robot", "h", "plant", "geometry", "params", "method")


def _split(task):
    options = task.options()
    run_kw = {k: options.pop(k) for k in _RUN_KEYS if k in options}
    return run_kw, options


def batch_key(task):
    """Tasks with equal keys can share one :func:`run_tasks_batched` call:
    ``(controller, scenario, run configuration)``."""
    run_kw, _ = _split(task)
    return (task.controller, task.scenario,
            tuple(sorted((k, repr(v)) for k, v in run_kw.items())))


def run_tasks_batched(tasks):
    """Run tasks of one controller and scenario in lock-step.

    Parameters
    ----------
    tasks : sequence of Task
        Sharing :func:`batch_key`; seeds, noise levels and controller
        options may differ.

    Returns
    -------
    list of TaskResult
        In the order of `tasks`, each as :func:`~.runner.run_task` returns
        it; ``seconds`` and ``cpu_seconds`` are the batch's wall and CPU
        time divided by the number of tasks. A single task runs on
        :func:`~.runner.run_task` itself.

    Raises
    ------
    ValueError
        If the tasks do not share one :func:`batch_key`, or a task asks
        for the interconnect simulator.
    """
    tasks = list(tasks)
    if not tasks:
        return []
    keys = {batch_key(t) for t in tasks}
    if len(keys) > 1:
        raise ValueError(f"run_tasks_batched needs tasks of one controller, "
                         f"scenario and run configuration, got {sorted(keys)}")
    for task in tasks:
        task.register()
    run_kw, _ = _split(tasks[0])
    if run_kw.pop("method", "fused") != "fused":
        raise ValueError("run_tasks_batched runs the fused lock-step "
                         "simulator; a task asks for method='interconnect'")
    if len(tasks) == 1:
        # One loop: the per-run fused simulator gives the same run (a
        # batch's rows equal zfl.run) at 1/3-1/5 of the lock-step
        # path's fixed cost per step (measured: circle, fl1 0.05 vs
        # 0.32 s, zfl 0.11 vs 0.41 s); the omega_max ablation's runs are
        # such groups.
        return [run_task(tasks[0])]
    start, cpu = time.perf_counter(), time.process_time()
    res = run_batch(tasks[0].controller, tasks[0].scenario,
                    seeds=[t.seed for t in tasks],
                    noise=[t.noise for t in tasks],
                    options=[_split(t)[1] for t in tasks],
                    plant=run_kw.pop("plant", None) or "unicycle", **run_kw)
    seconds = (time.perf_counter() - start) / len(tasks)
    cpu = (time.process_time() - cpu) / len(tasks)
    return [task_result(task, res[i], seconds, cpu)
            for i, task in enumerate(tasks)]
