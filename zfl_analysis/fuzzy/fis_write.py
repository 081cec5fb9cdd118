"""Writing :class:`~.fis_model.FIS` data as MATLAB ``.fis`` text.

The format is the one :mod:`.fis_file` reads; numbers are written with
``repr``, so a file reads back bit-identical.

>>> from zfl_analysis.fuzzy.fis_file import parse_fis, _EXAMPLE
>>> text = format_fis(parse_fis(_EXAMPLE))
>>> format_fis(parse_fis(text)) == text
True
"""
from pathlib import Path

from .fis_model import SYSTEM_METHODS, FisError

__all__ = ["format_fis", "write_fis_text"]


def _num(x):
    return repr(float(x)) if x != int(x) or abs(x) >= 1e15 else str(int(x))


def format_fis(fis):
    """The ``.fis`` text of a :class:`FIS` (numbers written exactly:
    ``repr`` of each float, so a read-back is bit-identical)."""
    lines = ["[System]", f"Name='{fis.name}'", f"Type='{fis.type}'",
             f"Version={fis.version}", f"NumInputs={len(fis.inputs)}",
             f"NumOutputs={len(fis.outputs)}", f"NumRules={len(fis.rules)}"]
    lines += [f"{k}='{fis.methods[k]}'" for k in SYSTEM_METHODS]
    for prefix, variables in (("Input", fis.inputs), ("Output", fis.outputs)):
        for k, var in enumerate(variables, start=1):
            lines += ["", f"[{prefix}{k}]", f"Name='{var.name}'",
                      f"Range=[{_num(var.range[0])} {_num(var.range[1])}]",
                      f"NumMFs={len(var.mfs)}"]
            lines += [f"MF{i}='{mf.name}':'{mf.kind}',["
                      + " ".join(_num(p) for p in mf.params) + "]"
                      for i, mf in enumerate(var.mfs, start=1)]
    lines += ["", "[Rules]"]
    lines += [" ".join(str(a) for a in r.antecedent) + ", "
              + " ".join(str(c) for c in r.consequent)
              + f" ({_num(r.weight)}) : {r.connective}" for r in fis.rules]
    return "\n".join(lines) + "\n"


def write_fis_text(fis, path):
    """Write `fis` to `path` as a ``.fis`` file; returns the Path."""
    for var in fis.inputs + fis.outputs:
        for text in (var.name,) + var.term_names:
            if "'" in text or "\n" in text:
                raise FisError(f"{fis.source}: name {text!r} cannot be "
                               "written to a .fis file (a quote or newline)")
    path = Path(path)
    path.write_text(format_fis(fis), encoding="utf-8")
    return path
