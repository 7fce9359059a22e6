"""Fixtures of the simulator's tests: the shipped profiles' settings, read as simulate_bag reads them."""
import pytest

from handeye_ata.simulation.settings import load_settings


@pytest.fixture
def ecm_settings():
    return lambda *assignments: load_settings('ecm', (), assignments)


@pytest.fixture
def kuka_settings():
    return lambda *assignments: load_settings('kuka', (), assignments)
