"""Ctrl-C and SIGKILL sent to a real ``zfl-analysis reproduce``.

Each test starts the command in its own process group (as a terminal
does; forked from an interpreter that has already imported the package,
``tests/_forked_commands.py``, which saves ~3 CPU-s of imports per
command; ``tests/test_cli.py`` runs the installed console script itself), waits for a line it prints on stderr (so the moment is reached
whatever the machine's speed: the announcement of the grid, the first
progress line, the statistics, a figure) and sends the signal to the whole
group, workers included, like Ctrl-C at a terminal. ``proc.wait(timeout=)``
is only a guard against a hang (an earlier version hung for ever in 2 of
6 such interrupts); no duration is asserted.

The output folder starts with the files of an earlier run *with different
contents* than this run would write (a real earlier run of the same
command writes the same bytes, so it could not show a mix), plus files of
another command. After every interruption the folder must be byte for
byte what it was, and no staging folder may remain beside it (except
after SIGKILL, which cannot be handled; then the next run names it).
The last test lets a run finish into the same folder: it replaces its own
files and keeps the others.

Deselect with ``-m "not interrupt"``.
"""
import os
import queue
import re
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from _forked_commands import Zygote

pytestmark = pytest.mark.interrupt

#: Seconds an interrupted command may take to exit before it counts as
#: hung (generous: the machine is shared; the command needs well under 1 s).
HANG_GUARD = 20
#: Seconds to wait for the line that marks the moment to interrupt.
LINE_GUARD = 240

# --batch-size 1: one run per lock-step chunk, so the grid has 22 tasks
# to interrupt (whole chunks would finish it in a few of them)
SMALL = ["--quick", "--controllers", "zfl,fl1", "--scenarios", "line",
         "--seeds", "2", "--batch-size", "1"]
RUNS = 22             # sim 10 + real robot 10 + omega_rpm 2
#: What the SMALL grid writes (controllers zfl, fl1; scenario line).
WRITTEN = (["metrics.csv", "metrics_real_robot.csv", "metrics_omega_rpm.csv",
            "run_statistics.csv", "summary.md", "summary_real_robot.md",
            "statistics.csv", "statistics.md", "statistics_real_robot.csv",
            "statistics_real_robot.md", "omega_max_ablation.md", "claims.md",
            "timings.csv", "README.md"]
           + [f"{stem}.{ext}" for stem in (
               "fig05_membership_functions", "fig07_scenarios",
               "fig08_tracking_line", "fig13_metrics_noise_free",
               "fig14_metrics_low_noise", "fig15_metrics_high_noise")
              for ext in ("png", "svg")])
#: What ``reproduce --plant p3dx --quick --controllers fl1 --scenarios
#: line`` writes.
WRITTEN_P3DX = ["p3dx_metrics.csv", "p3dx_fig_tracking_line.png",
                "p3dx_fig_summary_none.png", "p3dx_fig_summary_low.png",
                "p3dx_fig_summary_high.png", "p3dx_kinematic_vs_physics.csv",
                "p3dx_kinematic_vs_physics.md",
                "p3dx_fig_kinematic_vs_physics.png",
                "p3dx_fig_tracking_line_50ms.png", "p3dx_sensitivity.csv",
                "p3dx_runs.csv", "p3dx_summary.csv", "p3dx_start_poses.csv",
                "p3dx_timings.csv"]
# Lines the command may print besides its last one.
PROGRESS = re.compile(r"^(\[|grid: |p3dx grids: |statistics: |figures?: "
                      r"|note: )")


def tree(folder):
    folder = Path(folder)
    return {p.relative_to(folder).as_posix(): p.read_bytes()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def leftovers(out):
    """Staging folders of `out` (beside it or inside it)."""
    return (sorted(out.parent.glob(out.name + ".partial-*"))
            + sorted(out.glob(".partial-*")))


def make_previous(out, names):
    """`out` holding an earlier run's `names` and another command's files."""
    out.mkdir(parents=True)
    for name in names:
        (out / name).write_bytes(f"earlier run: {name}\n".encode())
    (out / "p3dx_notes.md").write_text("another command's\n")
    (out / "mine").mkdir()
    (out / "mine" / "draft.txt").write_text("not the command's\n")
    return tree(out)


@pytest.fixture(scope="module")
def zygote():
    """The interpreter the commands are forked from (tests/_forked_commands:
    real processes, signals and exit statuses; the ~3 CPU-s of imports
    paid once per test process instead of once per command)."""
    z = Zygote()
    yield z
    z.close()


def interrupt(zygote, argv, when, sig=signal.SIGINT):
    """Run ``zfl-analysis argv``; when a stderr line matches `when`, send
    `sig` to its process group. Returns ``(status, lines after the
    signal)``; fails if the line never comes or the command hangs."""
    proc = zygote.start(argv)
    lines = proc.lines
    try:
        seen = []
        while True:
            try:
                line = lines.get(timeout=LINE_GUARD)
            except queue.Empty:
                pytest.fail(f"no line matching {when!r} in {LINE_GUARD} s: "
                            f"{seen[-5:]}")
            if line is None:
                pytest.fail(f"ended (status {proc.wait()}) before a line "
                            f"matching {when!r}: {seen[-5:]}")
            seen.append(line)
            if re.search(when, line):
                break
        os.killpg(proc.pid, sig)
        try:
            status = proc.wait(timeout=HANG_GUARD)
        except subprocess.TimeoutExpired:
            pytest.fail(f"still running {HANG_GUARD} s after {sig.name} at "
                        f"{line!r}")
        after = []
        while not lines.empty():
            item = lines.get()
            if item is not None:
                after.append(item)
        return status, after
    finally:
        try:                       # nothing of it may outlive the test
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        proc.wait()


def assert_one_line(status, after, what):
    """Status 130, no traceback, last line says `what` (a regex)."""
    text = "\n".join(after)
    assert status == 130, text
    assert "Traceback" not in text, text
    assert after and re.fullmatch(r"zfl-analysis: interrupted " + what,
                                  after[-1]), text
    assert all(PROGRESS.match(l) for l in after[:-1]), text


@pytest.fixture(scope="module")
def out(tmp_path_factory):
    folder = tmp_path_factory.mktemp("interrupt") / "paper_figures"
    return folder, make_previous(folder, WRITTEN)


def untouched(out, before):
    return (f"previous results in {re.escape(str(out))} left untouched")


# ----------------------------------------------------------------- SIGINT
# The hang was a race (2 of 6 interrupts before the fix); the fix removes
# the blocking wait itself (workers ignore SIGINT and are terminated);
# three tries (and the eight other interrupts of a local pool below)
# guard it without doubling the suite's longest part.
@pytest.mark.parametrize("i", range(3))
def test_ctrl_c_mid_grid_on_local_processes(out, i, zygote):
    folder, before = out
    status, after = interrupt(zygote, ["reproduce", *SMALL, "--jobs", "2", "--out",
                               folder], rf"^\[1/{RUNS}\]")
    assert_one_line(status, after, rf"during the grid \(\d+/{RUNS} runs "
                    rf"done\); {untouched(folder, before)}")
    assert tree(folder) == before
    assert leftovers(folder) == []


@pytest.mark.parametrize("when, what", [
    (r"^grid: ", r"during the grid( \(\d+/22 runs done\))?"),
    (r"^statistics: ", r"while computing the statistics"),
    (r"^figures: ", r"while drawing the figures"),
])
def test_ctrl_c_at_other_moments(out, when, what, zygote):
    folder, before = out
    status, after = interrupt(zygote, ["reproduce", *SMALL, "--jobs", "2", "--out",
                               folder], when)
    assert_one_line(status, after, what + "; " + untouched(folder, before))
    assert tree(folder) == before
    assert leftovers(folder) == []


def test_ctrl_c_mid_grid_in_process(out, zygote):
    folder, before = out
    status, after = interrupt(zygote, ["reproduce", *SMALL, "--jobs", "1", "--out",
                               folder], rf"^\[1/{RUNS}\]")
    assert_one_line(status, after, rf"during the grid \(\d+/{RUNS} runs "
                    rf"done\); {untouched(folder, before)}")
    assert tree(folder) == before


def test_ctrl_c_inside_an_nmpc_solve_in_process(out, zygote):
    """CasADi runs the SIGINT handler inside its solver and makes the
    KeyboardInterrupt a failed solve; the run must stop all the same."""
    folder, before = out
    status, after = interrupt(zygote, ["reproduce", "--quick", "--controllers",
                               "nmpc", "--scenarios", "line", "--seeds", "1",
                               "--batch-size", "1", "--jobs", "1", "--out",
                               folder], r"^\[1/\d+\]")
    assert_one_line(status, after, r"during the grid \(\d+/\d+ runs "
                    rf"done\); {untouched(folder, before)}")
    assert tree(folder) == before


def test_ctrl_c_of_a_first_run_leaves_nothing(tmp_path, zygote):
    folder = tmp_path / "new"
    status, after = interrupt(zygote, ["reproduce", *SMALL, "--jobs", "2", "--out",
                               folder], r"^statistics: ")
    assert_one_line(status, after, r"while computing the statistics; "
                    rf"nothing written to {re.escape(str(folder))}")
    assert list(tmp_path.iterdir()) == []


# The suite's one Dask LocalCluster (conftest.dask_client): its processes
# are the pytest worker's children, outside the process group the Ctrl-C
# is sent to, so it reaches the command only, as with a remote cluster;
# sharing it saves starting a scheduler and two fresh worker interpreters
@pytest.mark.xdist_group("dask_local_cluster")      # conftest.DASK_CLUSTER
def test_ctrl_c_mid_grid_on_dask(out, dask_client, zygote):
    folder, before = out
    scheduler = dask_client.scheduler.address
    status, after = interrupt(zygote, ["reproduce", *SMALL, "--scheduler", scheduler,
                               "--out", folder], rf"^\[1/{RUNS}\]")
    assert_one_line(status, after, rf"during the grid \(\d+/{RUNS} runs "
                    rf"done\); {untouched(folder, before)}")
    assert tree(folder) == before


# ---------------------------------------------------------------- SIGKILL
@pytest.mark.parametrize("when", [r"^statistics: ", r"^figure: "])
def test_sigkill_after_the_grid_leaves_the_previous_results(out, when, zygote):
    folder, before = out
    status, after = interrupt(zygote, ["reproduce", *SMALL, "--jobs", "2", "--out",
                               folder], when, signal.SIGKILL)
    assert status == -signal.SIGKILL
    assert tree(folder) == before
    # the staging folder stays (nothing can run on SIGKILL), beside DIR
    assert leftovers(folder) and all(
        p.parent == folder.parent and p.is_dir() for p in leftovers(folder))


# ---------------------------------------------------------------- p3dx
P3DX = ["reproduce", "--plant", "p3dx", "--quick", "--controllers", "fl1",
        "--scenarios", "line"]


@pytest.fixture(scope="module")
def p3dx_out(tmp_path_factory):
    pytest.importorskip("mujoco")
    folder = tmp_path_factory.mktemp("interrupt_p3dx") / "paper_figures"
    # another command's files: reproduce's own, and a README index
    return folder, make_previous(folder, WRITTEN_P3DX + ["metrics.csv",
                                                         "README.md"])


@pytest.mark.parametrize("when, sig", [
    (r"^p3dx grids: ", signal.SIGINT),
    # after its first chunk (one controller's lock-step batches: the quick
    # grid of fl1 on the line is two chunks, 6 and 13 runs)
    (r"^\[\d+/\d+\]", signal.SIGINT),
    (r"^\[\d+/\d+\]", signal.SIGKILL),
])
def test_interrupting_reproduce_p3dx(p3dx_out, when, sig, zygote):
    folder, before = p3dx_out
    status, after = interrupt(zygote, [*P3DX, "--out", folder], when, sig)
    if sig == signal.SIGINT:
        assert_one_line(status, after, r"during the (p3dx grids|grid \(\d+/"
                        r"\d+ runs done\)); " + untouched(folder, before))
        assert leftovers(folder) == []
    else:
        assert status == -signal.SIGKILL
    assert tree(folder) == before


def test_a_complete_p3dx_run_keeps_the_other_files(p3dx_out, zygote):
    folder, before = p3dx_out
    killed = leftovers(folder)                  # from the SIGKILL above
    status, stderr = zygote.run([*P3DX, "--out", folder], timeout=600)
    assert status == 0, stderr
    for path in killed:
        assert f"note: {path} is left from an interrupted run" in stderr
        shutil.rmtree(path)
    assert leftovers(folder) == []
    after = tree(folder)
    for name in WRITTEN_P3DX:
        assert after.pop(name) != before.pop(name), name
    assert after == before


# ------------------------------------------------------ and then complete
def test_a_complete_run_replaces_its_files_and_keeps_the_others(out, zygote):
    """Last: a run into the folder the interrupts left alone completes."""
    folder, before = out
    killed = leftovers(folder)                  # from the SIGKILL tests
    status, stderr = zygote.run(["reproduce", *SMALL, "--jobs", "2",
                                 "--out", folder], timeout=600)
    assert status == 0, stderr
    for path in killed:
        assert f"note: {path} is left from an interrupted run" in stderr
        shutil.rmtree(path)
    assert leftovers(folder) == []
    assert not list(folder.glob("INCOMPLETE-*"))
    after = tree(folder)
    for name in WRITTEN:
        assert not after.pop(name).startswith(b"earlier run: "), name
        before.pop(name)
    assert after == before              # the other command's, byte for byte
    index = (folder / "README.md").read_text(encoding="utf-8")
    assert "`p3dx_*` (1 files" in index
