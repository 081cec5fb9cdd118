"""Reading a two-input Mamdani rule-table file (TOML) into an engine.

See :func:`load_mamdani` and ``zfl_analysis/data/zhao_fgs_pid.toml``.  The
reading (:mod:`.rulefile_source`) and the checks (:mod:`.rulefile_schema`)
are shared with the rule-base loader.
"""
import numpy as np

from .mamdani import MamdaniInference
from .rulefile_schema import (MAX_GRID_POINTS, MAX_MAMDANI_OUTPUT_TERMS,
                              MAX_OUTPUTS, MAX_RULES, MIN_CORE_GAP, Checker,
                              show)
from .rulefile_source import read_source
from .rulefile import MISSING, MISSING_CELL
from .sets import gmir, membership
from .sparse import fill_table

__all__ = ["load_mamdani"]

_TOP = ("meta", "missing", "inputs", "outputs", "tables")
_META = ("name", "description", "source", "author", "version", "notes")
_INPUT = ("description", "unit", "singletons", "terms")
_OUTPUT = ("description", "unit", "universe", "grid_points", "terms")


def _parse_table(ck, keys, text, row_terms, col_terms, out_terms, missing):
    where = f"tables.{keys[-1]}"
    rows = ck.string_lines(keys, text)
    if len(rows) != len(row_terms):
        ck.fail(keys, f"{where}: expected {len(row_terms)} rows "
                      f"({', '.join(row_terms)}), got {len(rows)}")
    table = np.empty((len(row_terms), len(col_terms)), dtype=int)
    for r, ((line_no, line), want) in enumerate(zip(rows, row_terms)):
        label, sep, body = line.partition(":")
        if not sep or label.strip() != want:
            ck.fail(None, f"{where}: row {r + 1} must start with '{want}:', "
                          f"got {show(line)}", line_no)
        tokens = body.split()
        if len(tokens) != len(col_terms):
            ck.fail(None, f"{where}: row {want} needs {len(col_terms)} "
                          f"entries (columns {', '.join(col_terms)}), got "
                          f"{len(tokens)}", line_no)
        for k, tok in enumerate(tokens):
            if tok == MISSING_CELL:
                if missing != "allow":
                    ck.fail(None, f"{where}: row {want}, column "
                                  f"{col_terms[k]}: {MISSING_CELL!r} marks a "
                                  "missing rule; declare missing = \"allow\""
                                  " at the top of the file to allow missing "
                                  "cells", line_no)
                table[r, k] = -1
                continue
            if tok not in out_terms:
                ck.fail(None, f"{where}: row {want}, column {col_terms[k]}: "
                              f"unknown term {show(tok)}; known: "
                              f"{', '.join(out_terms)}", line_no)
            table[r, k] = out_terms.index(tok)
    return table


def _read_output(ck, name, sec, grid_override):
    keys = ("outputs", name)
    what = f"outputs.{name}"
    ck.name(name, keys, "output name")
    ck.table(sec, keys, _OUTPUT, required=("terms",), what=what)
    for key in ("description", "unit"):
        ck.string(sec.get(key, ""), keys + (key,), f"{what}.{key}")
    terms, tri = ck.terms(sec, keys, what, max_terms=MAX_MAMDANI_OUTPUT_TERMS,
                          singleton_error=(
                              "a Mamdani output term needs a1 < a3 (a "
                              "singleton has no area, so its centroid is "
                              "undefined)"))
    if "universe" in sec:
        lo, hi = ck.interval(sec["universe"], keys + ("universe",),
                             f"{what}.universe", ("lo", "hi"))
    else:
        lo, hi = float(tri[:, 0].min()), float(tri[:, 2].max())
    grid = ck.integer(sec.get("grid_points", 201), keys + ("grid_points",),
                      f"{what}.grid_points", 2, MAX_GRID_POINTS)
    if grid_override is not None:       # an argument: the engine checks it
        grid = grid_override
    resolution = MIN_CORE_GAP * (hi - lo)
    ck.sides(terms, tri, keys + ("terms",), what, resolution)
    valid_grid = (isinstance(grid, (int, np.integer))
                  and 2 <= grid <= MAX_GRID_POINTS)
    y = np.linspace(lo, hi, grid if valid_grid else 2)
    for t, (term, (a1, _, a3)) in enumerate(zip(terms, tri.tolist())):
        tkeys = keys + ("terms", term)
        if not min(a3, hi) - max(a1, lo) >= resolution:
            ck.fail(tkeys, f"{what} term {term!r}: [{a1}, {a3}] has no area "
                           f"inside the universe [{lo}, {hi}] (at least "
                           f"{MIN_CORE_GAP:g} x its width); its centroid "
                           "would be undefined")
        if valid_grid and not membership(tri[t], y).max() > 0:
            ck.fail(tkeys, f"{what} term {term!r}: no point of the "
                           f"{grid}-point grid on [{lo}, {hi}] lies inside "
                           "it; the grid centroid would be undefined "
                           "(raise grid_points)")
    return terms, tri, (lo, hi), grid


def load_mamdani(path, *, defuzzification="exact", grid_points=None):
    """Read a two-input Mamdani rule-table file (TOML).

    The file has ``[inputs.<name>]`` for exactly two inputs (rows, then
    columns of every table) with a ``.terms`` table (and optional
    ``description``, ``unit``, ``singletons``), ``[outputs.<name>]`` with
    an optional ``universe = [lo, hi]``, ``grid_points``, ``description``,
    ``unit`` and a ``.terms`` table, and ``[tables]`` with one multi-line
    string per output: one line per row term, ``"ROW: t t t ..."`` with
    one output term name per column term.  See
    ``zfl_analysis/data/zhao_fgs_pid.toml``. With ``missing = "allow"``
    at the top, a cell may be ``-`` (no rule); it is filled from its
    neighbours in its table as :func:`~.sparse.fill_gaps` fills a rule
    base (the term nearest to the mean of their values), listed in the
    engine's ``filled``.

    Every key and value is checked as by
    :func:`~zfl_analysis.fuzzy.load_rule_base` (unknown keys suggest the
    closest known one; input terms cover the span of their cores without
    a gap); every output term must have area inside its universe and a
    point of its grid.  Limits: 256 KiB and keys of at most 8 dotted parts
    (checked before parsing), 64 terms per input, 9 per output, 1024
    rules, 8 outputs, ``grid_points <= 2001``
    (``docs/method.md``, "Rule files").

    Parameters
    ----------
    path : str or Path
    defuzzification : {"exact", "grid"}, default "exact"
    grid_points : int or sequence of int, optional
        Overrides the file's per-output ``grid_points`` (default 201).

    Returns
    -------
    MamdaniInference
        With ``source`` (the path), ``meta`` (the ``[meta]`` table),
        ``tables`` (each output's table of term indices, gaps filled) and
        ``filled`` (each output's filled cells, ``(k, 2)`` row and column
        indices) attributes.

    Raises
    ------
    RuleBaseError
        If the file is missing, unreadable, too large, not UTF-8, not TOML,
        or malformed; the message names the file, the line and the field
        (table, row, column).
    """
    source = read_source(path, "rule-table")
    ck, path = Checker(source), source.path
    data = ck.table(source.data, (), _TOP,
                    required=("inputs", "outputs", "tables"))
    meta = ck.table(data.get("meta", {}), ("meta",), _META)
    for key, value in meta.items():
        ck.string(value, ("meta", key), f"[meta] {key}")
    inputs = ck.table(data["inputs"], ("inputs",))
    if len(inputs) != 2:
        ck.fail(("inputs",) + tuple(list(inputs)[2:3]), (
            "[inputs] must define exactly two inputs (rows, columns), got "
            f"{len(inputs)}: " + (", ".join(map(str, inputs)) or "none")))
    in_names = tuple(inputs)
    in_terms, in_tri = [], []
    for n in in_names:
        ck.name(n, ("inputs", n), "input name")
        ck.table(inputs[n], ("inputs", n), _INPUT, required=("terms",),
                 what=f"inputs.{n}")
        for key in ("description", "unit"):
            ck.string(inputs[n].get(key, ""), ("inputs", n, key),
                      f"inputs.{n}.{key}")
        terms, tri = ck.input_terms(inputs[n], ("inputs", n), f"inputs.{n}")
        in_terms.append(tuple(terms))
        in_tri.append(tri)
    n_rules = len(in_terms[0]) * len(in_terms[1])
    if n_rules > MAX_RULES:
        ck.fail(("inputs", in_names[1], "terms"), (
            f"[inputs]: {len(in_terms[0])} x {len(in_terms[1])} terms make "
            f"{n_rules} rules; at most {MAX_RULES} are allowed"))
    outputs = ck.table(data["outputs"], ("outputs",))
    if not 1 <= len(outputs) <= MAX_OUTPUTS:
        ck.fail(("outputs",), f"[outputs] must define 1 to {MAX_OUTPUTS} "
                              f"outputs, got {len(outputs)}")
    out_names = tuple(outputs)
    if grid_points is not None and np.ndim(grid_points) != 0:
        grid_points = list(grid_points)
    per_output = []
    for o, name in enumerate(out_names):
        override = (grid_points[o] if isinstance(grid_points, list)
                    and o < len(grid_points) else grid_points)
        per_output.append(_read_output(ck, name, outputs[name], override))
    out_terms, out_tri, universes, grids = (list(x) for x in zip(*per_output))
    tables = ck.table(data["tables"], ("tables",))
    missing = [n for n in out_names if n not in tables]
    extra = [n for n in tables if n not in out_names]
    if missing or extra:
        ck.fail(("tables",) + tuple(extra[:1]), (
            f"[tables] must have one table per output {list(out_names)}; "
            f"missing {missing}, unknown {extra}"))
    missing = ck.string(data.get("missing", "error"), ("missing",),
                        "missing")
    if missing not in MISSING:
        ck.fail(("missing",), f"missing = {show(missing)} must be one of "
                              + ", ".join(map(repr, MISSING)))
    grid = [_parse_table(ck, ("tables", n),
                         ck.string(tables[n], ("tables", n), f"tables.{n}"),
                         in_terms[0], in_terms[1], out_terms[o], missing)
            for o, n in enumerate(out_names)]
    # absent cells are filled from their neighbours (docs/method.md §5b):
    # the nearest term to the mean of their values (GMIR)
    filled = {}
    for o, n in enumerate(out_names):
        gaps = np.argwhere(grid[o] < 0)
        if len(gaps) == grid[o].size:
            ck.fail(("tables", n), f"tables.{n}: every cell is "
                                   f"{MISSING_CELL!r}; a table needs at "
                                   "least one rule")
        if len(gaps):
            grid[o] = fill_table(grid[o][:, :, None],
                                 [gmir(out_tri[o])])[0][:, :, 0]
        filled[n] = gaps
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
    except ValueError as exc:          # the arguments, not the file
        ck.fail(None, str(exc))
    engine.source = str(path)
    engine.meta = dict(meta)
    engine.tables = {n: g for n, g in zip(out_names, grid)}
    engine.filled = filled
    return engine
