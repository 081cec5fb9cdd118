"""Reading and writing MATLAB ``.fis`` files (type-1 Mamdani and Sugeno).

The format (MATLAB's ``readfis``/``writeFIS``, version 2.0): INI-like
sections ``[System]``, ``[Input1]`` ... ``[InputM]``, ``[Output1]`` ...,
``[Rules]``; ``Key=value`` lines with quoted strings (``Name='tipper'``),
vectors (``Range=[0 10]``) and MF lines ``MF1='poor':'gaussmf',[1.5 0]``;
rule lines ``1 1, 1 (1) : 2`` (antecedent MF indices, consequent MF
indices, weight, connective 1 = AND, 2 = OR); ``%`` starts a comment line.
Anything else — an unknown key, a missing one, a malformed line, an
unsupported membership function or method, the interval type-2 types — is
refused with a :class:`~.fis_model.FisError` naming the file and the line.
The writer is :mod:`.fis_write`.

>>> from zfl_analysis.fuzzy.fis_write import format_fis
>>> fis = parse_fis(format_fis(parse_fis(_EXAMPLE)))
>>> fis.name, fis.input_names, fis.rules[0].antecedent
('one', ('x',), (1,))
"""
from pathlib import Path
import re

from .fis_model import (FIS, MF_PARAMETERS, SUGENO_OUTPUTS, SYSTEM_METHODS,
                        FisError, FisMF, FisRule, FisVariable)

__all__ = ["read_fis", "parse_fis"]

#: Largest .fis file read, bytes (a FIS of a few thousand rules).
MAX_FIS_BYTES = 1 << 20
#: Largest counts accepted (sanity bounds far above any toolbox example).
MAX_COUNTS = {"NumInputs": 64, "NumOutputs": 64, "NumRules": 100_000,
              "NumMFs": 1000}
_SYSTEM_KEYS = ("Name", "Type", "Version", "NumInputs", "NumOutputs",
                "NumRules", "AndMethod", "OrMethod", "ImpMethod", "AggMethod",
                "DefuzzMethod")
_VAR_KEYS = ("Name", "Range", "NumMFs")
_TYPES = ("mamdani", "sugeno")
_TYPE2 = ("mamdanitype2", "sugenotype2")
_SECTION = re.compile(r"^\[(System|Input(\d+)|Output(\d+)|Rules)\]$")
_MF = re.compile(r"^MF(\d+)\s*=\s*'([^']*)'\s*:\s*'([^']*)'\s*,\s*\[([^\]]*)\]$")
_RULE = re.compile(r"^([-\d.\s]+),([-\d.\s]+)\(([^)]*)\)\s*:\s*([\d.]+)$")

_EXAMPLE = """[System]
Name='one'
Type='sugeno'
NumInputs=1
NumOutputs=1
NumRules=1
AndMethod='prod'
OrMethod='max'
ImpMethod='prod'
AggMethod='sum'
DefuzzMethod='wtaver'

[Input1]
Name='x'
Range=[0 1]
NumMFs=1
MF1='a':'trimf',[0 0 1]

[Output1]
Name='y'
Range=[0 1]
NumMFs=1
MF1='c':'constant',[0.5]

[Rules]
1, 1 (1) : 1
"""


class _Reader:
    def __init__(self, source):
        self.source = source

    def fail(self, line_no, message):
        where = f"{self.source}, line {line_no}" if line_no else self.source
        raise FisError(f"{where}: {message}")

    def number(self, text, line_no, what):
        try:
            value = float(text)
        except ValueError:
            self.fail(line_no, f"{what}: {text!r} is not a number")
        if value != value or value in (float("inf"), float("-inf")):
            self.fail(line_no, f"{what}: {text!r} is not finite")
        return value

    def vector(self, text, line_no, what):
        body = text.strip()
        if not (body.startswith("[") and body.endswith("]")):
            self.fail(line_no, f"{what}: expected a vector [a b ...], got "
                               f"{text!r}")
        return tuple(self.number(t, line_no, what)
                     for t in body[1:-1].replace(",", " ").split())

    def string(self, text, line_no, what):
        text = text.strip()
        if len(text) < 2 or text[0] != "'" or text[-1] != "'":
            self.fail(line_no, f"{what}: expected a quoted string 'text', "
                               f"got {text!r}")
        return text[1:-1]

    def integer(self, text, line_no, what, low=0, high=None):
        value = self.number(text, line_no, what)
        if value != int(value) or value < low or (high is not None
                                                  and value > high):
            self.fail(line_no, f"{what}: expected an integer in [{low}, "
                               f"{high}], got {text!r}")
        return int(value)


def _sections(rd, text):
    """``[(name, header line, [(line_no, line), ...]), ...]``."""
    sections, current = [], None
    for line_no, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith("%") or line.startswith("#"):
            continue
        if line.startswith("["):
            if _SECTION.match(line) is None:
                if current is not None and current[0] == "Rules":
                    current[2].append((line_no, line))
                    continue
                rd.fail(line_no, f"unknown section {line!r}; a .fis file has "
                                 "[System], [Input<k>], [Output<k>], [Rules]")
            if any(s[0] == line[1:-1] for s in sections):
                rd.fail(line_no, f"section {line} appears twice")
            current = (line[1:-1], line_no, [])
            sections.append(current)
        elif current is None:
            rd.fail(line_no, f"{line!r} before the first section [System]")
        else:
            current[2].append((line_no, line))
    return sections


def _keys(rd, section, lines, allowed, mf_ok):
    values, mfs = {}, []
    for line_no, line in lines:
        if mf_ok and line.startswith("MF"):
            m = _MF.match(line)
            if m is None:
                rd.fail(line_no, f"[{section}]: malformed membership function"
                                 f" {line!r}; expected MF<k>='name':'type',"
                                 "[params]")
            mfs.append((line_no, m))
            continue
        key, sep, value = line.partition("=")
        key = key.strip()
        if not sep:
            rd.fail(line_no, f"[{section}]: malformed line {line!r}; expected"
                             " Key=value")
        if key not in allowed:
            rd.fail(line_no, f"[{section}]: unknown key {key!r}; known: "
                             + ", ".join(allowed))
        if key in values:
            rd.fail(line_no, f"[{section}]: key {key!r} appears twice")
        values[key] = (line_no, value.strip())
    return values, mfs


def _system(rd, header, lines):
    values, _ = _keys(rd, "System", lines, _SYSTEM_KEYS, False)
    missing = [k for k in _SYSTEM_KEYS if k not in values and k != "Version"]
    if missing:
        rd.fail(header, f"[System] lacks {', '.join(missing)}")
    line_no, text = values["Type"]
    kind = rd.string(text, line_no, "Type")
    if kind in _TYPE2:
        rd.fail(line_no, f"Type={kind!r}: interval type-2 .fis files are not "
                         "supported yet (type-1 'mamdani' and 'sugeno' are)")
    if kind not in _TYPES:
        rd.fail(line_no, f"Type={kind!r}: unknown FIS type; supported: "
                         + ", ".join(_TYPES))
    methods = {}
    for key, allowed in SYSTEM_METHODS.items():
        line_no, text = values[key]
        value = rd.string(text, line_no, key)
        allowed = allowed[kind] if isinstance(allowed, dict) else allowed
        if value not in allowed:
            rd.fail(line_no, f"{key}={value!r} is not supported for a {kind} "
                             f"FIS; supported: {', '.join(allowed)}")
        methods[key] = value
    counts = {k: rd.integer(values[k][1], values[k][0], k, low=0 if k ==
                            "NumRules" else 1, high=MAX_COUNTS[k])
              for k in ("NumInputs", "NumOutputs", "NumRules")}
    version = values["Version"][1].strip("'") if "Version" in values else "2.0"
    name = rd.string(values["Name"][1], values["Name"][0], "Name")
    return name, kind, version, methods, counts


def _variable(rd, label, header, lines, kind, output, n_inputs):
    values, mfs = _keys(rd, label, lines, _VAR_KEYS, True)
    missing = [k for k in _VAR_KEYS if k not in values]
    if missing:
        rd.fail(header, f"[{label}] lacks {', '.join(missing)}")
    name = rd.string(values["Name"][1], values["Name"][0], f"[{label}] Name")
    line_no, text = values["Range"]
    rng = rd.vector(text, line_no, f"[{label}] Range")
    if len(rng) != 2 or not rng[0] < rng[1]:
        rd.fail(line_no, f"[{label}] Range must be [low high] with low < "
                         f"high, got {text}")
    n_mfs = rd.integer(values["NumMFs"][1], values["NumMFs"][0],
                       f"[{label}] NumMFs", low=1, high=MAX_COUNTS["NumMFs"])
    if len(mfs) != n_mfs:
        rd.fail(header, f"[{label}] declares NumMFs={n_mfs} but lists "
                        f"{len(mfs)} MF lines")
    out = []
    for k, (line_no, m) in enumerate(mfs, start=1):
        index, term, mf_type, params = m.groups()
        if int(index) != k:
            rd.fail(line_no, f"[{label}]: expected MF{k}, got MF{index}")
        numbers = tuple(rd.number(t, line_no, f"[{label}] MF{k}")
                        for t in params.replace(",", " ").split())
        sugeno_out = output and kind == "sugeno"
        if sugeno_out:
            want = {"constant": 1, "linear": n_inputs + 1}.get(mf_type)
            if want is None:
                rd.fail(line_no, f"[{label}] MF{k} {term!r}: a Sugeno output"
                                 " is one of " + ", ".join(SUGENO_OUTPUTS)
                                 + f", got {mf_type!r}")
        else:
            if mf_type not in MF_PARAMETERS:
                rd.fail(line_no, f"[{label}] MF{k} {term!r}: membership "
                                 f"function {mf_type!r} is not supported; "
                                 "supported: " + ", ".join(MF_PARAMETERS))
            want = MF_PARAMETERS[mf_type][0]
        if len(numbers) != want:
            rd.fail(line_no, f"[{label}] MF{k} {term!r}: {mf_type} takes "
                             f"{want} parameters, got {len(numbers)}")
        _check_mf(rd, line_no, label, k, term, mf_type, numbers)
        out.append(FisMF(term, mf_type, numbers))
    names = [mf.name for mf in out]
    if len(set(names)) != len(names):
        rd.fail(header, f"[{label}] has duplicate MF names {names}")
    return FisVariable(name, rng, tuple(out))


def _check_mf(rd, line_no, label, k, term, mf_type, p):
    bad = None
    if mf_type == "trimf" and not p[0] <= p[1] <= p[2]:
        bad = "needs a <= b <= c"
    elif mf_type == "trapmf" and not p[0] <= p[1] <= p[2] <= p[3]:
        bad = "needs a <= b <= c <= d"
    elif mf_type in ("gaussmf",) and not p[0] > 0:
        bad = "needs sigma > 0"
    elif mf_type == "gauss2mf" and not (p[0] > 0 and p[2] > 0):
        bad = "needs sigma1, sigma2 > 0"
    elif mf_type == "gbellmf" and not p[0] != 0:
        bad = "needs a != 0"
    if bad:
        rd.fail(line_no, f"[{label}] MF{k} {term!r}: {mf_type} {list(p)} "
                         f"{bad}")


def _rules(rd, lines, inputs, outputs, kind):
    rules = []
    for line_no, line in lines:
        m = _RULE.match(line)
        if m is None:
            rd.fail(line_no, f"[Rules]: malformed rule {line!r}; expected "
                             "'<input MFs>, <output MFs> (<weight>) : "
                             "<1 AND | 2 OR>'")
        ante_t, cons_t, weight_t, conn_t = m.groups()
        ante = [rd.number(t, line_no, "rule antecedent") for t in ante_t.split()]
        cons = [rd.number(t, line_no, "rule consequent") for t in cons_t.split()]
        for values, variables, what in ((ante, inputs, "input"),
                                        (cons, outputs, "output")):
            if len(values) != len(variables):
                rd.fail(line_no, f"[Rules]: {len(values)} {what} indices, "
                                 f"the FIS has {len(variables)} {what}s")
            for v, var in zip(values, variables):
                if v != int(v) or abs(v) > len(var.mfs):
                    rd.fail(line_no, f"[Rules]: {what} {var.name!r} has MFs "
                                     f"1..{len(var.mfs)}, got {v:g}")
        if kind == "sugeno" and any(c < 0 for c in cons):
            rd.fail(line_no, "[Rules]: a negated (NOT) consequent is not "
                             "defined for a Sugeno FIS")
        if all(a == 0 for a in ante):
            rd.fail(line_no, "[Rules]: a rule needs at least one antecedent")
        weight = rd.number(weight_t, line_no, "rule weight")
        if not 0.0 <= weight <= 1.0:
            rd.fail(line_no, f"[Rules]: weight must be in [0, 1], got "
                             f"{weight_t.strip()}")
        conn = rd.number(conn_t, line_no, "rule connective")
        if conn not in (1.0, 2.0):
            rd.fail(line_no, f"[Rules]: connective must be 1 (AND) or 2 (OR),"
                             f" got {conn_t}")
        rules.append(FisRule(tuple(int(a) for a in ante),
                             tuple(int(c) for c in cons), weight, int(conn)))
    return tuple(rules)


def parse_fis(text, source="<text>"):
    """Parse the text of a ``.fis`` file.

    Parameters
    ----------
    text : str
    source : str, optional
        Named in error messages (a path).

    Returns
    -------
    FIS

    Raises
    ------
    FisError
        Naming `source` and the line, for anything malformed or not
        supported (see the module docstring).
    """
    rd = _Reader(source)
    sections = _sections(rd, text)
    by_name = {s[0]: s for s in sections}
    if "System" not in by_name:
        rd.fail(None, "no [System] section")
    name, kind, version, methods, counts = _system(rd, *by_name["System"][1:])
    variables = {}
    for prefix, key in (("Input", "NumInputs"), ("Output", "NumOutputs")):
        found = [s[0] for s in sections if s[0].startswith(prefix)]
        want = [f"{prefix}{k}" for k in range(1, counts[key] + 1)]
        if sorted(found) != sorted(want):
            rd.fail(by_name["System"][1], f"{key}={counts[key]} but the file "
                    f"has sections {[f'[{n}]' for n in found]}")
        variables[prefix] = [
            _variable(rd, f"{prefix}{k}", *by_name[f"{prefix}{k}"][1:], kind,
                      prefix == "Output", counts["NumInputs"])
            for k in range(1, counts[key] + 1)]
    if "Rules" not in by_name:
        rd.fail(None, "no [Rules] section")
    rules = _rules(rd, by_name["Rules"][2], variables["Input"],
                   variables["Output"], kind)
    if len(rules) != counts["NumRules"]:
        rd.fail(by_name["Rules"][1], f"NumRules={counts['NumRules']} but "
                                     f"[Rules] lists {len(rules)} rules")
    return FIS(name, kind, tuple(variables["Input"]),
               tuple(variables["Output"]), rules, methods, source, version)


def read_fis(path):
    """Read a MATLAB ``.fis`` file (type-1 Mamdani or Sugeno).

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    FIS
        Evaluate it with :class:`~.fis_engine.FisInference`, or build a
        map in signal units with :meth:`zfl_analysis.FuzzyMap.from_fis`.

    Raises
    ------
    FisError
        For a file that is malformed or uses what is not supported,
        naming the file and the line; OSError if it cannot be read.

    Examples
    --------
    >>> fis = read_fis("tests/data/fis/tipper.fis")     # doctest: +SKIP
    >>> fis.type, fis.methods["DefuzzMethod"]           # doctest: +SKIP
    ('mamdani', 'centroid')
    """
    path = Path(path)
    size = path.stat().st_size
    if size > MAX_FIS_BYTES:
        raise FisError(f"{path}: {size} bytes, more than the {MAX_FIS_BYTES}"
                       " a .fis file may have")
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise FisError(f"{path}: not UTF-8 text ({exc.reason} at byte "
                       f"{exc.start})") from None
    return parse_fis(text, str(path))
