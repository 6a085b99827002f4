"""Rotor estimates at one stamp -> one wind sample: fusion methods, pairing, notch, pipeline."""
