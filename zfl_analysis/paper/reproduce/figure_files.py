"""The paper's figures of a reproduction, saved to files (Figs. 5, 7-15)."""
from pathlib import Path

import matplotlib

from .. import figures as paper_figures
from ..catalog import tracking_figure_number

# --------------------------------------------------------------- figures
FIGURE_FORMATS = ("png", "svg")


def save_figure(fig, out, stem, formats=FIGURE_FORMATS, dpi=110):
    """Save `fig` as ``out/stem.<format>`` for each format; the paths.

    SVGs get a fixed hash salt and no date, so regenerating them gives the
    same bytes.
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


def draw_figures(out, sim_results, sim_rows, controllers, scenarios, seeds,
                  formats, note):
    fp = paper_figures
    files = []
    note("figure: Fig. 5 membership functions")
    fig = fp.membership_figure()
    files += save_figure(fig, out, "fig05_membership_functions", formats)
    note("figure: Fig. 7 scenarios")
    files += save_figure(fp.scenarios_figure(), out, "fig07_scenarios",
                         formats)
    clean = {}
    for r in sim_results:
        if r.result is not None:
            clean.setdefault(r.task.scenario, []).append(r.result)
    for s in scenarios:
        if s not in clean:
            continue
        note(f"figure: tracking {s}")
        fig = fp.paper_tracking_figure(clean[s])
        files += save_figure(fig, out, tracking_stem(s), formats)
    for noise, stem in SUMMARY_STEMS.items():
        if not any(r["noise"] == noise for r in sim_rows):
            continue
        note(f"figure: metric summary, noise {noise}")
        fig = fp.metric_summary_figure(sim_rows, noise=noise,
                                       controllers=controllers,
                                       scenarios=scenarios)
        files += save_figure(fig, out, stem, formats)
    return files
