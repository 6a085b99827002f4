"""Calibration fits: torque-coefficient tables and the angular sensitivity of eq. 18."""
