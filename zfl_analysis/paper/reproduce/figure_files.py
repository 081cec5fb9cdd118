"""The paper's figures of a reproduction, saved to files (Figs. 5, 7-15).

Each figure is a :class:`FigureJob` (what to draw, from picklable data)
that :func:`draw_figure_job` draws and saves; :func:`draw_figures` runs
them through :func:`~zfl_analysis.paper.reproduce.runner.run_grid`, so on
``jobs`` local processes (matplotlib's drawing is single-threaded and the
figures are independent) with the grid's handling of Ctrl-C and failures.
The files are the same whichever process drew them.
"""
from dataclasses import dataclass
from pathlib import Path

import matplotlib

from ...metrics import PAPER_METRICS
from ...plotstyle import DPI, check_formats, save_figure
from ..catalog import paper_controllers, tracking_figure_number
from .interruption import Interrupted

__all__ = ["FIGURE_FORMATS", "DPI", "save_figure", "tracking_stem",
           "SUMMARY_STEMS", "RIVAL_STEMS", "FigureJob",
           "draw_figure_job", "figure_jobs", "draw_figures", "check_formats"]

# --------------------------------------------------------------- figures
#: Formats ``reproduce`` writes unless ``--format`` says otherwise (the
#: committed ones; PDF only when asked: it costs a third more time).
FIGURE_FORMATS = ("png", "svg")
#: File stems of the companions of Figs. 8-12 and 13-15: Z-FL against
#: the rivals the paper did not compare (its figures show its four).
RIVAL_STEMS = {"tracking": "fig08-12_rivals_tracking",
               "summary": "fig13-15_rivals_metrics"}


def tracking_stem(scenario_name):
    """File stem of a scenario's tracking figure: the paper's figure number
    (``fig09_tracking_circle``), or none for a scenario of your own."""
    number = tracking_figure_number(scenario_name)
    if number is None:
        return f"tracking_{scenario_name}"
    return f"fig{number:02d}_tracking_{scenario_name}"


SUMMARY_STEMS = {"none": "fig13_metrics_noise_free",
                 "low": "fig14_metrics_low_noise",
                 "high": "fig15_metrics_high_noise"}
#: Relative drawing cost of each kind of figure (submission order).
_FIGURE_COST = {"summary": 3.0, "rivals_summary": 3.5,
                "rivals_tracking": 3.0, "tracking": 1.5, "scenarios": 1.5,
                "membership": 1.0}


@dataclass(frozen=True, eq=False)
class FigureJob:
    """One figure to draw and save (picklable: shipped to a worker).

    Attributes
    ----------
    kind : {"membership", "scenarios", "tracking", "summary", \
            "rivals_tracking", "rivals_summary"}
    stem : str
        File stem (``fig09_tracking_circle``).
    out : Path
    formats : tuple of str
    what : str
        Its name in progress lines (``"tracking circle"``).
    data : tuple
        ``tracking``, ``rivals_tracking``: the RunResults; ``summary``:
        ``(rows, noise, controllers, scenarios)``; ``rivals_summary``:
        ``(rows, controllers, scenarios)``.
    """

    kind: str
    stem: str
    out: Path
    formats: tuple
    what: str
    data: tuple = ()

    @property
    def label(self):
        return f"{self.what} ({self.stem})"


def draw_figure_job(job):
    """Draw and save one :class:`FigureJob`; the paths written (the
    figure is closed once saved)."""
    matplotlib.use("Agg")           # a worker process has no display
    import matplotlib.pyplot as plt

    from .. import figures as fp

    if job.kind == "membership":
        fig = fp.membership_figure()
    elif job.kind == "scenarios":
        fig = fp.scenarios_figure()
    elif job.kind == "tracking":
        fig = fp.paper_tracking_figure(list(job.data))
    elif job.kind == "rivals_tracking":
        fig = fp.rivals_tracking_figure(list(job.data))
    elif job.kind == "rivals_summary":
        rows, controllers, scenarios = job.data
        fig = fp.rivals_summary_figure(rows, controllers=controllers,
                                       scenarios=scenarios)
    else:
        rows, noise, controllers, scenarios = job.data
        fig = fp.metric_summary_figure(rows, noise=noise,
                                       controllers=controllers,
                                       scenarios=scenarios)
    try:
        return save_figure(fig, job.out, job.stem, job.formats)
    finally:
        plt.close(fig)


def _split(controllers):
    """The paper's four (those present; all if none is) and the companion's
    controllers: Z-FL with the rivals (empty when no rival ran)."""
    paper = [c for c in controllers if c in paper_controllers()]
    rivals = [c for c in controllers if c not in paper]
    companion = (["zfl"] if "zfl" in controllers else []) + rivals
    return (paper or list(controllers)), (companion if paper and rivals
                                          else [])


def figure_jobs(out, sim_results, sim_rows, controllers, scenarios,
                formats):
    """The :class:`FigureJob` of every figure of a reproduction, in the
    order of the files: Figs. 8-15 with the paper's four controllers, and
    their companions (:data:`RIVAL_STEMS`: Z-FL and the rivals)."""
    from ..figures import RIVAL_METRICS

    formats = check_formats(formats, "figure formats")
    paper, companion = _split(controllers)
    jobs = [FigureJob("membership", "fig05_membership_functions", out,
                      formats, "Fig. 5 membership functions"),
            FigureJob("scenarios", "fig07_scenarios", out, formats,
                      "Fig. 7 scenarios")]
    clean = {}
    for r in sim_results:
        if r.result is not None:
            clean.setdefault(r.task.scenario, []).append(r.result)
    for s in scenarios:
        runs = tuple(r for r in clean.get(s, ()) if r.controller in paper)
        if runs:
            jobs.append(FigureJob("tracking", tracking_stem(s), out,
                                  formats, f"tracking {s}", runs))
    # only the rows a summary draws travel to its worker
    drawn = [r for r in sim_rows if r["metric"] in PAPER_METRICS]
    for noise, stem in SUMMARY_STEMS.items():
        rows = tuple(r for r in drawn if r["noise"] == noise
                     and r["controller"] in paper)
        if rows:
            jobs.append(FigureJob(
                "summary", stem, out, formats,
                f"metric summary, noise {noise}",
                (rows, noise, tuple(paper), tuple(scenarios))))
    if companion:
        runs = tuple(r for s in scenarios for r in clean.get(s, ())
                     if r.controller in companion)
        if runs:
            jobs.append(FigureJob("rivals_tracking",
                                  RIVAL_STEMS["tracking"], out, formats,
                                  "tracking, Z-FL and the rivals", runs))
        rows = tuple(r for r in drawn if r["controller"] in companion
                     and r["metric"] in RIVAL_METRICS)
        if rows:
            jobs.append(FigureJob("rivals_summary", RIVAL_STEMS["summary"],
                                  out, formats,
                                  "metric summary, Z-FL and the rivals",
                                  (rows, tuple(companion),
                                   tuple(scenarios))))
    return jobs


class _Notes:
    """Progress of the figures as ``figure: ...`` lines."""

    def __init__(self, note):
        self.note = note

    def update(self, n=1, what=""):
        self.note(f"figure: {what}")

    def message(self, text):
        self.note(text)


def draw_figures(out, sim_results, sim_rows, controllers, scenarios, seeds,
                 formats, note, jobs=1):
    """Draw every figure into `out` on `jobs` local processes; the paths.

    Raises
    ------
    Interrupted
        On Ctrl-C, ``"while drawing the figures"`` (workers terminated).
    RunFailed
        If a figure fails (naming it).
    """
    from .runner import run_grid

    work = figure_jobs(out, sim_results, sim_rows, controllers, scenarios,
                       formats)
    jobs = max(1, min(jobs, len(work)))
    note(f"figures: drawing {len(work)} on "
         + (f"{jobs} local processes" if jobs > 1 else "this process"))
    try:
        paths = run_grid(work, jobs=jobs, progress=_Notes(note),
                         runner=draw_figure_job,
                         cost=lambda job: _FIGURE_COST[job.kind])
    except Interrupted as exc:
        raise Interrupted("while drawing the figures") from exc
    return [p for job_paths in paths for p in job_paths]
