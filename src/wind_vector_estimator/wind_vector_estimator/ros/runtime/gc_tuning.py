"""Keep Python's garbage collector out of a 1 kHz loop.

A full collection traverses every object the collector tracks; a running stack holds
tens of thousands (rclpy, numpy, the nodes), so a collection stalls the process for
tens of milliseconds, i.e. tens of late samples. Per-message objects die by reference
counting and the stack makes no reference cycles in its loops, so after start-up the
start-up heap is frozen (never traversed again) and collections are made rarer.
Measured: composed-mode latency p99 8.1 ms -> about 1 ms (see docs/benchmarks.md).
"""

import gc

#: Allocations (minus deallocations) between generation-0 collections (CPython: 700).
GEN0_THRESHOLD = 20_000


def enter_steady_state() -> None:
    """Call once every node is constructed: collect, freeze the heap, collect rarely."""
    gc.collect()
    gc.freeze()
    _, gen1, gen2 = gc.get_threshold()
    gc.set_threshold(GEN0_THRESHOLD, gen1, gen2)
