"""wind_replay's entry point: one BLAS thread, then :func:`.replay.main`.

The batch paths multiply thin arrays (n x 3 by 3 x 6 and the like): a BLAS thread pool
brings nothing there, and on a machine whose cores are busy its threads wait for one
(measured on the 2-core benchmark machine under load: the fusion of a 200 s log 2 to
10 times slower per product). The setting must precede numpy's import, so it is made
here, before :mod:`.replay` is imported; a value the user set is kept.
"""

from __future__ import annotations

import os

#: The thread-count variables of the BLAS libraries numpy may be built with.
BLAS_THREADS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def main(argv: list[str] | None = None) -> int:
    for name in BLAS_THREADS:
        os.environ.setdefault(name, "1")
    from wind_vector_estimator.cli.replay import main as replay_main

    return replay_main(argv)
