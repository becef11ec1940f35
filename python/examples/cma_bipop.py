"""pycma's fmin2 with BIPOP restarts (`pip install cma`) on every run of a manifest, in the box
scaled to [0, 1] with sigma0 = 0.3 of each range, restarted until the budget ends it, as
steerbench's own cmaes."""

import cma
import numpy as np

import steerbench


def cma_bipop(problem, seed):
    lower, span = problem.lower, problem.upper - problem.lower
    rng = np.random.default_rng(seed)  # pycma's own seed is 32-bit and nonzero: drawn from it
    options = {"bounds": [0, 1], "seed": int(rng.integers(1, 2**32)), "verbose": -9}

    def batch(us):  # one population a call; fmin2 keeps each design in [0, 1]
        return list(problem(lower + span * np.asarray(us)))

    try:
        cma.fmin2(None, rng.uniform(0, 1, problem.dimension), 0.3, options, restarts=10**6,
                  bipop=True, parallel_objective=batch)  # fmt: skip
    except steerbench.BudgetExhausted:
        pass  # the budget ends the run; its result is the best design evaluated


if __name__ == "__main__":
    from _common import arguments

    args = arguments("cma-bipop")
    steerbench.run(args.manifest, {"cma_bipop": cma_bipop}, out=args.out, threads=args.threads)
