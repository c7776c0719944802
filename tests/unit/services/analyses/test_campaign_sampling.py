"""The sampler: each distribution's samples against its declared law, and sample k's inputs
depending on (seed, k) only, however the samples are chunked."""

import math

import numpy as np
import pytest
from scipy import stats

from services.analyses.campaign.sampling import BLOCK, correlate, sample_values, unit_block
from services.analyses.campaign.schema import Input

N = 4000


def one(distribution, **parameters):
    return Input("x", ("initial_state", "heading_deg"), distribution,
                 tuple(sorted(parameters.items())), "test")


def draw(x, method="monte_carlo", n=N, seed=7):
    return sample_values(method, seed, n, 0, n, [x])[:, 0]


def test_uniform_samples_follow_the_uniform_law():
    v = draw(one("uniform", low=70.0, high=86.0))
    assert v.min() >= 70 and v.max() <= 86
    assert stats.kstest(v, stats.uniform(70, 16).cdf).pvalue > 1e-3


def test_normal_samples_have_the_declared_mean_and_sigma():
    v = draw(one("normal", mean=-0.1, sigma=0.05))
    assert stats.kstest(v, stats.norm(-0.1, 0.05).cdf).pvalue > 1e-3
    assert abs(v.mean() + 0.1) < 4 * 0.05 / math.sqrt(N)


def test_truncated_normal_samples_stay_in_bounds_and_follow_the_truncated_law():
    law = stats.truncnorm((-0.5 + 0.1) / 0.05, (0.0 + 0.1) / 0.05, loc=-0.1, scale=0.05)
    v = draw(one("truncated_normal", mean=-0.1, sigma=0.05, low=-0.5, high=0.0))
    assert v.min() >= -0.5 and v.max() <= 0.0
    assert stats.kstest(v, law.cdf).pvalue > 1e-3


def test_lognormal_samples_have_the_declared_median_and_log_sigma():
    v = draw(one("lognormal", median=1.0, sigma=0.15))
    assert stats.kstest(np.log(v), stats.norm(0.0, 0.15).cdf).pvalue > 1e-3


def test_truncated_lognormal_samples_stay_in_bounds():
    v = draw(one("lognormal", median=1.0, sigma=0.5, low=0.6, high=1.6))
    assert v.min() >= 0.6 and v.max() <= 1.6


def test_triangular_samples_follow_the_triangular_law():
    v = draw(one("triangular", low=0.1, mode=0.2, high=0.4))
    assert stats.kstest(v, stats.triang(1 / 3, loc=0.1, scale=0.3).cdf).pvalue > 1e-3
    assert abs(v.mean() - 0.7 / 3) < 0.005


@pytest.mark.parametrize("method", ["latin_hypercube", "sobol"])
def test_stratified_samplers_follow_the_declared_law_more_evenly(method):
    v = draw(one("uniform", low=0.0, high=1.0), method=method, n=1024)
    counts = np.histogram(v, bins=32, range=(0, 1))[0]
    assert counts.min() == counts.max() == 32  # each stratum of 1/32 holds exactly N/32


@pytest.mark.parametrize("method", ["monte_carlo", "latin_hypercube", "sobol"])
def test_sample_k_is_the_same_bit_for_bit_however_the_samples_are_chunked(method):
    inputs = [one("normal", mean=0.0, sigma=1.0, low=-2.0, high=3.0),
              one("lognormal", median=2.0, sigma=0.3), one("triangular", low=0, mode=1, high=5)]
    whole = sample_values(method, 11, 1000, 0, 1000, inputs)
    cuts = [0, 1, 37, 63, 64, 600, 1000]
    parts = np.concatenate([sample_values(method, 11, 1000, a, b - a, inputs)
                            for a, b in zip(cuts, cuts[1:])])
    assert whole.tobytes() == parts.tobytes()


def test_monte_carlo_sample_k_does_not_depend_on_n():
    x = [one("uniform", low=0.0, high=1.0)]
    assert (sample_values("monte_carlo", 3, 100, 0, 100, x)[:, 0].tobytes()
            == sample_values("monte_carlo", 3, 5000, 0, 100, x)[:, 0].tobytes())


def test_sobol_blocks_are_the_points_of_one_long_sequence():
    from scipy.stats import qmc

    long = qmc.Sobol(3, scramble=True, rng=5).random(4 * BLOCK)
    assert np.array_equal(unit_block("sobol", 5, 3, 2, 0), long[2 * BLOCK:3 * BLOCK])


def test_different_seeds_give_different_samples():
    x = [one("uniform", low=0.0, high=1.0)]
    assert not np.array_equal(sample_values("monte_carlo", 1, 10, 0, 10, x),
                              sample_values("monte_carlo", 2, 10, 0, 10, x))


def test_a_correlated_pair_has_the_rank_correlation_of_its_gaussian_copula():
    rho = 0.7
    u = np.random.default_rng(1).random((20000, 2))
    v = correlate(u, [((0, 1), np.linalg.cholesky(np.array([[1, rho], [rho, 1]])))])
    # Spearman's rho of a bivariate normal with correlation r is (6 / pi) arcsin(r / 2)
    # (Pearson 1907; Kruskal 1958, J. Am. Stat. Assoc. 53, 814)
    expected = 6 / math.pi * math.asin(rho / 2)
    assert abs(stats.spearmanr(v[:, 0], v[:, 1]).statistic - expected) < 0.01
    assert stats.kstest(v[:, 1], "uniform").pvalue > 1e-3  # the marginals stay uniform
