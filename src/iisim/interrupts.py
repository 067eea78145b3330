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


class Terminated(KeyboardInterrupt):
    """SIGTERM received (exit status 128 + 15 = 143)."""

    exit_status = 143


def raise_terminated(signum, frame):
    """A SIGTERM handler: raise :class:`Terminated` in the main thread."""
    raise Terminated()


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
        if state.pending is not None and signum == signal.SIGINT:
            previous = state._previous.get(signum, signal.SIG_DFL)
            state.pending = None
            state._restore()
            _deliver(signum, previous, frame)   # second Ctrl-C: do not wait
            return
        state.pending = signum

    # getsignal gives None for a handler not installed from Python: treat it as default
    state._previous = {s: signal.getsignal(s) or signal.SIG_DFL for s in SIGNALS}
    for s in SIGNALS:
        signal.signal(s, hold)
    try:
        yield state
    finally:
        state.deliver()
