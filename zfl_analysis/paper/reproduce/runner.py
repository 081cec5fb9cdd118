"""Running a grid: one task, executors (local, processes, Dask), progress."""
from concurrent.futures import as_completed
import math
import os
import sys
import time

from ...experiment import run
from .grid import TaskResult, task_cost
from .transient import UNITS, ground_speed_metrics, transient_metrics


def _host():
    import socket
    return f"{socket.gethostname()}:{os.getpid()}"


def run_task(task):
    """Run one :class:`Task` (a top-level function, so executors can ship it).

    Returns
    -------
    TaskResult
    """
    task.register()
    start = time.perf_counter()
    res = run(task.controller, task.scenario, noise=task.noise,
              seed=task.seed, **task.options())
    t = res.response.time
    x_err = res.signal("xr_out") - res.signal("x")
    y_err = res.signal("yr_out") - res.signal("y")
    metrics, statistics = {}, {}
    for key, value in res.metrics.items():
        (metrics if key in UNITS else statistics)[key] = float(value)
    metrics.update(transient_metrics(t, x_err, y_err))
    metrics.update(ground_speed_metrics(t, res.signal("x"), res.signal("y")))
    return TaskResult(task, metrics, statistics,
                      res if task.keep else None,
                      time.perf_counter() - start, _host())


# --------------------------------------------------------------- progress
class Progress:
    """A progress bar on a terminal, a few plain lines elsewhere.

    Parameters
    ----------
    total : int
    stream : file, default sys.stderr
    label : str
    enabled : bool, optional
        Default: draw the bar when `stream` is a terminal; otherwise print
        a line at every tenth of the total (logs stay short).
    """

    def __init__(self, total, stream=None, label="runs", enabled=None):
        self.total, self.done, self.label = total, 0, label
        self.stream = sys.stderr if stream is None else stream
        isatty = getattr(self.stream, "isatty", lambda: False)()
        self.bar = isatty if enabled is None else enabled
        self.start = time.perf_counter()
        self._last_draw = 0.0
        self._next_line = 0

    def update(self, n=1, what=""):
        self.done += n
        now = time.perf_counter()
        elapsed = now - self.start
        rate = self.done / elapsed if elapsed > 0 else 0.0
        eta = (self.total - self.done) / rate if rate > 0 else math.inf
        if self.bar:
            if now - self._last_draw < 0.1 and self.done < self.total:
                return
            self._last_draw = now
            width = 28
            fill = int(width * self.done / max(self.total, 1))
            line = (f"\r{self.label} [{'#' * fill}{'.' * (width - fill)}] "
                    f"{self.done}/{self.total} {elapsed:5.1f} s "
                    f"{rate:5.1f}/s ETA {eta:4.0f} s  {what[:40]:<40}")
            self.stream.write(line)
            if self.done >= self.total:
                self.stream.write("\n")
            self.stream.flush()
        elif self.done >= self._next_line or self.done >= self.total:
            self.stream.write(
                f"[{self.done}/{self.total}] {self.label}: {elapsed:.1f} s, "
                f"{rate:.1f}/s{', last ' + what if what else ''}\n")
            self.stream.flush()
            self._next_line = self.done + max(1, self.total // 10)

    def message(self, text):
        if self.bar:
            self.stream.write("\r" + " " * 110 + "\r")
        self.stream.write(text + "\n")
        self.stream.flush()


# ------------------------------------------------------------------- grid
def dask_executor(address):
    """``(client, executor)`` of the Dask scheduler at `address`.

    Raises
    ------
    ImportError
        If ``dask.distributed`` is not installed (``pip install
        "zfl_analysis[dask]"``).
    """
    try:
        from distributed import Client
    except ImportError as exc:
        raise ImportError(
            "--scheduler needs dask.distributed: pip install "
            "'zfl_analysis[dask]'") from exc
    client = Client(address, timeout=30)
    return client, client.get_executor()


def run_grid(tasks, executor=None, jobs=1, progress=None):
    """Run every task; results in the order of `tasks`.

    Parameters
    ----------
    tasks : sequence of Task
    executor : concurrent.futures.Executor, optional
        Where to run (it is not shut down). Default: `jobs` local
        processes, or in this process when ``jobs == 1``.
    jobs : int, default 1
    progress : Progress, optional

    Returns
    -------
    list of TaskResult

    Raises
    ------
    RuntimeError
        If a run fails; the message names the task (the remaining tasks
        are cancelled).
    """
    tasks = list(tasks)
    results = [None] * len(tasks)
    own = None
    if executor is None and jobs > 1 and len(tasks) > 1:
        from concurrent.futures import ProcessPoolExecutor
        own = executor = ProcessPoolExecutor(max_workers=jobs)
    try:
        if executor is None:
            for i, task in enumerate(tasks):
                results[i] = _checked_run(task)
                if progress:
                    progress.update(1, task.label)
            return results
        # Slowest first, so the last tasks to finish are short ones.
        order = sorted(range(len(tasks)), key=lambda i: -task_cost(tasks[i]))
        futures = {executor.submit(run_task, tasks[i]): i for i in order}
        try:
            for fut in as_completed(futures):
                i = futures[fut]
                try:
                    results[i] = fut.result()
                except Exception as exc:
                    raise RuntimeError(
                        f"run {tasks[i].label} failed: "
                        f"{type(exc).__name__}: {exc}") from exc
                if progress:
                    progress.update(1, tasks[i].label)
        except BaseException:
            for fut in futures:
                fut.cancel()
            raise
        return results
    finally:
        if own is not None:
            own.shutdown(wait=True, cancel_futures=True)


def _checked_run(task):
    try:
        return run_task(task)
    except Exception as exc:
        raise RuntimeError(f"run {task.label} failed: "
                           f"{type(exc).__name__}: {exc}") from exc


def rows_of(results):
    """Long-form metric rows of task results, in task order."""
    return [{"scenario": r.task.scenario, "controller": r.task.controller,
             "noise": r.task.noise, "seed": r.task.seed, "metric": m,
             "value": v}
            for r in results for m, v in r.metrics.items()]
