"""Heading-loop analyses that several tests share, computed once per process.

:func:`zfl_analysis.analysis.analyse_heading_loop` is a pure function of
its arguments, takes seconds, and the tests only read what it returns, so
tests that need the same analysis (or the sampled prediction inside it)
take it from :func:`analysis` instead of each recomputing it. What every
test asserts is unchanged: the cached object is exactly the one a fresh
call returns (``prediction`` is ``predict_limit_cycles(FuzzySlice(name,
D, **options), heading_loop(h, delay, lag))``, the call the analysis makes).

Tests sharing an entry carry its :func:`share` mark, an ``xdist_group``:
under ``pytest -n auto --dist loadgroup`` (the README's test command) they
run in one worker, which computes the analysis once. Without xdist, or
with another ``--dist``, each process computes it at most once itself.
"""
import functools

import pytest

from zfl_analysis import analysis as an


def _key(name, h, D, delay=0, lag=0.0, omega_max="rad_s", **options):
    return (name, float(h), float(D), int(delay), float(lag), omega_max,
            tuple(sorted(options.items())))


@functools.lru_cache(maxsize=None)
def _analysis(key):
    name, h, D, delay, lag, omega_max, options = key
    return an.analyse_heading_loop(name, h=h, D=D, delay=delay, lag=lag,
                                   omega_max=omega_max, **dict(options))


def analysis(name, h, D, delay=0, lag=0.0, omega_max="rad_s", **options):
    """``analyse_heading_loop(name, h=h, D=D, ...)``, once per process."""
    return _analysis(_key(name, h, D, delay, lag, omega_max, **options))


def prediction(name, h, D, delay=0, lag=0.0, omega_max="rad_s", **options):
    """The sampled describing-function prediction of that analysis."""
    return analysis(name, h, D, delay, lag, omega_max, **options).prediction


def share(name, h, D, delay=0, lag=0.0, omega_max="rad_s", **options):
    """The xdist_group mark of the tests that share this analysis."""
    key = _key(name, h, D, delay, lag, omega_max, **options)
    return pytest.mark.xdist_group("heading_loop:" + ",".join(
        str(k) for k in key))
