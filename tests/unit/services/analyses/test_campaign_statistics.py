"""Intervals, summaries, rank correlations and the stopping rule, against published values
and cases with a known answer."""

import math

import numpy as np

from services.analyses.campaign.statistics import (clopper_pearson_interval, next_total,
                                                   rank_correlations, summary,
                                                   wilson_interval)


def test_wilson_interval_of_newcombes_example():
    # Newcombe 1998, Stat. Med. 17, 857, Table I, example (a): 81 of 263 -> 0.2553 to 0.3662
    lo, hi = wilson_interval(81, 263)
    assert abs(lo - 0.2553) < 1e-4 and abs(hi - 0.3662) < 1e-4


def test_clopper_pearson_interval_of_newcombes_example():
    # the same example, exact method: 0.2527 to 0.3676
    lo, hi = clopper_pearson_interval(81, 263)
    assert abs(lo - 0.2527) < 1e-4 and abs(hi - 0.3676) < 1e-4


def test_intervals_at_zero_and_all_successes_reach_the_bound():
    assert wilson_interval(0, 50)[0] == 0.0 and wilson_interval(50, 50)[1] == 1.0
    assert clopper_pearson_interval(0, 50)[0] == 0.0
    # the exact upper bound for 0 of n is 1 - (alpha/2)^(1/n)
    assert abs(clopper_pearson_interval(0, 50)[1] - (1 - 0.025 ** (1 / 50))) < 1e-12


def test_wilson_interval_covers_a_known_probability_95_percent_of_the_time():
    rng = np.random.default_rng(2024)
    for p, n in ((0.3, 200), (0.9, 100), (0.05, 400)):
        k = rng.binomial(n, p, size=4000)
        covered = np.mean([lo <= p <= hi for lo, hi in (wilson_interval(int(x), n) for x in k)])
        assert 0.93 <= covered <= 0.97, (p, n, covered)


def test_clopper_pearson_interval_covers_at_least_95_percent():
    rng = np.random.default_rng(7)
    k = rng.binomial(100, 0.2, size=3000)
    covered = np.mean([lo <= 0.2 <= hi for lo, hi in
                       (clopper_pearson_interval(int(x), 100) for x in k)])
    assert covered >= 0.945


def test_summary_of_known_values():
    s = summary(np.array([1.0, 2.0, 3.0, 4.0, np.nan]))
    assert abs(s.pop("p95") - 3.85) < 1e-12  # linear interpolation: 3 + 0.85 (4 - 3)
    assert s == {"count": 4, "mean": 2.5, "median": 2.5, "min": 1.0, "max": 4.0}
    assert summary(np.array([np.nan]))["mean"] is None


def test_rank_correlation_of_a_linear_model_with_normal_inputs_is_known():
    rng = np.random.default_rng(3)
    x = rng.standard_normal((20000, 3))
    y = 3 * x[:, 0] + x[:, 1]  # x[:, 2] does not enter the model
    rho = rank_correlations(x, {"y": y}, ["a", "b", "unused"])["y"]
    # Pearson correlations 3/sqrt(10) and 1/sqrt(10); Spearman = (6/pi) asin(r/2) (bivariate
    # normal: Kruskal 1958)
    assert abs(rho["a"] - 6 / math.pi * math.asin(3 / math.sqrt(10) / 2)) < 0.01
    assert abs(rho["b"] - 6 / math.pi * math.asin(1 / math.sqrt(10) / 2)) < 0.01
    assert abs(rho["unused"]) < 4 / math.sqrt(20000)


def test_a_monotone_output_has_rank_correlation_one_and_a_constant_output_none():
    x = np.random.default_rng(4).random((500, 2))
    rho = rank_correlations(x, {"exp": np.exp(x[:, 0]), "flat": np.ones(500)}, ["a", "b"])
    assert abs(rho["exp"]["a"] - 1.0) < 1e-12
    assert rho["flat"] == {"a": None, "b": None}


def test_fixed_rule_asks_for_n():
    assert next_total(64, [10], 1000, 64, None) == 1000


def test_target_rule_stops_once_every_fragment_is_within_the_half_width():
    assert next_total(10000, [5000], 50000, 64, 0.01) == 10000  # half-width 0.0098


def test_target_rule_grows_towards_the_wald_estimate_at_most_fourfold():
    # p = 0.5, w = 0.01: z^2 p (1-p) / w^2 = 9604 samples
    assert next_total(64, [32], 100000, 64, 0.01) == 256
    assert next_total(4096, [2048], 100000, 64, 0.01) == 9604
    assert next_total(4096, [2048], 5000, 64, 0.01) == 5000
