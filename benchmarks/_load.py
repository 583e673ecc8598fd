"""The "busy" condition of the latency benchmarks: other processes keeping the machine's cores saturated."""

from __future__ import annotations

import multiprocessing as mp
from collections.abc import Iterator
from contextlib import contextmanager


def _spin(stop) -> None:
    x = 0
    while not stop.is_set():
        x = (x * 1103515245 + 12345) % 2**31


@contextmanager
def busy_cores(hogs: int) -> Iterator[None]:
    """``hogs`` processes spinning on the CPU while the block runs (0: the machine as it is)."""
    stop = mp.Event()
    procs = [mp.Process(target=_spin, args=(stop,)) for _ in range(hogs)]
    for p in procs:
        p.start()
    try:
        yield
    finally:
        stop.set()
        for p in procs:
            p.join()
