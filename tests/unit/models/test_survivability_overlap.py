"""first_overlap finds the pair that the test of every pair finds, without testing every pair."""

import random

import numpy as np
import pytest

from models.materials import builtin_materials
from models.survivability import geometry
from models.survivability.geometry import Component, components_overlap, first_overlap

AL = {m.name: m for m in builtin_materials()}["Al-6061-T6"]


def every_pair(components):
    for k in range(len(components)):
        for j in range(k):
            if components_overlap(components[j], components[k]):
                return j, k
    return None


def random_component(rng: random.Random, k: int) -> Component:
    shape = rng.choice(["sphere", "cylinder", "box"])
    centre = [rng.uniform(-0.4, 0.4) for _ in range(3)]
    if shape == "box":
        return Component(str(k), "", shape, centre, AL, 1e-3,
                         size_m=[rng.uniform(0.01, 0.2) for _ in range(3)])
    axis = np.array([rng.uniform(-1, 1) for _ in range(3)]) if shape == "cylinder" else None
    return Component(str(k), "", shape, centre, AL, 1e-3, radius_m=rng.uniform(0.01, 0.1),
                     length_m=rng.uniform(0.01, 0.3) if axis is not None else 0.0,
                     axis=axis / np.linalg.norm(axis) if axis is not None else None)


@pytest.mark.parametrize("seed", range(20))
def test_first_overlap_is_the_first_pair_of_the_test_of_every_pair(seed):
    rng = random.Random(seed)
    for _ in range(25):
        components = [random_component(rng, k) for k in range(rng.randint(0, 14))]
        assert first_overlap(components) == every_pair(components)


def test_touching_spheres_do_not_overlap():
    a = Component("a", "", "sphere", [0, 0, 0], AL, 1e-3, radius_m=0.5)
    b = Component("b", "", "sphere", [1, 0, 0], AL, 1e-3, radius_m=0.5)
    assert first_overlap([a, b]) is None
    c = Component("c", "", "sphere", [0.99, 0, 0], AL, 1e-3, radius_m=0.5)
    assert first_overlap([a, c]) == (0, 1)


def test_a_thousand_apart_components_need_no_exact_test(monkeypatch):
    calls = []
    monkeypatch.setattr(geometry, "components_overlap", lambda a, b: calls.append(1) or True)
    lattice = [Component(str(i), "", "box" if i % 2 else "sphere",
                         [0.02 * (i % 45), 0.02 * (i // 45 % 45), 0.0], AL, 1e-3,
                         radius_m=0.004, size_m=[0.008] * 3) for i in range(1000)]
    assert first_overlap(lattice) is None
    assert calls == []
