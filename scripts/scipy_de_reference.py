#!/usr/bin/env python3
"""Reference numbers for tests/de.rs: scipy's differential_evolution, evaluations to a target.

scipy's defaults (popsize 15 per variable, mutation (0.5, 1) dithered per generation,
recombination 0.7, Latin-hypercube init, updating 'immediate') with polish=False and tol=0
(no convergence stop), on [-5, 5]^6: the number of the evaluation that first reaches
f <= target (at most 3e5 evaluations), over seeds 1..11, for each case tests/de.rs checks.

    pip install scipy numpy && python3 scripts/scipy_de_reference.py
"""
import statistics

import numpy as np
import scipy
from scipy.optimize import differential_evolution

# sum_i 1e6^(i / (n - 1)) x_i^2 on 6 variables (condition 1e6, as pycma's ff.elli)
ELLIPSOID_SCALES = 1e6 ** (np.arange(6) / 5.0)
FUNCTIONS = {
    "sphere": (lambda x: float(np.sum(np.square(x))), 1e-8),
    "ellipsoid": (lambda x: float(np.sum(ELLIPSOID_SCALES * np.square(x))), 1e-8),
}
CASES = [
    ("best1bin", "immediate", ["sphere", "ellipsoid"]),
    ("best1bin", "deferred", ["sphere"]),
    ("rand1bin", "immediate", ["sphere"]),
    ("currenttobest1bin", "immediate", ["sphere"]),
]


class Reached(Exception):
    pass


def evaluations_to_target(f, target, strategy, updating, seed):
    count = 0

    def counted(x):
        nonlocal count
        count += 1
        value = f(x)
        if value <= target:
            raise Reached
        return value

    try:
        differential_evolution(counted, 6 * [(-5.0, 5.0)], strategy=strategy, updating=updating,
                               maxiter=300000 // 90, tol=0, polish=False, rng=seed)
    except Reached:
        return count
    return float("inf")


print(f"scipy {scipy.__version__}")
for strategy, updating, names in CASES:
    for name in names:
        f, target = FUNCTIONS[name]
        counts = [evaluations_to_target(f, target, strategy, updating, s) for s in range(1, 12)]
        print(f"{strategy}/{updating} {name} (f <= {target:g}): median "
              f"{statistics.median(counts)} evaluations; runs {counts}")
