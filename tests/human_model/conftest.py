import numpy as np
import pytest

from human_model import Anthropometry, HumanModel


@pytest.fixture(scope="session")
def human() -> HumanModel:
    return HumanModel.from_anthropometry(Anthropometry(sex="male", stature_m=1.75, mass_kg=75.0))


@pytest.fixture(scope="session")
def woman() -> HumanModel:
    return HumanModel.from_anthropometry(Anthropometry(sex="female", stature_m=1.62, mass_kg=61.0))


def _random_posture(human: HumanModel, rng: np.random.Generator, dofs=None) -> np.ndarray:
    """Neutral posture with the given DOF (all by default) drawn uniformly inside their limits."""
    q = human.q_neutral()
    for i, name in enumerate(human.dof_names):
        if dofs is None or name in dofs:
            q[7 + i] = rng.uniform(human.lower_limits_rad[i], human.upper_limits_rad[i])
    return q


@pytest.fixture(scope="session")
def random_posture():
    return _random_posture
