"""Sphinx configuration of the zfl_analysis documentation.

Build (README, "Documentation")::

    pip install -e ".[docs]"
    sphinx-build -W -b html docs docs/_build/html

The notebooks (``docs/notebooks`` is a link to ``notebooks/``) are executed
at build time by myst-nb (they are committed without outputs);
``-D nb_execution_mode=off`` skips that (``tests/test_docs.py`` does, since
``tests/test_notebooks.py`` already runs them). The API reference is
generated from the docstrings by autosummary (``api.rst``).
"""
from importlib.metadata import version as _version

project = "zfl_analysis"
author = "zfl_analysis developers"
copyright = "2026, zfl_analysis developers"
release = _version("zfl_analysis")
version = release

extensions = [
    "myst_nb",                       # Markdown pages and executed notebooks
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "numpydoc",
]

source_suffix = {".rst": "restructuredtext", ".md": "myst-nb",
                 ".ipynb": "myst-nb"}
exclude_patterns = ["_build", "tools", "_gallery.md", "_toplevel.rst",
                    "Thumbs.db", ".DS_Store",
                    "notebooks/.ipynb_checkpoints"]
templates_path = ["_templates"]
html_theme = "alabaster"
html_title = f"zfl_analysis {release}"
html_static_path = []

# -- API reference ---------------------------------------------------------
autosummary_generate = True
# Every public (non-underscore) module and every public name defined in it,
# documented once, where it is defined; the top-level re-exports are
# listed by _write_toplevel (links to those pages).
autosummary_ignore_module_all = True
autosummary_imported_members = False
autodoc_default_options = {"members": False}
numpydoc_show_class_members = False        # members come from the template
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False


def _module_first():
    """Make autosummary resolve a module before a same-named attribute.

    ``zfl_analysis.systems.unicycle`` is a module and, in the package's
    namespace, the function ``unicycle`` it defines (likewise
    ``systems.tracking_error`` and ``tuning.tune``). Autosummary tries
    ``MODNAME.OBJ`` first, so it would document the function as the
    module and miss the module's members; this resolves a name that is an
    importable module of the package to the module.
    """
    import importlib
    import inspect

    from sphinx.ext import autosummary

    original = autosummary._import_by_name

    def import_by_name(name, grouped_exception=True):
        if name.startswith("zfl_analysis"):
            try:
                mod = importlib.import_module(name)
            except ImportError:
                mod = None
            if inspect.ismodule(mod):
                return mod, None, name
        return original(name, grouped_exception)

    autosummary._import_by_name = import_by_name


_module_first()

# -- Markdown and notebooks -------------------------------------------------
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence"]
myst_heading_anchors = 3
nb_execution_mode = "auto"                 # execute notebooks without outputs
nb_execution_timeout = 900                 # s per cell: a hang guard only
nb_execution_raise_on_error = True
nb_merge_streams = True


# -- The figure gallery ----------------------------------------------------
def _write_gallery(app):
    """Write ``_gallery.md`` (included by reproduction.md): every PNG of
    ``paper_figures/``, captioned from the index table of
    ``paper_figures/README.md`` (the file stem where the index has none)."""
    import re
    from pathlib import Path

    src = Path(app.srcdir)
    folder = src.parent / "paper_figures"
    captions = {}
    index = folder / "README.md"
    if index.is_file():
        for line in index.read_text(encoding="utf-8").splitlines():
            m = re.match(r"\|\s*`([^`*]+)\.\*`\s*\|\s*(.+?)\s*\|$", line)
            if m:
                captions[m.group(1)] = m.group(2)
    lines = []
    for png in sorted(folder.glob("*.png")):
        caption = captions.get(png.stem, png.stem.replace("_", " "))
        lines += [f"```{{figure}} /../paper_figures/{png.name}",
                  ":width: 100%", "",
                  f"{caption} (`{png.name}`)", "```", ""]
    text = "\n".join(lines) or "No figures in `paper_figures/`.\n"
    out = src / "_gallery.md"
    if not out.is_file() or out.read_text(encoding="utf-8") != text:
        out.write_text(text, encoding="utf-8")


def _write_toplevel(app):
    """Write ``_toplevel.rst`` (included by api.rst): the names of
    ``zfl_analysis.__all__`` that are functions or classes, each linked to
    the page of the module that defines it."""
    import inspect
    from pathlib import Path

    import zfl_analysis

    rows = []
    for name in zfl_analysis.__all__:
        obj = getattr(zfl_analysis, name)
        if inspect.isfunction(obj) or inspect.isclass(obj):
            rows.append(f"   ~{obj.__module__}.{obj.__qualname__}")
    text = ".. autosummary::\n\n" + "\n".join(rows) + "\n"
    out = Path(app.srcdir) / "_toplevel.rst"
    if not out.is_file() or out.read_text(encoding="utf-8") != text:
        out.write_text(text, encoding="utf-8")


def setup(app):
    # architecture.md's ```layers block (read by tests/test_architecture.py)
    from pygments.lexers.special import TextLexer
    app.add_lexer("layers", TextLexer)
    app.connect("builder-inited", _write_gallery)
    app.connect("builder-inited", _write_toplevel)
