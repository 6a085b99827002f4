"""Propeller characteristics: monotone cubic, coefficient maps over (J, rpm), UIUC tables."""
