"""Compiled kernels (numba) of the core's hot loops, the same arithmetic as the numpy paths.

* :mod:`.coefficients`: a coefficient map's curves packed into flat arrays, and the C_Q
  inversion (method eq. 17) and the inflow of eqs. 16-17 over arrays, element by element
  (two elements at a time).
* :mod:`.observer`: the counter-torque observer's recursion (eqs. 13-15) over a run of
  regular samples.
* :mod:`.estimator`: a rotor estimator's run of regular samples (gate, observer, inflow,
  status), what ``RotorEstimator.process_batch`` runs.
* :mod:`.thrust`: the rotor thrust and its variance (eqs. 2, T1, T2) over arrays.
* :mod:`.vector`: the linear vector fusion (recursion, lag gate, outputs), sample after
  sample.
* :mod:`.fusion_input`: the fusion's check that a rotor's estimates are usable, over
  its arrays.
* :mod:`.drag`: the drag force on the body and its covariance (eqs. D1-D3), row by
  row, with the 3x3 symmetric root of eq. D3 by Jacobi rotations.

Every kernel is ``numba.njit`` with the options of :data:`.coefficients.JIT` (cached, no
GIL, no fastmath; the kernels that allocate nothing also without array reference
counting, :data:`.coefficients.NO_REFCOUNT_JIT`, the rotor kernels' helpers inlined,
:data:`.coefficients.INLINE_JIT`): IEEE arithmetic in the order the numpy and
per-sample paths use, so the results are theirs (bit for bit where those are a plain
per-element loop). The compiled code is cached in ``__pycache__`` beside this package;
``tools/bootstrap.py`` compiles it after the build (:mod:`.warmup`), so processes load
it instead of compiling it.
"""
