"""Run-time parameters: python-control ``params`` honoured on every call.

A python-control system receives a dict ``params`` in each call of its
update and output functions: the system's own ``params`` (its current
settings, the factory's options), updated with whatever
``control.input_output_response(..., params=...)`` (or
:func:`zfl_analysis.simulate`) was given. :class:`RuntimeParams` turns that
dict into the object the system's functions actually use (a named tuple of
checked gains, a fuzzy map built for those options, ...):

- **once per distinct value**: the result is cached, keyed on the values
  themselves, so the per-call cost is a few dict look-ups and a tuple; no
  set-up, no checks, no engine rebuild on the hot path. The cache is a
  pure function of the values (never of the call order), so output
  functions stay pure inside an interconnect's repeated passes;
- **checked**: a value given at run time is checked the first time it is
  seen, and a bad one raises an error naming the system, the key and the
  valid range.

python-control's params are one flat namespace across an interconnect
(every subsystem sees every key), so each system's keys must be distinct
from those of the blocks it is wired to; see
:func:`zfl_analysis.simulation.closed_loop`.
"""

__all__ = ["RuntimeParams", "ParamCheck"]


class ParamCheck:
    """How to check one run-time parameter.

    Parameters
    ----------
    check : callable
        ``check(value) -> value`` (the checked, normalised value, e.g. a
        preset name resolved to a number); raises ``TypeError`` or
        ``ValueError`` for a bad value.
    valid : str
        The valid range in words, with units, for error messages (e.g.
        ``"a positive, finite number in rad/s, or 'rad_s' or 'rpm'"``).
    """

    __slots__ = ("check", "valid")

    def __init__(self, check, valid):
        self.check, self.valid = check, valid


def _frozen(values):
    """A hashable key for a tuple of values whose dicts are unhashable: a
    dict becomes ``(_DICT, sorted items)`` (equal dicts, equal keys); None
    if a value stays unhashable."""
    out = []
    for v in values:
        if isinstance(v, dict):
            try:
                v = (_DICT, tuple(sorted(v.items())))
                hash(v)
            except TypeError:
                return None
        out.append(v)
    try:
        hash(tuple(out))
    except TypeError:
        return None
    return tuple(out)


#: Tags a frozen dict in a cache key (no run-time value is this object).
_DICT = object()


class RuntimeParams:
    """A system's run-time parameters, resolved to settings and cached.

    Parameters
    ----------
    system : str
        Name of the system, for error messages.
    defaults : dict of str -> object
        The system's current settings (already checked): its ``params``.
    checks : dict of str -> ParamCheck
        One entry per key of `defaults`.
    build : callable
        ``build(**checked) -> settings``, called once per distinct set of
        values; may raise ``ValueError`` for values that are valid alone
        but not together (its message should name the keys).
    default_settings : object, optional
        The settings for `defaults`, if already built.
    maxsize : int, default 32
        Distinct value sets kept (the defaults are always kept).

    Notes
    -----
    Call the instance with the ``params`` dict a python-control function
    receives; keys it lacks take their defaults, keys it does not know are
    ignored (they belong to other blocks of the interconnect).
    """

    def __init__(self, system, defaults, checks, build, default_settings=None,
                 maxsize=32):
        missing = set(defaults) ^ set(checks)
        if missing:
            raise ValueError(f"{system}: parameters {sorted(missing)} need "
                             "both a default and a check")
        self.system = system
        self.defaults = dict(defaults)
        self.names = tuple(defaults)
        self._checks = checks
        self._build = build
        self.maxsize = int(maxsize)
        self._default_key = tuple(self.defaults[n] for n in self.names)
        if default_settings is None:
            default_settings = build(**self.defaults)
        self.default_settings = default_settings
        self._cache = {self._default_key: default_settings}

    def __call__(self, params):
        """Settings for a python-control ``params`` dict (hot path)."""
        names = self.names
        try:
            key = tuple([params[n] for n in names])
        except (KeyError, TypeError):       # a partial dict, or None
            defaults = self.defaults
            params = params or {}
            key = tuple([params[n] if n in params else defaults[n]
                         for n in names])
        values = key
        try:
            return self._cache[key]
        except KeyError:
            pass
        except TypeError:                   # an unhashable value
            key = _frozen(key)
            if key is None:                 # no cache
                return self.resolve(dict(zip(names, values)))
            try:
                return self._cache[key]
            except KeyError:
                pass
        settings = self.resolve(dict(zip(names, values)))
        cache = self._cache
        if len(cache) >= self.maxsize:      # keep the defaults' entry
            cache.clear()
            cache[self._default_key] = self.default_settings
        cache[key] = settings
        return settings

    def check(self, name, value):
        """The checked value of one parameter, or an error naming it."""
        if name not in self._checks:
            raise KeyError(
                f"{self.system}: unknown parameter {name!r}; its parameters "
                f"are {list(self.names)}")
        spec = self._checks[name]
        try:
            return spec.check(value)
        except (TypeError, ValueError) as exc:
            raise type(exc)(
                f"{self.system}: parameter {name!r} = {value!r} is invalid: "
                f"must be {spec.valid} ({exc})") from None

    def resolve(self, values):
        """Check `values` (dict) and build their settings (not cached)."""
        checked = {n: self.check(n, values[n]) for n in self.names}
        try:
            return self._build(**checked)
        except ValueError as exc:
            raise ValueError(f"{self.system}: parameters "
                             f"{checked}: {exc}") from None
