"""iisim.interrupts: SIGINT and SIGTERM held back for a block, delivered when it ends."""

import os
import signal

import pytest

from iisim.interrupts import deferred_signals


@pytest.fixture
def received():
    """SIGTERM recorded in a list instead of ending the test process."""
    got = []
    previous = signal.signal(signal.SIGTERM, lambda signum, frame: got.append(signum))
    yield got
    signal.signal(signal.SIGTERM, previous)


def test_a_signal_in_the_block_is_delivered_when_it_ends(received):
    with deferred_signals() as held:
        os.kill(os.getpid(), signal.SIGTERM)
        assert received == [] and held.pending == signal.SIGTERM
    assert received == [signal.SIGTERM]


def test_a_signal_while_the_handlers_are_restored_is_delivered_not_lost(received):
    with deferred_signals() as held:
        restore = held._restore

        def restore_as_a_signal_comes():
            os.kill(os.getpid(), signal.SIGTERM)     # still held: the block's handler
            restore()

        held._restore = restore_as_a_signal_comes
    assert received == [signal.SIGTERM]
