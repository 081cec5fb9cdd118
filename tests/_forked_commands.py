"""``zfl-analysis`` commands as real processes forked from one interpreter.

The interrupt tests send Ctrl-C and SIGKILL to some twenty real
commands. Started as ``python -m zfl_analysis``, each first spends ~3
CPU-seconds importing python-control, SciPy, Matplotlib and the package
-- a third of the test's cost, and not what the test is about (a Ctrl-C
during the imports is Python's own, and the README promises a prompt stop
only "once running, past its imports").

:class:`Zygote` is one interpreter that has made those imports; each
command is ``os.fork()``-ed from it and runs ``zfl_analysis.cli.main``
exactly as ``python -m zfl_analysis`` would: in its own session and
process group (as a terminal starts it), with Python's default SIGINT
handler, stdin and stdout on ``/dev/null``, its stderr relayed line by
line, ``atexit`` handlers run at the end, and its exit status (or the
signal that killed it) reported as ``Popen.wait`` reports it. Its worker
processes (a process pool, a Dask client) are its own children, as in a
command started from a shell.
"""
import json
import os
import queue
import signal
import subprocess
import sys
import threading

#: Runs in the zygote. Protocol on its stdout, one line each: ``ready``
#: once imported; then per request ``P <pid>``, ``E <stderr line>`` ...,
#: ``X <exit code>`` (negative: killed by that signal).
_ZYGOTE = r"""
import atexit, json, os, sys, traceback
from zfl_analysis.cli import main
import zfl_analysis.paper.reproduce, zfl_analysis.figures
try:
    import zfl_analysis.paper.p3dx_experiments, mujoco
except ImportError:
    pass
out = sys.stdout
out.write("ready\n"); out.flush()
for request in sys.stdin:
    argv = json.loads(request)
    read_end, write_end = os.pipe()
    sys.stdout.flush(); sys.stderr.flush()
    pid = os.fork()
    if pid == 0:
        os.setsid()
        os.close(read_end)
        os.dup2(write_end, 2); os.close(write_end)
        null = os.open(os.devnull, os.O_RDWR)
        os.dup2(null, 0); os.dup2(null, 1); os.close(null)
        status = 1
        try:
            status = main(argv)
        except SystemExit as exc:
            status = exc.code if isinstance(exc.code, int) else 1
        except BaseException:
            traceback.print_exc()
        finally:
            try:
                atexit._run_exitfuncs()
            finally:
                sys.stderr.flush()
                os._exit(status or 0)
    os.close(write_end)
    out.write(f"P {pid}\n"); out.flush()
    with os.fdopen(read_end, errors="replace") as err:
        for line in err:
            out.write("E " + line.rstrip("\n") + "\n"); out.flush()
    _, wait_status = os.waitpid(pid, 0)
    out.write(f"X {os.waitstatus_to_exitcode(wait_status)}\n"); out.flush()
"""


class Zygote:
    """One pre-imported interpreter that forks ``zfl-analysis`` commands.

    Commands run one at a time (:meth:`start` waits for the previous one
    to be reaped). Close with :meth:`close`.
    """

    def __init__(self):
        # A shell started with SIGINT ignored (``pytest &``) passes that
        # on; the zygote and its commands must get the default handler.
        ignored = signal.getsignal(signal.SIGINT) is signal.SIG_IGN
        if ignored:
            signal.signal(signal.SIGINT, signal.default_int_handler)
        try:
            self._proc = subprocess.Popen(
                [sys.executable, "-c", _ZYGOTE], stdin=subprocess.PIPE,
                stdout=subprocess.PIPE, text=True, bufsize=1,
                start_new_session=True)
        finally:
            if ignored:
                signal.signal(signal.SIGINT, signal.SIG_IGN)
        line = self._proc.stdout.readline()
        if line != "ready\n":
            raise RuntimeError(f"the zygote did not start: {line!r}")
        self._current = None

    def start(self, argv):
        """A :class:`ForkedCommand` running ``zfl-analysis argv``."""
        if self._current is not None:
            self._current.wait()
        self._proc.stdin.write(json.dumps([str(a) for a in argv]) + "\n")
        self._proc.stdin.flush()
        self._current = ForkedCommand(self._proc.stdout)
        return self._current

    def run(self, argv, timeout):
        """Run to the end: ``(exit code, stderr text)``."""
        cmd = self.start(argv)
        code = cmd.wait(timeout)
        return code, "\n".join(cmd.all_lines())

    def close(self):
        if self._current is not None:
            try:
                os.killpg(self._current.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            self._current.wait()
        self._proc.stdin.close()
        self._proc.wait(timeout=30)


class ForkedCommand:
    """A forked command: ``pid`` (also its process group), ``lines`` (a
    queue of its stderr lines, then ``None`` at its exit) and
    :meth:`wait`, as ``subprocess.Popen`` gives them."""

    def __init__(self, stream):
        head = stream.readline()
        if not head.startswith("P "):
            raise RuntimeError(f"the zygote did not fork: {head!r}")
        self.pid = int(head[2:])
        self.lines = queue.Queue()
        self.returncode = None
        self._seen = []
        self._done = threading.Event()
        self._reader = threading.Thread(target=self._read, args=(stream,),
                                        daemon=True)
        self._reader.start()

    def _read(self, stream):
        for line in stream:
            kind, text = line[:1], line[2:].rstrip("\n")
            if kind == "E":
                self._seen.append(text)
                self.lines.put(text)
            elif kind == "X":
                self.returncode = int(text)
                break
        self.lines.put(None)
        self._done.set()

    def wait(self, timeout=None):
        """The exit code; ``subprocess.TimeoutExpired`` after `timeout` s."""
        if not self._done.wait(timeout):
            raise subprocess.TimeoutExpired(f"zfl-analysis (pid {self.pid})",
                                            timeout)
        return self.returncode

    def all_lines(self):
        """Every stderr line so far."""
        return list(self._seen)
