"""Inspect fuzzy controllers: control surfaces, describing functions, rules.

Computation lives in :mod:`.surfaces` (control surfaces and their features),
:mod:`.describing` (describing-function analysis of the heading loop,
checked against its simulation) and :mod:`.firing` (rule activations of a
run as tables and on the rule grid); drawing in :mod:`.plots` (functions taking
``ax=`` and returning the matplotlib Figure).

>>> import zfl_analysis as zfl
>>> s = zfl.analysis.control_surface("zfl", output="omega")
>>> res = zfl.analysis.analyse_heading_loop("zfl", h=1.0, D=0.6)
>>> print(res.summary())                                  # doctest: +SKIP
"""
from .surfaces import *  # noqa: F401,F403
from .surfaces import __all__ as _surfaces_all
from .describing import *  # noqa: F401,F403
from .describing import __all__ as _describing_all

from .firing import *  # noqa: F401,F403
from .firing import __all__ as _firing_all

__all__ = list(_surfaces_all) + list(_describing_all) + list(_firing_all)
from . import plots  # noqa: E402
from .plots import *  # noqa: F401,F403,E402
from .plots import __all__ as _plots_all  # noqa: E402

__all__ += list(_plots_all) + ["plots"]
