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

# tests/cmaes.rs `box_transform_is_pycmas`: pycma's BoxConstraintsLinQuadTransformation on [0, 1].
from cma.transformations import BoxConstraintsLinQuadTransformation

points = [-3.7, -1.2, -0.6, -0.1, -0.05, -0.02, 0.0, 0.03, 0.05, 0.5, 0.95, 0.97, 1.0, 1.04,
          1.05, 1.08, 1.6, 2.3, 5.55]
tf = BoxConstraintsLinQuadTransformation([[0, 1]])
print("box transform on [0, 1]:", [float(v) for v in tf(points)])

# tests/cmaes.rs `constants_are_pycmas`: n = 20, lambda = 12 (pycma's CMAParameters docstring).
es = cma.CMAEvolutionStrategy(20 * [0.1], 1, {"popsize": 12, "verbose": -9})
es.ask()  # the step-size adaptation initializes on the first ask
print("n = 20, lambda = 12: mueff", es.sp.weights.mueff, "cc", es.sp.cc, "cs",
      es.adapt_sigma.cs, "c1", es.sp.c1, "cmu", es.sp.cmu, "damps", es.adapt_sigma.damps)
print("weights", list(es.sp.weights))
