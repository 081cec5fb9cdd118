"""Output folders that change only when a run is complete, and Ctrl-C in-process.

:class:`StagedOutput` is checked on plain files (what is in the folder
before and after, byte for byte); :func:`run_grid` is interrupted by a
real SIGINT sent to this process from inside the grid (from the progress
callback, so it arrives while the grid runs, never outside it).
tests/test_interrupt.py does the same to the real command in a
subprocess, including SIGKILL.
"""
import multiprocessing
import os
import signal
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from zfl_analysis.paper import reproduce as rp
from zfl_analysis.paper.reproduce import staging


def tree(folder):
    """Every file under `folder` (relative path -> bytes)."""
    folder = Path(folder)
    return {p.relative_to(folder).as_posix(): p.read_bytes()
            for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.fixture
def previous(tmp_path):
    """A folder holding an earlier run's files and another command's."""
    out = tmp_path / "figs"
    (out / "keep").mkdir(parents=True)
    for name in ("metrics.csv", "claims.md", "README.md"):
        (out / name).write_text(f"previous {name}\n", encoding="utf-8")
    (out / "p3dx_metrics.csv").write_text("another command's\n",
                                         encoding="utf-8")
    (out / "keep" / "notes.txt").write_text("mine\n", encoding="utf-8")
    return out


def siblings(out):
    return sorted(p.name for p in out.parent.iterdir() if p != out)


def test_commit_moves_only_its_files_and_keeps_the_others(previous):
    before = tree(previous)
    with staging.StagedOutput(previous) as stage:
        assert stage.dir.parent == previous.parent      # a sibling
        (stage.dir / "metrics.csv").write_text("new\n", encoding="utf-8")
        (stage.dir / "fig.png").write_bytes(b"png")
        (stage.dir / "scratch.tmp").write_text("not listed")
        assert tree(previous) == before                 # nothing moved yet
        files = stage.commit([stage.dir / "metrics.csv",
                              stage.dir / "fig.png"])
    assert files == [previous / "metrics.csv", previous / "fig.png"]
    after = tree(previous)
    assert after.pop("metrics.csv") == b"new\n"
    assert after.pop("fig.png") == b"png"
    before.pop("metrics.csv")
    assert after == before                  # the rest byte for byte
    assert siblings(previous) == []         # staging folder gone


@pytest.mark.parametrize("error", [RuntimeError("boom"), KeyboardInterrupt()])
def test_a_failed_or_interrupted_run_leaves_the_folder_as_it_was(previous,
                                                                 error):
    before = tree(previous)
    with pytest.raises(type(error)) as info:
        with staging.StagedOutput(previous) as stage:
            stage.phase = "while drawing the figures"
            (stage.dir / "metrics.csv").write_text("half new")
            raise error
    assert tree(previous) == before
    assert siblings(previous) == []
    if isinstance(error, KeyboardInterrupt):
        assert isinstance(info.value, rp.Interrupted)
        assert str(info.value) == (
            f"interrupted while drawing the figures; previous results in "
            f"{previous} left untouched")


def test_an_interrupted_first_run_leaves_nothing(tmp_path):
    out = tmp_path / "new" / "figs"
    with pytest.raises(rp.Interrupted, match="nothing written"):
        with staging.StagedOutput(out) as stage:
            (stage.dir / "metrics.csv").write_text("half new")
            raise rp.Interrupted("during the grid (3/22 runs done)")
    assert not out.exists()
    assert list(out.parent.iterdir()) == []


def test_an_unwritable_folder_fails_before_any_work(tmp_path):
    (tmp_path / "afile").write_text("a file, not a folder")
    with pytest.raises(OSError):
        with staging.StagedOutput(tmp_path / "afile" / "figs"):
            pytest.fail("entered")


def test_a_crash_during_the_moves_is_marked(previous, monkeypatch):
    """Killed half-way through the moves (emulated: os.replace fails on
    the second file), the folder says so, and a later complete run that
    rewrites the listed files removes the mark."""
    real_replace = os.replace
    calls = []

    def crash_on_second(src, dst):
        if not str(dst).endswith(".txt"):           # not the marker itself
            calls.append(dst)
            if len(calls) == 2:
                raise OSError("emulated crash")
        return real_replace(src, dst)

    monkeypatch.setattr(staging.os, "replace", crash_on_second)
    with pytest.raises(OSError, match="emulated"):
        with staging.StagedOutput(previous) as stage:
            for name in ("metrics.csv", "claims.md"):
                (stage.dir / name).write_text("new")
            stage.commit([stage.dir / "metrics.csv", stage.dir / "claims.md"])
    # a real mix: the first file is new, the second still the old one
    assert (previous / "metrics.csv").read_text() == "new"
    assert (previous / "claims.md").read_text() == "previous claims.md\n"
    markers = sorted(previous.glob("INCOMPLETE-*.txt"))
    assert len(markers) == 1
    listed = markers[0].read_text(encoding="utf-8")
    assert "metrics.csv" in listed and "claims.md" in listed
    monkeypatch.setattr(staging.os, "replace", real_replace)
    notes = []
    with staging.StagedOutput(previous, note=notes.append) as stage:
        for name in ("metrics.csv", "claims.md"):
            (stage.dir / name).write_text("newer")
        stage.commit([stage.dir / "metrics.csv", stage.dir / "claims.md"])
    assert any("INCOMPLETE" in n for n in notes)
    assert not list(previous.glob("INCOMPLETE-*"))
    assert (previous / "claims.md").read_text() == "newer"
    assert (previous / "p3dx_metrics.csv").read_text() == "another command's\n"


def test_a_ctrl_c_during_the_moves_waits_for_them(previous, monkeypatch):
    real_replace = os.replace
    sent = []

    def replace_then_interrupt(src, dst):
        if not sent and not str(dst).endswith(".txt"):
            sent.append(dst)
            os.kill(os.getpid(), signal.SIGINT)
        return real_replace(src, dst)

    monkeypatch.setattr(staging.os, "replace", replace_then_interrupt)
    names = ("metrics.csv", "claims.md", "fig.png")
    with pytest.raises(rp.Interrupted, match="after the results were "
                       "complete; the new results are in"):
        with staging.StagedOutput(previous) as stage:
            for name in names:
                (stage.dir / name).write_text("new")
            stage.commit([stage.dir / n for n in names])
    assert sent
    for name in names:                       # every file moved all the same
        assert (previous / name).read_text() == "new"
    assert not list(previous.glob("INCOMPLETE-*"))
    assert siblings(previous) == []


def test_leftovers_of_a_killed_run_are_named(previous):
    left = previous.parent / f"{previous.name}.partial-99999-abc"
    left.mkdir()
    notes = []
    with staging.StagedOutput(previous, note=notes.append):
        pass
    assert any(str(left) in n for n in notes)
    assert left.is_dir()                     # named, not deleted


# ------------------------------------------------------------- run_grid
def _tasks():
    return rp.build_tasks(["fl1"], ["line"], 2, "sim")    # 5 short runs


class _InterruptingProgress(rp.Progress):
    """Sends this process a SIGINT when the first run is reported."""

    def __init__(self, total):
        import io
        super().__init__(total, stream=io.StringIO())
        self.sent = False

    def update(self, n=1, what=""):
        super().update(n, what)
        if not self.sent:
            self.sent = True
            os.kill(os.getpid(), signal.SIGINT)


@pytest.mark.parametrize("where", ["in-process", "own pool", "executor"])
def test_ctrl_c_stops_the_grid(where):
    tasks = _tasks()
    bar = _InterruptingProgress(len(tasks))
    before = set(multiprocessing.active_children())
    handler = signal.getsignal(signal.SIGINT)
    with pytest.raises(rp.Interrupted) as info:
        if where == "executor":
            with ThreadPoolExecutor(1) as ex:
                rp.run_grid(tasks, executor=ex, progress=bar)
        else:
            rp.run_grid(tasks, jobs=1 if where == "in-process" else 2,
                        progress=bar)
    assert bar.sent
    assert str(info.value).startswith("interrupted during the grid (")
    done = int(str(info.value).split("(")[1].split("/")[0])
    assert 1 <= done <= len(tasks)
    assert signal.getsignal(signal.SIGINT) is handler      # restored
    # the pool's workers are gone, not left running
    assert not set(multiprocessing.active_children()) - before


def test_a_grid_after_an_interrupted_one_runs():
    tasks = _tasks()
    with pytest.raises(rp.Interrupted):
        rp.run_grid(tasks, jobs=2, progress=_InterruptingProgress(len(tasks)))
    results = rp.run_grid(tasks, jobs=2)
    assert [r.task for r in results] == tasks
