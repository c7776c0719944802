"""The inputs of a campaign's samples: pure functions of (method, seed, sample index).

Sample k's point of the unit hypercube is that of block ``k // BLOCK`` (:func:`unit_block`):

* ``monte_carlo``: block b is ``numpy.random.default_rng([seed, b]).random((BLOCK, d))``
  (PCG64 seeded by the pair), so sample k depends on (seed, k) only;
* ``sobol``: points ``b BLOCK`` to ``(b + 1) BLOCK - 1`` of the scrambled Sobol' sequence of
  ``scipy.stats.qmc.Sobol(d, rng=seed)`` (fast-forwarded: the same points as one long draw);
* ``latin_hypercube``: rows of ``scipy.stats.qmc.LatinHypercube(d, rng=seed).random(N)``; a
  Latin hypercube stratifies the N samples together, so sample k depends on (seed, N, k).

Every transformation (correlation, inverse distribution functions) is applied to whole blocks,
whatever samples a task was given: the arrays numpy sees are the same however a campaign is
chunked, so the values are the same bit for bit. A block is :data:`BLOCK` samples.

Correlated groups use a Gaussian copula: the group's normal scores ``z = Phi^-1(u)`` are
multiplied by the Cholesky factor L of its matrix and mapped back, ``u' = Phi(L z)``.

Inverse distribution functions (:func:`inverse_cdf`), u clipped to [2^-53, 1 - 2^-53]:
normal ``mean + sigma Phi^-1(u)``; truncated normal ``scipy.stats.truncnorm.ppf``; uniform
``low + u (high - low)``; log-normal ``median exp(sigma Phi^-1(u))`` (truncated in log space);
triangular ``scipy.stats.triang.ppf``.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from functools import lru_cache

import numpy as np
from scipy import special, stats
from scipy.stats import qmc

BLOCK = 64
_EPS = 2.0 ** -53


@lru_cache(maxsize=4)
def _latin_hypercube(seed: int, dimensions: int, total: int) -> np.ndarray:
    design = qmc.LatinHypercube(dimensions, rng=seed).random(total)
    design.setflags(write=False)
    return design


def unit_block(method: str, seed: int, dimensions: int, block: int, total: int) -> np.ndarray:
    """The (BLOCK, d) points of the unit hypercube of block ``block`` (module docstring);
    ``total`` (N) matters to the Latin hypercube only, whose last block may be shorter."""
    if method == "monte_carlo":
        return np.random.default_rng([seed, block]).random((BLOCK, dimensions))
    if method == "sobol":
        engine = qmc.Sobol(dimensions, scramble=True, rng=seed)
        if block:
            engine.fast_forward(block * BLOCK)
        with warnings.catch_warnings():  # balance holds over powers of 2; BLOCK is one
            warnings.simplefilter("ignore", UserWarning)
            return engine.random(BLOCK)
    if method == "latin_hypercube":
        return _latin_hypercube(seed, dimensions, total)[block * BLOCK:(block + 1) * BLOCK]
    raise ValueError(f"unknown sampling method {method!r}")


def correlate(u: np.ndarray, groups: Sequence[tuple[Sequence[int], np.ndarray]]) -> np.ndarray:
    """The Gaussian copula of each group (module docstring) applied to the points ``u``."""
    if not groups:
        return u
    out = u.copy()
    for columns, factor in groups:
        cols = list(columns)
        z = special.ndtri(np.clip(u[:, cols], _EPS, 1.0 - _EPS))
        out[:, cols] = special.ndtr(z @ np.asarray(factor).T)
    return out


def inverse_cdf(distribution: str, parameters: dict, u: np.ndarray) -> np.ndarray:
    """Values of the distribution at the probabilities ``u`` (module docstring)."""
    u = np.clip(u, _EPS, 1.0 - _EPS)
    p = parameters
    low, high = p.get("low", -math.inf), p.get("high", math.inf)
    if distribution == "uniform":
        return low + u * (high - low)
    if distribution in ("normal", "truncated_normal"):
        if math.isinf(low) and math.isinf(high):
            return p["mean"] + p["sigma"] * special.ndtri(u)
        a, b = (low - p["mean"]) / p["sigma"], (high - p["mean"]) / p["sigma"]
        return np.clip(stats.truncnorm.ppf(u, a, b, loc=p["mean"], scale=p["sigma"]), low, high)
    if distribution == "lognormal":
        mu, sigma = math.log(p["median"]), p["sigma"]
        if math.isinf(high) and low <= 0:
            return np.exp(mu + sigma * special.ndtri(u))
        a = -math.inf if low <= 0 else (math.log(low) - mu) / sigma
        b = math.inf if math.isinf(high) else (math.log(high) - mu) / sigma
        value = np.exp(stats.truncnorm.ppf(u, a, b, loc=mu, scale=sigma))
        return np.clip(value, max(low, 0.0), high)
    if distribution == "triangular":
        width = high - low
        return stats.triang.ppf(u, (p["mode"] - low) / width, loc=low, scale=width)
    raise ValueError(f"unknown distribution {distribution!r}")


def sample_block(method: str, seed: int, total: int, block: int, inputs: Sequence,
                 groups: Sequence = ()) -> np.ndarray:
    """The (BLOCK, d) input values of block ``block``: one column per input (objects with
    ``distribution`` and ``parameters``, as :class:`services.analyses.campaign.schema.Input`)."""
    u = correlate(unit_block(method, seed, len(inputs), block, total), groups)
    return np.column_stack([inverse_cdf(x.distribution, dict(x.parameters), u[:, j])
                            for j, x in enumerate(inputs)])


def sample_values(method: str, seed: int, total: int, first: int, count: int,
                  inputs: Sequence, groups: Sequence = ()) -> np.ndarray:
    """The (count, d) input values of samples ``first`` .. ``first + count - 1``, through the
    blocks they fall in (module docstring)."""
    rows = []
    for block in range(first // BLOCK, (first + count - 1) // BLOCK + 1):
        values = sample_block(method, seed, total, block, inputs, groups)
        lo = max(first, block * BLOCK) - block * BLOCK
        hi = min(first + count, (block + 1) * BLOCK) - block * BLOCK
        rows.append(values[lo:hi])
    return np.concatenate(rows) if rows else np.empty((0, len(inputs)))
