#!/usr/bin/env python3
"""Independent check of alignment (docs/model.md#alignment) against `steerbench evaluate`.

Reuses the numpy reference chain of scripts/mechanism_reference.py (imported from this folder)
and finds the adjustable tie rod's length WITHOUT the closed form L = |T - P(0)| of
src/model/alignment.rs: by root-finding delta_o(0; L) = 0 (scipy.optimize.brentq on a bracketed
scan) in the reference's own chain, with the rod (six_bar: the right tie rod D2C2; rack_pinion:
R2C2; four_bar: its one tie rod C1C2 = b) given the length L and every other link as designed.

  * The root nearest the design's own rod length b is taken. For the six-bar and the rack the
    scan covers [0.5 b, 1.5 b]; no root there -> `unaligned` (docs/model.md: more than 50 % off,
    or the configuration's branch lands on the mirror root). The four-bar's b is replaced
    entirely: its scan covers (0, 10 track].
  * For an unaligned design the binary still evaluates some linkage (its closed-form L); to
    compare that row too (and the precedence `unassembled` before `unaligned` of
    docs/metrics.md#statuses) the reference takes the configuration's own root outside the
    +-50 % (wide scan), else the root of the mirror branch (the rod triangle's sign flipped),
    whose length is the one the closed form gives on the mirror.

Modes:
  nice -n 19 python3 scripts/alignment_reference.py check --binary target/release/steerbench
      [--designs N] [--assembled M] [--seed S] [--floor DEG|none] [--mechanisms ...]
    For every configuration of each mechanism: N uniform designs in the default bounds plus M
    drawn until the aligned linkage assembles, with turns left, both and both with a floor
    (default 35). Compares max_err_deg, max_err_right_deg, straight_outer_deg, status and
    aligned_tie_rod (and reports F, min_transmission_deg) with
    `steerbench evaluate --mechanism M --design ... --config=... --alignment toe` (with a
    temporary manifest whose [objective] says alignment = "toe" instead of the flag when the
    settings differ from the defaults). Exit 1 on a disagreement beyond 1e-9 deg / 1e-9
    relative in length (right-turn columns of a sweep that ends at a lock pose: --lock-tol, as
    in mechanism_reference.py, where the lock's square-root singularity leaves ulp-level
    bisection differences at 1e-5 deg).
  nice -n 19 python3 scripts/alignment_reference.py optimum [--grid 120] [--starts 4]
      [--configs -1,1] [--floors none,35] [--binary target/release/steerbench]
    The four-bar under alignment, turns both, free [a, beta] (a in [8, 20], beta in [225, 315],
    b solved): the global minimax of the worse of the left and right max structural error, by
    a dense grid then Nelder-Mead from the best grid points (with a floor: designs whose least
    transmission angle over both sweeps is below floor - 0.1 deg are infeasible; the best is
    then also refined along the floor's boundary). With --binary the optimum is re-evaluated by
    `steerbench evaluate --alignment toe` (manifest with turns both).
"""
from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import tempfile
from dataclasses import replace

import numpy as np
from scipy.optimize import brentq, minimize, minimize_scalar

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import mechanism_reference as mr  # noqa: E402

VEHICLE = mr.Vehicle()
ALIGNED_DEG = 1e-9  # |straight-ahead delta_o| of a verified root (degrees)
REACH = 0.5         # the six-bar's and the rack's rod within +-50 % of b
F_TOL = 1e-8        # relative difference of F allowed (rounding, and the rod's root to 1e-15)


# ----------------------------------------------------------------------------------------------
# The chains with the adjustable rod as a length of its own (appended variable "L")
# ----------------------------------------------------------------------------------------------


def six_bar_aligned_chain(x, t, vehicle, c1):
    """six_bar_chain with the right tie rod D2C2 of length L (x[6]); the left one stays b."""
    a, b, c, d, e, _beta, rod = x
    a1, a2 = 0j, complex(vehicle.track, 0.0)
    bp = (vehicle.track / 2 + e) + 1j * vehicle.pivot_y
    d1, g1, s1 = mr.tri(c1, bp, b, c, t[0])
    d2, g2, s2 = mr.tri(d1, bp, d, c, t[1])
    c2, g3, s3 = mr.tri(d2, a2, rod, a, t[2])
    joints = [(d1 - c1, a1 - c1, b, a), (c1 - d1, bp - d1, b, c),
              (c2 - d2, bp - d2, rod, c), (d2 - c2, a2 - c2, rod, a)]
    return mr.Pose(c2, [g1, g2, g3], [s1, s2, s3], joints)


def rack_pinion_aligned_chain(x, t, vehicle, c1):
    """rack_pinion_chain with the right tie rod R2C2 of length L (x[5]); R1C1 stays b."""
    a, b, r, h, _beta, rod = x
    a1, a2 = 0j, complex(vehicle.track, 0.0)
    dy = h - c1.imag
    root2 = b * b - dy * dy
    r1 = (c1.real + t[0] * np.sqrt(np.maximum(root2, 0.0))) + 1j * (h + 0.0 * dy)
    r2 = r1 + r
    c2, g, sc = mr.tri(r2, a2, rod, a, t[1])
    joints = [(r1 - c1, a1 - c1, b, a), (r2 - c2, a2 - c2, rod, a),
              (c1 - r1, 1j, b, 1.0), (c2 - r2, 1j, rod, 1.0)]
    return mr.Pose(c2, [-root2, g], [b * b + dy * dy, sc], joints)


def _extended(name, chain):
    m = mr.MECHANISMS[name]
    return replace(m, variables=m.variables + ("L",), lower=m.lower + (0.0,), upper=m.upper + (1e9,),
                   chain=chain)


ALIGNED = {
    "six_bar": _extended("six_bar", six_bar_aligned_chain),
    "rack_pinion": _extended("rack_pinion", rack_pinion_aligned_chain),
    "four_bar": mr.MECHANISMS["four_bar"],  # b is the rod itself
}


def with_rod(name, x, rod):
    """The aligned mechanism's parameters: the design with the rod's length `rod` (scalar or
    array)."""
    x = [float(v) for v in x]
    if name == "four_bar":
        return [x[0], rod, x[2]]
    return x + [rod]


def design_rod(name, x):
    """The rod's design length: b for every mechanism (the right tie rod is designed as b)."""
    return float(x[mr.MECHANISMS[name].index("b")])


def straight_outer_deg(name, x, t, rod):
    """delta_o at delta_i = 0 (degrees, atan2 of eq. 10's sin and cos) for rod length(s)."""
    rod = np.asarray(rod, dtype=float)
    _, s, c = mr.solve(ALIGNED[name], with_rod(name, x, rod), t, VEHICLE, np.zeros(rod.shape),
                       np.ones(rod.shape))
    return np.degrees(np.arctan2(s, c))


def roots(name, x, t, lo, hi, n):
    """Every verified root of delta_o(0; L) = 0 on [lo, hi]: brentq on each sign change of a
    scan of n points; a 'root' with |delta_o| > 1e-9 deg (the +-180 wrap) is dropped."""
    grid = np.linspace(lo, hi, n)
    f = straight_outer_deg(name, x, t, grid)

    def g(rod):
        return float(straight_outer_deg(name, x, t, np.array([rod]))[0])

    out = []
    finite = np.isfinite(f[:-1]) & np.isfinite(f[1:])
    for i in np.nonzero(finite & (f[:-1] == 0.0))[0]:
        out.append(float(grid[i]))
    for i in np.nonzero(finite & (f[:-1] * f[1:] < 0))[0]:
        r = brentq(g, grid[i], grid[i + 1], xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=500)
        if abs(g(r)) <= ALIGNED_DEG:
            out.append(float(r))
    if f[-1] == 0.0:
        out.append(float(grid[-1]))
    return out


def solve_rod(name, x, t):
    """(L, aligned, how): the reference's rod length and whether the design aligns.

    how: "own" (root within reach), "own-far" (root of the configuration's branch beyond reach),
    "mirror" (only the mirror branch aligns), "none" (no root at all)."""
    b = design_rod(name, x)
    wide = (1e-6, 10.0 * VEHICLE.track, 20001)
    if name == "four_bar":
        rs = roots(name, x, t, *wide)
        if rs:
            return min(rs, key=lambda r: abs(r - b)), True, "own"
    else:
        rs = [r for r in roots(name, x, t, (1 - REACH) * b, (1 + REACH) * b, 2001)
              if abs(r - b) <= REACH * b]
        if rs:
            return min(rs, key=lambda r: abs(r - b)), True, "own"
        rs = roots(name, x, t, *wide)
        if rs:
            return min(rs, key=lambda r: abs(r - b)), False, "own-far"
    mirror = tuple(t[:-1]) + (-t[-1],)  # the rod's triangle is the chain's last sign
    rs = roots(name, x, mirror, *wide)
    if rs:
        return min(rs, key=lambda r: abs(r - b)), False, "mirror"
    return float("nan"), False, "none"


def aligned_metrics(name, x, t, settings, last_target="exact"):
    """Reference metrics of the aligned linkage, status with `unaligned` in its place
    (docs/metrics.md#statuses: unassembled, unaligned, flipped, below_floor, ok)."""
    rod, aligned, how = solve_rod(name, x, t)
    if how == "none":
        return None, rod, how
    m = mr.Model(ALIGNED[name], with_rod(name, x, rod), t, VEHICLE, settings).metrics(last_target)
    if name != "four_bar":
        # The reach row g_L = ((L - b) / b)^2 - REACH^2 joins the penalty (docs/model.md#alignment).
        b = design_rod(name, x)
        g = ((rod - b) / b) ** 2 - REACH ** 2
        if g > 0:
            m["penalty"] += g * g
            m["objective"] += settings.penalty * g * g
    if m["status"] != "unassembled" and not aligned:
        m["status"] = "unaligned"
    m["aligned_tie_rod"] = rod
    return m, rod, how


# ----------------------------------------------------------------------------------------------
# The binary
# ----------------------------------------------------------------------------------------------


class Binary(mr.Binary):
    """mechanism_reference's Binary with alignment = "toe": the flag without a manifest, the
    manifest's [objective] alignment = "toe" with one (evaluate refuses both when they differ)."""

    def manifest(self, mech, settings, with_mechanism=True):
        key = (mech.name, settings)
        if key not in self.manifests:
            text = mr.manifest_text(mech, settings, True)
            head, tail = text.split("\n[[solver]]")
            path = os.path.join(self.tmpdir, f"aligned{len(self.manifests)}.toml")
            with open(path, "w") as fh:
                fh.write(head.rstrip("\n") + '\nalignment = "toe"\n\n[[solver]]' + tail)
            self.manifests[key] = path
        return self.manifests[key]

    def evaluate(self, mech, x, t, settings, with_mechanism=True):
        cmd = [self.path, "evaluate", "--mechanism", mech.name,
               "--design=" + ",".join(repr(float(v)) for v in x), "--config=" + ",".join(str(v) for v in t)]
        if settings != mr.Settings():
            cmd += ["--manifest", self.manifest(mech, settings)]
        else:
            cmd += ["--alignment", "toe"]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            return None, (proc.stderr.strip().splitlines() or ["exit %d" % proc.returncode])[0]
        lines = proc.stdout.strip().splitlines()
        return dict(zip(lines[0].split(","), lines[1].split(","))), None


# ----------------------------------------------------------------------------------------------
# check
# ----------------------------------------------------------------------------------------------


def draw(name, t, rng, uniform, assembled):
    mech = mr.MECHANISMS[name]
    lo, hi = np.array(mech.lower, float), np.array(mech.upper, float)
    designs = [rng.uniform(lo, hi) for _ in range(uniform)]
    quick = mr.Settings(sweep_points=41)
    for _ in range(assembled):
        for _ in range(400):
            x = rng.uniform(lo, hi)
            b = design_rod(name, x)
            span = (1e-6, 10.0 * VEHICLE.track, 20001) if name == "four_bar" else \
                ((1 - REACH) * b, (1 + REACH) * b, 2001)
            rs = [r for r in roots(name, x, t, *span) if name == "four_bar" or abs(r - b) <= REACH * b]
            if rs and mr.Model(ALIGNED[name], with_rod(name, x, min(rs, key=lambda r: abs(r - b))), t,
                               VEHICLE, quick).left_sweep()["closes"].all():
                designs.append(x)
                break
    return designs


def compare_row(ref, got, angle_tol, lock_tol, len_tol):
    """(problems, deviations) of one row."""
    problems, dev = [], {}
    if got.get("status") != ref["status"]:
        problems.append(f"status {got.get('status')} vs {ref['status']}")
    at_lock = ref["_right"]["march_ends_at_lock"]
    for col in ("max_err_deg", "max_err_right_deg", "straight_outer_deg", "min_transmission_deg"):
        d = abs(float(got[col]) - ref[col])
        # max_err_deg is the right turn's under turns = "both" when that is the worse.
        from_right = "right" in col or (col == "max_err_deg" and ref[col] != ref.get("max_err_left_deg", ref[col]))
        key = col + ("@lock" if (at_lock and from_right) else "")
        dev[key] = d
        tol = lock_tol if key.endswith("@lock") else angle_tol
        if col == "min_transmission_deg":
            continue  # reported, not gated (near toggle acos is ill-conditioned)
        if d > tol:
            problems.append(f"{col} {got[col]} vs {ref[col]!r} (diff {float(got[col]) - ref[col]:.2e})")
    rod = float(got["aligned_tie_rod"])
    dev["rod"] = abs(rod - ref["aligned_tie_rod"]) / max(abs(ref["aligned_tie_rod"]), 1e-300)
    if dev["rod"] > len_tol:
        problems.append(f"aligned_tie_rod {rod!r} vs {ref['aligned_tie_rod']!r} (rel {dev['rod']:.2e})")
    dev["F"] = abs(float(got["objective"]) - ref["objective"]) / max(abs(ref["objective"]), 1e-300)
    if dev["F"] > F_TOL:
        problems.append(f"objective {got['objective']} vs {ref['objective']!r} (rel {dev['F']:.2e})")
    return problems, dev


def run_check(args) -> int:
    rng = np.random.default_rng(args.seed)
    variants = [mr.Settings(turns="left"), mr.Settings(turns="both")]
    if args.floor is not None:
        variants.append(mr.Settings(turns="both", min_transmission_deg=args.floor))
    first, total, rows_out = None, 0, []
    cols = ("max_err_deg", "max_err_right_deg", "max_err_right_deg@lock", "straight_outer_deg", "rod", "F",
            "min_transmission_deg")
    print(f"{'mechanism':12s} {'config':9s} {'rows':>4s} {'bad':>3s} {'|d|err':>8s} {'|d|right':>8s} "
          f"{'@lock':>8s} {'|d|toe':>8s} {'rel dL':>8s} {'rel dF':>8s} {'|d|trans':>8s} "
          f"{'unaligned ref/bin/agree':>23s}  statuses (reference)", flush=True)
    with tempfile.TemporaryDirectory(prefix="alignment-reference-", dir="/tmp") as tmp:
        binary = Binary(args.binary, tmp)
        for name in args.mechanisms.split(","):
            mech = mr.MECHANISMS[name]
            for t in mech.configurations():
                crng = np.random.default_rng(rng.integers(2**63))
                designs = draw(name, t, crng, args.designs, args.assembled)
                n = bad = un_ref = un_bin = un_agree = 0
                dev = dict.fromkeys(cols, 0.0)
                statuses: dict[str, int] = {}
                for x in designs:
                    for settings in variants:
                        got, err = binary.evaluate(mech, x, t, settings)
                        ref, rod, how = aligned_metrics(name, x, t, settings)
                        n += 1
                        problems = []
                        if got is None:
                            problems = ["binary failed: " + err]
                        elif ref is None:
                            problems = [f"reference finds no root on either branch (binary: status "
                                        f"{got.get('status')}, L {got.get('aligned_tie_rod')})"]
                        else:
                            problems, d = compare_row(ref, got, args.angle_tol, args.lock_tol, args.len_tol)
                            if problems and ref["right_locks"] and ref["right_reach_deg"] > 0:
                                for variant in ("below", "above"):  # mechanism_reference's ulp ties
                                    alt, _, _ = aligned_metrics(name, x, t, settings, variant)
                                    p2, d2 = compare_row(alt, got, args.angle_tol, args.lock_tol, args.len_tol)
                                    if not p2:
                                        problems, d = p2, d2
                                        break
                            for k, v in d.items():
                                dev[k] = max(dev.get(k, 0.0), v)
                            statuses[ref["status"]] = statuses.get(ref["status"], 0) + 1
                            ru, bu = ref["status"] == "unaligned", got.get("status") == "unaligned"
                            un_ref, un_bin, un_agree = un_ref + ru, un_bin + bu, un_agree + (ru and bu)
                        if problems:
                            bad += 1
                            if first is None:
                                first = (f"{name} config {','.join(map(str, t))} turns={settings.turns} "
                                         f"floor={settings.min_transmission_deg} root={how}\n  design "
                                         f"{','.join(repr(float(v)) for v in x)}\n  " + "; ".join(problems))
                total += n
                cfg = "(" + ",".join(f"{v:+d}" for v in t) + ")"
                st = " ".join(f"{k}={v}" for k, v in sorted(statuses.items()))
                print(f"{name:12s} {cfg:9s} {n:4d} {bad:3d} {dev['max_err_deg']:8.1e} {dev['max_err_right_deg']:8.1e} "
                      f"{dev['max_err_right_deg@lock']:8.1e} {dev['straight_outer_deg']:8.1e} {dev['rod']:8.1e} "
                      f"{dev['F']:8.1e} {dev['min_transmission_deg']:8.1e} "
                      f"{un_ref:>9d}/{un_bin:d}/{un_agree:d}{'':6s}  {st}", flush=True)
                rows_out.append((name, cfg, n, bad))
    if first:
        print("FIRST DISAGREEMENT: " + first)
        return 1
    print(f"all {total} compared rows agree (angles within {args.angle_tol:g} deg, right-turn columns at a "
          f"lock within {args.lock_tol:g} deg, aligned_tie_rod within {args.len_tol:g} relative)")
    return 0


# ----------------------------------------------------------------------------------------------
# optimum: the four-bar's aligned minimax over [a, beta]
# ----------------------------------------------------------------------------------------------

A_BOUNDS, BETA_BOUNDS = (8.0, 20.0), (225.0, 315.0)


def batch_rod(a, beta, t, n_scan=600):
    """The four-bar's aligned b for a batch of (a, beta) (vectorised version of solve_rod: scan
    (0, 10 track], bisection on the first sign change that is not the +-180 wrap, verified)."""
    m = len(a)
    grid = np.linspace(1e-6, 10.0 * VEHICLE.track, n_scan)[None, :]
    A, Bt = a[:, None], beta[:, None]

    def f(rod):
        _, s, c = mr.solve(mr.MECHANISMS["four_bar"], [A, rod, Bt], t, VEHICLE, np.zeros(rod.shape),
                           np.ones(rod.shape))
        return np.degrees(np.arctan2(s, c))

    fg = f(np.broadcast_to(grid, (m, n_scan)).copy())
    change = (fg[:, :-1] * fg[:, 1:] < 0) & (np.abs(fg[:, :-1]) + np.abs(fg[:, 1:]) < 180.0)
    has = change.any(axis=1)
    i = np.argmax(change, axis=1)
    lo, hi = grid[0, i].copy(), grid[0, i + 1].copy()
    flo = fg[np.arange(m), i]
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        fm = f(mid[:, None])[:, 0]
        same = np.sign(fm) == np.sign(flo)
        lo, hi, flo = np.where(same, mid, lo), np.where(same, hi, mid), np.where(same, fm, flo)
    rod = 0.5 * (lo + hi)
    ok = has & (np.abs(f(rod[:, None])[:, 0]) <= 1e-7)
    return np.where(ok, rod, np.nan)


def fast_parts(a, beta, t):
    """For a batch of (a, beta): the left sweep's max error (the 401 points of the reference,
    exactly), an approximate right-turn max error (a march of the left wheel from 0 to -70 deg in
    0.05 deg steps up to the right wheel's 40 deg, the crossing interpolated quadratically), the least
    transmission angle over both, and whether the design aligns, assembles and is not flipped."""
    mech = mr.MECHANISMS["four_bar"]
    rod = batch_rod(a, beta, t)
    good = np.isfinite(rod)
    A, R, Bt = a[:, None], np.where(good, rod, 50.0)[:, None], beta[:, None]
    left = np.radians(np.linspace(0.0, VEHICLE.max_inner_deg, 401))[None, :]
    p, s, c = mr.solve(mech, [A, R, Bt], t, VEHICLE, np.sin(left), np.cos(left))
    do = np.degrees(np.arctan2(s, c))
    err_l = np.abs(np.degrees(mr.ackermann(VEHICLE, left)) - do).max(axis=1)
    closes_l = (p.rows[0] <= 0).all(axis=1)
    trans_l = np.min([mr.transmission_deg(u, v) for u, v, _, _ in p.joints], axis=0).min(axis=1)
    right = np.radians(-np.arange(0.0, 70.0 + 1e-9, 0.05))[None, :]
    p, s, c = mr.solve(mech, [A, R, Bt], t, VEHICLE, np.sin(right), np.cos(right))
    inner = -np.degrees(np.arctan2(s, c))
    closes = p.rows[0] <= 0
    valid = np.cumprod(closes & (inner <= VEHICLE.max_inner_deg), axis=1).astype(bool)
    eps = np.degrees(mr.ackermann(VEHICLE, np.radians(inner))) + np.degrees(right)
    err_r = np.where(valid, np.abs(eps), 0.0).max(axis=1)
    k = valid.sum(axis=1) - 1  # last valid sample; k + 1 crosses 40 deg if it closes
    rows = np.arange(len(a))
    k1 = np.minimum(k + 1, valid.shape[1] - 1)
    cross = (k + 1 < valid.shape[1]) & closes[rows, k1] & (inner[rows, k1] > VEHICLE.max_inner_deg)
    k0 = np.maximum(k - 1, 0)
    x0, x1, x2 = inner[rows, k0], inner[rows, k], inner[rows, k1]
    y0, y1, y2 = eps[rows, k0], eps[rows, k], eps[rows, k1]
    q = VEHICLE.max_inner_deg
    with np.errstate(divide="ignore", invalid="ignore"):  # quadratic through the last three samples
        e40 = np.abs(y0 * (q - x1) * (q - x2) / ((x0 - x1) * (x0 - x2))
                     + y1 * (q - x0) * (q - x2) / ((x1 - x0) * (x1 - x2))
                     + y2 * (q - x0) * (q - x1) / ((x2 - x0) * (x2 - x1)))
    cross &= (k >= 1) & np.isfinite(e40)
    err_r = np.where(cross, np.maximum(err_r, e40), err_r)
    trans_r = np.where(valid, np.min([mr.transmission_deg(u, v) for u, v, _, _ in p.joints], axis=0),
                       90.0).min(axis=1)
    ok = good & closes_l & (np.abs(do[:, 0]) <= 90)
    return np.maximum(err_l, err_r), np.minimum(trans_l, trans_r), ok, rod


def grid_values(a, beta, t, floor):
    """fast_parts' worse-turn max error, inf where infeasible (floor: least transmission below
    floor - 0.1)."""
    err, trans, ok, _ = fast_parts(a, beta, t)
    if floor is not None:
        ok = ok & (trans >= floor - 0.1)
    return np.where(ok, err, np.inf)


def fast(z, t, floor):
    """fast_parts for one (a, beta) as a Nelder-Mead objective: 1e3 + violation where infeasible."""
    viol = max(0.0, A_BOUNDS[0] - z[0], z[0] - A_BOUNDS[1], BETA_BOUNDS[0] - z[1], z[1] - BETA_BOUNDS[1])
    if viol > 0:
        return 1e3 + viol
    err, trans, ok, _ = fast_parts(np.array([z[0]]), np.array([z[1]]), t)
    if not ok[0]:
        return 1.1e3
    if floor is not None and trans[0] < floor - 0.1:
        return 1e3 + (floor - 0.1 - trans[0])
    return float(err[0])


def exact(z, t, floor):
    """(value, metrics, b) of the reference for z = (a, beta): the worse of max_err_deg and
    max_err_right_deg of the aligned four-bar, turns both; 1e3 + violation where infeasible."""
    a, beta = float(z[0]), float(z[1])
    viol = max(0.0, A_BOUNDS[0] - a, a - A_BOUNDS[1], BETA_BOUNDS[0] - beta, beta - BETA_BOUNDS[1])
    if viol > 0:
        return 1e3 + viol, None, float("nan")
    settings = mr.Settings(turns="both", min_transmission_deg=floor)
    m, rod, how = aligned_metrics("four_bar", [a, 60.0, beta], t, settings)
    if m is None:
        return 2e3, None, rod
    value = max(m["max_err_deg"], m["max_err_right_deg"])
    if m["status"] != "ok":
        least = min(m["min_transmission_deg"], m["min_transmission_right_deg"])
        return 1e3 + (max(0.0, floor - 0.1 - least) if floor is not None and m["status"] == "below_floor"
                      else 100.0), m, rod
    return value, m, rod


def boundary_refine(z, t, floor, span=1.0):
    """With a floor: minimise fast() along the floor's boundary, beta(a) with least
    transmission = floor - 0.1 (brentq in beta near z), over a near z (bounded Brent)."""
    target = floor - 0.1

    def g(a, b):
        _, trans, ok, _ = fast_parts(np.array([a]), np.array([b]), t)
        return trans[0] - target if ok[0] else np.nan

    def val(a):
        for w in (0.25, 1.0, 4.0):
            lo, hi = max(BETA_BOUNDS[0], z[1] - w), min(BETA_BOUNDS[1], z[1] + w)
            glo, ghi = g(a, lo), g(a, hi)
            if np.isfinite(glo) and np.isfinite(ghi) and glo * ghi < 0:
                b = brentq(lambda q: g(a, q), lo, hi, xtol=1e-13)
                # the root may sit an ulp on the infeasible side: step to the feasible one
                b = b + (1e-11 if g(a, b + 1e-11) >= 0 else -1e-11)
                v = fast((a, b), t, floor)
                if v < val.best[0]:
                    val.best = (v, a, b)
                return v
        return 1e3
    val.best = (np.inf, None, None)
    minimize_scalar(val, bounds=(max(A_BOUNDS[0], z[0] - span), min(A_BOUNDS[1], z[0] + span)),
                    method="bounded", options=dict(xatol=1e-10))
    return val.best


def nelder_mead(fun, z, step, maxfev):
    return minimize(fun, z, method="Nelder-Mead",
                    options=dict(xatol=1e-10, fatol=1e-12, maxfev=maxfev,
                                 initial_simplex=[z, z + [step[0], 0], z + [0, step[1]]]))


def optimise(t, floor, AA, BB, parts, args):
    """Grid, Nelder-Mead on fast() from the best few grid points, (with a floor) along the
    floor's boundary, then Nelder-Mead on the exact reference. None when no grid point is
    feasible."""
    err, trans, ok = parts
    feasible = ok & (trans >= floor - 0.1) if floor is not None else ok
    v = np.where(feasible, err, np.inf)
    za, zb = AA.ravel(), BB.ravel()
    da, db = za.max() - za.min(), zb.max() - zb.min()
    starts = []
    for k in np.argsort(v):  # the best few grid points, at least 3 % of the box apart
        if not np.isfinite(v[k]) or len(starts) >= args.starts:
            break
        z = np.array([za[k], zb[k]])
        if all(max(abs(z[0] - q[0]) / da, abs(z[1] - q[1]) / db) >= 0.03 for _, q in starts):
            starts.append((v[k], z))
    if not starts:
        return None
    best, how = (np.inf, None), "grid + NM"
    for _, z in starts:
        sol = nelder_mead(lambda q: fast(q, t, floor), z, (0.1, 0.5), args.maxfev)
        if sol.fun < best[0]:
            best = (float(sol.fun), sol.x)
    if floor is not None:
        bv, ba, bb = boundary_refine(best[1], t, floor)
        if ba is not None and bv < best[0]:
            best, how = (bv, np.array([ba, bb])), how + " + boundary"
    fast_value, z = best
    at_z = exact(z, t, floor)[0]
    sol = nelder_mead(lambda q: exact(q, t, floor)[0], z, (1e-3, 1e-3), args.polish)
    if sol.fun < at_z:
        z, how = sol.x, how + " + exact NM"
    value, m, rod = exact(z, t, floor)
    return dict(config=t[0], floor=floor, value=value, a=float(z[0]), beta=float(z[1]), b=rod, m=m,
                how=how, fast=fast_value, grid_best=float(v.min()), feasible=int(np.isfinite(v).sum()),
                starts=[(float(g), float(q[0]), float(q[1])) for g, q in starts])


def run_optimum(args) -> int:
    configs = [(int(c),) for c in args.configs.split(",")]
    floors = [None if f == "none" else float(f) for f in args.floors.split(",")]
    ga = np.linspace(*A_BOUNDS, args.grid)
    gb = np.linspace(*BETA_BOUNDS, args.grid)
    AA, BB = np.meshgrid(ga, gb, indexing="ij")
    results = []
    for t in configs:
        chunks = [fast_parts(AA.ravel()[k:k + 2000], BB.ravel()[k:k + 2000], t) for k in range(0, AA.size, 2000)]
        parts = tuple(np.concatenate([c[i] for c in chunks]) for i in range(3))
        for floor in floors:
            r = optimise(t, floor, AA, BB, parts, args)
            fl = "none" if floor is None else f"{floor:g}"
            if r is None:
                print(f"config {t[0]:+d} floor {fl}: no grid point aligns, assembles (and holds the floor)",
                      flush=True)
                results.append(dict(config=t[0], floor=floor, value=None))
                continue
            m = r["m"]
            print(f"config {t[0]:+d} floor {fl}: grid {args.grid}x{args.grid}: {r['feasible']} feasible, best "
                  f"{r['grid_best']:.6f}; starts {', '.join(f'{g:.4f}@({a:.3f},{b:.3f})' for g, a, b in r['starts'])}; "
                  f"{r['how']}: {r['value']:.10f} (fast {r['fast']:.10f}) at a={r['a']!r} beta={r['beta']!r} "
                  f"b={r['b']!r} (left {m['max_err_left_deg']:.10f}, right {m['max_err_right_deg']:.10f}, least "
                  f"transmission {min(m['min_transmission_deg'], m['min_transmission_right_deg']):.6f}, "
                  f"status {m['status']})", flush=True)
            results.append(r)
    print()
    print(f"{'config':>6s} {'floor':>5s} {'minimax deg':>12s} {'a':>12s} {'beta':>13s} {'b (solved)':>12s} "
          f"{'left':>9s} {'right':>9s} {'least mu':>9s} {'grid best':>9s}  binary (worse turn, |d|, rel dL, status)")
    code = 0
    with tempfile.TemporaryDirectory(prefix="alignment-optimum-", dir="/tmp") as tmp:
        binary = Binary(args.binary, tmp) if args.binary else None
        for r in results:
            fl = "-" if r["floor"] is None else f"{r['floor']:g}"
            if r["value"] is None:
                print(f"{r['config']:>+6d} {fl:>5s} {'infeasible':>12s}  (every grid design unaligned or unassembled)")
                continue
            m = r["m"]
            tail = "-"
            if binary:
                settings = mr.Settings(turns="both", min_transmission_deg=r["floor"])
                got, err = binary.evaluate(mr.MECHANISMS["four_bar"], [r["a"], r["b"], r["beta"]], (r["config"],),
                                           settings)
                if got is None:
                    tail, code = "failed: " + err, 1
                else:
                    bv = max(float(got["max_err_deg"]), float(got["max_err_right_deg"]))
                    d = abs(bv - r["value"])
                    dl = abs(float(got["aligned_tie_rod"]) - r["b"]) / r["b"]
                    tail = f"{bv:.10f} ({d:.1e} deg, {dl:.1e}, {got['status']})"
                    if d > 1e-9 or dl > 1e-9 or got["status"] != m["status"]:
                        code = 1
                        tail += " DISAGREES"
            print(f"{r['config']:>+6d} {fl:>5s} {r['value']:12.6f} {r['a']:12.8f} {r['beta']:13.8f} {r['b']:12.8f} "
                  f"{m['max_err_deg']:9.6f} {m['max_err_right_deg']:9.6f} "
                  f"{min(m['min_transmission_deg'], m['min_transmission_right_deg']):9.4f} {r['grid_best']:9.6f}  {tail}")
    return code


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="mode", required=True)
    c = sub.add_parser("check", help="compare with `steerbench evaluate --alignment toe` on random designs")
    c.add_argument("--binary", required=True)
    c.add_argument("--designs", type=int, default=10, help="uniform designs per configuration")
    c.add_argument("--assembled", type=int, default=None, help="designs that assemble aligned; default = designs")
    c.add_argument("--seed", type=int, default=2018)
    c.add_argument("--floor", default="35", help="floor of the third variant (turns both); 'none' to skip it")
    c.add_argument("--mechanisms", default="six_bar,four_bar,rack_pinion")
    c.add_argument("--angle-tol", type=float, default=1e-9, help="degrees")
    c.add_argument("--lock-tol", type=float, default=1e-4,
                   help="degrees, right-turn columns of a sweep that ends at a lock pose (mechanism_reference.py)")
    c.add_argument("--len-tol", type=float, default=1e-9, help="relative, aligned_tie_rod")
    o = sub.add_parser("optimum", help="the four-bar's aligned minimax over [a, beta], turns both")
    o.add_argument("--grid", type=int, default=120)
    o.add_argument("--starts", type=int, default=4, help="Nelder-Mead starts from the best grid points")
    o.add_argument("--maxfev", type=int, default=800, help="evaluations of each Nelder-Mead on the fast function")
    o.add_argument("--polish", type=int, default=120, help="evaluations of the exact Nelder-Mead polish")
    o.add_argument("--configs", default="-1,1")
    o.add_argument("--floors", default="none,35")
    o.add_argument("--binary", default=None, help="re-evaluate each optimum with this steerbench")
    argv = list(sys.argv[1:] if argv is None else argv)
    for i in range(len(argv) - 1):  # `--configs -1,1`: glue values that start with '-'
        if argv[i] in ("--configs",) and argv[i + 1].startswith("-"):
            argv[i:i + 2] = [argv[i] + "=" + argv[i + 1], ""]
    args = ap.parse_args([a for a in argv if a != ""])
    if args.mode == "check":
        args.floor = None if args.floor == "none" else float(args.floor)
        if args.assembled is None:
            args.assembled = args.designs
        return run_check(args)
    return run_optimum(args)


if __name__ == "__main__":
    sys.exit(main())
