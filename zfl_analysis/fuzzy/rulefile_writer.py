"""Writing a :class:`RuleBase` as a rule file: :func:`rule_base_toml`.

The inverse of :func:`~.rulefile.load_rule_base`: the text it writes loads
back into an equal rule base (every triangle, bound, scale, rule and
reliability; numbers written with ``repr``, so exactly). Used to hand a
tuned rule base to a user as a file they can read, edit and pass as
``rule_base=``.
"""
from collections import Counter
from pathlib import Path

import numpy as np

from .rulefile import MISSING_CELL
from .rules import RuleBaseError
from .sets import gmir

__all__ = ["rule_base_toml", "write_rule_base"]


def _num(x):
    x = float(x)
    if not np.isfinite(x):
        raise RuleBaseError(f"cannot write the non-finite number {x!r}")
    return repr(x)


def _tri(t):
    return "[" + ", ".join(_num(v) for v in t) + "]"


def _str(s):
    return '"' + str(s).replace("\\", "\\\\").replace('"', '\\"') + '"'


def _terms(lines, section, names, triangles, width):
    lines.append(f"\n[{section}.terms]")
    for name, tri in zip(names, triangles):
        lines.append(f"{name:<{width}} = {_tri(tri)}")
    singles = [n for n, t in zip(names, triangles) if t[0] == t[2]]
    return singles


def rule_base_toml(rule_base, *, header=None):
    """The rule file of `rule_base`, as text.

    Parameters
    ----------
    rule_base : RuleBase
        Two inputs (the table's columns and rows: the first input is
        written as the columns, as in the paper's Table 1), every rule of
        the grid at most once (absent cells are written ``-``, with
        ``missing = "allow"``), one antecedent reliability per input.
    header : str, optional
        Comment lines written at the top (e.g. how the rule base was made).

    Returns
    -------
    str

    Raises
    ------
    RuleBaseError
        For a rule base the format cannot express: not two inputs, a rule
        repeated, antecedent reliabilities that differ between
        the terms of one input.
    """
    rb = rule_base
    if len(rb.inputs) != 2:
        raise RuleBaseError(f"{rb.source}: a rule file has two inputs, "
                            f"this rule base {len(rb.inputs)}")
    col, row = rb.inputs
    cells = {}
    for i, (a, b) in enumerate(np.asarray(rb.antecedents)):
        if (int(b), int(a)) in cells:
            raise RuleBaseError(f"{rb.source}: rule ({col.name}="
                                f"{col.term_names[a]}, {row.name}="
                                f"{row.term_names[b]}) appears twice")
        cells[int(b), int(a)] = i
    # a sparse rule base writes its absent cells as "-" under
    # missing = "allow" (docs/method.md §2, "Rule files")
    sparse = len(cells) != col.n_terms * row.n_terms
    lines = [f"# {line}" for line in (header or "").splitlines()]
    lines += ["[meta]", f"name = {_str(rb.name)}", "", "[reliability]"]
    lines += [f"{k} = {_tri(v)}" for k, v in rb.reliability.items()]
    ante_rel = np.asarray(rb.antecedent_reliability, dtype=object)
    for j, var in enumerate(rb.inputs):
        rels = set(ante_rel[:, j].tolist())
        if len(rels) != 1:
            raise RuleBaseError(f"{rb.source}: input {var.name!r} has "
                                f"antecedent reliabilities {sorted(rels)}; "
                                "a rule file gives one per input")
        lines += ["", f"[inputs.{var.name}]"]
        if var.description:
            lines.append(f"description = {_str(var.description)}")
        lines += [f"unit = {_str(var.unit)}", f"reliability = "
                  f"{_str(rels.pop())}"]
        width = max(map(len, var.term_names))
        block = []
        singles = _terms(block, f"inputs.{var.name}", var.term_names,
                         var.triangles, width)
        if singles:
            lines.append("singletons = [" + ", ".join(map(_str, singles))
                         + "]")
        lines += block
    for out in rb.outputs:
        k = out.scale if out.scale_name is not None else 1.0
        lines += ["", f"[outputs.{out.name}]"]
        if out.description:
            lines.append(f"description = {_str(out.description)}")
        lines.append(f"unit = {_str(out.unit)}")
        if out.scale_name is not None:
            lines.append(f"scale = {_str(out.scale_name)}")
        lines.append(f"bound = [{_num(out.bound[0] / k)}, "
                     f"{_num(out.bound[1] / k)}]")
        values = out.triangles / k
        lo, hi = out.bound
        if np.any((gmir(out.triangles) < lo) | (gmir(out.triangles) > hi)):
            lines.append("clip = true")
        block = []
        singles = _terms(block, f"outputs.{out.name}", out.term_names,
                         values, max(map(len, out.term_names)))
        if singles:
            lines.append("singletons = [" + ", ".join(map(_str, singles))
                         + "]")
        lines += block
    cons = np.asarray(rb.consequents)
    cons_rel = np.asarray(rb.consequent_reliability, dtype=object)
    default = Counter(cons_rel.ravel().tolist()).most_common(1)[0][0]
    table, width = [], 0
    for b in range(row.n_terms):
        cells_b = []
        for a in range(col.n_terms):
            i = cells.get((b, a))
            if i is None:
                cells_b.append(MISSING_CELL)
                continue
            parts = []
            for j, out in enumerate(rb.outputs):
                term = out.term_names[cons[i, j]]
                rel = cons_rel[i, j]
                parts.append(term if rel == default else f"{term}:{rel}")
            cells_b.append(",".join(parts))
        width = max([width] + list(map(len, cells_b)))
        table.append((row.term_names[b], cells_b))
    label_w = max(map(len, row.term_names))
    lines += ["", "[rules]", f"rows = {_str(row.name)}",
              f"columns = {_str(col.name)}",
              "outputs = [" + ", ".join(_str(o.name) for o in rb.outputs)
              + "]", f"consequent_reliability = {_str(default)}"]
    if sparse:
        lines.append('missing = "allow"')
    lines += ['table = """',
              " " * (label_w + 3) + "  ".join(
                  f"{t:<{width}}" for t in col.term_names).rstrip()]
    for label, cells_b in table:
        lines.append(f"{label:<{label_w}} |  " + "  ".join(
            f"{c:<{width}}" for c in cells_b).rstrip())
    lines += ['"""', ""]
    return "\n".join(lines)


def write_rule_base(rule_base, path, *, header=None):
    """Write :func:`rule_base_toml` to `path`; returns the Path."""
    path = Path(path)
    path.write_text(rule_base_toml(rule_base, header=header),
                    encoding="utf-8")
    return path
