"""Quality measures of a front (MODELS.md 7): services/optimisation/quality.py. Both objectives
maximised."""

from __future__ import annotations

import math
import random

import pytest

from services.optimisation.quality import (
    hypervolume_2d,
    hypervolume_ratio,
    ideal_nadir,
    non_dominated,
    normalise,
    normalised_hypervolume,
)


def dominates(a, b):
    """The definition: at least as good in both objectives and not equal (maximisation)."""
    return a[0] >= b[0] and a[1] >= b[1] and tuple(a) != tuple(b)


def _brute_force_non_dominated(points):
    return [i for i, p in enumerate(points) if not any(dominates(q, p) for q in points)]


# --------------------------------------------------------------------------- non-dominated set


def test_non_dominated_set_of_a_hand_made_case():
    points = [(0.1, 0.9), (0.5, 0.5), (0.4, 0.4), (0.9, 0.1), (0.5, 0.2), (0.9, 0.05)]
    assert non_dominated(points) == [0, 1, 3]


def test_duplicates_of_a_non_dominated_point_are_all_kept():
    assert non_dominated([(1.0, 0.0), (0.0, 1.0), (1.0, 0.0), (0.5, 0.5), (0.5, 0.4)]) == [0, 1, 2, 3]


def test_non_dominated_matches_brute_force_with_ties():
    rng = random.Random(4)
    for _ in range(300):
        q = rng.choice([2, 4, 10, 1000])
        points = [(rng.randrange(q) / q, rng.randrange(q) / q) for _ in range(rng.randint(1, 40))]
        assert non_dominated(points) == _brute_force_non_dominated(points)


def test_non_dominated_refuses_non_finite_points():
    with pytest.raises(ValueError, match="finite"):
        non_dominated([(0.1, float("nan"))])


def test_the_front_of_rows_skips_infeasible_designs_and_sorts_by_lmf():
    from services.optimisation.results import front_of

    def row(name, lmf, pnp, violation=0.0):
        return {"id": name, "liquid_mass_fraction": lmf, "probability_of_no_penetration": pnp,
                "objectives": [lmf or 0.0, pnp or 0.0], "constraint_violation": violation}

    rows = [row("a", 0.8, 0.90), row("b", None, None, 0.3), row("c", 0.2, 0.99),
            row("d", 0.1, 0.95), row("e", 0.9, 0.99, 0.1), row("f", 0.8, 0.90)]
    assert [r["id"] for r in front_of(rows)] == ["c", "a", "f"]  # equal points both kept


# --------------------------------------------------------------------------- hypervolume


def test_a_single_point_gives_its_box_area():
    assert hypervolume_2d([(0.5, 0.4)], (0.0, 0.0)) == pytest.approx(0.2)
    assert hypervolume_2d([(0.5, 0.4)], (-0.1, -0.1)) == pytest.approx(0.6 * 0.5)


def test_two_and_three_point_staircases_by_hand():
    # (1, 0.2) and (0.4, 0.8): 1 x 0.2 + 0.4 x (0.8 - 0.2) = 0.44
    assert hypervolume_2d([(0.4, 0.8), (1.0, 0.2)], (0.0, 0.0)) == pytest.approx(0.44)
    # (3, 1), (2, 2), (1, 3): slabs 3 + 2 + 1
    assert hypervolume_2d([(1, 3), (3, 1), (2, 2)], (0, 0)) == pytest.approx(6.0)


def test_adding_a_dominated_point_leaves_the_hypervolume_unchanged():
    front = [(1.0, 0.2), (0.6, 0.6), (0.2, 1.0)]
    base = hypervolume_2d(front, (0.0, 0.0))
    assert hypervolume_2d(front + [(0.5, 0.5), (0.6, 0.6), (0.2, 0.2)], (0.0, 0.0)) == base


def test_adding_a_non_dominated_point_increases_the_hypervolume():
    front = [(1.0, 0.2), (0.6, 0.6), (0.2, 1.0)]
    base = hypervolume_2d(front, (0.0, 0.0))
    grown = hypervolume_2d(front + [(0.8, 0.45)], (0.0, 0.0))
    assert grown == pytest.approx(base + (0.8 - 0.6) * (0.45 - 0.2))
    assert grown > base


def test_points_not_beyond_the_reference_point_add_nothing():
    assert hypervolume_2d([(0.5, 0.0), (-1.0, 5.0)], (0.0, 0.0)) == 0.0
    assert hypervolume_2d([], (0.0, 0.0)) == 0.0


def test_hypervolume_does_not_depend_on_point_order():
    rng = random.Random(1)
    points = [(rng.random(), rng.random()) for _ in range(50)]
    shuffled = points[:]
    rng.shuffle(shuffled)
    assert hypervolume_2d(points, (0, 0)) == pytest.approx(hypervolume_2d(shuffled, (0, 0)), rel=1e-14)


def test_dense_zdt1_front_matches_the_analytic_hypervolume():
    """ZDT1's front f2 = 1 - sqrt(f1) in maximised form, normalised by ideal (0, 0) and nadir
    (-1, -1), reference point at the nadir minus 10 %: HV = 0.1 + 2/3 + 0.11 (exact integral)."""
    n = 20001
    front = [(-x, -(1.0 - math.sqrt(x))) for x in (i / (n - 1) for i in range(n))]
    assert normalised_hypervolume(front, ideal=(0.0, 0.0), nadir=(-1.0, -1.0)) == pytest.approx(
        0.1 + 2.0 / 3.0 + 0.11, abs=1e-4)


# --------------------------------------------------------------------------- normalisation (MODELS 7)


def test_reference_point_is_the_nadir_minus_ten_percent_of_the_range():
    # extremes only: (1, 0) and (0, 1) normalised, reference (-0.1, -0.1): 1.1 x 0.1 + 0.1 x 1.0
    assert normalised_hypervolume([(1, 0), (0, 1)], ideal=(1, 1), nadir=(0, 0)) == pytest.approx(0.21)
    # the ideal point alone: (1.1)^2
    assert normalised_hypervolume([(1, 1)], ideal=(1, 1), nadir=(0, 0)) == pytest.approx(1.21)


def test_normalised_hypervolume_is_invariant_to_the_scale_of_the_objectives():
    front = [(0.1, 0.9), (0.5, 0.6), (0.9, 0.1)]
    scaled = [(10 * x + 3, 0.001 * y - 7) for x, y in front]
    i1, n1 = ideal_nadir(front)
    i2, n2 = ideal_nadir(scaled)
    assert normalised_hypervolume(front, i1, n1) == pytest.approx(normalised_hypervolume(scaled, i2, n2))


def test_ideal_and_nadir_of_a_reference_front_ignore_dominated_points():
    ideal, nadir = ideal_nadir([(0.1, 0.9), (0.9, 0.1), (0.05, 0.05), (0.5, 0.5)])
    assert ideal == (0.9, 0.9) and nadir == (0.1, 0.1)


def test_a_degenerate_range_uses_a_unit_scale():
    assert normalise([(2.0, 3.0)], ideal=(2.0, 5.0), nadir=(2.0, 1.0)) == [(0.0, 0.5)]


def test_hypervolume_ratio_is_one_for_the_reference_front_and_less_for_part_of_it():
    reference = [(x, 1 - x * x) for x in (i / 20 for i in range(21))]
    assert hypervolume_ratio(reference, reference) == pytest.approx(1.0)
    part = reference[::4]
    assert 0.8 < hypervolume_ratio(part, reference) < 1.0
    assert hypervolume_ratio(reference + [(0.5, 0.2)], reference) == pytest.approx(1.0)
