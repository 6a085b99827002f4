"""Simulator of the two-rotor test stand: plant, sensors, wind scenarios, node."""
