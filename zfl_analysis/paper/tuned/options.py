"""The tuned parameters as files, and back: :func:`tuned_options`.

``parameters.csv`` (written by :func:`write_parameters`) has one row per
(controller, fold, parameter) with the value at full precision
(``repr``), so the options read back are exactly the ones the study
tested; ``fold`` is the held-out scenario, or ``"all"`` for the
parameters tuned on every scenario (the loadable default).
"""
import csv
from pathlib import Path

import numpy as np

from ...tuning import ParameterSpace
from ..catalog import run_options
from .design import ALL

__all__ = ["tuned_options", "write_parameters", "PARAMETERS_FILE",
           "DEFAULT_FOLDER"]

#: File name of the tuned parameters.
PARAMETERS_FILE = "parameters.csv"
#: Where ``zfl-analysis reproduce --tuned`` commits its outputs (a source
#: checkout's ``paper_figures/tuned``).
DEFAULT_FOLDER = Path(__file__).resolve().parents[3] / "paper_figures" / "tuned"
_HEADER = ["controller", "fold", "parameter", "value"]


def write_parameters(tunes, path):
    """Write ``{(controller, fold): TuneResult}`` as `path` (CSV)."""
    path = Path(path)
    with path.open("w", newline="", encoding="utf-8") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(_HEADER)
        for (c, fold), res in tunes.items():
            space = ParameterSpace.of(c)
            for name in space.names:
                head, _, key = name.partition(".")
                v = res.options[head][key] if key else res.options[head]
                w.writerow([c, fold, name, repr(float(v))])
    return path


def tuned_options(controller, fold=ALL, folder=None):
    """The tuned options of `controller`, as ``zfl.run(**options)`` takes
    them.

    Parameters
    ----------
    controller : str
    fold : str, default "all"
        ``"all"``: tuned on the five scenarios; a scenario name: the fold
        that held it out.
    folder : path, optional
        Default :data:`DEFAULT_FOLDER` (the committed
        ``paper_figures/tuned``).

    Returns
    -------
    dict

    Raises
    ------
    FileNotFoundError
        Naming the file, when it does not exist (an installed package
        without a source checkout: pass `folder`).
    ValueError
        For a controller or fold the file does not have, naming both.

    Examples
    --------
    >>> import zfl_analysis as zfl
    >>> opts = tuned_options("fl1")                       # doctest: +SKIP
    >>> zfl.run("fl1", "circle", h=0.05, **opts)          # doctest: +SKIP
    """
    path = Path(folder or DEFAULT_FOLDER) / PARAMETERS_FILE
    if not path.is_file():
        raise FileNotFoundError(
            f"no tuned parameters at {path}: run `zfl-analysis reproduce "
            "--tuned` or pass folder=")
    values = {}
    with path.open(encoding="utf-8", newline="") as f:
        for row in csv.DictReader(f):
            if row["controller"] == controller and row["fold"] == fold:
                values[row["parameter"]] = float(row["value"])
    if not values:
        raise ValueError(f"{path} has no tuned parameters of controller "
                         f"{controller!r} in fold {fold!r}")
    space = ParameterSpace.of(controller)
    missing = [n for n in space.names if n not in values]
    if missing:
        raise ValueError(f"{path}: {controller!r} fold {fold!r} lacks "
                         f"{missing}")
    return space.options(np.array([values[n] for n in space.names]),
                         base=run_options(controller, "sim"))
