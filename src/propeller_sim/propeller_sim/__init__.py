"""Simulator of the two-rotor test stand: plant, sensors, wind scenarios, node."""

import wind_vector_estimator  # noqa: F401 - first: one BLAS thread before numpy loads
