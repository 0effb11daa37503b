"""Stops while a sweep saves or spawns its workers: Ctrl-C and SIGTERM ignored while the rows are
written (`ignore_stops`), or only noted while a worker process is spawned (`stops_deferred`)."""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from screwbench.errors import STOP_SIGNALS


@contextmanager
def stops_deferred() -> Iterator[None]:
    """Ctrl-C and SIGTERM only noted inside; the first one noted is raised again on leaving,
    for the handler it had (a KeyboardInterrupt; ignored if it was ignored). Nothing is
    deferred outside the main thread (where signals are not handled) or when a handler was
    installed from C."""
    current = [signal.getsignal(sig) for sig in STOP_SIGNALS]
    if threading.current_thread() is not threading.main_thread() or None in current:
        yield  # a handler installed from C (None) could not be put back
        return
    noted: list[int] = []
    previous = {sig: signal.signal(sig, lambda s, _f: noted.append(s)) for sig in STOP_SIGNALS}
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        if noted:
            signal.raise_signal(noted[0])


def ignore_stops() -> dict[int, Any]:
    """Ignore Ctrl-C and SIGTERM from now on; the handlers they had."""
    return {signum: signal.signal(signum, signal.SIG_IGN) for signum in STOP_SIGNALS}
