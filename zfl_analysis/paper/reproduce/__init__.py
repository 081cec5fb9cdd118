"""Reproduce the paper: the experiment grid, its tables, statistics, claims, figures.

``zfl-analysis reproduce`` is :func:`reproduce`. It runs three grids of
:func:`zfl_analysis.run`, each a list of :class:`Task`:

- ``"sim"`` — the paper's Sec. IV: h = 0.05 s, start heading -pi, every
  controller with its defaults; noise-free once (seed 0) and each noise
  level with seeds ``0 .. seeds - 1``. Written to ``metrics.csv``.
- ``"real_robot"`` — a kinematic stand-in for Sec. V: the same grid with
  h = 1 s and start heading 0 (``zfl.scenario(name, real_robot=True)``),
  ``omega_max="rpm"`` for every controller that takes it (the only reading
  under which the fuzzy controllers drive at h = 1 s, docs/method.md §3)
  and the Kanayama gains method.md §11 gives for h = 1 s. Written to
  ``metrics_real_robot.csv``. The physics plant (issue 6) replaces it.
- ``"omega_rpm"`` — the omega_max ablation: every controller that takes
  ``omega_max``, noise-free, with the paper's literal 6 rpm. Written to
  ``metrics_omega_rpm.csv`` and compared with ``"sim"`` in
  ``omega_max_ablation.md``.

Every task is a pure function of its fields: the controller, the plant and
the noise are built inside :func:`run_task` from names and the seed, so a
result does not depend on which worker ran it or in which order. The grid
runs in-process, on local processes (``jobs``), or on any
:class:`concurrent.futures.Executor` — e.g. a Dask cluster's
``Client.get_executor()`` (``scheduler=``). Nothing is cached: every call
runs every task.

Besides the paper's metrics, every run records four transient metrics of
the X and Y errors (the paper's "overshoot and steady-state error of X(t)
and Y(t)", which it never defines; :func:`transient_metrics` gives our
reading).

Controller and scenario names, labels and presets come from
:mod:`zfl_analysis.paper.catalog` (which reads the specs). The work is
split by job: :mod:`.grid` (grid configurations, tasks), :mod:`.transient` (the extra metrics of a run),
:mod:`.runner` (running tasks: in-process, local processes, Dask;
progress), :mod:`.interruption` (Ctrl-C: what it stopped, SIGINT
handlers), :mod:`.staging` (an output folder that changes only when a run
is complete), :mod:`.tables` (CSV and Markdown tables), :mod:`.ablation`
(the omega_max ablation), :mod:`.figure_files` (the figures) and
:mod:`.pipeline` (:func:`reproduce` itself and the output index). The
public names are importable from ``zfl_analysis.paper.reproduce``.
"""
from .ablation import steady_speed_bound, write_ablation_md
from .figure_files import FIGURE_FORMATS, SUMMARY_STEMS, save_figure, tracking_stem
from .grid import (CONFIGS, CSV_HEADER, QUICK, Task, TaskResult, build_tasks,
                   config_options, task_cost)
from .pipeline import reproduce
from .interruption import Interrupted
from .runner import (Progress, RunFailed, SchedulerError, dask_executor,
                     rows_of, run_grid, run_task)
from .staging import StagedOutput
from .tables import (STATISTICS_HEADER, read_metrics_csv, read_metrics_table,
                     write_metrics_csv,
                     write_run_statistics, write_statistics,
                     write_summary_md)
from .transient import (GROUND_UNITS, INITIAL_WINDOW, STEADY_WINDOW,
                        TRANSIENT_UNITS, UNITS, ground_speed,
                        ground_speed_metrics, transient_metrics)

__all__ = ["CONFIGS", "Task", "TaskResult", "build_tasks", "config_options",
           "task_cost", "run_task", "run_grid", "transient_metrics",
           "reproduce", "rows_of", "Progress", "CSV_HEADER", "QUICK",
           "dask_executor", "Interrupted", "RunFailed", "SchedulerError",
           "StagedOutput"]
