"""Unit tests of the pure estimation core (no ROS graph needed)."""

from pathlib import Path

import pytest

DATA = Path(__file__).resolve().parents[1] / "data"


@pytest.fixture(scope="session")
def apce_9x75():
    """(C_Q map, C_F map) of the shipped APC 9x7.5E UIUC data."""
    from wind_vector_estimator.uiuc import load_uiuc

    return load_uiuc(DATA / "apce_9x7.5_uiuc.csv")
