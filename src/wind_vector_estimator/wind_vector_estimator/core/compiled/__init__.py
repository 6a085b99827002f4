"""Compiled kernels (numba) of the core's hot loops, the same arithmetic as the numpy paths.

* :mod:`.coefficients`: a coefficient map's curves packed into flat arrays, and the C_Q
  inversion (method eq. 17) and the inflow of eqs. 16-17 over arrays, element by element.
* :mod:`.observer`: the counter-torque observer's recursion (eqs. 13-15) over a run of
  regular samples.

Every kernel is ``numba.njit(cache=True, nogil=True)``, without fastmath: IEEE arithmetic
in the order the numpy paths use, so the results are theirs (bit for bit wherever the
numpy path is a plain per-element loop). The compiled code is cached in ``__pycache__``
beside this package; ``tools/bootstrap.py`` compiles it after the build (:mod:`.warmup`),
so processes load it instead of compiling.
"""
