import pytest

from human_model import Anthropometry, HumanModel


@pytest.fixture(scope="session")
def human_small() -> HumanModel:
    """A 5th-percentile-ish woman, shared by the app tests."""
    return HumanModel.from_anthropometry(Anthropometry(sex="female", stature_m=1.55, mass_kg=55.0))
