"""Running a grid: one task, executors (local, processes, Dask), progress."""
from concurrent.futures import FIRST_COMPLETED, wait
import math
import multiprocessing
import os
import signal
import sys
import time

from ...experiment import run
from .grid import TaskResult, task_cost
from .interruption import (Interrupted, sigint_at_next_line, sigint_deferred,
                           sigint_flag)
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
    start, cpu = time.perf_counter(), time.process_time()
    res = run(task.controller, task.scenario, noise=task.noise,
              seed=task.seed, **task.options())
    return task_result(task, res, time.perf_counter() - start,
                       time.process_time() - cpu)


def task_result(task, res, seconds, cpu_seconds=0.0):
    """The :class:`TaskResult` of `task` from its run `res` (a RunResult):
    the run's metrics (tracking metrics, then transient and ground-speed
    ones) apart from what else the controller reports; `seconds` and
    `cpu_seconds`: its wall and CPU time."""
    t = res.response.time
    x_err = res.signal("xr_out") - res.signal("x")
    y_err = res.signal("yr_out") - res.signal("y")
    metrics, statistics = {}, {}
    for key, value in res.metrics.items():
        (metrics if key in UNITS else statistics)[key] = float(value)
    metrics.update(transient_metrics(t, x_err, y_err))
    metrics.update(ground_speed_metrics(t, res.signal("x"), res.signal("y")))
    return TaskResult(task, metrics, statistics,
                      res if task.keep else None, seconds, _host(),
                      cpu_seconds)


# --------------------------------------------------------------- progress
#: Seconds before the terminal bar appears: shorter grids stay quiet.
PROGRESS_DELAY = 2.0


class Progress:
    """Progress of a grid: a ``tqdm`` bar on a terminal, a few lines elsewhere.

    On a terminal (or with ``enabled=True``) a :class:`tqdm.tqdm` bar
    with the count, rate and ETA, shown once the grid has run for `delay`
    seconds (so short grids print nothing); elsewhere (a log, CI) one
    plain line at every tenth of the total, so logs stay short.

    Parameters
    ----------
    total : int
        Number of runs.
    stream : file, default sys.stderr
    label : str
        What is counted (``"runs"``).
    enabled : bool, optional
        Draw the bar; default: when `stream` is a terminal.
    delay : float, default :data:`PROGRESS_DELAY`
        Seconds before the bar appears.

    Examples
    --------
    >>> import io
    >>> bar = Progress(4, stream=io.StringIO())
    >>> for _ in range(4):
    ...     bar.update(1, "a run")
    >>> bar.close()
    """

    def __init__(self, total, stream=None, label="runs", enabled=None,
                 delay=PROGRESS_DELAY):
        self.total, self.done, self.label = total, 0, label
        self.stream = sys.stderr if stream is None else stream
        isatty = getattr(self.stream, "isatty", lambda: False)()
        self.bar = isatty if enabled is None else enabled
        self.start = time.perf_counter()
        self._next_line = 0
        self._tqdm = None
        if self.bar:
            from tqdm.auto import tqdm

            self._tqdm = tqdm(total=total, file=self.stream, unit=" " + label,
                              delay=delay, mininterval=0.1, leave=True,
                              dynamic_ncols=True, smoothing=0.1)

    def update(self, n=1, what=""):
        """Count `n` more runs done; `what`: the last one's label."""
        self.done += n
        if self._tqdm is not None:
            self._tqdm.set_postfix_str(what[:40], refresh=False)
            self._tqdm.update(n)
            if self.done >= self.total:
                self.close()
            return
        if self.done >= self._next_line or self.done >= self.total:
            elapsed = time.perf_counter() - self.start
            rate = self.done / elapsed if elapsed > 0 else 0.0
            eta = (self.total - self.done) / rate if rate > 0 else math.inf
            self.stream.write(
                f"[{self.done}/{self.total}] {self.label}: {elapsed:.1f} s, "
                f"{rate:.1f}/s, ETA {eta:.0f} s"
                f"{', last ' + what if what else ''}\n")
            self.stream.flush()
            self._next_line = self.done + max(1, self.total // 10)

    def message(self, text):
        """Print one line of text (above the bar on a terminal)."""
        if self._tqdm is not None:
            self._tqdm.write(text, file=self.stream)
        else:
            self.stream.write(text + "\n")
        self.stream.flush()

    def close(self):
        """Close the bar (left on the terminal); lines need no closing."""
        if self._tqdm is not None:
            self._tqdm.close()


def make_progress(progress, total, label="runs"):
    """The progress object of a grid of `total` runs from a ``progress=``
    argument: None or True -> :class:`Progress`, False -> None (silent),
    anything else (an object with ``update`` and ``message``) itself."""
    if progress is None or progress is True:
        return Progress(total, label=label)
    if progress is False:
        return None
    return progress


# ------------------------------------------------------------------- grid
#: Seconds to wait for a Dask scheduler to answer (``Client(timeout=)``).
CONNECT_TIMEOUT = 30
#: Seconds a Dask client may take to close before it is abandoned.
CLOSE_TIMEOUT = 5
# How often a wait on an executor looks at the Ctrl-C flag (s).
_POLL = 0.2


class RunFailed(RuntimeError):
    """A run of a grid raised; the message names the run.

    Parameters
    ----------
    label : str
        The run, e.g. a :attr:`Task.label`.
    exc : Exception
        What it raised (also set as ``__cause__`` by the raiser).
    task : Task, optional

    Attributes
    ----------
    label, task, error
        The run, its task (or None) and the exception it raised.
    """

    def __init__(self, label, exc, task=None):
        super().__init__(f"run {label} failed: {type(exc).__name__}: {exc}")
        self.label, self.task, self.error = label, task, exc


class SchedulerError(ConnectionError):
    """A Dask scheduler address that is invalid or does not answer."""


def dask_executor(address, timeout=None):
    """``(client, executor)`` of the Dask scheduler at `address`.

    Parameters
    ----------
    address : str
        E.g. ``tcp://host:8786``.
    timeout : float, optional
        Seconds to wait for the scheduler (default :data:`CONNECT_TIMEOUT`).

    Raises
    ------
    ImportError
        If ``dask.distributed`` is not installed (``pip install
        "zfl_analysis[dask]"``).
    SchedulerError
        If the address is not valid or nothing answers there in time.
    """
    try:
        from distributed import Client
    except ImportError as exc:
        raise ImportError(
            "--scheduler needs dask.distributed: pip install "
            "'zfl_analysis[dask]'") from exc
    try:
        client = Client(address, timeout=CONNECT_TIMEOUT if timeout is None
                        else timeout)
    except (OSError, ValueError, TypeError) as exc:
        # OSError: refused, unknown host, timed out; ValueError and
        # TypeError: an address distributed cannot parse.
        raise SchedulerError(f"cannot use the Dask scheduler {address!r}: "
                             f"{exc}") from exc
    return client, client.get_executor()


def close_client(client, abandoned=False):
    """Close a Dask `client` within :data:`CLOSE_TIMEOUT` s, Ctrl-C or not.

    Parameters
    ----------
    client : distributed.Client
    abandoned : bool
        The grid was interrupted or failed, so its remaining futures were
        cancelled: distributed then logs errors (with tracebacks) for the
        results it was still fetching, which say nothing to the user;
        logging is muted while the client closes.

    A failure to close is not raised: by then the results are in hand, or
    another exception (the reason for closing) is on its way up and must
    not be replaced.
    """
    import logging

    muted = logging.root.manager.disable
    with sigint_deferred():
        if abandoned:
            logging.disable(logging.CRITICAL)
        try:
            client.close(timeout=CLOSE_TIMEOUT)
        except Exception:                   # noqa: BLE001 - see docstring
            pass
        finally:
            logging.disable(muted)


def run_grid(tasks, executor=None, jobs=1, progress=None, runner=None,
             cost=None):
    """Run every task; results in the order of `tasks`.

    Parameters
    ----------
    tasks : sequence of Task
        Or any picklable tasks with a ``label`` that `runner` takes.
    executor : concurrent.futures.Executor, optional
        Where to run (it is not shut down). Default: `jobs` local
        processes, or in this process when ``jobs == 1``.
    jobs : int, default 1
    progress : Progress, optional
    runner : callable, default :func:`run_task`
        ``runner(task) -> result``, a top-level function (executors ship
        it by name), e.g. the p3dx experiments' ``run_p3dx_task``.
    cost : callable, default :func:`task_cost`
        ``cost(task) -> float``: tasks are submitted costliest first.

    Returns
    -------
    list of TaskResult

    Raises
    ------
    RunFailed
        If a run fails (a :class:`RuntimeError` naming the task; the
        remaining tasks are cancelled).
    Interrupted
        On Ctrl-C (SIGINT), within a fraction of a second: queued tasks
        are cancelled and the local worker processes terminated (those of
        a given `executor` are left to its owner). It says how many runs
        were done.
    """
    tasks = list(tasks)
    runner = run_task if runner is None else runner
    cost = task_cost if cost is None else cost
    if executor is None and (jobs <= 1 or len(tasks) <= 1):
        return _run_here(tasks, progress, runner)
    # While waiting on an executor, a Ctrl-C only sets this flag: a
    # KeyboardInterrupt raised inside concurrent.futures' waits could
    # leave one of its locks held. Installed before a local pool starts,
    # so a (forked) worker that gets a SIGINT before its initializer runs
    # only sets its own copy of the flag.
    with sigint_flag() as interrupted:
        if executor is not None:
            results = _run_on(executor, tasks, progress, interrupted,
                              runner, cost)
        else:
            from concurrent.futures import ProcessPoolExecutor

            before = set(multiprocessing.active_children())
            pool = ProcessPoolExecutor(max_workers=jobs,
                                       initializer=_ignore_sigint)
            try:
                results = _run_on(pool, tasks, progress, interrupted,
                                  runner, cost)
            except BaseException:
                _stop_pool(pool, before)
                raise
            pool.shutdown(wait=True)           # idle workers: prompt
        if interrupted.is_set():               # as the last run came in
            total = sum(map(_runs, tasks))
            raise _grid_interrupted(total, total)
    return results


def _grid_interrupted(done, total):
    return Interrupted(f"during the grid ({done}/{total} runs done)")


def _runs(task):
    """How many runs `task` stands for (a lock-step chunk: several)."""
    return getattr(task, "runs", 1)


def _run_here(tasks, progress, runner):
    results, done = [None] * len(tasks), 0
    try:
        # A Ctrl-C inside a CasADi solve would be swallowed (a failed
        # solve); sigint_at_next_line raises it once back in Python code.
        with sigint_at_next_line() as interrupted:
            for i, task in enumerate(tasks):
                if interrupted.is_set():    # swallowed by C code after all
                    raise KeyboardInterrupt
                try:
                    results[i] = runner(task)
                except Exception as exc:
                    if interrupted.is_set():  # C code made it an error
                        raise KeyboardInterrupt from exc
                    raise RunFailed(task.label, exc, task) from exc
                done += _runs(task)
                if progress:
                    progress.update(_runs(task), task.label)
            if interrupted.is_set():
                raise KeyboardInterrupt
    except KeyboardInterrupt as exc:
        raise _grid_interrupted(done, sum(map(_runs, tasks))) from exc
    return results


def _ignore_sigint():
    """Initializer of the local worker processes.

    A Ctrl-C at a terminal signals the whole process group. Workers that
    raised KeyboardInterrupt mid-run, or while holding the lock of the
    task queue, left the others blocked on a pipe read and the parent
    waiting for them for ever; the parent alone handles it (and
    terminates the workers).
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _run_on(executor, tasks, progress, interrupted, runner, cost):
    """Run `tasks` on `executor`, polling the Event `interrupted`."""
    results, done = [None] * len(tasks), 0
    # Slowest first, so the last tasks to finish are short ones.
    order = sorted(range(len(tasks)), key=lambda i: -cost(tasks[i]))
    futures = {}
    try:
        for i in order:
            if interrupted.is_set():
                break
            futures[executor.submit(runner, tasks[i])] = i
        pending = set(futures)
        while pending and not interrupted.is_set():
            finished, pending = wait(pending, timeout=_POLL,
                                     return_when=FIRST_COMPLETED)
            for fut in sorted(finished, key=futures.get):
                i = futures[fut]
                try:
                    results[i] = fut.result()
                except Exception as exc:
                    raise RunFailed(tasks[i].label, exc, tasks[i]) from exc
                done += _runs(tasks[i])
                if progress:
                    progress.update(_runs(tasks[i]), tasks[i].label)
        if interrupted.is_set():
            raise _grid_interrupted(done, sum(map(_runs, tasks)))
    except BaseException:
        for fut in futures:
            fut.cancel()
        raise
    return results


def _stop_pool(pool, before):
    """Stop the ProcessPoolExecutor `pool` now: drop its queued tasks and
    terminate its workers, running or not (``shutdown(wait=True)`` would
    wait for the running ones). `before`: the children of this process
    from before the pool was made."""
    with sigint_deferred():
        terminate = getattr(pool, "terminate_workers", None)
        if terminate is not None:                  # Python >= 3.14
            terminate()
            return
        workers = _pool_workers(pool, before)
        pool.shutdown(wait=False, cancel_futures=True)
        for proc in workers:
            proc.terminate()
        for proc in workers:
            proc.join(timeout=2)
            if proc.is_alive():
                proc.kill()
                proc.join(timeout=2)


def _pool_workers(pool, before):
    """The worker processes of the ProcessPoolExecutor `pool`.

    Before Python 3.14 the executor has no public handle on them: this
    reads its private ``_processes`` (pid -> multiprocessing.Process,
    CPython 3.8-3.13; emptied by shutdown(), so call this first). Where it
    is missing, the fallback is every multiprocessing child of this
    process that is not in `before` (the pool's workers, unless another
    thread started children meanwhile).
    """
    processes = getattr(pool, "_processes", None)
    if isinstance(processes, dict):
        return list(processes.values())
    return [p for p in multiprocessing.active_children() if p not in before]


def rows_of(results):
    """Long-form metric rows of task results, in task order."""
    return [{"scenario": r.task.scenario, "controller": r.task.controller,
             "noise": r.task.noise, "seed": r.task.seed, "metric": m,
             "value": v}
            for r in results for m, v in r.metrics.items()]
