"""Reading and validating a rule-base file (TOML) into a :class:`RuleBase`.

The paper's Table 1 ships as ``zfl_analysis/data/paper_table1.toml``;
:func:`load_rule_base` reads that file or a user's edited copy.  Every key
and value is checked when the file is loaded (the format and its limits
are in ``docs/method.md``, "Rule files"): a file that loads builds every
engine and evaluates to finite commands, and a malformed one is refused
with one :class:`RuleBaseError` naming the file, the line, the rule or key
and the field.  The reading (:mod:`.rulefile_source`) and the checks
(:mod:`.rulefile_schema`) are shared with the Mamdani loader.
"""
import math
import numbers
from importlib import resources
from pathlib import Path

import numpy as np

from .rules import RuleBase
from .rulefile_schema import (MAX_OUTPUTS, MAX_RELIABILITIES, MAX_RULES,
                              MAX_TERMS, Checker, show)
from .rulefile_source import read_source
from .sets import gmir
from .variables import LinguisticVariable, OutputVariable

__all__ = ["load_rule_base", "default_rule_base_path", "INPUT_UNITS",
           "MISSING", "MISSING_CELL"]

#: Units an input may declare (the fuzzy maps convert signals from rad/m).
INPUT_UNITS = ("m", "rad", "deg", "")
_TOP = ("meta", "reliability", "inputs", "outputs", "rules")
_META = ("name", "description", "source", "author", "version", "notes")
_INPUT = ("description", "unit", "reliability", "singletons", "terms")
_OUTPUT = ("description", "unit", "scale", "bound", "clip", "singletons",
           "terms")
_RULES = ("rows", "columns", "outputs", "consequent_reliability", "missing",
          "table")
#: Values of ``[rules] missing``: refuse (default) or allow absent cells.
MISSING = ("error", "allow")
#: The cell of an absent rule in a table (under ``missing = "allow"``).
MISSING_CELL = "-"


def default_rule_base_path():
    """Path of the shipped rule base (the paper's Table 1)."""
    return Path(str(resources.files("zfl_analysis") / "data"
                    / "paper_table1.toml"))


def load_rule_base(path=None, *, scales=None):
    """Load and validate a rule-base file (TOML).

    Every key is checked (an unknown one is an error suggesting the
    closest known key) and every value type-checked: triangles ordered and
    finite, input terms covering their universe without a gap, output
    bounds ``low < high``, each consequent's value (GMIR) inside its
    output's bound unless the output declares ``clip = true``,
    reliabilities in [0, 1] and not identically 0, a term with
    ``a1 == a3`` only if listed in its variable's ``singletons``. A
    table cell ``-`` (no rule) is an error naming the line and the rule
    unless ``[rules]`` declares ``missing = "allow"``; the rule base is
    then sparse (:mod:`.sparse`, ``docs/method.md`` §5b).

    Limits: a file of at most 256 KiB and keys of at most 8 dotted parts
    (both checked before parsing), at most 64 terms per variable, 1024
    rules, 8 outputs and 32 reliability terms (``rulefile_schema.MAX_*``);
    within them, loading takes under a second and building every engine
    a few MiB (``docs/method.md``, "Rule files").

    Parameters
    ----------
    path : str or Path, optional
        The file; default the shipped paper rule base
        (:func:`default_rule_base_path`).
    scales : dict of str -> float, optional
        Values for the ``scale`` names used by outputs (e.g.
        ``{"omega_max": 6.0}``); an output with a scale not given here is an
        error.

    Returns
    -------
    RuleBase

    Raises
    ------
    RuleBaseError
        Naming the file, line, rule and field of the first problem found;
        never another exception for any file content.  A missing file
        raises :class:`~.rulefile_source.RuleFileNotFoundError`, which is
        both a RuleBaseError and a FileNotFoundError.
    """
    path = default_rule_base_path() if path is None else Path(path)
    source = read_source(path, "rule-base")
    ck = Checker(source)
    data = ck.table(source.data, (), _TOP,
                    required=("reliability", "inputs", "outputs", "rules"))
    meta = ck.table(data.get("meta", {}), ("meta",), _META)
    for key, value in meta.items():
        ck.string(value, ("meta", key), f"[meta] {key}")
    reliability = _read_reliability(ck, data["reliability"])
    inputs = _read_inputs(ck, data["inputs"], reliability)
    outputs = _read_outputs(ck, data["outputs"], dict(scales or {}))
    rules = ck.table(data["rules"], ("rules",), _RULES,
                     required=("rows", "columns", "table"), what="[rules]")
    return _read_rule_table(ck, rules, inputs, outputs, reliability,
                            meta.get("name", path.stem), path)


def _known_reliability(ck, reliability, name, keys, what):
    if not isinstance(name, str) or name not in reliability:
        ck.fail(keys, f"{what}: unknown reliability {show(name)}; known: "
                      + ", ".join(reliability))
    return name


def _read_reliability(ck, spec):
    keys = ("reliability",)
    ck.table(spec, keys)
    if not 1 <= len(spec) <= MAX_RELIABILITIES:
        ck.fail(keys, f"[reliability]: {len(spec)} terms; 1 to "
                      f"{MAX_RELIABILITIES} are allowed")
    out = {}
    for key, value in spec.items():
        ck.name(key, keys + (key,), "reliability term")
        tri = ck.triangle(value, keys + (key,), f"reliability {key!r}")
        if tri[0] < 0 or tri[2] > 1:
            ck.fail(keys + (key,), f"reliability {key!r} must lie in "
                                   f"[0, 1], got {tri}")
        if tri[2] == 0:
            ck.fail(keys + (key,), (
                f"reliability {key!r} is [0, 0, 0]: every rule using it "
                "would output 0 (Z-FL multiplies by P(R)); give it a "
                "positive a3"))
        out[key] = tri
    return out


def _read_inputs(ck, spec, reliability):
    keys = ("inputs",)
    ck.table(spec, keys)
    if len(spec) != 2:
        ck.fail(keys + tuple(list(spec)[2:3]), (
            f"[inputs] must define exactly two inputs (the rows and columns"
            f" of the [rules] table), got {len(spec)}: "
            + (", ".join(map(str, spec)) or "none")))
    inputs = []
    for name, item in spec.items():
        section = keys + (name,)
        ck.name(name, section, "input name")
        what = f"input {name!r}"
        ck.table(item, section, _INPUT, required=("terms",), what=what)
        unit = ck.string(item.get("unit", ""), section + ("unit",),
                         f"{what}: unit")
        if unit not in INPUT_UNITS:
            ck.fail(section + ("unit",), (
                f"{what}: unit {unit!r} is not one of "
                + ", ".join(repr(u) for u in INPUT_UNITS)
                + " (the units the fuzzy maps convert signals to)"))
        description = ck.string(item.get("description", ""),
                                section + ("description",),
                                f"{what}: description")
        rel = _known_reliability(ck, reliability, item.get("reliability", "U"),
                                 section + ("reliability",), what)
        names, tris = ck.input_terms(item, section, what)
        inputs.append(LinguisticVariable(
            name, names, tris, unit=unit, description=description,
            reliability=(rel,) * len(names)))
    n_rules = inputs[0].n_terms * inputs[1].n_terms
    if n_rules > MAX_RULES:
        ck.fail(keys + (inputs[1].name, "terms"), (
            f"[inputs]: {inputs[0].n_terms} x {inputs[1].n_terms} terms "
            f"make {n_rules} rules; at most {MAX_RULES} are allowed"))
    return inputs


def _read_outputs(ck, spec, scales):
    keys = ("outputs",)
    ck.table(spec, keys)
    if not 1 <= len(spec) <= MAX_OUTPUTS:
        ck.fail(keys, f"[outputs]: {len(spec)} outputs; 1 to {MAX_OUTPUTS} "
                      "are allowed")
    outputs = []
    for name, item in spec.items():
        section = keys + (name,)
        ck.name(name, section, "output name")
        what = f"output {name!r}"
        ck.table(item, section, _OUTPUT, required=("bound", "terms"),
                 what=what)
        scale, scale_name = 1.0, None
        if "scale" in item:
            scale_name = ck.string(item["scale"], section + ("scale",),
                                   f"{what}: scale")
            if scale_name not in scales:
                ck.fail(section + ("scale",), (
                    f"{what}: scale {scale_name!r} has no value; pass "
                    f"scales={{{scale_name!r}: ...}}"))
            scale = scales[scale_name]
            if (isinstance(scale, bool) or not isinstance(scale, numbers.Real)
                    or not (math.isfinite(scale) and scale > 0)):
                ck.fail(section + ("scale",), (
                    f"{what}: scale {scale_name!r} must be positive and "
                    f"finite, got {show(scales[scale_name])}"))
            scale = float(scale)
        lo, hi = ck.interval(item["bound"], section + ("bound",),
                             f"{what}: bound")
        clip = ck.boolean(item.get("clip", False), section + ("clip",),
                          f"{what}: clip")
        names, tris = ck.terms(item, section, what, max_terms=MAX_TERMS)
        tol = 1e-12 * max(abs(lo), abs(hi), hi - lo)
        for term, value in zip(names, gmir(tris)):
            if not clip and not lo - tol <= value <= hi + tol:
                ck.fail(section + ("terms", term), (
                    f"{what} term {term!r}: its value (GMIR) {value:.6g} "
                    f"lies outside the bound [{lo:g}, {hi:g}], so commands "
                    f"would be clipped; move the term, widen the bound or "
                    f"declare clip = true in [outputs.{name}]"))
        outputs.append(OutputVariable(
            name, names, scale * tris, (scale * lo, scale * hi),
            unit=ck.string(item.get("unit", ""), section + ("unit",),
                           f"{what}: unit"),
            description=ck.string(item.get("description", ""),
                                  section + ("description",),
                                  f"{what}: description"),
            scale_name=scale_name, scale=scale))
    return outputs


def _read_rule_table(ck, rules, inputs, outputs, reliability, name, path):
    keys = ("rules",)
    by_name = {v.name: (j, v) for j, v in enumerate(inputs)}
    out_names = [o.name for o in outputs]
    for key in ("rows", "columns"):
        if not isinstance(rules[key], str) or rules[key] not in by_name:
            ck.fail(keys + (key,), f"[rules] {key} = {show(rules[key])} is not"
                                   " an input; inputs: " + ", ".join(by_name))
    if rules["rows"] == rules["columns"]:
        ck.fail(keys, "a rule table needs exactly two distinct inputs as "
                      f"rows and columns, got {rules['rows']!r} for both")
    given = rules.get("outputs", out_names)
    if ck.name_list(given, keys + ("outputs",), "[rules] outputs") \
            != out_names:
        ck.fail(keys + ("outputs",), f"[rules] outputs {show(given)} must "
                                     f"list the outputs in order: {out_names}")
    row_j, row_var = by_name[rules["rows"]]
    col_j, col_var = by_name[rules["columns"]]
    default_rel = _known_reliability(
        ck, reliability, rules.get("consequent_reliability", "U"),
        keys + ("consequent_reliability",), "[rules] consequent_reliability")
    missing = ck.string(rules.get("missing", "error"), keys + ("missing",),
                        "[rules] missing")
    if missing not in MISSING:
        ck.fail(keys + ("missing",), f"[rules] missing = {show(missing)} "
                                     "must be one of "
                                     + ", ".join(map(repr, MISSING)))
    table = ck.string(rules["table"], keys + ("table",), "[rules] table")
    lines = ck.string_lines(keys + ("table",), table)
    if not lines:
        ck.fail(keys + ("table",), "[rules] table is empty")
    header_line, header = lines[0][0], lines[0][1].split()
    hint = (" (the first line of the table must list the "
            f"{col_var.name} terms)" if "|" in lines[0][1] else "")
    for term in header:
        if term not in col_var.term_names:
            ck.fail(None, f"table header: unknown {col_var.name} term "
                          f"{show(term)}; known: "
                          + ", ".join(col_var.term_names) + hint, header_line)
    for term in col_var.term_names:
        if header.count(term) > 1:
            ck.fail(None, f"table header: {col_var.name} term {term!r}"
                          " appears twice (duplicate rules)", header_line)
        if term not in header:
            ck.fail(None, f"table header: {col_var.name} term {term!r}"
                          " has no column (missing rules)", header_line)
    cols = [col_var.term_index(t) for t in header]

    ante, cons, ante_rel, cons_rel, labels = [], [], [], [], []
    seen = set()
    for where, line in lines[1:]:
        if "|" not in line:
            ck.fail(None, f"table row {show(line)}: expected 'TERM | cells'",
                    where)
        label, cells = line.split("|", 1)
        label, cells = label.strip(), cells.split()
        if label not in row_var.term_names:
            ck.fail(None, f"table row {show(label)}: unknown {row_var.name} "
                          "term; known: " + ", ".join(row_var.term_names),
                    where)
        if label in seen:
            ck.fail(None, f"table row {label!r}: duplicate row "
                          "(duplicate rules)", where)
        seen.add(label)
        if len(cells) != len(header):
            ck.fail(None, f"table row {label!r}: {len(cells)} cells for "
                          f"{len(header)} columns (missing or extra cell)",
                    where)
        r = row_var.term_index(label)
        for col_term, c, cell in zip(header, cols, cells):
            rule = f"rule ({row_var.name}={label}, {col_var.name}={col_term})"
            if cell == MISSING_CELL:
                if missing != "allow":
                    ck.fail(None, f"{rule}: cell {MISSING_CELL!r} marks a "
                                  "missing rule; declare missing = "
                                  '"allow" in [rules] to allow missing '
                                  "cells", where)
                continue
            parts = cell.split(",")
            if len(parts) != len(outputs):
                ck.fail(None, f"{rule}: cell {show(cell)} must give "
                              f"{len(outputs)} consequents "
                              f"({','.join(out_names)})", where)
            terms, rels = [], []
            for out, part in zip(outputs, parts):
                term, colon, rel = part.partition(":")
                if term not in out.term_names:
                    ck.fail(None, f"{rule}: field {out.name!r}: unknown term "
                                  f"{show(term)}; known: "
                                  + ", ".join(out.term_names), where)
                terms.append(out.term_index(term))
                if colon and rel not in reliability:
                    ck.fail(None, f"{rule}: field {out.name!r}: unknown "
                                  f"reliability {show(rel)}; known: "
                                  + ", ".join(reliability), where)
                rels.append(rel or default_rel)
            row = [0, 0]
            row[row_j], row[col_j] = r, c
            ante.append(row)
            cons.append(terms)
            cons_rel.append(rels)
            ante_rel.append([inputs[0].reliability[row[0]],
                             inputs[1].reliability[row[1]]])
            labels.append(f"{rule}, line {where}")
    missing = [t for t in row_var.term_names if t not in seen]
    if missing:
        ck.fail(keys + ("table",),
                f"table: no row for {row_var.name} term(s) "
                + ", ".join(missing) + " (missing rules)")
    if not ante:
        ck.fail(keys + ("table",), f"table: every cell is {MISSING_CELL!r};"
                                   " a rule base needs at least one rule")
    return RuleBase(
        tuple(inputs), tuple(outputs), np.array(ante), np.array(cons),
        reliability, np.array(ante_rel, dtype=object),
        np.array(cons_rel, dtype=object),
        name=str(name), source=str(path), labels=tuple(labels))
