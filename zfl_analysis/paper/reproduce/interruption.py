"""Ctrl-C during a reproduction: what was interrupted, and SIGINT handlers.

A reproduction spends its time in three kinds of code, and a Ctrl-C must
stop each within a second or so without leaving a worker, a lock or a
half-written folder behind:

- waiting on an executor (local processes, Dask): an exception raised
  asynchronously inside ``concurrent.futures`` can leave its locks held,
  so while waiting SIGINT only sets a flag (:func:`sigint_flag`) that the
  waiting loop polls;
- running a simulation in this process: CasADi (the NMPC controller) runs
  Python's signal handler inside its solver and turns the
  ``KeyboardInterrupt`` into a failed solve, which the controller survives;
  so the handler of :func:`sigint_at_next_line` raises it at the next line
  of *Python* code instead (via a one-shot trace function);
- cleaning up or moving files into place: :func:`sigint_deferred` records
  a SIGINT and lets the short critical section finish.

Handlers can only be installed from the main thread; elsewhere these
context managers change nothing (a SIGINT never reaches another thread).
Nor do they when SIGINT is ignored (``nohup``, ``cmd &`` in a script).
"""
import _thread
from contextlib import contextmanager
import signal
import sys
import threading

__all__ = ["Interrupted", "sigint_flag", "sigint_at_next_line",
           "sigint_deferred"]


class Interrupted(KeyboardInterrupt):
    """A Ctrl-C that stopped a reproduction, saying what it stopped.

    A :class:`KeyboardInterrupt`, so ``except KeyboardInterrupt`` still
    catches it. ``str()`` is one line, e.g. ``interrupted during the grid
    (37/120 runs done); previous results in paper_figures left untouched``.

    Parameters
    ----------
    what : str
        What was running (``"during the grid (3/22 runs done)"``).
    outcome : str, optional
        What became of the output folder.
    """

    def __init__(self, what, outcome=""):
        super().__init__(what, outcome)
        self.what, self.outcome = what, outcome

    def __str__(self):
        return "interrupted " + self.what + (
            f"; {self.outcome}" if self.outcome else "")


def _in_main_thread():
    return threading.current_thread() is threading.main_thread()


@contextmanager
def _handler(handler):
    """Install `handler` for SIGINT (main thread only); restore on exit.

    Not if SIGINT is ignored: whoever started this process meant it to be
    (a shell starts background commands so), and the handler would undo it.
    """
    if (not _in_main_thread()
            or signal.getsignal(signal.SIGINT) is signal.SIG_IGN):
        yield
        return
    previous = signal.signal(signal.SIGINT, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


@contextmanager
def sigint_flag():
    """While active, SIGINT sets the yielded :class:`threading.Event` and
    raises nothing (the caller polls it)."""
    flag = threading.Event()
    with _handler(lambda signum, frame: flag.set()):
        yield flag


# A trace function that raises once: Python calls it before the next line
# (or call) of Python code in the frames it was set on, and unsets it after
# it raises.
def _raise_keyboard_interrupt(frame, event, arg):
    raise KeyboardInterrupt


# While armed: the frames whose f_trace we replaced, with what they had,
# and the trace function we replaced (a debugger's or coverage's), so
# that disarming gives them back.
_armed = []
_replaced_trace = []
_REARM = 0.25        # s between re-armings while an interrupt is pending


def _arm(frame):
    _disarm()
    _replaced_trace.append(sys.gettrace())
    while frame is not None:
        _armed.append((frame, frame.f_trace))
        frame.f_trace = _raise_keyboard_interrupt
        frame = frame.f_back
    sys.settrace(_raise_keyboard_interrupt)


def _disarm():
    """Cancel an armed interruption; True if one was pending (armed and
    not yet raised)."""
    pending = sys.gettrace() is _raise_keyboard_interrupt
    if _replaced_trace:
        sys.settrace(_replaced_trace.pop())
    while _armed:
        frame, previous = _armed.pop()
        if frame.f_trace is _raise_keyboard_interrupt:
            frame.f_trace = previous
    return pending


@contextmanager
def sigint_at_next_line():
    """While active, SIGINT raises :class:`KeyboardInterrupt` at the next
    line of Python code, even if it arrived inside C code that would have
    swallowed an exception raised there (CasADi's solvers). Yields a
    :class:`threading.Event` set by every SIGINT, for loops that want to
    check it too."""
    flag, done = threading.Event(), threading.Event()
    lock = threading.Lock()

    def rearm():
        # C code that calls Python (CasADi converting arguments) can still
        # swallow the KeyboardInterrupt the trace raises, and Python then
        # drops the trace: simulate the SIGINT again until the block ends.
        # Under `lock`, so that none is simulated once the block is over.
        while not done.wait(_REARM):
            with lock:
                if not done.is_set():
                    _thread.interrupt_main()

    def handler(signum, frame):
        if not flag.is_set():
            flag.set()
            threading.Thread(target=rearm, daemon=True,
                             name="sigint-rearm").start()
        _arm(frame)

    pending = False
    with _handler(handler):
        try:
            yield flag
        finally:
            # Still under `handler`: a SIGINT simulated just before this
            # is handled here (armed, then disarmed and counted below).
            with lock:
                done.set()
            if _in_main_thread():
                pending = _disarm()
    if pending:       # a SIGINT as the block ended: do not lose it
        raise KeyboardInterrupt


@contextmanager
def sigint_deferred():
    """While active, SIGINT is recorded, not raised; yields a list that
    holds one entry per SIGINT received (empty if none). An interruption
    armed by :func:`sigint_at_next_line` and not yet raised is cancelled
    and counted in the list, so the critical section runs to its end and
    the caller still learns of it."""
    got = []
    if _in_main_thread() and _disarm():
        got.append(signal.SIGINT)
    with _handler(lambda signum, frame: got.append(signum)):
        yield got
