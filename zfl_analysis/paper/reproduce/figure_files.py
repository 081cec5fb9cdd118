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

from ..catalog import tracking_figure_number
from .interruption import Interrupted

# --------------------------------------------------------------- figures
FIGURE_FORMATS = ("png", "svg")
#: Resolution of the PNGs (dots per inch).
DPI = 110


def save_figure(fig, out, stem, formats=FIGURE_FORMATS, dpi=DPI):
    """Save `fig` as ``out/stem.<format>`` for each format; the paths.

    The files carry no run-dependent metadata, so regenerating them gives
    the same bytes: SVGs get a fixed hash salt (the ids of clip paths and
    glyphs) and no date, PNGs only the ``Software`` key (no time stamp).
    """
    paths = []
    with matplotlib.rc_context({"svg.hashsalt": "zfl_analysis",
                                "svg.fonttype": "path"}):
        for fmt in formats:
            path = Path(out) / f"{stem}.{fmt}"
            meta = {"Date": None} if fmt in ("svg", "pdf") else {}
            fig.savefig(path, dpi=dpi, metadata=meta)
            paths.append(path)
    return paths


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
_FIGURE_COST = {"summary": 3.0, "tracking": 1.5, "scenarios": 1.5,
                "membership": 1.0}


@dataclass(frozen=True, eq=False)
class FigureJob:
    """One figure to draw and save (picklable: shipped to a worker).

    Attributes
    ----------
    kind : {"membership", "scenarios", "tracking", "summary"}
    stem : str
        File stem (``fig09_tracking_circle``).
    out : Path
    formats : tuple of str
    what : str
        Its name in progress lines (``"tracking circle"``).
    data : tuple
        ``tracking``: the RunResults; ``summary``: ``(rows, noise,
        controllers, scenarios)``.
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
    """Draw and save one :class:`FigureJob`; the paths written."""
    matplotlib.use("Agg")           # a worker process has no display
    from .. import figures as fp

    if job.kind == "membership":
        fig = fp.membership_figure()
    elif job.kind == "scenarios":
        fig = fp.scenarios_figure()
    elif job.kind == "tracking":
        fig = fp.paper_tracking_figure(list(job.data))
    else:
        rows, noise, controllers, scenarios = job.data
        fig = fp.metric_summary_figure(rows, noise=noise,
                                       controllers=controllers,
                                       scenarios=scenarios)
    return save_figure(fig, job.out, job.stem, job.formats)


def figure_jobs(out, sim_results, sim_rows, controllers, scenarios,
                formats):
    """The :class:`FigureJob` of every figure of a reproduction, in the
    order of the files."""
    jobs = [FigureJob("membership", "fig05_membership_functions", out,
                      tuple(formats), "Fig. 5 membership functions"),
            FigureJob("scenarios", "fig07_scenarios", out, tuple(formats),
                      "Fig. 7 scenarios")]
    clean = {}
    for r in sim_results:
        if r.result is not None:
            clean.setdefault(r.task.scenario, []).append(r.result)
    jobs += [FigureJob("tracking", tracking_stem(s), out, tuple(formats),
                       f"tracking {s}", tuple(clean[s]))
             for s in scenarios if s in clean]
    rows = tuple(sim_rows)
    jobs += [FigureJob("summary", stem, out, tuple(formats),
                       f"metric summary, noise {noise}",
                       (rows, noise, tuple(controllers), tuple(scenarios)))
             for noise, stem in SUMMARY_STEMS.items()
             if any(r["noise"] == noise for r in rows)]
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
