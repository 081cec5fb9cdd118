"""Reading and validating a rule-base file (TOML) into a :class:`RuleBase`.

The paper's Table 1 ships as ``zfl_analysis/data/paper_table1.toml``;
:func:`load_rule_base` reads that file or a user's edited copy and refuses
malformed ones with an error that names the file, the line, the rule and
the field.
"""
import re
from importlib import resources
from pathlib import Path

import numpy as np

try:  # Python >= 3.11
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as tomllib

from .rules import RuleBase, RuleBaseError
from .variables import LinguisticVariable, OutputVariable

__all__ = ["load_rule_base", "default_rule_base_path"]


def default_rule_base_path():
    """Path of the shipped rule base (the paper's Table 1)."""
    return Path(str(resources.files("zfl_analysis") / "data"
                    / "paper_table1.toml"))


class _Locator:
    """Find the line of a table header or key in the raw TOML text."""

    def __init__(self, text):
        self.lines = text.splitlines()

    def header(self, dotted):
        pat = re.compile(r"^\s*\[\s*" + re.escape(dotted).replace(r"\.", r"\s*\.\s*")
                         + r"\s*\]")
        for i, line in enumerate(self.lines):
            if pat.match(line):
                return i + 1
        return None

    def key(self, dotted_table, key):
        start = self.header(dotted_table) or 0
        pat = re.compile(r"^\s*" + re.escape(key) + r"\s*=")
        for i in range(start, len(self.lines)):
            if i > start and self.lines[i].lstrip().startswith("["):
                break
            if pat.match(self.lines[i]):
                return i + 1
        return start or None

    def table_row(self, label, occurrence):
        pat = re.compile(r"^\s*" + re.escape(label) + r"\s*\|")
        seen = 0
        for i, line in enumerate(self.lines):
            if pat.match(line):
                if seen == occurrence:
                    return i + 1
                seen += 1
        return None


class _Reader:
    """Validating reader for one rule-base file."""

    def __init__(self, path, text):
        self.path, self.loc = str(path), _Locator(text)

    def fail(self, line, what):
        at = f"{self.path}, line {line}" if line else self.path
        raise RuleBaseError(f"{at}: {what}")

    def table(self, data, key, where):
        value = data.get(key)
        if not isinstance(value, dict):
            self.fail(self.loc.header(where.rsplit(".", 1)[0]) if "." in where
                      else None, f"missing table [{where}]")
        return value

    def triangle(self, value, section, key, what):
        line = self.loc.key(section, key)
        if (not isinstance(value, list) or len(value) != 3
                or not all(isinstance(a, (int, float)) and not isinstance(a, bool)
                           for a in value)):
            self.fail(line, f"{what}: must be three numbers [a1, a2, a3], "
                            f"got {value!r}")
        a1, a2, a3 = (float(a) for a in value)
        if not all(np.isfinite([a1, a2, a3])):
            self.fail(line, f"{what}: vertices must be finite, got {value!r}")
        if a1 > a2:
            self.fail(line, f"{what}: a1 = {a1} > a2 = {a2} "
                            "(need a1 <= a2 <= a3)")
        if a2 > a3:
            self.fail(line, f"{what}: a2 = {a2} > a3 = {a3} "
                            "(need a1 <= a2 <= a3)")
        return [a1, a2, a3]

    def terms(self, spec, section, what, scale=1.0):
        terms = spec.get("terms")
        if not isinstance(terms, dict) or not terms:
            self.fail(self.loc.header(section), f"{what}: no [{section}.terms]")
        names, tris = [], []
        for term, value in terms.items():
            tri = self.triangle(value, f"{section}.terms", term,
                                f"{what} term {term!r}")
            names.append(term)
            tris.append([scale * a for a in tri])
        return names, np.array(tris)


def load_rule_base(path=None, *, scales=None):
    """Load and validate a rule-base file (TOML).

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
        Naming the file, line, rule and field of the first problem found.
    FileNotFoundError
        If `path` does not exist.
    """
    path = default_rule_base_path() if path is None else Path(path)
    text = Path(path).read_text(encoding="utf-8")
    rd = _Reader(path, text)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise RuleBaseError(f"{path}: not valid TOML: {exc}") from None
    scales = dict(scales or {})

    rel_spec = rd.table(data, "reliability", "reliability")
    reliability = {}
    for key, value in rel_spec.items():
        tri = rd.triangle(value, "reliability", key, f"reliability {key!r}")
        if tri[0] < 0 or tri[2] > 1:
            rd.fail(rd.loc.key("reliability", key),
                    f"reliability {key!r} must lie in [0, 1], got {tri}")
        reliability[key] = tri

    def known_rel(name, line, what):
        if name not in reliability:
            rd.fail(line, f"{what}: unknown reliability {name!r}; known: "
                          + ", ".join(reliability))
        return name

    inputs = []
    for name, spec in rd.table(data, "inputs", "inputs").items():
        section = f"inputs.{name}"
        names, tris = rd.terms(spec, section, f"input {name!r}")
        cores = tris[:, 1]
        if np.any(np.diff(cores) <= 0):
            bad = int(np.argmax(np.diff(cores) <= 0)) + 1
            rd.fail(rd.loc.key(f"{section}.terms", names[bad]),
                    f"input {name!r} term {names[bad]!r}: cores must be "
                    f"strictly ascending in file order, got {cores[bad]} "
                    f"after {cores[bad - 1]}")
        default_rel = known_rel(spec.get("reliability", "U"),
                                rd.loc.key(section, "reliability"),
                                f"input {name!r}")
        inputs.append(LinguisticVariable(
            name, names, tris, unit=str(spec.get("unit", "")),
            description=str(spec.get("description", "")),
            reliability=(default_rel,) * len(names)))

    outputs = []
    for name, spec in rd.table(data, "outputs", "outputs").items():
        section = f"outputs.{name}"
        scale_name = spec.get("scale")
        scale = 1.0
        if scale_name is not None:
            if scale_name not in scales:
                rd.fail(rd.loc.key(section, "scale"),
                        f"output {name!r}: scale {scale_name!r} has no value;"
                        f" pass scales={{{scale_name!r}: ...}}")
            scale = float(scales[scale_name])
            if not (np.isfinite(scale) and scale > 0):
                raise RuleBaseError(
                    f"{path}: output {name!r}: scale {scale_name!r} must be "
                    f"positive and finite, got {scales[scale_name]!r}")
        names, tris = rd.terms(spec, section, f"output {name!r}", scale)
        bound = spec.get("bound")
        if (not isinstance(bound, list) or len(bound) != 2
                or not all(isinstance(b, (int, float)) for b in bound)
                or bound[0] > bound[1]):
            rd.fail(rd.loc.key(section, "bound"),
                    f"output {name!r}: bound must be [low, high] numbers, "
                    f"got {bound!r}")
        outputs.append(OutputVariable(
            name, names, tris, tuple(scale * b for b in bound),
            unit=str(spec.get("unit", "")),
            description=str(spec.get("description", "")),
            scale_name=None if scale_name is None else str(scale_name),
            scale=scale))

    return _read_rule_table(rd, data, inputs, outputs, reliability,
                            known_rel, path)


def _read_rule_table(rd, data, inputs, outputs, reliability, known_rel, path):
    rules = rd.table(data, "rules", "rules")
    by_name = {v.name: (j, v) for j, v in enumerate(inputs)}
    out_names = [o.name for o in outputs]
    for key in ("rows", "columns"):
        if rules.get(key) not in by_name:
            rd.fail(rd.loc.key("rules", key),
                    f"[rules] {key} = {rules.get(key)!r} is not an input; "
                    "inputs: " + ", ".join(by_name))
    if len(inputs) != 2 or rules["rows"] == rules["columns"]:
        rd.fail(rd.loc.header("rules"),
                "a rule table needs exactly two distinct inputs as rows "
                "and columns")
    if list(rules.get("outputs", out_names)) != out_names:
        rd.fail(rd.loc.key("rules", "outputs"),
                f"[rules] outputs {rules.get('outputs')!r} must list the "
                f"outputs in order: {out_names}")
    row_j, row_var = by_name[rules["rows"]]
    col_j, col_var = by_name[rules["columns"]]
    default_rel = known_rel(rules.get("consequent_reliability", "U"),
                            rd.loc.key("rules", "consequent_reliability"),
                            "[rules] consequent_reliability")
    table = rules.get("table")
    if not isinstance(table, str):
        rd.fail(rd.loc.key("rules", "table"), "[rules] table must be a string")
    lines = [ln for ln in table.splitlines() if ln.strip()
             and not ln.strip().startswith("#")]
    if not lines:
        rd.fail(rd.loc.key("rules", "table"), "[rules] table is empty")
    header_line = rd.loc.key("rules", "table") + 1
    header = lines[0].split()
    for term in header:
        if term not in col_var.term_names:
            rd.fail(header_line, f"table header: unknown {col_var.name} term "
                                 f"{term!r}; known: "
                                 + ", ".join(col_var.term_names))
    for term in col_var.term_names:
        if header.count(term) > 1:
            rd.fail(header_line, f"table header: {col_var.name} term {term!r}"
                                 " appears twice (duplicate rules)")
        if term not in header:
            rd.fail(header_line, f"table header: {col_var.name} term {term!r}"
                                 " has no column (missing rules)")
    cols = [col_var.term_index(t) for t in header]

    ante, cons, ante_rel, cons_rel, labels = [], [], [], [], []
    seen = {}
    for line in lines[1:]:
        if "|" not in line:
            rd.fail(rd.loc.key("rules", "table"),
                    f"table row {line.strip()!r}: expected 'TERM | cells'")
        label, cells = line.split("|", 1)
        label, cells = label.strip(), cells.split()
        where = rd.loc.table_row(label, seen.get(label, 0))
        seen[label] = seen.get(label, 0) + 1
        if label not in row_var.term_names:
            rd.fail(where, f"table row {label!r}: unknown {row_var.name} term;"
                           " known: " + ", ".join(row_var.term_names))
        if seen[label] > 1:
            rd.fail(where, f"table row {label!r}: duplicate row "
                           "(duplicate rules)")
        if len(cells) != len(header):
            rd.fail(where, f"table row {label!r}: {len(cells)} cells for "
                           f"{len(header)} columns (missing or extra cell)")
        r = row_var.term_index(label)
        for col_term, c, cell in zip(header, cols, cells):
            rule = f"rule ({row_var.name}={label}, {col_var.name}={col_term})"
            parts = cell.split(",")
            if len(parts) != len(outputs):
                rd.fail(where, f"{rule}: cell {cell!r} must give "
                               f"{len(outputs)} consequents "
                               f"({','.join(out_names)})")
            terms, rels = [], []
            for out, part in zip(outputs, parts):
                term, _, rel = part.partition(":")
                if term not in out.term_names:
                    rd.fail(where, f"{rule}: field {out.name!r}: unknown term "
                                   f"{term!r}; known: "
                                   + ", ".join(out.term_names))
                terms.append(out.term_index(term))
                rels.append(known_rel(rel or default_rel, where,
                                      f"{rule}: field {out.name!r}"))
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
        rd.fail(rd.loc.key("rules", "table"),
                f"table: no row for {row_var.name} term(s) "
                + ", ".join(missing) + " (missing rules)")
    meta = data.get("meta", {})
    return RuleBase(
        tuple(inputs), tuple(outputs), np.array(ante), np.array(cons),
        reliability, np.array(ante_rel, dtype=object),
        np.array(cons_rel, dtype=object),
        name=str(meta.get("name", Path(path).stem)), source=str(path),
        labels=tuple(labels))
