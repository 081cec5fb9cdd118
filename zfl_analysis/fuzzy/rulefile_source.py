"""Reading a rule file: size limit, UTF-8, TOML, and the line of every key.

:func:`read_source` refuses a file larger than
:data:`~.rulefile_schema.MAX_FILE_BYTES` before parsing it, and reports
non-UTF-8 bytes, invalid TOML and nesting too deep for the parser as one
:class:`~.rules.RuleBaseError` with the line; :class:`Locator` finds the
line of every table, key and array element of the parsed text, for the
checks of :mod:`.rulefile_schema`.
"""
import os
import re
import stat
from dataclasses import dataclass
from pathlib import Path

try:  # Python >= 3.11
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as tomllib

from .rules import RuleBaseError
from .rulefile_schema import MAX_FILE_BYTES, MAX_KEY_PARTS, display_path

__all__ = ["RuleFileNotFoundError", "Source", "read_source", "Locator"]

_PART = r"""(?:[A-Za-z0-9_\-]+|"(?:[^"\\\n]|\\.)*"|'[^'\n]*')"""
#: A key or table name of more than MAX_KEY_PARTS parts, where keys start.
_LONG_KEY = re.compile(r"(?m)(?:^|[\[{,])[ \t]*" + _PART
                       + r"(?:[ \t]*\.[ \t]*" + _PART
                       + r"){%d,}" % MAX_KEY_PARTS)


class RuleFileNotFoundError(RuleBaseError, FileNotFoundError):
    """A rule file that does not exist (both a RuleBaseError and a
    FileNotFoundError)."""


@dataclass(frozen=True)
class Source:
    """A parsed rule file: its path, text, TOML data and key lines."""

    path: Path
    text: str
    data: dict
    locator: "Locator"


def read_source(path, kind="rule"):
    """Read, decode and parse a rule file, refusing it with a RuleBaseError.

    The size is checked (from ``stat`` and again while reading) before
    anything is parsed; non-UTF-8 bytes, invalid TOML and nesting too deep
    for the parser are reported with their line.

    Parameters
    ----------
    path : str or Path
    kind : str
        What the file is, for messages (``"rule"``, ``"rule-table"``).

    Returns
    -------
    Source

    Raises
    ------
    RuleFileNotFoundError
        If `path` does not exist.
    RuleBaseError
        For every other problem.
    """
    path = Path(path)
    where = display_path(path)
    try:
        info = os.stat(path)
        if not stat.S_ISREG(info.st_mode):
            raise RuleBaseError(f"{where}: cannot read {kind} file: not a "
                                "regular file")
        if info.st_size > MAX_FILE_BYTES:
            raise RuleBaseError(_too_large(where, kind, info.st_size))
        with open(path, "rb") as fh:
            raw = fh.read(MAX_FILE_BYTES + 1)
    except FileNotFoundError:
        raise RuleFileNotFoundError(
            f"{where}: cannot read {kind} file: no such file") from None
    except (OSError, ValueError) as exc:     # ValueError: a NUL in the path
        raise RuleBaseError(f"{where}: cannot read {kind} file: "
                            f"{getattr(exc, 'strerror', None) or exc}") from None
    if len(raw) > MAX_FILE_BYTES:
        raise RuleBaseError(_too_large(where, kind, len(raw)))
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        col = exc.start - (raw.rfind(b"\n", 0, exc.start) + 1) + 1
        raise RuleBaseError(
            f"{where}, line {line}: not UTF-8 text: byte "
            f"0x{raw[exc.start]:02x} at column {col} ({exc.reason}); a "
            f"{kind} file is TOML text") from None
    text = text[1:] if text.startswith("\ufeff") else text   # editors' BOM
    m = _LONG_KEY.search(text)
    if m:
        line = text.count("\n", 0, m.start()) + 1
        raise RuleBaseError(
            f"{where}, line {line}: a key or table name of more than "
            f"{MAX_KEY_PARTS} dotted parts (a {kind} file needs at most 4)")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        msg = str(exc).splitlines()[0] if str(exc) else "parse error"
        m = re.search(r"line (\d+)", msg)
        line = int(m.group(1)) if m else text.count("\n") + 1
        raise RuleBaseError(f"{where}, line {line}: not valid TOML: {msg}") \
            from None
    except RecursionError:
        raise RuleBaseError(f"{where}: not valid TOML for a {kind} file: "
                            "values nested too deeply") from None
    except ValueError:                  # int() of more than 4300 digits
        m = re.search(r"\d{4301,}", text)
        line = text.count("\n", 0, m.start()) + 1 if m else None
        at = f"{where}, line {line}" if line else where
        raise RuleBaseError(f"{at}: not valid TOML for a {kind} file: an "
                            "integer of more than 4300 digits") from None
    return Source(path, text, data, Locator(text))


def _too_large(where, kind, size):
    return (f"{where}: {size} bytes: a {kind} file may have at most "
            f"{MAX_FILE_BYTES} bytes ({MAX_FILE_BYTES // 1024} KiB)")


class Locator:
    """Line numbers of the tables, keys and array elements of a TOML text.

    The text must already have parsed (every line found is then exact); if
    the scan meets something it does not expect it stops, and later keys
    fall back to the line of their table.
    """

    _ESC_OR_END = re.compile(r'\\.|"""', re.S)
    _BARE = re.compile(r"[A-Za-z0-9_\-]+")
    _SCALAR = re.compile(r"[^,\]\}#\n]*")
    _MAX_DEPTH = 64

    def __init__(self, text):
        self.lines, self.strings = {}, {}
        self.raw_lines = text.splitlines()
        self._t, self._i, self._n = text, 0, 1
        try:
            self._scan()
        except (IndexError, ValueError, AttributeError, tomllib.TOMLDecodeError,
                RecursionError):
            pass
        del self._t

    def line(self, keys):
        """Line of `keys` (a tuple path), else of its nearest parent, or None."""
        keys = tuple(keys)
        while keys:
            if keys in self.lines:
                return self.lines[keys]
            keys = keys[:-1]
        return None

    # --------------------------------------------------------- the scan
    def _mark(self, keys):
        self.lines.setdefault(tuple(keys), self._n)

    def _skip(self, chars=" \t", comments=False):
        t = self._t
        while self._i < len(t):
            c = t[self._i]
            if c in chars:
                self._n += c == "\n"
                self._i += 1
            elif comments and c == "#":
                while self._i < len(t) and t[self._i] != "\n":
                    self._i += 1
            else:
                break

    def _scan(self):
        t, table, arrays = self._t, (), {}
        while True:
            self._skip(" \t\r\n", comments=True)
            if self._i >= len(t):
                return
            if t[self._i] == "[":
                double = t.startswith("[[", self._i)
                self._i += 2 if double else 1
                keys = tuple(self._key())
                self._skip()
                self._i += 2 if double else 1
                for k in range(1, len(keys) + 1):
                    self._mark(keys[:k])
                if double:
                    index = arrays.get(keys, 0)
                    arrays[keys] = index + 1
                    keys += (index,)
                    self._mark(keys)
                table = keys
            else:
                keys = self._key()
                self._skip()
                self._i += 1                                    # "="
                for k in range(1, len(keys) + 1):
                    self._mark(table + tuple(keys[:k]))
                self._skip()
                self._value(table + tuple(keys), 0)

    def _key(self):
        t, keys = self._t, []
        while True:
            self._skip()
            c = t[self._i]
            if c == '"':
                start = self._i
                self._basic_string()
                keys.append(tomllib.loads("k = " + t[start:self._i])["k"])
            elif c == "'":
                end = t.index("'", self._i + 1)
                keys.append(t[self._i + 1:end])
                self._i = end + 1
            else:
                m = self._BARE.match(t, self._i)
                keys.append(m.group())
                self._i = m.end()
            self._skip()
            if t[self._i] != ".":
                return keys
            self._i += 1

    def _basic_string(self):
        t, j = self._t, self._i + 1
        while t[j] != '"':
            j += 2 if t[j] == "\\" else 1
        self._i = j + 1

    def _multiline(self, keys, delim):
        t = self._t
        start = self._i + 3
        if delim == '"""':
            end = next(m.start() for m in self._ESC_OR_END.finditer(t, start)
                       if m.group() == '"""')
        else:
            end = t.index("'''", start)
        end += 3
        for _ in range(2):            # up to two quotes end the content
            if end < len(t) and t[end] == delim[0]:
                end += 1
        first = self._n + (1 if t.startswith(("\n", "\r\n"), start) else 0)
        self.strings[keys] = first
        self._n += t.count("\n", self._i, end)
        self._i = end

    def _value(self, keys, depth):
        if depth > self._MAX_DEPTH:
            raise ValueError("nested too deeply")
        t = self._t
        c = t[self._i]
        if t.startswith('"""', self._i) or t.startswith("'''", self._i):
            self._multiline(keys, t[self._i:self._i + 3])
        elif c == '"':
            self._basic_string()
        elif c == "'":
            self._i = t.index("'", self._i + 1) + 1
        elif c == "[":
            self._i += 1
            index = 0
            while True:
                self._skip(" \t\r\n", comments=True)
                if t[self._i] == "]":
                    self._i += 1
                    return
                self._mark(keys + (index,))
                self._value(keys + (index,), depth + 1)
                index += 1
                self._skip(" \t\r\n", comments=True)
                if t[self._i] == ",":
                    self._i += 1
        elif c == "{":
            self._i += 1
            while True:
                self._skip()
                if t[self._i] == "}":
                    self._i += 1
                    return
                sub = self._key()
                self._skip()
                self._i += 1                                    # "="
                for k in range(1, len(sub) + 1):
                    self._mark(keys + tuple(sub[:k]))
                self._skip()
                self._value(keys + tuple(sub), depth + 1)
                self._skip()
                if t[self._i] == ",":
                    self._i += 1
        else:
            self._i = self._SCALAR.match(t, self._i).end()
