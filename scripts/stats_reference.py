#!/usr/bin/env python3
"""Reference numbers for tests/stats.rs (the tie-aware additions), from scipy and numpy.

Run: python3 scripts/stats_reference.py   (scipy >= 1.11)

- The Wilcoxon exact/normal switch: R's wilcox.test uses the exact distribution for n < 50 and
  the normal approximation (continuity-corrected) from n = 50; scipy's method="auto" switches one
  later (exact at n = 50), so both methods are printed for n = 49 and n = 50.
- Friedman's test with ties (scipy.stats.friedmanchisquare applies the tie correction).
- chi-square upper tails for even and odd degrees of freedom.
- The Hodges-Lehmann estimate (median of Walsh averages), by numpy.
"""
import numpy as np
from scipy import stats


def differences(n):
    # Distinct magnitudes 1..n, a fixed sign pattern: negative where i % 3 == 0.
    return [(-1.0 if i % 3 == 0 else 1.0) * (i + 1) for i in range(n)]


for n in (49, 50):
    d = differences(n)
    exact = stats.wilcoxon(d, method="exact")
    approx = stats.wilcoxon(d, method="approx", correction=True)
    print(f"n={n} W={exact.statistic} exact_p={exact.pvalue!r} normal_p={approx.pvalue!r}")

blocks = [
    [1.0, 2.0, 3.0, 4.0],
    [2.0, 1.0, 3.0, 4.0],
    [1.0, 1.0, 2.0, 3.0],
    [1.0, 3.0, 2.0, 4.0],
    [2.0, 2.0, 2.0, 1.0],
]
columns = list(zip(*blocks))
f = stats.friedmanchisquare(*columns)
print(f"friedman Q={f.statistic!r} p={f.pvalue!r}")

for x, nu in ((3.0, 1), (3.0, 2), (7.5, 3), (7.5, 4), (12.0, 5), (0.2, 7)):
    print(f"chi2.sf({x}, {nu}) = {stats.chi2.sf(x, nu)!r}")

d = np.array([0.3, -1.2, 0.5, 2.0, -0.1, 0.7])
walsh = [(d[i] + d[j]) / 2 for i in range(len(d)) for j in range(i, len(d))]
print(f"hodges_lehmann = {np.median(walsh)!r}")
