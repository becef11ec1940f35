#!/usr/bin/env python3
"""Reference numbers for tests/cmaes.rs: pycma's evaluations to reach f <= 1e-8.

6-D, lambda = 10, x0 = (3, ..., 3), sigma0 = 2, pycma's defaults otherwise (active CMA-ES,
no restarts, no bounds), seeds 1..11. pycma checks `ftarget` after each generation, so a
count is a whole number of generations times lambda; tests/cmaes.rs counts the same way.

    pip install cma numpy && python3 scripts/pycma_reference.py
"""
import statistics
import warnings

import cma
import numpy as np

warnings.filterwarnings("ignore")

FUNCTIONS = {
    "sphere": lambda x: float(np.sum(np.square(x))),
    # cma.ff.elli: sum_i 1e6^(i / (n - 1)) x_i^2, condition 1e6
    "ellipsoid": lambda x: float(cma.ff.elli(x)),
    "rosenbrock": lambda x: float(cma.ff.rosen(x)),
}

print(f"pycma {cma.__version__}")
for name, f in FUNCTIONS.items():
    counts = []
    for seed in range(1, 12):
        es = cma.CMAEvolutionStrategy(
            6 * [3.0], 2.0,
            {"popsize": 10, "ftarget": 1e-8, "seed": seed, "verbose": -9, "maxfevals": 1e5},
        )
        es.optimize(f)
        counts.append(es.result.evaluations if es.result.fbest <= 1e-8 else float("inf"))
    print(f"{name}: median {statistics.median(counts)} evaluations; runs {counts}")
