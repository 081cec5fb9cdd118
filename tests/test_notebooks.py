"""Every notebook in notebooks/ runs top to bottom in a real Jupyter kernel.

Executed with nbclient and an ipykernel "python3" kernel of this
interpreter; any error in any cell fails the test. Notebooks are committed
with their outputs cleared (also checked here). No time is measured: the
per-cell ``timeout`` only stops a hung kernel from blocking the suite (how
long the notebooks take is not a property of the code under test).
"""
from pathlib import Path

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")

NOTEBOOKS = sorted((Path(__file__).resolve().parents[1] / "notebooks")
                   .glob("*.ipynb"))
#: Hang guard only, seconds per cell: far above what any cell needs.
CELL_TIMEOUT = 600


def test_the_five_notebooks_exist():
    names = [p.stem for p in NOTEBOOKS]
    assert names == ["01_quickstart", "02_control_surfaces",
                     "03_describing_functions", "04_reproduce_the_paper",
                     "05_nmpc_vs_fuzzy"]


@pytest.mark.heavy
@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_runs(path, tmp_path, monkeypatch):
    book = nbformat.read(path, as_version=4)
    for cell in book.cells:
        if cell.cell_type == "code":
            assert not cell.outputs and cell.execution_count is None, (
                f"{path.name} is committed with outputs; clear them")
    # headless, and any figure files land in a scratch directory
    monkeypatch.setenv("MPLBACKEND", "Agg")
    client = nbclient.NotebookClient(
        book, timeout=CELL_TIMEOUT, kernel_name="python3",
        resources={"metadata": {"path": str(tmp_path)}})
    client.execute()                  # raises CellExecutionError on error
    errors = [o for c in book.cells if c.cell_type == "code"
              for o in c.outputs if o.output_type == "error"]
    assert not errors
