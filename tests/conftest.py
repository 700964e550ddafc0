"""Shared fixtures: the canonical vehicles of the thesis, and unit constants."""
import os
import sys

import pytest

sys.path.insert(0, os.path.dirname(__file__))  # for tests/thesis_tables.py

import plants  # noqa: E402

MPH = 0.44704
FT = 0.3048
INCH = 0.0254


@pytest.fixture(scope="session")
def baseline():
    return plants.thesis_baseline()


@pytest.fixture(scope="session")
def riw_baseline():
    return plants.thesis_riw_baseline()


@pytest.fixture(scope="session")
def example_vehicle():
    return plants.thesis_example_vehicle()
