"""Designs and genes of the tank problem (MODELS.md 6.2, 6.5): decoding, bounds, keys, grid."""

import math
import random

import pytest

from services.optimisation.design import (Design, decode, design_space, encode, parse_design,
                                          variable_bounds)
from services.optimisation.optimiser import Bounds


def gene_space(scenario):
    """The optimiser's gene bounds: integer variables widened by 0.5 on each side."""
    bounds = Bounds(*variable_bounds(scenario))
    return bounds.gene_lower, bounds.gene_upper, bounds.is_integer


def test_variable_bounds_are_the_first_and_last_choice_of_each_variable(scenario):
    assert variable_bounds(scenario) == ([0.0, 1.0, 0.5, 0.0], [2.0, 3.0, 5.0, 1.0],
                                         [True, True, False, True])


def test_gene_bounds_widen_integer_genes_by_half_a_step(scenario):
    # MODELS.md 6.5: integer variables real-coded, bounds widened by 0.5 on each side
    lower, upper, integer = gene_space(scenario)
    assert lower == [-0.5, 0.5, 0.5, -0.5]
    assert upper == [2.5, 3.5, 5.0, 1.5]
    assert integer == [True, True, False, True]


def test_decode_rounds_integer_genes(scenario):
    assert decode(scenario, [0.49, 1.5, 2.0, 0.5]) == Design("Al-6061-T6", 2, 2.0, "cylinder")
    assert decode(scenario, [1.51, 2.49, 2.0, 0.49]) == Design("A316", 2, 2.0, "sphere")


def test_decode_clamps_every_gene_to_its_bounds(scenario):
    lower, upper, _ = gene_space(scenario)
    assert decode(scenario, lower) == Design("Al-6061-T6", 1, 0.5, "sphere")
    assert decode(scenario, upper) == Design("A316", 3, 5.0, "cylinder")
    assert decode(scenario, [-9, -9, -9, -9]) == Design("Al-6061-T6", 1, 0.5, "sphere")
    assert decode(scenario, [9, 9, 9, 9]) == Design("A316", 3, 5.0, "cylinder")


def test_each_choice_gets_an_equal_share_of_the_widened_gene_range(scenario):
    lower, upper, _ = gene_space(scenario)
    counts = {}
    n = 3000
    for i in range(n):
        g = lower[1] + (upper[1] - lower[1]) * (i + 0.5) / n
        k = decode(scenario, [0, g, 1, 0]).tanks
        counts[k] = counts.get(k, 0) + 1
    assert counts == {1: 1000, 2: 1000, 3: 1000}


def test_decode_refuses_non_finite_genes(scenario):
    with pytest.raises(ValueError):
        decode(scenario, [0, 1, math.nan, 0])


def test_encode_decode_round_trip(scenario):
    for d in design_space(scenario, 3):
        assert decode(scenario, encode(scenario, d)) == d


def test_equal_decoded_designs_share_a_key(scenario):
    a = decode(scenario, [0, 1, 1.5, 0])
    b = decode(scenario, [0.2, 1.3, 1.5 + 1e-12, -0.4])
    assert a == b and a.key() == b.key() and hash(a) == hash(b)
    assert a.to_dict() == {"material": "Al-6061-T6", "tanks": 1, "thickness_mm": 1.5,
                           "shape": "sphere"}
    assert parse_design(a.to_dict()) == a


def test_a_design_reads_back_from_its_key_exactly(scenario):
    rng = random.Random(11)
    lower, upper, _ = gene_space(scenario)
    for _ in range(2000):
        d = decode(scenario, [rng.uniform(a, b) for a, b in zip(lower, upper)])
        back = Design.from_key(d.key())
        assert back == d and back.thickness_mm == d.thickness_mm and back.key() == d.key()
    odd = Design("Al|Li 2195", 3, 0.1 + 0.2, "cylinder")  # a user material named with a bar
    assert Design.from_key(odd.key()) == odd


def test_design_space_is_the_full_grid(scenario):
    designs = design_space(scenario, 5)
    assert len(designs) == 3 * 2 * 3 * 5
    assert len({d.key() for d in designs}) == len(designs)
    assert {d.thickness_mm for d in designs} == {0.5, 1.625, 2.75, 3.875, 5.0}
