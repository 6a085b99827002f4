"""The package's import-time settings."""

import os
import subprocess
import sys


def test_importing_the_package_first_sets_one_blas_thread_unless_the_user_set_one():
    """A BLAS thread pool only spins on the estimator's small matrices (it cost 15 % of a
    core per process at 1 kHz): the package asks for one thread before numpy loads."""
    code = ("import wind_vector_estimator, numpy, os; "
            "print(os.environ['OPENBLAS_NUM_THREADS'], os.environ['OMP_NUM_THREADS'])")
    env = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_NUM_THREADS",
                                                            "OMP_NUM_THREADS")}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, check=True).stdout.split()
    assert out == ["1", "1"]
    env["OPENBLAS_NUM_THREADS"] = "4"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, check=True).stdout.split()
    assert out == ["4", "1"]
