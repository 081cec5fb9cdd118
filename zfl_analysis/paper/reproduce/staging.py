"""Output folders that change all at once: stage every file, then move them in.

A reproduction writes a dozen tables and figures that only make sense
together (claims read the statistics, the statistics read the metrics).
:class:`StagedOutput` has them written into a staging folder beside the
output folder (``DIR.partial-<pid>-<random>``; inside it, as
``DIR/.partial-<pid>-<random>``, when the parent cannot be written or is
another file system) and moves them into ``DIR`` only once the last one
is written, each with :func:`os.replace` (atomic per file; same file
system, so no copy).

So, whatever stops a run before that — an exception, Ctrl-C, SIGKILL, a
full disk — the files already in ``DIR`` are untouched; a run stopped by
Ctrl-C or an exception also removes its staging folder (after SIGKILL it
stays, and the next run into ``DIR`` names it). Files in ``DIR`` that the
run does not write (another command's, e.g. ``reproduce --plant p3dx``'s
``p3dx_*``) are never moved or deleted.

The moves themselves take milliseconds; a Ctrl-C during them is deferred
until they are done. Only SIGKILL or a crash of the machine in those
milliseconds can leave a mix of two runs, and then it is marked: the
moves happen while ``DIR/INCOMPLETE-<pid>.txt`` exists (written before the
first move, removed after the last, listing the files), so a reader who
finds such a file knows the files it lists may come from two runs. The
next complete run that writes all of them removes it. (Durability across
a power cut, i.e. fsync, is not attempted.)
"""
from glob import escape
import os
import shutil
import tempfile
from pathlib import Path

from .interruption import Interrupted, sigint_deferred

__all__ = ["StagedOutput", "MARKER_PREFIX"]

#: Name prefix of the marker that exists while files are moved into place.
MARKER_PREFIX = "INCOMPLETE-"


class StagedOutput:
    """A context manager: files written into :attr:`dir` appear in `out`
    only through :meth:`commit`.

    Parameters
    ----------
    out : str or Path
        The output folder (created, with its parents, on entry).
    note : callable, optional
        Called with one line of text for each leftover of an earlier,
        killed run found on entry.
    command : str
        Named in the marker file.

    Attributes
    ----------
    dir : Path
        The staging folder to write into (created on entry).
    phase : str
        What the run is doing, e.g. ``"while drawing the figures"``: on a
        :class:`KeyboardInterrupt` inside the ``with`` block, the exit
        raises :class:`Interrupted` with this and the fate of `out`
        (an :class:`Interrupted` raised inside keeps its own ``what``).

    Raises
    ------
    OSError
        On entry, if `out` cannot be created or written.

    Examples
    --------
    >>> with StagedOutput(out) as stage:                  # doctest: +SKIP
    ...     path = stage.dir / "table.csv"
    ...     path.write_text("...")
    ...     final = stage.commit([path])                  # out/table.csv
    """

    def __init__(self, out, note=None, command="zfl-analysis"):
        self.out = Path(out)
        self.note = note or (lambda text: None)
        self.command = command
        self.phase = "while starting"
        self.dir = None
        self.committed = False
        self._created = False
        self._had_files = False

    # ------------------------------------------------------------ entry
    def __enter__(self):
        self._created = not self.out.exists()
        self.out.mkdir(parents=True, exist_ok=True)
        try:
            # Fail now, not after an hour of simulation: the moves at the
            # end need `out` to be writable.
            with tempfile.TemporaryFile(dir=self.out, prefix=".write-test-"):
                pass
            self._had_files = any(self.out.iterdir())
            self._report_leftovers()
            self.dir = _make_staging_dir(self.out)
        except BaseException:
            self._remove_out_if_created()
            raise
        return self

    def _remove_out_if_created(self):
        if self._created:
            try:
                self.out.rmdir()          # only if still empty
            except OSError:
                pass

    def _report_leftovers(self):
        real = self.out.resolve()
        for path in (sorted(real.parent.glob(escape(real.name)
                                             + ".partial-*"))
                     + sorted(real.glob(".partial-*"))):
            if path.is_dir():
                self.note(f"note: {path} is left from an interrupted run "
                          f"(not used; delete it)")
        for marker in sorted(self.out.glob(f"{MARKER_PREFIX}*.txt")):
            self.note(f"note: {marker}: a run was killed while moving its "
                      "files into place; the files it lists may mix two "
                      "runs")

    # ----------------------------------------------------------- commit
    def commit(self, files):
        """Move `files` (paths inside :attr:`dir`) into `out`; their new paths.

        A SIGINT during the moves is deferred until they are done, then
        raised as :class:`Interrupted` (the new results are complete).
        """
        names = [Path(f).resolve().relative_to(self.dir.resolve())
                 for f in files]
        names = list(dict.fromkeys(names))
        marker = self.out / f"{MARKER_PREFIX}{os.getpid()}.txt"
        with sigint_deferred() as got:
            _write_atomically(marker, (
                f"{self.command} (process {os.getpid()}) is moving the files "
                f"below from\n{self.dir}\ninto this folder. If this file is "
                "still here, it was stopped part-way and the files below may"
                "\nmix two runs: run the command again.\n\n")
                + "".join(f"{n.as_posix()}\n" for n in names))
            for name in names:
                target = self.out / name
                target.parent.mkdir(parents=True, exist_ok=True)
                os.replace(self.dir / name, target)
            os.unlink(marker)
            self.committed = True
            self._remove_markers_covered_by(names)
            shutil.rmtree(self.dir, ignore_errors=True)
        if got:
            raise Interrupted("after the results were complete",
                              f"the new results are in {self.out}")
        return [self.out / name for name in names]

    def _remove_markers_covered_by(self, names):
        # A killed run's marker is stale once every file it lists has
        # been rewritten by one complete run.
        written = {n.as_posix() for n in names}
        for marker in self.out.glob(f"{MARKER_PREFIX}*.txt"):
            try:
                listed = marker.read_text(encoding="utf-8").split("\n\n", 1)
            except (OSError, UnicodeDecodeError):
                continue
            if len(listed) == 2 and set(listed[1].split()) <= written:
                marker.unlink(missing_ok=True)

    # ------------------------------------------------------------- exit
    def __exit__(self, exc_type, exc, tb):
        if self.committed or self.dir is None:
            return False
        with sigint_deferred():           # a second Ctrl-C: clean up anyway
            shutil.rmtree(self.dir, ignore_errors=True)
            self._remove_out_if_created()
        if exc_type is None or not issubclass(exc_type, KeyboardInterrupt):
            return False
        if self._had_files:
            outcome = f"previous results in {self.out} left untouched"
        else:
            outcome = f"nothing written to {self.out}"
        if self.dir.exists():
            outcome += f" (could not remove {self.dir})"
        if isinstance(exc, Interrupted):
            exc.outcome = outcome
            return False
        raise Interrupted(self.phase, outcome) from exc


def _make_staging_dir(out):
    """A new, empty staging folder on the same file system as `out`."""
    real = Path(out).resolve()
    suffix = f".partial-{os.getpid()}-"
    try:
        # Beside `out` when that is the same file system (os.replace
        # cannot cross file systems: `out` may be a mount point).
        if os.stat(real.parent).st_dev == os.stat(real).st_dev:
            return Path(tempfile.mkdtemp(prefix=real.name + suffix,
                                         dir=real.parent))
    except OSError:                       # the parent is not writable
        pass
    return Path(tempfile.mkdtemp(prefix=suffix, dir=real))


def _write_atomically(path, text):
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)
