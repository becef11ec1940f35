#!/usr/bin/env python3
"""Independent reference for the run seeds of src/experiment/plan.rs (the rule documented on
`run_seed`): splitmix64(splitmix64(splitmix64(master) ^ code) ^ replicate), where code is
4 [t1 > 0] + 2 [t2 > 0] + [t3 > 0] and splitmix64 is Vigna's finalizer with its increment.
Prints the values pinned in plan.rs's tests."""

MASK = (1 << 64) - 1


def splitmix64(z):
    z = (z + 0x9E3779B97F4A7C15) & MASK
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
    return z ^ (z >> 31)


def run_seed(master, signs, replicate):
    t1, t2, t3 = signs
    code = 4 * (t1 > 0) + 2 * (t2 > 0) + (t3 > 0)
    return splitmix64(splitmix64(splitmix64(master) ^ code) ^ replicate)


for master, signs, replicate in [(2018, (-1, -1, -1), 0), (2018, (1, -1, -1), 29), (7, (1, 1, 1), 1)]:
    print(master, signs, replicate, run_seed(master, signs, replicate))
