"""The Examples sections of the package's docstrings run as doctests.

Every module of ``zfl_analysis`` (found with :mod:`pkgutil`, so a new
module is included without being listed here) has its docstring examples
run by :mod:`doctest`; an example whose output differs fails its module's
test. The examples are kept fast (short runs, no NMPC).
"""
import doctest
import importlib
import pkgutil

import numpy as np
import pytest

import zfl_analysis

MODULES = ["zfl_analysis"] + sorted(
    info.name for info in pkgutil.walk_packages(zfl_analysis.__path__,
                                                "zfl_analysis.")
    if not info.name.endswith("__main__"))


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    finder = doctest.DocTestFinder(exclude_empty=True)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS
                                   | doctest.NORMALIZE_WHITESPACE)
    with np.printoptions(legacy=False):
        for test in finder.find(module, name, globs=dict(vars(module))):
            runner.run(test)
    result = runner.summarize(verbose=False)
    assert result.failed == 0, f"{result.failed} doctest(s) of {name} failed"


def test_the_most_used_modules_have_examples():
    # every public function and class of these modules has an Examples
    # section that doctest finds (docs/tools/docstring_coverage.py counts
    # the whole library layer)
    finder = doctest.DocTestFinder(exclude_empty=True)
    for name in ("zfl_analysis.experiment", "zfl_analysis.batch",
                 "zfl_analysis.scenarios", "zfl_analysis.maps",
                 "zfl_analysis.metrics", "zfl_analysis.statistics",
                 "zfl_analysis.noise", "zfl_analysis.simulation"):
        module = importlib.import_module(name)
        found = {t.name.split(".")[2] for t in finder.find(module, name)
                 if t.examples and t.name.count(".") >= 2}
        names = getattr(module, "__all__",
                        [n for n in vars(module) if not n.startswith("_")])
        public = {n for n in names if callable(getattr(module, n))
                  and getattr(getattr(module, n), "__module__", "") == name}
        assert public <= found, (name, sorted(public - found))
