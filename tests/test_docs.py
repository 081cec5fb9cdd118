"""The documentation site builds with warnings as errors, and covers what
it claims to: every public module of the package, every figure of
``paper_figures/``, every top-level name.

One Sphinx build (``-W``, HTML, notebook execution off: the notebooks are
run by ``tests/test_notebooks.py``, not twice), shared by the tests of
this module. The oracles are independent listings: the package's modules
from :mod:`pkgutil`, the figures from the folder, the names from
``zfl_analysis.__all__``.
"""
import importlib
import inspect
import pkgutil
import re
from pathlib import Path

import pytest

sphinx_build = pytest.importorskip("sphinx.cmd.build")
pytest.importorskip("myst_nb")
pytest.importorskip("numpydoc")

import zfl_analysis  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
DOCS = REPO / "docs"

pytestmark = pytest.mark.xdist_group("docs_build")


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    out = tmp_path_factory.mktemp("docs")
    status = sphinx_build.build_main(
        ["-W", "--keep-going", "-q", "-b", "html",
         "-D", "nb_execution_mode=off",
         "-d", str(out / "doctrees"), str(DOCS), str(out / "html")])
    return status, out / "html"


@pytest.mark.heavy
def test_the_site_builds_without_warnings(site):
    status, html = site
    assert status == 0, "sphinx-build -W failed; see the captured stderr"
    for page in ("index", "getting_started", "method", "architecture",
                 "reproduction", "byoc", "notebooks", "api", "changelog"):
        assert (html / f"{page}.html").is_file(), page
    for nb in (REPO / "notebooks").glob("*.ipynb"):
        assert (html / "notebooks" / f"{nb.stem}.html").is_file(), nb.name


def _public_modules():
    names = ["zfl_analysis"]
    for info in pkgutil.walk_packages(zfl_analysis.__path__, "zfl_analysis."):
        if not any(p.startswith("_") for p in info.name.split(".")[1:]):
            names.append(info.name)
    return names


def test_every_public_module_and_name_has_a_page(site):
    status, html = site
    assert status == 0
    pages = html / "_autosummary"
    for name in _public_modules():
        assert (pages / f"{name}.html").is_file(), name
    # every public function and class defined in a module, on its page
    for name in ("zfl_analysis.experiment", "zfl_analysis.scenarios",
                 "zfl_analysis.fuzzy.sets"):
        mod = importlib.import_module(name)
        for attr, obj in vars(mod).items():
            if attr.startswith("_") or not (inspect.isfunction(obj)
                                            or inspect.isclass(obj)):
                continue
            if obj.__module__ == name:
                assert (pages / f"{name}.{attr}.html").is_file(), attr
    # the top-level names, each linked to the page where it is defined
    api = (html / "api.html").read_text(encoding="utf-8")
    for attr in zfl_analysis.__all__:
        obj = getattr(zfl_analysis, attr)
        if inspect.isfunction(obj) or inspect.isclass(obj):
            target = f"{obj.__module__}.{obj.__qualname__}.html"
            assert f'href="_autosummary/{target}' in api, attr


def test_the_gallery_shows_every_committed_figure(site):
    status, html = site
    assert status == 0
    page = (html / "reproduction.html").read_text(encoding="utf-8")
    shown = set(re.findall(r'<img[^>]+src="_images/([^"]+\.png)"', page))
    assert shown == {p.name for p in (REPO / "paper_figures").glob("*.png")}
    # captions from paper_figures/README.md's index, e.g. Fig. 9's
    assert "Fig. 9: circle" in page
