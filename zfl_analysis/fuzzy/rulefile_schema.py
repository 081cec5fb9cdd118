"""Type-checking rule files (TOML) and their limits, shared by both loaders.

:func:`load_rule_base` (:mod:`.rulefile`) and :func:`load_mamdani`
(:mod:`.mamdani_file`) read their files with
:func:`.rulefile_source.read_source` and check every value with a
:class:`Checker`.  Every problem is one
:class:`~.rules.RuleBaseError` whose message starts ``"<file>, line <n>:"``
(the line is left out only when the problem has none: a missing table, a
file too large or unreadable) and names the key or field.

Limits
------
A rule file is refused, before it is parsed, if it is larger than
:data:`MAX_FILE_BYTES` (256 KiB; the shipped files are about 6 KiB) or
has a key of more than :data:`MAX_KEY_PARTS` (8) dotted parts.
After parsing, a variable may have at most :data:`MAX_TERMS` (64) terms,
a Mamdani output at most :data:`MAX_MAMDANI_OUTPUT_TERMS` (9), a table at
most :data:`MAX_RULES` (1024) rules, a file at most :data:`MAX_OUTPUTS`
(8) outputs and :data:`MAX_RELIABILITIES` (32) reliability terms, and a
vertex ``|a| <=`` :data:`MAX_ABS` (1e12).  The engines' set-up memory
grows with the square of the number of terms of a variable (Z-FL's
distance tables) or of a Mamdani output (its centroid breakpoints), and
their batch memory with the number of rules; the limits on terms and
rules bound both (``docs/method.md``, "Rule files").
"""
import difflib
import re

import numpy as np

from .rules import RuleBaseError
from .sets import membership

__all__ = ["MAX_FILE_BYTES", "MAX_TERMS", "MAX_MAMDANI_OUTPUT_TERMS",
           "MAX_RULES", "MAX_OUTPUTS", "MAX_RELIABILITIES", "MAX_ABS",
           "MIN_CORE_GAP", "MAX_GRID_POINTS", "MAX_KEY_PARTS", "Checker",
           "show", "dotted", "display_path",
           "uncovered_point"]

#: Largest rule file read, in bytes (checked before parsing).
MAX_FILE_BYTES = 256 * 1024
#: Most terms of one input or output variable.
MAX_TERMS = 64
#: Most terms of one Mamdani output (its exact centroid is cubic in them).
MAX_MAMDANI_OUTPUT_TERMS = 9
#: Most rules of one table (the product of the two inputs' term counts).
MAX_RULES = 1024
#: Most output variables of one file.
MAX_OUTPUTS = 8
#: Most reliability terms of one file.
MAX_RELIABILITIES = 32
#: Largest magnitude of a vertex, bound or universe end.
MAX_ABS = 1e12
#: Smallest gap between consecutive input cores, as a fraction of the span
#: of the cores (finer terms cannot be told apart in double precision).
MIN_CORE_GAP = 1e-9
#: Most dotted parts of one key or table name (``inputs.D.terms.VN`` has
#: 4); checked before parsing, since the TOML parser's time is quadratic in
#: them.
MAX_KEY_PARTS = 8
#: Most points of a Mamdani output's discrete-centroid grid.
MAX_GRID_POINTS = 2001
#: Names of variables, terms and reliabilities: word characters, then word
#: characters, ``.``, ``+`` or ``-`` (no spaces, ``,``, ``:``, ``|``, ``#``,
#: which the rule tables use as separators).
NAME_RE = re.compile(r"\w[\w.+\-]*")
MAX_NAME_LENGTH = 40


def display_path(path):
    """`path` as messages show it: as is, or quoted if it has a newline or
    another non-printable character (a message is one line)."""
    text = str(path)
    return text if text.isprintable() else repr(text)


def show(value, width=60):
    """``repr(value)`` on one line, shortened to about `width` characters."""
    try:
        text = repr(value)
    except ValueError:                  # an integer of > 4300 digits
        text = f"<an integer of {int(value.bit_length() * 0.30103)} digits>"
    return text if len(text) <= width else text[:width - 4] + " ..."


def _kind(value):
    """The TOML type of a parsed value, for messages."""
    if isinstance(value, bool):
        return "a boolean"
    for cls, name in ((str, "a string"), (int, "an integer"),
                      (float, "a float"), (list, "an array"),
                      (dict, "a table")):
        if isinstance(value, cls):
            return name
    return "a date/time"


# ------------------------------------------------------------ checking
def dotted(keys):
    """A key path as TOML writes it: ``inputs.D.terms.VN``."""
    return ".".join(str(k) for k in keys)


class Checker:
    """Type checks of the values of one parsed file
    (:class:`~.rulefile_source.Source`), failing with lines.

    Every method takes the key path ``keys`` (a tuple) of the value it
    checks, so the error can name the key and its line.
    """

    def __init__(self, source):
        self.path, self.loc = display_path(source.path), source.locator

    def fail(self, keys, what, line=None):
        """Raise the RuleBaseError ``"<file>, line <n>: <what>"``."""
        if line is None and keys is not None:
            line = self.loc.line(keys)
        at = f"{self.path}, line {line}" if line else self.path
        raise RuleBaseError(f"{at}: {what}")

    def table(self, value, keys, allowed=None, required=(), what=None):
        """`value` if it is a table with only `allowed` keys and every
        `required` one (``allowed=None``: any key)."""
        what = what or (f"[{dotted(keys)}]" if keys else "the file")
        if not isinstance(value, dict):
            self.fail(keys, f"{what} must be a table, got {_kind(value)} "
                            f"{show(value)}")
        if allowed is not None:
            for key, item in value.items():
                if key not in allowed:
                    self.unknown(keys, key, item, allowed)
        for key in required:
            if key not in value:
                self.fail(keys, f"{what}: missing key {key!r}" if keys
                          else f"missing table [{key}]")
        return value

    def unknown(self, keys, key, item, allowed):
        """Fail for an unknown `key`, suggesting the closest allowed one."""
        kind = "table" if isinstance(item, dict) else "key"
        name = (f"[{dotted(keys + (key,))}]" if kind == "table"
                else repr(key))
        if len(name) > 80:
            name = name[:76] + " ..."
        close = difflib.get_close_matches(str(key), list(allowed), n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        where = f"[{dotted(keys)}]: " if keys else ""
        self.fail(keys + (key,), f"{where}unknown {kind} {name}{hint}; "
                  f"allowed: {', '.join(allowed)}")

    def string(self, value, keys, what):
        """`value` if it is a string."""
        if not isinstance(value, str):
            self.fail(keys, f"{what} must be a string, got {_kind(value)} "
                            f"{show(value)}")
        return value

    def name(self, value, keys, what):
        """`value` if it is a valid name (see :data:`NAME_RE`)."""
        self.string(value, keys, what)
        if not NAME_RE.fullmatch(value) or len(value) > MAX_NAME_LENGTH:
            self.fail(keys, f"{what} {show(value)} is not a valid name: "
                            f"use at most {MAX_NAME_LENGTH} letters, digits, "
                            "'_', '.', '+', '-' (starting with a letter, "
                            "digit or '_')")
        return value

    def boolean(self, value, keys, what):
        """`value` if it is true or false."""
        if not isinstance(value, bool):
            self.fail(keys, f"{what} must be true or false, got "
                            f"{_kind(value)} {show(value)}")
        return value

    def integer(self, value, keys, what, low, high):
        """`value` if it is an integer in ``[low, high]``."""
        if isinstance(value, bool) or not isinstance(value, int) \
                or not low <= value <= high:
            self.fail(keys, f"{what} must be an integer in [{low}, {high}],"
                            f" got {show(value)}")
        return value

    def numbers(self, value, keys, what, count, form):
        """`value` as `count` finite floats of magnitude <= MAX_ABS."""
        if (not isinstance(value, list) or len(value) != count
                or not all(isinstance(a, (int, float))
                           and not isinstance(a, bool) for a in value)):
            self.fail(keys, f"{what}: must be {form}, got {show(value)}")
        for k, a in enumerate(value):
            if not abs(a) <= MAX_ABS:        # also NaN; before float(): 10**400
                self.fail(keys + (k,), f"{what}: {show(a)} must be finite "
                          f"with magnitude at most {MAX_ABS:g}")
        return [float(a) for a in value]

    def triangle(self, value, keys, what):
        """`value` as an ordered triangle ``[a1, a2, a3]`` of floats."""
        a1, a2, a3 = self.numbers(value, keys, what, 3,
                                  "three numbers [a1, a2, a3]")
        if a1 > a2:
            self.fail(keys, f"{what}: a1 = {a1} > a2 = {a2} "
                            "(need a1 <= a2 <= a3)")
        if a2 > a3:
            self.fail(keys, f"{what}: a2 = {a2} > a3 = {a3} "
                            "(need a1 <= a2 <= a3)")
        return [a1, a2, a3]

    def interval(self, value, keys, what, names=("low", "high")):
        """`value` as two floats ``[low, high]`` with ``low < high``."""
        form = f"[{names[0]}, {names[1]}]"
        lo, hi = self.numbers(value, keys, what, 2, f"two numbers {form}")
        if not lo < hi:
            self.fail(keys, f"{what}: must be {form} with {names[0]} < "
                            f"{names[1]}, got {show(value)}")
        return lo, hi

    def string_lines(self, keys, text):
        """``(line, text)`` of each non-blank, non-comment line of the
        string at `keys`; a line that cannot be matched to the file
        (escapes, line-ending backslashes) gets the line of the key."""
        first = self.loc.strings.get(tuple(keys))
        key_line = self.loc.line(keys)
        raw = self.loc.raw_lines
        out = []
        for k, line in enumerate(re.split(r"\r?\n", text)):
            s = line.strip()
            if not s or s.startswith("#"):
                continue
            n = key_line
            if first is not None and first + k <= len(raw) \
                    and raw[first + k - 1].strip() == s:
                n = first + k
            out.append((n, s))
        return out

    def name_list(self, value, keys, what):
        """`value` if it is an array of strings."""
        if not isinstance(value, list) or not all(isinstance(v, str)
                                                  for v in value):
            self.fail(keys, f"{what} must be an array of strings, got "
                            f"{show(value)}")
        return value

    def terms(self, spec, keys, what, max_terms=MAX_TERMS, min_terms=1,
              singleton_error=None):
        """Names and triangles, shape (n, 3), of ``spec["terms"]``.

        A term with ``a1 == a3`` must be listed in ``spec["singletons"]``
        (and every listed term must be one); with `singleton_error` given,
        a singleton is refused with that message instead.
        """
        terms = spec.get("terms")
        tkeys = keys + ("terms",)
        if not isinstance(terms, dict) or not terms:
            self.fail(tkeys, f"{what}: needs a non-empty table "
                            f"[{dotted(tkeys)}] of triangles, got "
                            f"{show(terms) if 'terms' in spec else 'none'}")
        if not min_terms <= len(terms) <= max_terms:
            self.fail(tkeys, f"{what}: {len(terms)} terms; "
                             f"{min_terms} to {max_terms} are allowed")
        names, tris = [], []
        for term, value in terms.items():
            self.name(term, tkeys + (term,), f"{what} term")
            tris.append(self.triangle(value, tkeys + (term,),
                                      f"{what} term {term!r}"))
            names.append(term)
            if singleton_error and tris[-1][0] == tris[-1][2]:
                self.fail(tkeys + (term,), f"{what} term {term!r}: "
                                           + singleton_error)
        declared = self.name_list(spec.get("singletons", []),
                                  keys + ("singletons",), f"{what}: singletons")
        for term in declared:
            if term not in terms:
                self.fail(keys + ("singletons",),
                          f"{what}: singletons lists {show(term)}, which is not "
                          "a term; terms: " + ", ".join(names))
        for term, (a1, _, a3) in zip(names, tris):
            if (a1 == a3) != (term in declared):
                self.fail(tkeys + (term,), (
                    f"{what} term {term!r}: [{a1}, {a1}, {a1}] is a "
                    f"singleton; list it in singletons = [...] of "
                    f"[{dotted(keys)}] if that is meant") if a1 == a3 else (
                    f"{what} term {term!r} is listed in singletons but is "
                    f"not one (a1 < a3)"))
        return names, np.array(tris, dtype=float).reshape(-1, 3)

    def input_terms(self, spec, keys, what):
        """:meth:`terms` of an input: at least two, cores strictly
        ascending in file order and :data:`MIN_CORE_GAP` apart, and no
        point between the first and last cores outside every term."""
        names, tris = self.terms(spec, keys, what, min_terms=2)
        tkeys = keys + ("terms",)
        cores = tris[:, 1]
        gap = MIN_CORE_GAP * (cores.max() - cores.min())
        for k in range(1, len(names)):
            if not cores[k] > cores[k - 1]:
                self.fail(tkeys + (names[k],), (
                    f"{what} term {names[k]!r}: cores must be strictly "
                    f"ascending in file order, got {cores[k]} after "
                    f"{cores[k - 1]}"))
            if not cores[k] - cores[k - 1] > gap:
                self.fail(tkeys + (names[k],), (
                    f"{what} term {names[k]!r}: core {cores[k]} is closer "
                    f"than {MIN_CORE_GAP:g} x the span of the cores to the "
                    f"core of {names[k - 1]!r} ({cores[k - 1]})"))
        x = uncovered_point(tris, cores[0], cores[-1])
        if x is not None:
            left = int(np.searchsorted(cores, x, side="right")) - 1
            self.fail(tkeys + (names[left],), (
                f"{what}: no term covers {x!r} (between the cores of "
                f"{names[left]!r} and {names[left + 1]!r}); no rule would "
                "fire there: close the gap"))
        return names, tris

    def sides(self, names, tris, tkeys, what, resolution):
        """Every side of every triangle is vertical (0) or at least
        `resolution` wide (the Mamdani exact centroid overflows on steeper
        sides)."""
        for term, (a1, a2, a3) in zip(names, tris.tolist()):
            for side, width in (("left", a2 - a1), ("right", a3 - a2)):
                if 0 < width < resolution:
                    self.fail(tkeys + (term,), (
                        f"{what} term {term!r}: its {side} side is {width:g} "
                        f"wide, less than {MIN_CORE_GAP:g} x the span "
                        f"({resolution:g}); make it 0 (a shoulder) or wider"))


def uncovered_point(triangles, lo, hi):
    """A point of ``[lo, hi]`` where every triangle's membership is 0, or None.

    The sum of the memberships is linear between consecutive vertices, so
    it is positive on ``[lo, hi]`` iff it is positive at every vertex
    inside and at the midpoint of every piece.
    """
    tri = np.asarray(triangles, dtype=float)
    v = np.unique(np.clip(np.concatenate([tri.ravel(), [lo, hi]]), lo, hi))
    points = np.sort(np.concatenate([v, 0.5 * (v[1:] + v[:-1])]))
    total = membership(tri, points[:, None]).sum(axis=1)
    bad = np.flatnonzero(~(total > 0))
    return float(points[bad[0]]) if bad.size else None
