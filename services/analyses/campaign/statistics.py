"""Statistics of a campaign's samples: pure functions over arrays.

* :func:`wilson_interval` - the Wilson score interval of a binomial proportion (Wilson 1927,
  J. Am. Stat. Assoc. 22, 209), ``(p + z^2/2n +- z sqrt(p(1-p)/n + z^2/4n^2)) / (1 + z^2/n)``;
* :func:`clopper_pearson_interval` - the exact interval (Clopper & Pearson 1934, Biometrika 26,
  404): beta quantiles ``B(alpha/2; k, n-k+1)``, ``B(1-alpha/2; k+1, n-k)``;
* :func:`summary` - mean, median, 95th percentile, min and max of the finite values;
* :func:`rank_correlations` - Spearman's rank correlation of each output with each input
  (Pearson's correlation of their ranks, ties averaged), the global sensitivity measure, valid
  with any sampler; ``None`` where an output does not vary;
* :func:`next_total` - the stopping rule: how many samples the campaign should have in all.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
from scipy import stats

#: two-sided 95 % standard normal quantile
Z95 = 1.959963984540054


def wilson_interval(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    if n == 0:
        return (0.0, 1.0)
    p = successes / n
    denominator = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denominator
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denominator
    return (0.0 if successes == 0 else max(0.0, centre - half),
            1.0 if successes == n else min(1.0, centre + half))


def clopper_pearson_interval(successes: int, n: int, alpha: float = 0.05
                             ) -> tuple[float, float]:
    if n == 0:
        return (0.0, 1.0)
    lo = 0.0 if successes == 0 else float(stats.beta.ppf(alpha / 2, successes,
                                                         n - successes + 1))
    hi = 1.0 if successes == n else float(stats.beta.ppf(1 - alpha / 2, successes + 1,
                                                         n - successes))
    return (lo, hi)


def half_width(successes: int, n: int) -> float:
    lo, hi = wilson_interval(successes, n)
    return (hi - lo) / 2


def summary(values: np.ndarray) -> dict:
    """Mean, median, 95th percentile (linear interpolation), min and max of the finite values,
    and their count; ``None`` for each when there is none."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return {"count": 0, "mean": None, "median": None, "p95": None, "min": None, "max": None}
    return {"count": int(v.size), "mean": float(np.mean(v)), "median": float(np.median(v)),
            "p95": float(np.percentile(v, 95)), "min": float(v.min()), "max": float(v.max())}


def rank_correlations(inputs: np.ndarray, outputs: Mapping[str, np.ndarray],
                      names: Sequence[str]) -> dict[str, dict[str, float | None]]:
    """output name -> input name -> Spearman's rho (module docstring)."""
    ranks = np.column_stack([stats.rankdata(inputs[:, j]) for j in range(inputs.shape[1])])
    centred = ranks - ranks.mean(axis=0)
    scale = np.sqrt((centred ** 2).sum(axis=0))
    out = {}
    for name, y in outputs.items():
        y = np.asarray(y, dtype=float)
        ry = stats.rankdata(y)
        cy = ry - ry.mean()
        sy = math.sqrt(float((cy ** 2).sum()))
        row = {}
        for j, input_name in enumerate(names):
            if sy == 0.0 or scale[j] == 0.0:
                row[input_name] = None
            else:
                row[input_name] = float(np.dot(centred[:, j], cy) / (scale[j] * sy))
        out[name] = row
    return out


def next_total(done: int, survived: Sequence[int], most: int, pilot: int,
               target_half_width: float | None) -> int:
    """The number of samples the campaign should have in all, given ``done`` samples and the
    survivals counted per fragment: ``most`` for a fixed N; with a target, ``done`` when every
    fragment's Wilson half-width is within it, else the Wald estimate of the N that reaches it,
    ``z^2 p (1 - p) / w^2`` for the worst fragment (p at least 1/done), at least ``done +
    pilot`` and at most four times ``done`` (the estimate from few samples is rough), capped
    at ``most``."""
    if target_half_width is None or done >= most:
        return most
    if done and all(half_width(k, done) <= target_half_width for k in survived):
        return done
    needed = done + pilot
    for k in survived:
        p = min(max(k / done, 1.0 / done), 1.0 - 1.0 / done) if done else 0.5
        needed = max(needed, math.ceil(Z95 * Z95 * p * (1 - p) / target_half_width ** 2))
    return min(most, needed, max(4 * done, done + pilot))
