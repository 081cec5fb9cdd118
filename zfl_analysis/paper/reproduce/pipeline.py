"""``zfl-analysis reproduce``: run the grids, write every output, an index."""
from importlib.metadata import PackageNotFoundError, version
import os
import time
from pathlib import Path

from ...scenarios import scenario as make_scenario
from ...statistics import compare
from .. import claims as claims_mod
from ..._numbers import TABLE_DIGITS
from ..catalog import (default_controllers, default_scenarios, is_extra,
                       marked_name, scenario_title, table_digits,
                       tracking_figure_number)
from .ablation import write_ablation_md
from .figure_files import (FIGURE_FORMATS, RIVAL_STEMS, draw_figures,
                           tracking_stem)
from .chunks import MAX_RUNS, run_grid_chunked
from .execution import grid_on_executor
from .grid import CONFIGS, QUICK, build_tasks
from .runner import make_progress, rows_of
from .staging import MARKER_PREFIX, StagedOutput
from .tables import (TIMINGS_FILE, write_metrics_csv, write_run_statistics,
                     write_statistics, write_summary_md, write_timings)

# ------------------------------------------------------------- reproduce
def cpu_seconds():
    """CPU time of this process and of its waited-for children (the
    worker processes of a finished local pool), user + system, s."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


def reproduce(out="paper_figures", controllers=None, scenarios=None,
              seeds=10, jobs=None, executor=None, scheduler=None,
              quick=False, progress=None, configs=tuple(CONFIGS),
              formats=FIGURE_FORMATS, run_options=None, figures=True,
              batch_size=MAX_RUNS):
    """Run the grids and write every table, statistic, claim and figure.

    Parameters
    ----------
    out : str or Path
        Output directory (created). Every file is written into a staging
        folder beside it and moved in only when all are written
        (:class:`~zfl_analysis.paper.reproduce.staging.StagedOutput`): a
        run that fails or is interrupted leaves `out` as it was. Files
        in `out` this call does not write are kept.
    controllers : sequence of str, optional
        Default: every registered controller, the paper's four first.
    scenarios : sequence of str, optional
        Default: every registered scenario, the paper's five first
        (``--quick``: line and circle).
    seeds : int, default 10
        Seeds of every noisy level (``--quick``: 2 unless given).
    jobs : int, optional
        Local worker processes (default: the CPUs available; 1 runs in
        this process). Ignored when `executor` or `scheduler` is given.
    executor : concurrent.futures.Executor, optional
        Where to run the grid.
    scheduler : str, optional
        Address of a Dask scheduler (``tcp://host:8786``); needs
        ``dask.distributed``.
    quick : bool
        Small grid for tests and CI.
    progress : bool or Progress-like, optional
        Default: a ``tqdm`` bar on stderr (count, ETA) when it is a
        terminal and the grid takes over 2 s, a few lines otherwise
        (:class:`~zfl_analysis.paper.reproduce.runner.Progress`). False:
        silent.
    configs : sequence of str
        Grids to run (keys of :data:`CONFIGS`); ``"sim"`` always runs.
    formats : sequence of str
        Figure formats (PNG first is the one a reader sees).
    run_options : mapping, optional
        Extra ``zfl.run`` options for every task (e.g. a plant name).
    figures : bool
        Draw the figures.
    batch_size : int, default 64
        Most runs of one lock-step chunk (:func:`~.chunks.chunk_tasks`):
        results do not depend on it; smaller chunks spread a small grid
        over more workers (and progress lines come per chunk).

    Returns
    -------
    dict
        ``files`` (every path written, in order), ``runs`` (per grid),
        ``seconds`` (wall time of the grid, statistics, figures, total),
        ``cpu_seconds`` (the same parts' CPU time, this process and its
        local worker processes; a Dask cluster's workers are not
        counted), ``run_seconds_by_controller`` and
        ``run_cpu_seconds_by_controller`` (summed over the runs, on their
        workers), ``runs_per_s``, ``jobs`` and ``claims`` (id -> verdict).

    Raises
    ------
    Interrupted
        On Ctrl-C (a :class:`KeyboardInterrupt` saying what was running
        and that `out` is untouched).
    RunFailed
        If a run of the grid fails (a :class:`RuntimeError` naming it).
    SchedulerError
        If `scheduler` is not a usable address.
    OSError
        If `out` cannot be created or written (checked before the grid).
    """
    t_start, cpu_start = time.perf_counter(), cpu_seconds()
    out = Path(out)
    controllers = list(controllers or default_controllers())
    if scenarios is None:
        scenarios = QUICK["scenarios"] if quick else default_scenarios()
    scenarios = list(dict.fromkeys(make_scenario(s).name for s in scenarios))
    configs = ["sim"] + [c for c in configs if c != "sim"]
    if jobs is None:
        try:
            jobs = len(os.sched_getaffinity(0))
        except AttributeError:
            jobs = os.cpu_count() or 1

    tasks = {cfg: build_tasks(controllers, scenarios, seeds, cfg,
                              extra=run_options) for cfg in configs}
    flat = [t for cfg in configs for t in tasks[cfg]]
    bar = make_progress(progress, len(flat))

    def note(text):
        if bar is not None:
            bar.message(text)

    # Everything is written into stage.dir and moved into `out` only when
    # complete: an interrupted or failed run leaves `out` as it was.
    with StagedOutput(out, note, "zfl-analysis reproduce") as stage:
        # lock-step chunks of runs that share a closed loop
        cpu_grid = cpu_seconds()
        results, where, grid_seconds = grid_on_executor(
            stage, lambda ex: run_grid_chunked(
                flat, executor=ex, jobs=jobs, progress=bar,
                max_runs=batch_size),
            n_runs=len(flat), executor=executor, scheduler=scheduler,
            jobs=jobs, bar=bar, note=note, phase="during the grid",
            label="grid")
        cpu_grid = cpu_seconds() - cpu_grid
        stage.phase = "while writing the tables"
        files, verdicts, timing, findings = _outputs(
            stage, results, tasks, configs, controllers, scenarios, seeds,
            formats, figures, note, jobs)
        stage.phase = "while writing the index"
        files.append(_write_index(stage.dir, files, controllers, scenarios,
                                  seeds, configs, quick, final=out,
                                  findings=findings))
        files = stage.commit(files)
    n_runs = {cfg: len(tasks[cfg]) for cfg in configs}
    total = time.perf_counter() - t_start
    per_controller, cpu_per_controller = {}, {}
    for r in results:
        c = r.task.controller
        per_controller[c] = per_controller.get(c, 0.0) + r.seconds
        cpu_per_controller[c] = (cpu_per_controller.get(c, 0.0)
                                 + r.cpu_seconds)
    return {"files": files, "runs": n_runs, "jobs": jobs, "executor": where,
            "seconds": {"grid": grid_seconds,
                        "statistics": timing["statistics"],
                        "figures": timing["figures"], "total": total},
            "cpu_seconds": {"grid": cpu_grid,
                            "statistics": timing["statistics_cpu"],
                            "figures": timing["figures_cpu"],
                            "total": cpu_seconds() - cpu_start},
            "runs_per_s": len(flat) / grid_seconds if grid_seconds else 0.0,
            "run_seconds_by_controller": per_controller,
            "run_cpu_seconds_by_controller": cpu_per_controller,
            "claims": verdicts}


def _outputs(stage, results, tasks, configs, controllers, scenarios, seeds,
             formats, figures, note, jobs=1):
    """Write the tables, statistics, claims and figures into ``stage.dir``.

    Returns ``(files, verdicts, timing, findings)``, `timing` the wall and
    CPU seconds of the statistics (and claims) and of the figures,
    `findings` the index's "What the reproduction finds" lines;
    ``stage.phase`` follows the work (for the message of a Ctrl-C).
    """
    out = stage.dir
    by_cfg, k = {}, 0
    for cfg in configs:
        by_cfg[cfg] = results[k:k + len(tasks[cfg])]
        k += len(tasks[cfg])
    files = []
    rows = {cfg: rows_of(by_cfg[cfg]) for cfg in configs}
    for cfg in configs:
        files.append(write_metrics_csv(out / CONFIGS[cfg]["csv"], rows[cfg]))
    files.append(write_run_statistics(out / "run_statistics.csv", results))
    files.append(write_timings(out / TIMINGS_FILE, results))
    files.append(write_summary_md(out / "summary.md", rows["sim"],
                                  controllers, scenarios,
                                  CONFIGS["sim"]["title"], seeds))
    if "real_robot" in configs:
        files.append(write_summary_md(
            out / "summary_real_robot.md", rows["real_robot"], controllers,
            scenarios, CONFIGS["real_robot"]["title"], seeds))

    t0, cpu0 = time.perf_counter(), cpu_seconds()
    stage.phase = "while computing the statistics"
    note("statistics: paired tests")
    rivals = [c for c in controllers if c != "zfl"]
    groups = {c: ("extra" if is_extra(c) else "paper") for c in rivals}
    comparisons = {}
    if "zfl" in controllers:
        for cfg in ("sim", "real_robot"):
            if cfg in configs:
                comparisons[cfg] = compare(rows[cfg], "zfl", rivals, groups)
        files += write_statistics(out / "statistics.csv",
                                  out / "statistics.md", comparisons["sim"],
                                  CONFIGS["sim"]["title"], seeds)
        if "real_robot" in comparisons:
            files += write_statistics(
                out / "statistics_real_robot.csv",
                out / "statistics_real_robot.md",
                comparisons["real_robot"], CONFIGS["real_robot"]["title"],
                seeds)
    if "omega_rpm" in configs:
        files.append(write_ablation_md(out / "omega_max_ablation.md",
                                       rows["sim"], rows["omega_rpm"],
                                       scenarios))
    verdicts, findings = {}, []
    if "zfl" in controllers:
        stage.phase = "while evaluating the claims"
        ctx = claims_mod.Context(rows=rows, comparisons=comparisons,
                                 controllers=controllers, scenarios=scenarios,
                                 seeds=seeds)
        claim_results = claims_mod.evaluate(ctx)
        # the sweep's verdicts sit in the final folder, not the staging one
        robustness = claims_mod.read_robustness(
            stage.out / "sensitivity" / "verdicts.csv")
        files.append(claims_mod.write_markdown(out / "claims.md",
                                               claim_results, ctx,
                                               robustness))
        findings = claims_mod.findings_lines(claim_results, ctx, robustness)
        verdicts = {c.claim.id: c.verdict for c in claim_results}
    timing = {"statistics": time.perf_counter() - t0,
              "statistics_cpu": cpu_seconds() - cpu0}

    t0, cpu0 = time.perf_counter(), cpu_seconds()
    if figures:
        stage.phase = "while drawing the figures"
        files += draw_figures(out, by_cfg["sim"], rows["sim"], controllers,
                              scenarios, seeds, formats, note, jobs=jobs)
    timing.update(figures=time.perf_counter() - t0,
                  figures_cpu=cpu_seconds() - cpu0)
    return files, verdicts, timing, findings


#: Sub-folders other commands write beside reproduce's files.
OTHER_FOLDERS = {"sensitivity": "zfl-analysis sensitivity",
                 "tuned": "zfl-analysis reproduce --tuned"}


def _write_index(out, files, controllers, scenarios, seeds, configs, quick,
                 final=None, findings=()):
    """Write ``README.md`` into `out`: `findings` (markdown lines), then
    an index of `files`; the files and folders of other commands are
    listed from `final` (the folder it will be moved into; default `out`),
    those that differ from run to run (timings) left out."""
    try:
        __version__ = version("zfl_analysis")
    except PackageNotFoundError:          # pragma: no cover - not installed
        __version__ = "unknown"
    path = Path(out) / "README.md"
    described = {
        "metrics.csv": "long-form metrics of the Sec. IV grid (scenario, "
                       "controller, noise, seed, metric, value)",
        "metrics_real_robot.csv": "the same for the Sec. V stand-in (h = 1 s)",
        "metrics_omega_rpm.csv": "noise-free runs with omega_max = 6 rpm",
        "run_statistics.csv": "what controllers report besides metrics "
                              "and timings (NMPC solver failures)",
        TIMINGS_FILE: "wall-clock seconds and worker of every run, NMPC "
                      "solve times: differs from run to run, not committed",
        "summary.md": "mean ± 95 % CI over seeds, Sec. IV grid",
        "summary_real_robot.md": "the same, Sec. V stand-in",
        "statistics.md": "paired Wilcoxon tests of Z-FL vs each rival, Holm",
        "statistics.csv": "every paired comparison, with bootstrap CIs and "
                          "effect sizes",
        "statistics_real_robot.md": "paired tests, Sec. V stand-in",
        "statistics_real_robot.csv": "every paired comparison, Sec. V "
                                     "stand-in",
        "claims.md": "each claim of Secs. IV-C, IV-D and V with its verdict",
        "omega_max_ablation.md": "6 rad/s vs 6 rpm, with the steady-speed "
                                 "bound",
        "fig05_membership_functions": "Fig. 5: MFs of D, φ_e, reliability",
        "fig07_scenarios": "Fig. 7: the five references and start poses",
        "fig13_metrics_noise_free": "Fig. 13: metrics, noise-free, the "
                                    "paper's four controllers",
        "fig14_metrics_low_noise": "Fig. 14: metrics, low noise, the "
                                   "paper's four controllers",
        "fig15_metrics_high_noise": "Fig. 15: metrics, high noise, the "
                                    "paper's four controllers",
        RIVAL_STEMS["tracking"]: "companion of Figs. 8-12: Z-FL and the "
                                 "controllers the paper did not compare (†), "
                                 "paths and D(t), noise-free",
        RIVAL_STEMS["summary"]: "companion of Figs. 13-15: Z-FL and the "
                                "rivals (†), IAE_xy and IAE_D, every noise "
                                "level",
    }
    for s in scenarios:
        number = tracking_figure_number(s)
        described[tracking_stem(s)] = (
            (f"Fig. {number}: {s}" if number else scenario_title(s))
            + ", trajectories, X/Y errors, linear velocity of the paper's "
            "four controllers")
    command = "zfl-analysis reproduce" + (" --quick" if quick else "") + (
        f" --seeds {seeds}" if seeds != 10 else "")
    lines = ["# paper_figures", "",
             "Figures are drawn at print size (7.16 in, IEEE double column; "
             "fonts of at least 7 pt), PNG at 300 dpi and SVG with editable "
             "text (`--format png,pdf,svg` adds a PDF with embedded TrueType "
             "fonts); a figure's number is in its file name and here, not in "
             "the figure. † marks a controller the paper did not compare.",
             "",
             f"Written by `{command}` (zfl_analysis {__version__}): "
             f"controllers {', '.join(controllers)}; scenarios "
             f"{', '.join(scenarios)}; noise none (seed 0) and low/high "
             f"(seeds 0…{seeds - 1}); grids {', '.join(configs)}. "
             "Deterministic: the same command writes the same numbers. "
             f"Every CSV value has {TABLE_DIGITS} significant digits"
             + "".join(f" ({marked_name(c)}: {table_digits(c)}, its "
                       "declared precision)" for c in controllers
                       if table_digits(c) != TABLE_DIGITS)
             + ", so a run on "
             "another machine writes the same bytes wherever the closed "
             f"loop is well conditioned; `{TIMINGS_FILE}` (wall-clock "
             "times) is the one file that differs from run to run.", "",
             *findings,
             "| file | what |", "|---|---|"]
    seen = set()
    for f in files:
        f = Path(f)
        key = f.name if f.name in described else f.stem
        shown = f.name if f.name in described else f"{f.stem}.*"
        if shown in seen:
            continue
        seen.add(shown)
        lines.append(f"| `{shown}` | {described.get(key, '')} |")
    written = {Path(f).name for f in files} | {path.name}
    others = {}
    final = Path(out if final is None else final)
    for f in sorted(final.iterdir()) if final.is_dir() else ():
        if (f.is_file() and f.name not in written
                and not f.name.startswith(MARKER_PREFIX)
                and not f.name.endswith("timings.csv")):   # not committed
            others.setdefault(f.name.split("_")[0].split(".")[0], []).append(
                f.name)
    folders = [f.name for f in sorted(final.iterdir())
               if f.is_dir() and f.name in OTHER_FOLDERS] if final.is_dir() \
        else []
    if others or folders:
        lines += ["", "Also in this folder, not written by this command: "
                  + "; ".join([f"`{k}_*` ({len(v)} files"
                               + (", `zfl-analysis reproduce --plant p3dx`"
                                  if k == "p3dx" else "") + ")"
                               for k, v in others.items()]
                              + [f"`{d}/` (`{OTHER_FOLDERS[d]}`)"
                                 for d in folders]) + "."]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path
