"""The robustness study (issue 14): controllers under perturbation.

Controllers x perturbation kinds x levels x scenarios x seeds, lock-step
(:mod:`.grid`), judged by the package's one rule (:mod:`.judging`),
written to ``paper_figures/robustness`` (:mod:`.report`); the kinds and
their levels in :mod:`.kinds` (``register_kind`` adds one, e.g. a
controller option such as a sparse rule base).
"""
from .grid import (METRICS, NOMINAL, QUICK, RobustnessDesign, RobustnessTask,
                   run_robustness, tasks)
from .judging import curves, paired, robustness_verdict
from .kinds import (KINDS, UNRELIABLE_DATA, Kind, available_kinds, kind,
                    register_kind)
from .report import write_robustness

__all__ = ["RobustnessDesign", "RobustnessTask", "QUICK", "run_robustness",
           "tasks", "curves", "paired", "robustness_verdict", "Kind",
           "KINDS", "UNRELIABLE_DATA", "available_kinds", "kind",
           "register_kind", "write_robustness", "METRICS", "NOMINAL"]
