"""The sensitivity of every verdict: :func:`run_sensitivity`.

For each :class:`~.settings.Setting`, the paper's four controllers run
both grids of ``zfl-analysis reproduce`` (Sec. IV at h = 0.05 s and the
Sec. V stand-in), the paired statistics and the claims are evaluated
exactly as ``reproduce`` does, and each claim's verdict is recorded. A
claim's **robustness** is in how many of the settings where it can be
judged it is reproduced.
"""
from dataclasses import dataclass

from ...statistics import compare
from .. import claims as claims_mod
from ..catalog import is_extra, paper_controllers, paper_scenarios
from ..claims.robustness import robustness_table
from ..reproduce import build_tasks, rows_of
from ..reproduce.chunks import run_grid_chunked
from ..reproduce.runner import make_progress
from .settings import SETTINGS

__all__ = ["SensitivityResult", "run_sensitivity", "sensitivity_tasks"]

GRIDS = ("sim", "real_robot")


@dataclass
class SensitivityResult:
    """Verdicts of every claim under every setting.

    Attributes
    ----------
    verdicts : pandas.DataFrame
        One row per (claim, setting): ``claim, setting, group, verdict,
        holds, total, untestable, uninformative``.
    settings : tuple of Setting
    seeds : int
    """

    verdicts: object
    settings: tuple
    seeds: int

    def robustness(self):
        """Per claim: settings where it is judged, where it is reproduced,
        mixed, not reproduced, and the text ``"reproduced in k of n
        settings"`` (:func:`~zfl_analysis.paper.claims.robustness_table`).

        Returns
        -------
        pandas.DataFrame, indexed by claim (in the claims' order).
        """
        return robustness_table(self.verdicts)


def sensitivity_tasks(settings, controllers, scenarios, seeds):
    """The grid tasks of every setting.

    Returns
    -------
    tasks : list of Task
    spans : list of (Setting, grid, start, stop)
        ``tasks[start:stop]`` is the grid `grid` of the setting.
    """
    tasks, spans = [], []
    for s in settings:
        for cfg in GRIDS:
            start = len(tasks)
            for c in controllers:
                tasks += build_tasks([c], scenarios, seeds, cfg,
                                     keep=lambda t: False,
                                     extra=s.options_for(c, cfg))
            spans.append((s, cfg, start, len(tasks)))
    return tasks, spans


def run_sensitivity(settings=SETTINGS, *, seeds=10, scenarios=None,
                    controllers=None, jobs=1, executor=None, progress=False):
    """Evaluate every claim under every setting.

    Parameters
    ----------
    settings : sequence of Setting, default :data:`~.settings.SETTINGS`
    seeds : int, default 10
        Seeds of each noisy level (10 as in ``reproduce``: with fewer than
        7 paired seeds no Holm-adjusted Wilcoxon test over three rivals
        can reach p < 0.05, and every noisy difference would fail).
    scenarios, controllers : sequence of str, optional
        Default the paper's five scenarios and four controllers.
    jobs, executor
        As :func:`~zfl_analysis.paper.reproduce.run_grid`.
    progress : bool or progress object, default False
        True: a progress bar over the runs of every setting.

    Returns
    -------
    SensitivityResult
    """
    import pandas as pd

    scenarios = list(scenarios or paper_scenarios())
    controllers = list(controllers or paper_controllers())
    tasks, spans = sensitivity_tasks(settings, controllers, scenarios, seeds)
    results = run_grid_chunked(tasks, executor=executor, jobs=jobs,
                               progress=make_progress(progress, len(tasks)))
    rivals = [c for c in controllers if c != "zfl"]
    groups = {c: ("extra" if is_extra(c) else "paper") for c in rivals}
    records = []
    for s in settings:
        rows, cmps = {}, {}
        for s2, cfg, a, b in spans:
            if s2 is s:
                rows[cfg] = rows_of(results[a:b])
                cmps[cfg] = compare(rows[cfg], "zfl", rivals, groups)
        ctx = claims_mod.Context(rows=rows, comparisons=cmps,
                                 controllers=controllers,
                                 scenarios=scenarios, seeds=seeds)
        for r in claims_mod.evaluate(ctx):
            records.append({"claim": r.claim.id, "setting": s.name,
                            "group": s.group, "verdict": r.verdict,
                            "holds": r.holds, "total": r.total,
                            "untestable": r.untestable,
                            "uninformative": r.uninformative})
    return SensitivityResult(pd.DataFrame(records), tuple(settings), seeds)
