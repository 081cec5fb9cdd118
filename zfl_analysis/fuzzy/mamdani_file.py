"""Reading a two-input Mamdani rule-table file (TOML) into an engine.

See :func:`load_mamdani` and ``zfl_analysis/data/zhao_fgs_pid.toml``.
"""
from pathlib import Path

import numpy as np

try:  # Python >= 3.11
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as tomllib

from .mamdani import MamdaniInference
from .rules import RuleBaseError
from .sets import check_triangles

__all__ = ["load_mamdani"]


def _parse_table(text, where, row_terms, col_terms, out_terms):
    rows = [line.strip() for line in text.strip().splitlines()
            if line.strip() and not line.strip().startswith("#")]
    if len(rows) != len(row_terms):
        raise RuleBaseError(
            f"{where}: expected {len(row_terms)} rows ({', '.join(row_terms)})"
            f", got {len(rows)}")
    table = np.empty((len(row_terms), len(col_terms)), dtype=int)
    for r, (line, want) in enumerate(zip(rows, row_terms)):
        label, sep, body = line.partition(":")
        if not sep or label.strip() != want:
            raise RuleBaseError(
                f"{where}: row {r + 1} must start with '{want}:', got "
                f"{line!r}")
        tokens = body.split()
        if len(tokens) != len(col_terms):
            raise RuleBaseError(
                f"{where}: row {want} needs {len(col_terms)} entries (columns "
                f"{', '.join(col_terms)}), got {len(tokens)}")
        for k, tok in enumerate(tokens):
            if tok not in out_terms:
                raise RuleBaseError(
                    f"{where}: row {want}, column {col_terms[k]}: unknown "
                    f"term {tok!r}; known: {', '.join(out_terms)}")
            table[r, k] = out_terms.index(tok)
    return table


def _terms(section, where):
    terms = section.get("terms")
    if not isinstance(terms, dict) or not terms:
        raise RuleBaseError(f"{where}: needs a [..terms] table of triangles")
    names = tuple(terms)
    try:
        tri = check_triangles([terms[k] for k in names], f"{where} terms")
    except ValueError as exc:
        raise RuleBaseError(str(exc)) from None
    if tri.ndim != 2:
        raise RuleBaseError(f"{where}: every term must be [a1, a2, a3]")
    return names, tri


def load_mamdani(path, *, defuzzification="exact", grid_points=None):
    """Read a two-input Mamdani rule-table file (TOML).

    The file has ``[inputs.<name>.terms]`` for exactly two inputs (rows,
    then columns of every table), ``[outputs.<name>]`` with an optional
    ``universe = [lo, hi]`` and ``grid_points`` and a ``.terms`` table, and
    ``[tables]`` with one multi-line string per output: one line per row
    term, ``"ROW: t t t ..."`` with one output term name per column term.
    See ``zfl_analysis/data/zhao_fgs_pid.toml``.

    Parameters
    ----------
    path : str or Path
    defuzzification : {"exact", "grid"}, default "exact"
    grid_points : int or sequence of int, optional
        Overrides the file's per-output ``grid_points`` (default 201).

    Returns
    -------
    MamdaniInference
        With ``source`` (the path) and ``meta`` (the ``[meta]`` table)
        attributes.

    Raises
    ------
    RuleBaseError
        If the file is missing, not TOML, or malformed; the message names
        the file and the field (table, row, column).
    """
    path = Path(path)
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except OSError as exc:
        raise RuleBaseError(f"cannot read rule-table file {path}: "
                            f"{exc.strerror or exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise RuleBaseError(f"{path}: not valid TOML: {exc}") from None
    inputs = data.get("inputs")
    outputs = data.get("outputs")
    tables = data.get("tables")
    if not isinstance(inputs, dict) or len(inputs) != 2:
        raise RuleBaseError(f"{path}: [inputs] must define exactly two inputs"
                            f" (rows, columns), got "
                            f"{list(inputs) if isinstance(inputs, dict) else inputs!r}")
    if not isinstance(outputs, dict) or not outputs:
        raise RuleBaseError(f"{path}: [outputs] must define at least one "
                            "output")
    if not isinstance(tables, dict):
        raise RuleBaseError(f"{path}: missing [tables]")
    in_names = tuple(inputs)
    in_terms, in_tri = zip(*(_terms(inputs[n], f"{path}: inputs.{n}")
                             for n in in_names))
    out_names = tuple(outputs)
    out_terms, out_tri, universes, grids = [], [], [], []
    for name in out_names:
        sec = outputs[name]
        terms, tri = _terms(sec, f"{path}: outputs.{name}")
        uni = sec.get("universe", [float(tri[:, 0].min()),
                                   float(tri[:, 2].max())])
        if (not isinstance(uni, list) or len(uni) != 2
                or not all(isinstance(v, (int, float)) for v in uni)
                or not uni[0] < uni[1]):
            raise RuleBaseError(f"{path}: outputs.{name}.universe must be "
                                f"[lo, hi] with lo < hi, got {uni!r}")
        out_terms.append(terms)
        out_tri.append(tri)
        universes.append(tuple(float(v) for v in uni))
        grids.append(sec.get("grid_points", 201))
    missing = [n for n in out_names if n not in tables]
    extra = [n for n in tables if n not in out_names]
    if missing or extra:
        raise RuleBaseError(f"{path}: [tables] must have one table per output"
                            f" {list(out_names)}; missing {missing}, unknown "
                            f"{extra}")
    grid = [_parse_table(tables[n], f"{path}: tables.{n}", in_terms[0],
                         in_terms[1], out_terms[o])
            for o, n in enumerate(out_names)]
    rows, cols = np.meshgrid(np.arange(len(in_terms[0])),
                             np.arange(len(in_terms[1])), indexing="ij")
    antecedents = np.stack([rows.ravel(), cols.ravel()], axis=1)
    consequents = np.stack([g.ravel() for g in grid], axis=1)
    try:
        engine = MamdaniInference(
            in_tri, out_tri, antecedents, consequents, universes=universes,
            defuzzification=defuzzification,
            grid_points=grids if grid_points is None else grid_points,
            input_names=in_names, output_names=out_names,
            input_terms=in_terms, output_terms=out_terms)
    except ValueError as exc:
        raise RuleBaseError(f"{path}: {exc}") from None
    engine.source = str(path)
    engine.meta = dict(data.get("meta", {}))
    engine.tables = {n: g for n, g in zip(out_names, grid)}
    return engine
