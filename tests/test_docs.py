"""The documentation site builds with warnings as errors, and covers what
it claims to: every public module of the package, every figure of
``paper_figures/``, every top-level name.

One Sphinx build, shared by the tests of this module: ``-W``, notebook
execution off (the notebooks are run by ``tests/test_notebooks.py``, not
twice), and the ``dummy`` builder, which reads and resolves every page
exactly as the HTML build does (autosummary, autodoc, numpydoc, myst-nb,
the cross-references; where its warnings come from) but writes no HTML,
a quarter of the cost. The oracles are independent listings: the
package's modules from :mod:`pkgutil`, the figures from the folder, the
names from ``zfl_analysis.__all__``; the pages are read from the build's
doctrees.
"""
import inspect
import pickle
import pkgutil
from pathlib import Path

import pytest

sphinx_build = pytest.importorskip("sphinx.cmd.build")
pytest.importorskip("myst_nb")
pytest.importorskip("numpydoc")
from docutils import nodes  # noqa: E402  (a dependency of Sphinx)

import zfl_analysis  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
DOCS = REPO / "docs"

pytestmark = pytest.mark.xdist_group("docs_build")


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    """(exit status, doctree folder) of one ``sphinx-build -W`` run."""
    out = tmp_path_factory.mktemp("docs")
    status = sphinx_build.build_main(
        ["-W", "--keep-going", "-q", "-b", "dummy",
         "-D", "nb_execution_mode=off",
         "-d", str(out / "doctrees"), str(DOCS), str(out / "dummy")])
    return status, out / "doctrees"


def _doctree(doctrees, page):
    with open(doctrees / f"{page}.doctree", "rb") as f:
        return pickle.load(f)


@pytest.mark.heavy
def test_the_site_builds_without_warnings(site):
    status, doctrees = site
    assert status == 0, "sphinx-build -W failed; see the captured stderr"
    for page in ("index", "getting_started", "method", "architecture",
                 "reproduction", "byoc", "notebooks", "api", "changelog"):
        assert (doctrees / f"{page}.doctree").is_file(), page
    for nb in (REPO / "notebooks").glob("*.ipynb"):
        assert (doctrees / "notebooks" / f"{nb.stem}.doctree").is_file(), nb


def _public_modules():
    names = ["zfl_analysis"]
    for info in pkgutil.walk_packages(zfl_analysis.__path__, "zfl_analysis."):
        if not any(p.startswith("_") for p in info.name.split(".")[1:]):
            names.append(info.name)
    return names


def test_every_public_module_and_name_has_a_page(site):
    status, doctrees = site
    assert status == 0
    pages = doctrees / "_autosummary"
    for name in _public_modules():
        assert (pages / f"{name}.doctree").is_file(), name
    # a module whose name is also a function of its package
    # (systems.unicycle) documents its members, not the function
    unicycle = _doctree(pages, "zfl_analysis.systems.unicycle")
    ids = {i for n in unicycle.findall(nodes.Element) for i in n["ids"]}
    assert "module-zfl_analysis.systems.unicycle" in ids
    assert (pages / "zfl_analysis.systems.unicycle.unicycle.doctree").is_file()
    # the top-level names, each linked to the page where it is defined
    api = _doctree(doctrees, "api")
    targets = {n.get("reftarget") for n in api.findall(nodes.Element)
               if n.tagname == "pending_xref"}
    for attr in zfl_analysis.__all__:
        obj = getattr(zfl_analysis, attr)
        if inspect.isfunction(obj) or inspect.isclass(obj):
            target = f"{obj.__module__}.{obj.__qualname__}"
            assert target in targets, attr
            assert (pages / f"{target}.doctree").is_file(), target


def test_the_gallery_shows_every_committed_figure(site):
    status, doctrees = site
    assert status == 0
    page = _doctree(doctrees, "reproduction")
    shown = {Path(n["uri"]).name for n in page.findall(nodes.image)}
    assert shown == {p.name for p in (REPO / "paper_figures").glob("*.png")}
    # captions from paper_figures/README.md's index, e.g. Fig. 9's
    captions = [n.astext() for n in page.findall(nodes.caption)]
    assert any(c.startswith("Fig. 9: circle") for c in captions), captions[:3]
