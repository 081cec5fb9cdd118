"""The cross-validated, equal-budget tuned comparison (issue 13 item 2).

:mod:`.design` fixes the folds (leave one scenario out), the start-pose
box and the seeds; :mod:`.study` runs ``zfl.tune`` on every fold and the
held-out tests (:func:`run_tuned_study`); :mod:`.judging` computes the
confidence intervals, the paired statistics and the verdicts (by
:mod:`zfl_analysis.paper.claims.rule`); :mod:`.report` writes
``paper_figures/tuned`` (``zfl-analysis reproduce --tuned``);
:mod:`.options` reads the tuned parameters back (:func:`tuned_options`).
"""
from .design import ALL, QUICK, TunedDesign, folds
from .judging import cells, default_vs_tuned, verdicts, zfl_vs_rivals
from .options import tuned_options
from .report import tuned_figure, write_tuned
from .study import TunedStudy, run_tuned_study

__all__ = ["ALL", "QUICK", "TunedDesign", "folds", "cells",
           "default_vs_tuned", "verdicts", "zfl_vs_rivals", "tuned_options",
           "tuned_figure", "write_tuned", "TunedStudy", "run_tuned_study"]
