"""Sensorless wind vector estimation for multi-directional-propeller drones.

Importing the package sets one BLAS thread (``OPENBLAS_NUM_THREADS``,
``OMP_NUM_THREADS``, ``MKL_NUM_THREADS`` = 1, unless already set), so it must come before
numpy's first import to take effect (it does in every windvec executable). The
estimator's matrices are 3x3 to 6x6 and its batch products thin: a BLAS thread pool
brings nothing, and its threads spin: measured on the 2-core machine, 8 rotors at 1 kHz
composed took 78 % of a core instead of 63 % (the simulator 88 % instead of 75 %), with
latency p99 80-800 ms instead of 11 ms, and wind_replay's fusion ran 2 to 10 times slower
on a busy machine.
"""

import os as _os

#: The thread-count variables of the BLAS libraries numpy may be built with.
BLAS_THREADS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")

for _name in BLAS_THREADS:
    _os.environ.setdefault(_name, "1")
