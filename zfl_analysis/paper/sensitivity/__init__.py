"""The sensitivity of every verdict to what the paper leaves open.

:mod:`.settings` names the variations (cores, ``p``, ``omega_max``, h);
:mod:`.sweep` runs both grids under each and evaluates every claim
(:func:`run_sensitivity`); :mod:`.report` writes the table, the Markdown
summary and the verdict map (``zfl-analysis sensitivity``).
"""
from .settings import (SETTINGS, Setting, default_settings, setting,
                       tuned_setting)
from .sweep import SensitivityResult, run_sensitivity
from .report import VERDICT_COLORS, verdict_map_figure, write_sensitivity

__all__ = ["SETTINGS", "Setting", "setting", "default_settings",
           "tuned_setting", "SensitivityResult",
           "run_sensitivity", "VERDICT_COLORS", "verdict_map_figure",
           "write_sensitivity"]
