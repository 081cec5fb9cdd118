"""The paper's experiments on the MuJoCo Pioneer 3DX (``reproduce --plant p3dx``).

:func:`reproduce_p3dx` writes, into one directory, files prefixed ``p3dx_``:

- **Sec. V on the physics plant** (the paper's Figs. 17-24): every
  controller x the five references x noise none/low/high, with the
  real-robot settings (h = 1 s, start heading 0,
  ``zfl.scenario(name, real_robot=True)``) and the options
  ``docs/method.md`` prescribes for h = 1 s (:func:`sec_v_options`:
  ``omega_max="rpm"`` wherever a controller takes it, §3; Kanayama's
  h = 1 s gains, §11: each controller's ``"real_robot"`` preset).  ``p3dx_metrics.csv`` (long form, as
  ``metrics.csv``), ``p3dx_fig_tracking_<scenario>.png`` (noise-free,
  Figs. 17-21) and ``p3dx_fig_summary_<noise>.png`` (Figs. 22-24).
- **Kinematic vs physics**: the same grid on both plants, for the
  simulation configuration (h = 0.05 s, heading -pi, Sec. IV; each
  controller's defaults) and, for reference, the real-robot one (the
  Sec. V options above).  The
  kinematic unicycle gets the physics plant's wheel geometry, so only the
  physics differs.  ``p3dx_kinematic_vs_physics.csv`` (mean over seeds of
  every metric) and ``.md`` (IAE_D, RMSE_D, max_D and the rankings),
  ``p3dx_fig_kinematic_vs_physics.png`` and the noise-free 50 ms runs on
  the physics plant, ``p3dx_fig_tracking_<scenario>_50ms.png``.
  The table ends with a sensitivity check (``p3dx_sensitivity.csv``): the
  noise-free 50 ms grid again with one plant parameter changed at a time.

Every cell is a distribution over the seeds (:mod:`.poses`: seed k
starts in a box around the paper's pose and, when noisy, draws wheel
noise k): ``p3dx_runs.csv`` (per run, the comparison grid),
``p3dx_summary.csv`` (per cell n, mean, sd, t interval; :mod:`.summary`),
``p3dx_start_poses.csv``; the Markdown judges Z-FL against each rival by
the claims' rule on those distributions.

Everything is a pure function of names and seeds. Within one invocation
a run two grids ask for is simulated once (:mod:`.runs`); nothing is kept
between invocations. NMPC's wall-clock solve times go to
``p3dx_timings.csv`` (not committed), not to the tables.

The work is split by job: :mod:`.settings` (names, options, variants,
seeds, the box), :mod:`.poses` (start poses), :mod:`.summary`
(distributions, intervals, verdicts),
:mod:`.tasks` (the runs, as tasks: one per table row), :mod:`.runs` (the
distinct runs behind the tasks, in chunks for ``reproduce``'s executors:
local processes or Dask, ``--jobs`` and ``--scheduler``), :mod:`.grids` (the
files made from their results), :mod:`.report` (tables and figures) and
:mod:`.entry` (:func:`reproduce_p3dx`). The public names are importable
from ``zfl_analysis.paper.p3dx_experiments``; the command is
:mod:`zfl_analysis.cli.reproduce_p3dx`.
"""
from .entry import reproduce_p3dx
from .report import kendall_tau
from .tasks import P3dxTask, build_p3dx_tasks, run_p3dx_task
from .settings import (COMPARISON_METRICS, CONFIGURATIONS, CSV_HEADER,
                       DEFAULT_SEEDS, PREFIX, QUICK_SCENARIOS, QUICK_SEEDS,
                       SENSITIVITY_VARIANTS, sec_v_options)

__all__ = ["reproduce_p3dx", "sec_v_options", "P3dxTask", "build_p3dx_tasks",
           "run_p3dx_task", "COMPARISON_METRICS",
           "CONFIGURATIONS", "DEFAULT_SEEDS", "QUICK_SCENARIOS",
           "QUICK_SEEDS", "SENSITIVITY_VARIANTS", "kendall_tau"]
