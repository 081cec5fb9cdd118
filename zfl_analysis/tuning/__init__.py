"""Equal-budget tuning of any registered controller (:func:`tune`).

:mod:`.space` reads a controller's tunable space from its spec;
:mod:`.tune` runs SciPy's differential evolution on it, each generation
one lock-step batch per scenario, the budget counted in closed-loop runs.
"""
from .space import ParameterSpace
from .tune import TuneResult, plan, tune

__all__ = ["ParameterSpace", "TuneResult", "plan", "tune"]
