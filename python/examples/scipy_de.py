"""scipy's differential evolution (vectorized: one batch a generation) on every run of a
manifest, paired by seed with steerbench's own solvers. As steerbench's `de`: `tol = 0`, restarted
with a fresh seed whenever the population collapses, until the budget ends it; no polish."""

import numpy as np
from scipy.optimize import differential_evolution

import steerbench


def scipy_de(problem, seed):
    rng = np.random.default_rng(seed)  # steerbench's seeds are 64-bit
    try:
        while True:  # scipy returns only when every member has the same value (tol = atol = 0)
            differential_evolution(
                lambda xs: problem(xs.T),  # scipy hands a batch as columns
                list(zip(problem.lower, problem.upper)),
                maxiter=problem.budget,  # the budget stops it (scipy 1.17 has no maxfun here)
                seed=rng, tol=0, atol=0, polish=False, vectorized=True, updating="deferred",
            )  # fmt: skip
    except steerbench.BudgetExhausted:
        pass  # the budget ends the run; its result is the best design evaluated


if __name__ == "__main__":
    from _common import arguments

    args = arguments("scipy-de")
    steerbench.run(args.manifest, {"scipy_de": scipy_de}, out=args.out, threads=args.threads)
