"""Suite-wide scheduling: the tests marked ``heavy`` run first.

Under ``pytest -n auto --dist loadgroup`` (the README's command) the
workers take the work units in collection order (pytest-xdist puts the
``xdist_group``s with most tests first, then the single tests in that
order). A test costing tens of CPU-seconds that comes last leaves one
worker busy while the other has nothing left: the suite's wall time is
then that test's, not the share of the work. Moving the ``heavy`` tests
to the front of the collection (stable: their own order, and that of
every other test, is kept) makes them start first, and the many cheap
tests fill in behind them. Nothing a test asserts depends on its place
in the order; no time is measured.
"""
import pytest


def pytest_collection_modifyitems(config, items):
    items[:] = sorted(items, key=lambda item: item.get_closest_marker(
        "heavy") is None)


#: The mark of the tests using :func:`dask_client`: under ``--dist
#: loadgroup`` they run in one worker, which starts one cluster for them.
DASK_CLUSTER = "dask_local_cluster"


@pytest.fixture(scope="session")
def dask_client():
    """A client of one real ``dask.distributed.LocalCluster`` (2 worker
    processes, one thread each), shared by the tests that run a grid on
    it; its workers start from fresh interpreters, so they know what a
    task needs (a controller spec registered by a test module) only from
    the task itself."""
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1,
                                  processes=True, dashboard_address=None) \
            as cluster, distributed.Client(cluster) as client:
        yield client


@pytest.fixture(autouse=True)
def _close_pyplot_figures():
    """Figures are pyplot-managed (``fig.show()`` works): close those a
    test leaves open, so a worker does not pile up hundreds of them."""
    yield
    import sys
    plt = sys.modules.get("matplotlib.pyplot")
    if plt is not None:
        plt.close("all")
