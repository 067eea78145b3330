"""Ctrl-C and SIGTERM: where they may not cut, and what SIGTERM becomes.

A batch system's time limit or ``kill`` sends SIGTERM; iisim's command line turns it into
:class:`Terminated`, a kind of :class:`KeyboardInterrupt`, so that everything which cleans
up after Ctrl-C (staging directories, checkpoints) does the same after SIGTERM and the
process exits with status 143 instead of dying mid-write.

:func:`deferred_signals` holds SIGINT and SIGTERM back for a block that must not be cut in
the middle (swapping a finished output directory into place, one nested-sampling
iteration): the signal is recorded and delivered when the block ends, or earlier through
:meth:`Deferral.deliver`. A second Ctrl-C while one is held is delivered at once.
"""

from __future__ import annotations

import contextlib
import os
import signal
import threading

SIGNALS = (signal.SIGINT, signal.SIGTERM)


@contextlib.contextmanager
def signals_kept_for_this_thread():
    """SIGINT and SIGTERM blocked in this thread for the block, so that the threads
    started inside it (numpy's and scipy's BLAS pools, at import) inherit the block and
    the kernel gives those signals to this thread. CPython 3.11 runs a Python signal
    handler only when the main thread next checks for it; a signal taken by a BLAS thread
    (as after Ctrl-Z and ``fg``, or a batch job suspended and resumed) could otherwise
    wait until the run ends. A signal that comes during the block is delivered at its
    end. No effect where ``pthread_sigmask`` does not exist."""
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, SIGNALS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


class Terminated(KeyboardInterrupt):
    """SIGTERM received (exit status 128 + 15 = 143)."""

    exit_status = 143


_caught = None   # the last signal iisim's handlers raised for (see honour_signals)


def raise_terminated(signum, frame):
    """A SIGTERM handler: raise :class:`Terminated` in the main thread."""
    global _caught
    _caught = signum
    raise Terminated()


def raise_interrupted(signum, frame):
    """A SIGINT handler: raise KeyboardInterrupt, as Python's own does (and remember it)."""
    global _caught
    _caught = signum
    raise KeyboardInterrupt()


def honour_signals() -> None:
    """At a safe point of a long loop: raise again a Ctrl-C or SIGTERM whose handler ran
    but whose exception never arrived. A handler's exception is raised wherever the main
    thread is, and C code that clears errors (numpy looking up an attribute of an astropy
    column, say) can swallow it: measured, one SIGINT or SIGTERM in three was lost in the
    middle of a long ECSV write. Only iisim's command line installs the handlers that
    remember; elsewhere this does nothing."""
    global _caught
    if _caught is not None:
        signum, _caught = _caught, None
        raise Terminated() if signum == signal.SIGTERM else KeyboardInterrupt()


def forget_signals() -> None:
    """The signal remembered for :func:`honour_signals` has been dealt with."""
    global _caught
    _caught = None


class Deferral:
    """State of one :func:`deferred_signals` block."""

    def __init__(self):
        self.pending = None          # the signal number held back, if any
        self._previous = {}

    def _restore(self):
        for signum, handler in self._previous.items():
            signal.signal(signum, handler)
        self._previous = {}

    def deliver(self):
        """Restore the handlers and deliver the held signal now (if any)."""
        previous = dict(self._previous)
        self._restore()
        # read only now: a signal that came while the handlers were being restored was
        # still held (and would be lost if the pending one had been read first)
        pending, self.pending = self.pending, None
        if pending is not None:
            _deliver(pending, previous.get(pending, signal.SIG_DFL))


def _deliver(signum, handler, frame=None):
    if callable(handler):
        handler(signum, frame)
    elif handler == signal.SIG_DFL:
        signal.signal(signum, signal.SIG_DFL)
        os.kill(os.getpid(), signum)


@contextlib.contextmanager
def deferred_signals():
    """Hold SIGINT and SIGTERM back during the block (see the module docstring).

    Outside the main thread (where Python cannot install handlers) the block runs as is.
    """
    state = Deferral()
    if threading.current_thread() is not threading.main_thread():
        yield state
        return

    def hold(signum, frame):
        second = state.pending is not None and signum == signal.SIGINT
        state.pending = signum
        if second:
            state.deliver()                     # second Ctrl-C: do not wait

    # getsignal gives None for a handler not installed from Python: treat it as default
    state._previous = {s: signal.getsignal(s) or signal.SIG_DFL for s in SIGNALS}
    for s in SIGNALS:
        signal.signal(s, hold)
    try:
        yield state
    finally:
        state.deliver()
