"""Mutated copies of the shipped rule files: a valid file or one clear error.

Hypothesis applies one to three mutations to the bytes of a shipped file —
a line deleted or duplicated, a value swapped for one of another type, a
key or table renamed (a typo or another known name), a number replaced or
scaled, a rule cell changed, random bytes inserted or overwritten, the
file truncated — and loads the result.  The outcome must be either

* a :class:`RuleBaseError` whose one-line message contains the file name,
  or
* a file that loads, builds every engine and evaluates to finite commands
  inside the output bounds at a few points.  For the type-1 and type-2
  maps the commands are averages of the rules' consequent values, which
  the loader keeps inside the bound, so they are inside it even before the
  map's final clip (unless the mutated file says ``clip``).

Any other exception fails the test.  The example count is modest and the
search derandomised, so the suite stays fast and repeatable.
"""
import math
import re

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from zfl_analysis.fuzzy import RuleBaseError, load_mamdani, load_rule_base
from zfl_analysis.maps import FUZZY_MAPS, fuzzy_map

from _rulefiles import shipped_mamdani_text, shipped_text

SETTINGS = settings(max_examples=150, deadline=None, derandomize=True,
                    database=None,
                    suppress_health_check=[HealthCheck.too_slow])
#: Observations (D [m], phi_e [rad]): inside, on the edges of and outside
#: the universes.
POINTS = [(0.0, 0.0), (0.03, 0.05), (0.3, -1.0), (0.7, 0.3), (1.5, 2.0),
          (2.5, math.pi), (7.0, -math.pi)]
#: Rule-base units per signal unit (rad, m), by the unit an input declares.
TO_UNIT = {"deg": 180.0 / math.pi, "rad": 1.0, "m": 1.0, "": 1.0}

VALUES = [b'"abc"', b'""', b"0", b"-1", b"7", b"1.5", b"-0.3", b"1e300",
          b"nan", b"inf", b"true", b"false", b"[]", b"[1]", b"[1, 2]",
          b"[0.5, 0.25]", b"[0, 1, 2]", b"[3, 2, 1]", b"[0, 0, 0]",
          b"[0.2, 0.2, 0.2]", b"[-0.3, 0.0, 0.3]", b'["a", "b", "c"]',
          b'["phi_e"]', b"{}", b"{ a = 1 }", b"1979-05-27", b"[[1]]",
          b'"U"', b'"S"', b'"omega_max"', b'"deg"', b'"rad"', b'"D"',
          b'"phi_e"', b'["v", "omega"]']
NAMES = [b"scale", b"bound", b"terms", b"unit", b"clip", b"rows", b"U", b"D",
         b"x", b"tables", b"universe", b"grid_points"]
NUMBERS = [b"0", b"0.0", b"0.05", b"-1", b"1", b"2.5", b"180", b"-180",
           b"1e-9", b"0.5", b"1.25", b"5", b"-5", b"0.85", b"3"]
FACTORS = [0.5, 0.9, 0.99, 1.01, 1.1, 2.0]
CELLS = [b"O,N", b"F,P", b"SL,O:A", b"X,N", b"O", b"O,N:S", b"F:A,SP:S",
         b"S", b"B", b"2", b"5", b"O,N,O", b"|"]

KEY = re.compile(rb"^(\s*)([A-Za-z0-9_\"'.\- ]+?)(\s*=)")
HEADER = re.compile(rb"^(\s*\[+)([^\]]*?)([A-Za-z0-9_]+)(\]+)")
NUMBER = re.compile(rb"-?\d+(\.\d+)?(e-?\d+)?")
CELL = re.compile(rb"[A-Za-z0-9]+(,[A-Za-z0-9:]+)?(:[A-Za-z]+)?")


def _pick(items, k):
    return items[k % len(items)] if items else None


def _typo(name, k):
    """A one-character typo of `name`: dropped, doubled or swapped."""
    i = k % max(len(name), 1)
    kind = k // max(len(name), 1) % 3
    if kind == 0 or len(name) < 2:
        return name[:i] + name[i + 1:] or b"x"
    if kind == 1:
        return name[:i] + name[i:i + 1] * 2 + name[i + 1:]
    j = min(i + 1, len(name) - 1)
    b = bytearray(name)
    b[i], b[j] = b[j], b[i]
    return bytes(b)


def mutate(data, op, a, b, blob):
    """Apply one mutation `op` with integer parameters `a`, `b`."""
    lines = data.split(b"\n")
    code = [i for i, ln in enumerate(lines)
            if ln.strip() and not ln.lstrip().startswith(b"#")]
    keyed = [i for i in code if KEY.match(lines[i])]
    headers = [i for i in code if HEADER.match(lines[i])]
    if op == "delete_line" and code:
        del lines[_pick(code, a)]
    elif op == "duplicate_line" and code:
        i = _pick(code, a)
        lines.insert(i, lines[i])
    elif op == "swap_value" and keyed:
        i = _pick(keyed, a)
        m = KEY.match(lines[i])
        lines[i] = lines[i][:m.end()] + b" " + _pick(VALUES, b)
    elif op == "rename_key" and keyed + headers:
        i = _pick(keyed + headers, a)
        m = KEY.match(lines[i])
        if m:
            new = _typo(m.group(2), b) if b % 2 else _pick(NAMES, b // 2)
            lines[i] = m.group(1) + new + lines[i][m.start(3):]
        else:
            m = HEADER.match(lines[i])
            new = _typo(m.group(3), b) if b % 2 else _pick(NAMES, b // 2)
            lines[i] = (lines[i][:m.start(3)] + new + lines[i][m.end(3):])
    elif op == "number":
        hits = [(i, m) for i in code for m in NUMBER.finditer(lines[i])]
        if hits:
            i, m = _pick(hits, a)
            lines[i] = (lines[i][:m.start()] + _pick(NUMBERS, b)
                        + lines[i][m.end():])
    elif op == "nudge":                  # a number scaled: often still valid
        hits = [(i, m) for i in code for m in NUMBER.finditer(lines[i])]
        if hits:
            i, m = _pick(hits, a)
            value = float(m.group()) * _pick(FACTORS, b)
            lines[i] = (lines[i][:m.start()] + repr(value).encode()
                        + lines[i][m.end():])
    elif op == "cell":
        rows = [i for i in code if re.match(rb"^\s*[A-Za-z0-9]+\s*[|:]",
                                            lines[i])]
        hits = [(i, m) for i in rows
                for m in CELL.finditer(lines[i], lines[i].find(b"|") + 1
                                       if b"|" in lines[i]
                                       else lines[i].find(b":") + 1)]
        if hits:
            i, m = _pick(hits, a)
            lines[i] = (lines[i][:m.start()] + _pick(CELLS, b)
                        + lines[i][m.end():])
    else:
        pos = a % (len(data) + 1)
        if op == "insert_bytes":
            return data[:pos] + blob + data[pos:]
        if op == "replace_bytes":
            return data[:pos] + blob + data[pos + len(blob):]
        if op == "truncate":
            return data[:pos]
    return b"\n".join(lines)


OPS = ["delete_line", "duplicate_line", "swap_value", "rename_key",
       "number", "nudge", "cell", "insert_bytes", "replace_bytes",
       "truncate"]
#: The edits a user makes; a file mutated by these alone often still loads.
EDITS = ["delete_line", "number", "nudge", "cell"]


def mutation_lists(ops, max_size):
    return st.lists(
        st.tuples(st.sampled_from(ops), st.integers(0, 10 ** 6),
                  st.integers(0, 10 ** 6), st.binary(min_size=1, max_size=8)),
        min_size=1, max_size=max_size)


mutations = mutation_lists(OPS, 3)


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    return tmp_path_factory.mktemp("fuzz")


def _write(workdir, name, original, muts):
    data = original
    for op, a, b, blob in muts:
        data = mutate(data, op, a, b, blob)
    path = workdir / name
    path.write_bytes(data)
    return path, data


def _refused(exc, path):
    msg = str(exc)
    assert str(path) in msg, msg
    assert "\n" not in msg, msg


@SETTINGS
@given(muts=mutations)
def test_mutated_rule_file_loads_and_evaluates_or_is_refused(workdir, muts):
    _check_rule_file(workdir, muts)


@settings(SETTINGS, max_examples=60)
@given(muts=mutation_lists(EDITS, 4))
def test_edited_rule_file_loads_and_evaluates_or_is_refused(workdir, muts):
    """Numbers, cells and lines changed: about a fifth of these files load,
    so the evaluation half of the property is exercised too."""
    _check_rule_file(workdir, muts)


def _check_rule_file(workdir, muts):
    path, data = _write(workdir, "mutated_rules.toml",
                        shipped_text().encode("utf-8"), muts)
    try:
        rb = load_rule_base(path, scales={"omega_max": 6.0})
    except RuleBaseError as exc:
        _refused(exc, path)
        return
    X = np.array(POINTS)
    Xr = X * np.array([TO_UNIT[v.unit] for v in rb.inputs])
    for name in FUZZY_MAPS:
        fmap = fuzzy_map(name, rule_base=path)
        lo, hi = fmap.bounds[:, 0], fmap.bounds[:, 1]
        Y = fmap(X)
        assert np.all(np.isfinite(Y)) and np.all((lo <= Y) & (Y <= hi)), Y
        for x in POINTS[:4]:
            y = np.array(fmap.evaluate(*x))
            assert np.all(np.isfinite(y)) and np.all((lo <= y) & (y <= hi))
        if name != "zfl" and b"clip" not in data:
            raw = np.asarray(fmap.engine(Xr))
            tol = 1e-9 * np.maximum(1.0, hi - lo)
            assert np.all((lo - tol <= raw) & (raw <= hi + tol)), raw


@settings(SETTINGS, max_examples=100)
@given(muts=mutations)
def test_mutated_mamdani_file_loads_and_evaluates_or_is_refused(workdir,
                                                               muts):
    path, _ = _write(workdir, "mutated_tables.toml",
                     shipped_mamdani_text().encode("utf-8"), muts)
    try:
        eng = load_mamdani(path)
    except RuleBaseError as exc:
        _refused(exc, path)
        return
    # every point between an input's first and last cores must fire
    spans = [(t[:, 1].min(), t[:, 1].max()) for t in eng.input_tri]
    grid = [np.linspace(lo, hi, 5) for lo, hi in spans]
    X = np.array([(a, b) for a in grid[0] for b in grid[1]])
    lo = np.array([u[0] for u in eng.universes])
    hi = np.array([u[1] for u in eng.universes])
    for method in ("exact", "grid"):
        Y = eng(X, defuzzification=method)
        assert np.all(np.isfinite(Y)), Y
        assert np.all((lo - 1e-9 <= Y) & (Y <= hi + 1e-9)), Y
    y = np.array(eng.evaluate_one([float(v) for v in X[7]]))
    assert np.all(np.isfinite(y)) and np.all((lo - 1e-9 <= y) & (y <= hi + 1e-9))
