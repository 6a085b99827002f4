"""Load the core's compiled kernels when a node starts, not with its first sample.

numba loads each kernel's cached machine code at the kernel's first call: about 0.3 s
for all of them in a process. Without this, that time would fall on the first batch of
samples (the first estimates then come 0.3 s late, and a backlog builds up behind them).
:func:`load_kernels` calls every kernel once on tiny inputs
(:func:`core.compiled.warmup.warm`), once per process, before the node reports ready.
"""

from __future__ import annotations

_loaded = False


def load_kernels() -> None:
    """Call every compiled kernel once (once per process)."""
    global _loaded
    if not _loaded:
        from wind_vector_estimator.core.compiled.warmup import warm

        warm()
        _loaded = True
