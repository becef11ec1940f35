#!/usr/bin/env python3
"""Independent numpy reference for the three steering mechanisms of docs/model.md.

Written from the specification (restated in docs/model.md, objective.md, metrics.md) and the paper (Romero-Nunez & Tuiran-Villalba, DYNA 2018), not
from the crate's model code; only the conventions of the right-turn sweep (how a right turn is
driven, where it stops, what is measured) follow src/model/metrics.rs, so the dense-sweep columns
can be compared number for number.

Mechanisms (docs/model.md; all share the frame A1 = (0, 0), A2 = (w, 0), +y forward):
  six_bar      x = [a, b, c, d, e, beta], signs (t1, t2, t3)  (docs/model.md, pivot = "offset":
               B = (w/2 + e, pivot_y))
  four_bar     x = [a, b, beta],          signs (t1,)         C2 = tri(C1, A2, b, a, t1)
  rack_pinion  x = [a, b, r, h, beta],    signs (t1, t2)      R1 = (C1x + t1 sqrt(b^2 - (h - C1y)^2), h),
                                                              R2 = R1 + (r, 0), C2 = tri(R2, A2, b, a, t2)

What is computed, for a vehicle (track 76, wheelbase 140, pivot_y -27, max_inner_deg 40) and
objective settings (precision_points 21, penalty 1e3, turns "left" | "both", sweep_points 401,
optional min_transmission_deg floor):
  * F = sum_k f_k^2 + kappa P (eqs. 2, 12-15): f = sin(di - do) - (w/l) sin(di) sin(do) with do
    the right wheel's angle (eq. 10) from the direction of A2C2 (its sin and cos, not an atan2),
    P = sum of max(0, g)^2 over every assembly row of every precision point (eqs. 13-14; g = l^2 - r1^2
    of each triangle, eq. 15; for the rack's slider g = (h - C1y)^2 - b^2), plus, with a floor
    mu_min, max(0, |cos mu| - cos mu_min)^2 per transmission joint and precision point (docs/model.md#transmission-joints).
    With turns = "both" the right-turn precision points are the left-wheel inputs
    di = -doA(di_k), k >= 1 (eq. 30: the right wheel inner at di_k, the left wheel at its Ackermann
    angle); eq. 2 is symmetric under (di, do) -> (-do, -di), so the same residual applies.
  * the dense-sweep metrics of docs/metrics.md / §6 (eq. 31: eps = doA - do): max_err_deg, rms_err_deg,
    worst_inner_deg (left turns), max_err_right_deg (right turns, to the lock if the linkage locks),
    min_transmission_deg (left sweep), assembles, status (ok / below_floor / flipped / unassembled).

Modes:
  python3 scripts/mechanism_reference.py check --binary target/release/steerbench [--designs N]
      [--assembled M] [--seed S] [--floor DEG|none] [--mechanisms six_bar,four_bar,rack_pinion]
    N designs uniform in each mechanism's default bounds plus M (default N/2) drawn the same way
    until they assemble, for every configuration, with turns = "left", "both" and "both" with a
    transmission floor (default 35); the six-bar both with `--mechanism six_bar` and without it
    (today's interface). A mechanism the binary rejects `--mechanism` for is reported SKIPPED.
    One line per mechanism and configuration; exit 1 with the first disagreement spelled out.
  python3 scripts/mechanism_reference.py optimum --mechanism four_bar --config -1 --turns both
      [--floor 35] [--starts 300] [--polish 10] [--seed S] [--fixed e=0]
  python3 scripts/mechanism_reference.py evaluate --mechanism four_bar --design 12,70,250 --config -1
      [--turns both] [--floor 35]

Conventions, checked against the six-bar binary (the check fails if any changes):
  * a triangle that does not close has h = 0 (docs/model.md) and do still comes from the direction of
    A2C2 normalised by its actual length |C2 - A2| (not by a);
  * the floor's |cos mu| is u.v / (nominal lengths), e.g. (D1 - C1).(A1 - C1) / (b a): with the
    actual lengths F differs (5e-5 relative on an unassembled design); the metric angle is the
    geometric one;
  * doA (eq. 30) is atan2(sin di, (w/l) sin di + cos di): the right-turn sweep meets inner angles
    outside (-90, 90) (a flipped wheel), where atan(1 / (w/l + cot di)) is another branch;
  * right turns as src/model/metrics.rs drives them: the left wheel stepped by 0.25 deg to
    -90 deg, the right wheel's inner angle -do unwrapped step to step, a lock (first step that
    does not close) or the crossing of max_inner refined by 52 bisections; the sweep's inner
    targets evenly on [0, reach], each mapped to the first marched bracket (searching forward)
    that reaches it; eps compares -di with doA(-do).

Resolutions of points docs/model.md leaves open (the Rust side must make the same ones):
  * rack t1: literally the specification's formula (docs/model.md), R1x = C1x + t1 sqrt(b^2 - (h - C1y)^2): t1 = +1 puts the
    left ball joint inboard of C1 (towards +x, the car's centre), t1 = -1 outboard. t2 is tri's
    side, as the six-bar's t3.
  * rack transmission at R1 (R2): mu is the angle between the tie rod R1C1 (R2C2) and the rack's
    normal (0, 1), folded to [0, 90] (90 = tie rod along the rack). For the floor
    |cos mu| = |C1y - h| / b with the nominal b, as every other joint (so where the slider does
    not close it exceeds 1 and the floor row grows with the gap); the metric is the geometric
    angle (0 where the slider does not close: R1 straight below or above C1).
  * the rack's slider row is g = (h - C1y)^2 - b^2 >= 0 -> penalty max(0, g)^2 (docs/model.md), and
    "closes" needs it <= 0 as well as the triangle's; at every point of the left sweep for
    `assembles`, and for the right-turn lock.
  * "straight-ahead pose" for every mechanism is the pose at di = 0 on the configuration's branch
    (for the rack: wherever the left arm at 180 - beta puts the rack; there is no separate rack
    centring); flipped = |do(0)| > 90.
  * right turns, for every mechanism, are driven as for the six-bar: the left wheel (the input,
    eqs. 3-4) to negative di; the rack is not driven directly.
"""
from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field, replace
from typing import Callable

import numpy as np

# ----------------------------------------------------------------------------------------------
# Vehicle, settings, mechanisms
# ----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Vehicle:
    """The paper's vehicle (Table 1; docs/model.md). `pivot_y` is the six-bar's only."""

    track: float = 76.0
    wheelbase: float = 140.0
    pivot_y: float = -27.0
    max_inner_deg: float = 40.0


@dataclass(frozen=True)
class Settings:
    """Objective settings (docs/objective.md)."""

    precision_points: int = 21
    penalty: float = 1e3
    turns: str = "left"  # "left" | "both"
    sweep_points: int = 401
    min_transmission_deg: float | None = None


@dataclass
class Pose:
    """The chain from C1 to C2, vectorised (points are complex numbers x + iy; arrays broadcast
    over a batch of designs and a set of inputs).

    rows: assembly rows g (> 0: that triangle / slider does not close), eq. 15;
    scales: per row, the size (cm^2) of the squares g is the difference of (r1^2 + s^2 + r2^2),
    which bounds its rounding error (used only by the check's tolerance);
    joints: per transmission joint, (u, v, |u|, |v|): the two vectors whose angle is the joint's
    transmission angle (folded to [0, 90], docs/model.md#transmission-joints) and their nominal lengths (link lengths;
    1 for the rack's normal). The metric uses the geometric angle of u and v; the floor's
    |cos mu| is u.v / (|u| |v|) with the nominal lengths (natural coordinates, as the six-bar
    binary computes it), so where a triangle does not close it may exceed 1.
    """

    c2: np.ndarray
    rows: list[np.ndarray]
    scales: list[np.ndarray]
    joints: list[tuple[np.ndarray, np.ndarray, object, object]]


@dataclass(frozen=True)
class Mechanism:
    name: str
    variables: tuple[str, ...]
    signs: int
    lower: tuple[float, ...]
    upper: tuple[float, ...]
    joint_names: tuple[str, ...]
    chain: Callable[..., Pose]

    def index(self, name: str) -> int:
        return self.variables.index(name)

    def configurations(self) -> list[tuple[int, ...]]:
        """All 2^k sign vectors, ordered by the seed code sum_j 2^(k-j) [t_j > 0] (docs/model.md)."""
        k = self.signs
        return [tuple(1 if (code >> (k - 1 - j)) & 1 else -1 for j in range(k)) for code in range(2**k)]


def dot(u, v):
    return u.real * v.real + u.imag * v.imag


def tri(p1, p2, r1, r2, t):
    """Triangulation (eqs. 5-8, docs/model.md): the point at r1 from p1 and r2 from p2, on side t.

    s = |p2 - p1|, l = (r1^2 + s^2 - r2^2) / (2 s), h = t sqrt(r1^2 - l^2),
    X = p1 + (l/s)(p2 - p1) + (h/s) R (p2 - p1), R a quarter turn (multiplication by i).
    Returns X, the assembly row g = l^2 - r1^2 (eq. 15; closes when g <= 0) and its scale
    r1^2 + s^2 + r2^2. Where it does not close, h = 0 (docs/model.md) so nothing is NaN.
    """
    d = p2 - p1
    s2 = d.real * d.real + d.imag * d.imag
    s = np.sqrt(s2)
    l = (r1 * r1 + s2 - r2 * r2) / (2.0 * s)
    h2 = r1 * r1 - l * l
    h = t * np.sqrt(np.maximum(h2, 0.0))
    return p1 + (l / s) * d + (h / s) * (1j * d), -h2, r1 * r1 + s2 + r2 * r2


def left_arm(a, cos_beta, sin_beta, sin_di, cos_di):
    """C1 = A1 + a (cos phi, sin phi), phi = di - beta + 180 (eqs. 3-4), by angle addition."""
    cos_phi = -(cos_di * cos_beta + sin_di * sin_beta)
    sin_phi = -(sin_di * cos_beta - cos_di * sin_beta)
    return a * cos_phi + 1j * (a * sin_phi)


def six_bar_chain(x, t, vehicle: Vehicle, c1) -> Pose:
    """docs/model.md (eqs. 5-8), pivot = "offset": B = (w/2 + e, pivot_y);
    D1 = tri(C1, B, b, c, t1), D2 = tri(D1, B, d, c, t2), C2 = tri(D2, A2, b, a, t3).

    Transmission (docs/model.md#transmission-joints): C1 (C1D1 vs C1A1), D1 (D1C1 vs D1B), D2 (D2C2 vs D2B), C2 (C2D2 vs C2A2).
    """
    a, b, c, d, e, _beta = x
    a1, a2 = 0j, complex(vehicle.track, 0.0)
    bp = (vehicle.track / 2 + e) + 1j * vehicle.pivot_y
    d1, g1, s1 = tri(c1, bp, b, c, t[0])
    d2, g2, s2 = tri(d1, bp, d, c, t[1])
    c2, g3, s3 = tri(d2, a2, b, a, t[2])
    joints = [(d1 - c1, a1 - c1, b, a), (c1 - d1, bp - d1, b, c),
              (c2 - d2, bp - d2, b, c), (d2 - c2, a2 - c2, b, a)]
    return Pose(c2, [g1, g2, g3], [s1, s2, s3], joints)


def four_bar_chain(x, t, vehicle: Vehicle, c1) -> Pose:
    """docs/model.md four_bar (Ackermann trapezoid): C2 = tri(C1, A2, b, a, t1).

    Transmission: C1 (C1C2 vs C1A1) and C2 (C2C1 vs C2A2).
    """
    a, b, _beta = x
    a1, a2 = 0j, complex(vehicle.track, 0.0)
    c2, g, sc = tri(c1, a2, b, a, t[0])
    return Pose(c2, [g], [sc], [(c2 - c1, a1 - c1, b, a), (c1 - c2, a2 - c2, b, a)])


def rack_pinion_chain(x, t, vehicle: Vehicle, c1) -> Pose:
    """docs/model.md rack_pinion (end take-off rack on y = h, ball joints R1, R2 = R1 + (r, 0)).

    R1 = (C1x + t1 sqrt(b^2 - (h - C1y)^2), h), the root taken as 0 where negative (row
    g = (h - C1y)^2 - b^2, penalised like eq. 13's rows); C2 = tri(R2, A2, b, a, t2).
    Transmission: C1 (C1R1 vs C1A1), C2 (C2R2 vs C2A2), R1 (R1C1 vs the rack's normal (0, 1)),
    R2 (R2C2 vs (0, 1)): 90 deg less the tie rod's angle to the rack, so a tie rod along the
    rack reads 90 (a slider-crank's slider).
    """
    a, b, r, h, _beta = x
    a1, a2 = 0j, complex(vehicle.track, 0.0)
    dy = h - c1.imag
    root2 = b * b - dy * dy
    r1 = (c1.real + t[0] * np.sqrt(np.maximum(root2, 0.0))) + 1j * (h + 0.0 * dy)
    r2 = r1 + r
    c2, g, sc = tri(r2, a2, b, a, t[1])
    joints = [(r1 - c1, a1 - c1, b, a), (r2 - c2, a2 - c2, b, a), (c1 - r1, 1j, b, 1.0), (c2 - r2, 1j, b, 1.0)]
    return Pose(c2, [-root2, g], [b * b + dy * dy, sc], joints)


MECHANISMS: dict[str, Mechanism] = {
    "six_bar": Mechanism(
        "six_bar", ("a", "b", "c", "d", "e", "beta"), 3,
        (8, 20, 5, 5, -13, 225), (20, 50, 20, 20, 13, 315), ("C1", "D1", "D2", "C2"), six_bar_chain),
    "four_bar": Mechanism(
        "four_bar", ("a", "b", "beta"), 1, (8, 40, 225), (20, 110, 315), ("C1", "C2"), four_bar_chain),
    "rack_pinion": Mechanism(
        "rack_pinion", ("a", "b", "r", "h", "beta"), 2,
        (8, 10, 10, -40, 225), (20, 50, 70, 20, 315), ("C1", "C2", "R1", "R2"), rack_pinion_chain),
}


def solve(mech: Mechanism, params, t, vehicle: Vehicle, sin_di, cos_di):
    """The pose and (sin do, cos do) of the right wheel, do = angle(A2C2) - beta (eq. 10), for
    `params` (one value, or a column of a batch, per design variable) at inputs di."""
    beta = np.radians(params[mech.index("beta")])
    cb, sb = np.cos(beta), np.sin(beta)
    c1 = left_arm(params[mech.index("a")], cb, sb, sin_di, cos_di)
    p = mech.chain(params, t, vehicle, c1)
    u = p.c2 - vehicle.track
    norm = np.hypot(u.real, u.imag)
    cos_do = (u.real * cb + u.imag * sb) / norm
    sin_do = (u.imag * cb - u.real * sb) / norm
    return p, sin_do, cos_do


def precision_inputs(vehicle: Vehicle, settings: Settings):
    """sin, cos of the left-wheel inputs of the objective: di_k evenly on [0, max] inclusive
    (k = 0..n-1, docs/objective.md) and, with turns = "both", -doA(di_k) for k >= 1 (eq. 30: the right
    wheel inner at di_k, the left wheel outer at its Ackermann angle; docs/objective.md)."""
    n = settings.precision_points
    di = np.radians(vehicle.max_inner_deg * np.arange(n) / (n - 1))
    s, c = np.sin(di), np.cos(di)
    if settings.turns == "both":
        oa = ackermann(vehicle, di[1:])
        s, c = np.concatenate([s, -np.sin(oa)]), np.concatenate([c, np.cos(oa)])
    return s, c


def objective_parts(mech: Mechanism, params, t, vehicle: Vehicle, settings: Settings):
    """The pieces of F (eqs. 2, 12-15, docs/objective.md) along the last axis: the residuals
    f_k = sin(di - do) - (w/l) sin di sin do, the penalty rows max(0, g) of every assembly row and
    (with a floor mu_min) max(0, |cos mu| - cos mu_min) of every joint at every precision point,
    and a bound on the rounding of F (for the check's tolerance: each f a sum of O(1) terms,
    each g a difference of squares of size `scale`, each floor row a ratio of O(1))."""
    s, c = precision_inputs(vehicle, settings)
    p, so, co = solve(mech, params, t, vehicle, s, c)
    k = vehicle.track / vehicle.wheelbase
    f = s * co - c * so - k * s * so
    rows = [np.maximum(0.0, g) for g in p.rows]
    eps = np.finfo(float).eps
    rounding = np.sum(2 * np.abs(f) * 8 * eps, axis=-1)
    rounding = rounding + settings.penalty * sum(np.sum(2 * g * 16 * eps * sc, axis=-1)
                                                 for g, sc in zip(rows, p.scales))
    if settings.min_transmission_deg is not None:
        cmin = math.cos(math.radians(settings.min_transmission_deg))
        q = [np.maximum(0.0, np.abs(dot(u, v)) / (lu * lv) - cmin) for u, v, lu, lv in p.joints]
        rounding = rounding + settings.penalty * sum(np.sum(2 * qq * 8 * eps, axis=-1) for qq in q)
        rows += q
    rows = [np.broadcast_to(r, f.shape) for r in rows]
    return f, np.concatenate(rows, axis=-1), rounding


def batch_residuals(mech: Mechanism, X: np.ndarray, t, vehicle: Vehicle, settings: Settings) -> np.ndarray:
    """Residual vectors (one row per design of the batch X, shape (m, len(variables))) whose
    squared norms are F: [f_k, sqrt(kappa) * penalty rows]."""
    params = [X[:, i:i + 1] for i in range(X.shape[1])]
    f, rows, _ = objective_parts(mech, params, t, vehicle, settings)
    return np.concatenate([f, math.sqrt(settings.penalty) * rows], axis=-1)


# ----------------------------------------------------------------------------------------------
# Kinematics shared by all mechanisms
# ----------------------------------------------------------------------------------------------


def wrap_deg(x):
    """Wrap into (-180, 180]."""
    return 180.0 - np.mod(180.0 - np.asarray(x, dtype=float), 360.0)


def ackermann(vehicle: Vehicle, inner_rad):
    """eq. 30: doA = acot(w/l + cot di), 0 at di = 0, as atan2(sin di, (w/l) sin di + cos di):
    the branch continuous through 0 and, for the inner angles a right-turn sweep can produce
    outside (-90, 90) (a wheel standing backwards), the one the binary uses."""
    inner_rad = np.asarray(inner_rad, dtype=float)
    k = vehicle.track / vehicle.wheelbase
    s, c = np.sin(inner_rad), np.cos(inner_rad)
    return np.arctan2(s, k * s + c)


@dataclass
class Model:
    """One mechanism, design, configuration, vehicle and settings."""

    mech: Mechanism
    x: np.ndarray
    t: tuple[int, ...]
    vehicle: Vehicle = field(default_factory=Vehicle)
    settings: Settings = field(default_factory=Settings)

    def __post_init__(self):
        self.x = np.asarray(self.x, dtype=float)
        if len(self.x) != len(self.mech.variables) or len(self.t) != self.mech.signs:
            raise ValueError(f"{self.mech.name}: design needs {len(self.mech.variables)} values and "
                             f"{self.mech.signs} signs")
        self.params = [float(v) for v in self.x]

    def pose_deg(self, left_deg):
        """Pose, do in degrees (eq. 10 with atan2, wrapped into (-180, 180]), and whether every
        row closes, at left-wheel angles (degrees)."""
        r = np.radians(np.atleast_1d(np.asarray(left_deg, dtype=float)))
        p, s, c = solve(self.mech, self.params, self.t, self.vehicle, np.sin(r), np.cos(r))
        right = wrap_deg(np.degrees(np.arctan2(s, c)))
        right = np.where(np.isfinite(right), right, 180.0)
        closes = np.all(np.stack([np.broadcast_to(g, r.shape) <= 0 for g in p.rows]), axis=0)
        return p, right, closes

    # -- objective (eqs. 2, 12-15; docs/objective.md) --------------------------------------------------
    def residuals(self) -> np.ndarray:
        """The vector whose squared norm is F."""
        f, rows, _ = objective_parts(self.mech, self.params, self.t, self.vehicle, self.settings)
        return np.concatenate([f, math.sqrt(self.settings.penalty) * rows])

    def objective(self) -> dict:
        """F = sum f_k^2 + kappa P (eq. 12), P (eq. 13) and sum f_k^2."""
        f, rows, rounding = objective_parts(self.mech, self.params, self.t, self.vehicle, self.settings)
        ack = float(np.sum(f * f))
        pen = float(np.sum(rows * rows))
        return {"objective": ack + self.settings.penalty * pen, "penalty": pen, "ackermann": ack,
                "_rounding": float(rounding)}

    # -- dense sweep (docs/metrics.md; right turns as src/model/metrics.rs drives them) ---------------
    def sweep_points(self, left_deg, inner_deg, outer_deg, ack_outer_deg):
        """Sweep points in this turn's wheels: eps = wrap(doA - outer) (eq. 31, degrees), the
        least transmission angle of the mechanism's joints (docs/model.md#transmission-joints) and whether it closes."""
        p, right, closes = self.pose_deg(left_deg)
        err = wrap_deg(np.asarray(ack_outer_deg) - np.asarray(outer_deg))
        err = np.where(np.isfinite(err), err, 180.0)
        n = len(np.atleast_1d(left_deg))
        trans = np.stack([np.broadcast_to(transmission_deg(u, v), (n,)) for u, v, _, _ in p.joints],
                         axis=1).min(axis=1)
        return dict(left=np.atleast_1d(left_deg), right=right, inner=inner_deg, err=err,
                    trans=np.minimum(trans, 90.0), closes=closes)

    def left_sweep(self):
        """Left turns: di evenly on [0, max_inner] (docs/objective.md); inner di, outer do, doA(di) (eq. 30)."""
        n = max(self.settings.sweep_points, 2)
        left = self.vehicle.max_inner_deg * np.arange(n) / (n - 1)
        _, right, _ = self.pose_deg(left)
        ack = np.degrees(ackermann(self.vehicle, np.radians(left)))
        return self.sweep_points(left, left, right, ack)

    RIGHT_STEP_DEG = 0.25   # march step of the left wheel (degrees)
    RIGHT_LIMIT_DEG = 90.0  # the march gives up when the left wheel passes -90
    BISECTIONS = 52

    def right_march(self):
        """March di = 0, -0.25, ..., -90, following the right wheel's inner angle -do
        continuously; stop at the first step that does not close (the lock, refined by bisection,
        keeping the closed end) or that reaches max_inner (refined by bisection, keeping the end
        at or past it). Returns (samples [(di, inner)], locks, ends_at_lock)."""
        maxi = self.vehicle.max_inner_deg
        _, r0, c0 = self.pose_deg(0.0)
        samples = [(0.0, -float(r0[0]))]
        if not c0[0]:
            return samples, True, False
        steps = int(round(self.RIGHT_LIMIT_DEG / self.RIGHT_STEP_DEG))
        grid = -np.arange(1, steps + 1) * self.RIGHT_STEP_DEG
        _, outer, closes = self.pose_deg(grid)

        def follow(prev_inner, out):
            return prev_inner - float(wrap_deg(out + prev_inner))

        def outer_at(left):
            _, o, c = self.pose_deg(left)
            return float(o[0]), bool(c[0])

        for k in range(steps):
            prev_left, prev_inner = samples[-1]
            left = float(grid[k])
            if not closes[k]:
                closed, open_ = prev_left, left
                for _ in range(self.BISECTIONS):
                    mid = 0.5 * (closed + open_)
                    if outer_at(mid)[1]:
                        closed = mid
                    else:
                        open_ = mid
                samples.append((closed, follow(prev_inner, outer_at(closed)[0])))
                return samples, True, True
            inner = follow(prev_inner, float(outer[k]))
            if inner >= maxi:
                short, past = prev_left, left
                for _ in range(self.BISECTIONS):
                    mid = 0.5 * (short + past)
                    if follow(prev_inner, outer_at(mid)[0]) >= maxi:
                        past = mid
                    else:
                        short = mid
                samples.append((past, follow(prev_inner, outer_at(past)[0])))
                return samples, False, False
            samples.append((left, inner))
        return samples, True, False

    def right_sweep(self, last_target: str = "exact"):
        """Right turns (docs/metrics.md): inner targets evenly on [0, reach]; each the first left-wheel
        angle (searching forward along the march) at which the right wheel stands at it, found by
        bisection in the marched bracket; eps (eq. 31) compares the left (outer) wheel, -di,
        with Ackermann at the right wheel's actual inner angle -do.

        A target above every later sample maps to the march's last sample. The last target,
        reach * (n - 1) / (n - 1) in floating point, may differ from reach by an ulp. When the
        march locks after its highest sample (an inner angle that rises, then falls before the
        lock) that matters: one ulp above reach sends the last sweep point to the lock pose, one
        ulp below finds the first crossing of reach inside the bracket before the highest sample
        (the true peak lies between samples), exactly reach returns the highest sample. Which
        happens depends on reach's last bits, so `last_target` = "exact" | "above" | "below"
        computes each (the check accepts any; see the report)."""
        maxi = self.vehicle.max_inner_deg
        samples, locks, ends_at_lock = self.right_march()
        reach = maxi if not locks else max(0.0, max(s[1] for s in samples))
        reach = min(max(reach, 0.0), maxi)
        n = max(self.settings.sweep_points, 2)
        targets = reach * np.arange(n) / (n - 1)
        targets[-1] = {"exact": reach, "above": np.nextafter(reach, np.inf),
                       "below": np.nextafter(reach, -np.inf)}[last_target]
        xs, ys = np.array([s[0] for s in samples]), np.array([s[1] for s in samples])
        left = np.empty(n)
        lo, hi, ref, pending = [], [], [], []
        i = 0
        for j, target in enumerate(targets):
            while i + 1 < len(samples) and ys[i + 1] < target:
                i += 1
            if ys[i] >= target or i + 1 == len(samples):
                left[j] = xs[i]
            elif ys[i + 1] == target:
                left[j] = xs[i + 1]
            else:
                lo.append(xs[i]), hi.append(xs[i + 1]), ref.append(ys[i]), pending.append(j)
        if pending:
            lo, hi, ref = np.array(lo), np.array(hi), np.array(ref)
            tg = targets[pending]
            for _ in range(60):  # f(lo) < 0 <= f(hi), vectorised bisection
                mid = 0.5 * (lo + hi)
                _, out, _ = self.pose_deg(mid)
                fm = ref - wrap_deg(out + ref) - tg
                below = fm < 0
                lo, hi = np.where(below, mid, lo), np.where(below, hi, mid)
            left[pending] = 0.5 * (lo + hi)
        _, right, _ = self.pose_deg(left)
        inner = -right
        ack = np.degrees(ackermann(self.vehicle, np.radians(inner)))
        pts = self.sweep_points(left, inner, -left, ack)
        lock_left = samples[-1][0]
        pts["ends_at_lock"] = ends_at_lock and left[-1] == lock_left
        pts["march_ends_at_lock"] = ends_at_lock
        pts["locks"] = locks
        return pts

    def metrics(self, last_target: str = "exact") -> dict:
        """The columns of `steerbench evaluate` (docs/objective.md)."""
        out = self.objective()
        left, right = self.left_sweep(), self.right_sweep(last_target)
        for side, pts in (("", left), ("_right", right)):
            mag = np.abs(pts["err"])
            worst = int(np.argmax(mag)) if mag.max() > 0 else 0
            out[f"max_err{side}_deg"] = float(mag.max())
            out[f"rms_err{side}_deg"] = float(np.sqrt(np.mean(pts["err"] ** 2)))
            out[f"worst{side}_inner_deg"] = float(pts["inner"][worst])
        # max_err_deg is over the turns the objective includes (docs/metrics.md): the worse of
        # both under turns = "both"; max_err_left_deg is the left turn's.
        out["max_err_left_deg"] = out["max_err_deg"]
        if self.settings.turns == "both":
            out["max_err_deg"] = max(out["max_err_deg"], out["max_err_right_deg"])
        out["min_transmission_deg"] = float(min(90.0, left["trans"].min()))
        reachable = right["trans"][:-1] if right["ends_at_lock"] and len(right["trans"]) > 1 else right["trans"]
        out["min_transmission_right_deg"] = float(min(90.0, reachable.min()))
        out["assembles"] = bool(left["closes"].all())
        out["right_locks"] = bool(right["locks"])
        out["right_reach_deg"] = float(max(0.0, right["inner"].max()))
        out["straight_outer_deg"] = float(left["right"][0])
        floor = self.settings.min_transmission_deg
        least = out["min_transmission_deg"]
        if self.settings.turns == "both":
            least = min(least, out["min_transmission_right_deg"])
        if not out["assembles"]:
            out["status"] = "unassembled"
        elif abs(out["straight_outer_deg"]) > 90.0:
            out["status"] = "flipped"
        elif floor is not None and least < floor - 0.1:  # FLOOR_TOLERANCE_DEG of metrics.rs
            out["status"] = "below_floor"
        else:
            out["status"] = "ok"
        ordered = {k: out[k] for k in COLUMNS}
        ordered["_rounding"], ordered["_kappa"] = out["_rounding"], self.settings.penalty
        ordered["_left"], ordered["_right"] = left, right
        return ordered


def transmission_deg(u, v):
    """The angle between two links folded into [0, 90] (docs/objective.md), as atan2(|u x v|, |u . v|)
    (well conditioned at toggle, where acos(|cos|) is not)."""
    cross = u.real * v.imag - u.imag * v.real
    mu = np.degrees(np.arctan2(np.abs(cross), np.abs(dot(u, v))))
    return np.where(np.isfinite(mu), mu, 180.0)


# ----------------------------------------------------------------------------------------------
# check: compare with the binary
# ----------------------------------------------------------------------------------------------

COLUMNS_ANGLE = ("max_err_deg", "rms_err_deg", "min_transmission_deg", "max_err_right_deg",
                 "rms_err_right_deg", "min_transmission_right_deg", "right_reach_deg")
# The header of `steerbench evaluate` (docs/results-folder.md and the binary's extra columns).
COLUMNS = ("objective", "penalty", "max_err_deg", "max_err_left_deg", "rms_err_deg", "worst_inner_deg",
           "max_err_right_deg",
           "min_transmission_deg", "assembles", "status", "ackermann", "rms_err_right_deg",
           "worst_right_inner_deg", "right_reach_deg", "right_locks", "min_transmission_right_deg",
           "straight_outer_deg")


def manifest_text(mech: Mechanism, settings: Settings, with_mechanism: bool) -> str:
    lines = ['name = "mechanism-reference"']
    if with_mechanism:
        lines.append(f'mechanism = "{mech.name}"')
    lines += ["", "[vehicle]", "track = 76.0", "wheelbase = 140.0", "max_inner_deg = 40.0"]
    if mech.name == "six_bar":
        lines += ['pivot = "offset"', "pivot_y = -27.0"]
    lines += ["", "[objective]", f"precision_points = {settings.precision_points}",
              f"penalty = {settings.penalty!r}", f'turns = "{settings.turns}"',
              f"sweep_points = {settings.sweep_points}"]
    if settings.min_transmission_deg is not None:
        lines.append(f"min_transmission_deg = {float(settings.min_transmission_deg)!r}")
    lines += ["", "[[solver]]", 'kind = "ga"', ""]
    return "\n".join(lines)


class Binary:
    def __init__(self, path: str, tmpdir: str):
        self.path, self.tmpdir, self.manifests = path, tmpdir, {}

    def manifest(self, mech, settings, with_mechanism):
        key = (mech.name, settings, with_mechanism)
        if key not in self.manifests:
            path = os.path.join(self.tmpdir, f"m{len(self.manifests)}.toml")
            with open(path, "w") as fh:
                fh.write(manifest_text(mech, settings, with_mechanism))
            self.manifests[key] = path
        return self.manifests[key]

    def evaluate(self, mech, x, t, settings, with_mechanism):
        """Returns (dict of columns, None) or (None, error text)."""
        cmd = [self.path, "evaluate"]
        if with_mechanism:
            cmd += ["--mechanism", mech.name]
        cmd += ["--design=" + ",".join(repr(float(v)) for v in x), "--config=" + ",".join(str(v) for v in t)]
        if settings != Settings():
            cmd += ["--manifest", self.manifest(mech, settings, with_mechanism)]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            return None, (proc.stderr.strip().splitlines() or ["exit %d" % proc.returncode])[0]
        lines = proc.stdout.strip().splitlines()
        return dict(zip(lines[0].split(","), lines[1].split(","))), None


def close_rel(a: float, b: float, rel=1e-12, floor=1e-300) -> bool:
    return a == b or abs(a - b) <= rel * max(abs(a), abs(b)) + floor


def compare(ref: dict, got: dict, angle_tol: float, lock_tol: float) -> str | None:
    """None when the binary's row agrees with the reference, else what disagrees."""
    problems = []
    # 1e-12 relative, widened to the rounding bound of F where a penalty row is a difference of
    # nearly equal squares (g = l^2 - r1^2 of ~1e-3 r1^2 loses 3 digits to cancellation)
    slack = ref["_rounding"]
    if not close_rel(ref["objective"], float(got["objective"]), floor=1e-300 + slack):
        problems.append(f"objective {got['objective']} vs {ref['objective']!r} "
                        f"(rel {abs(float(got['objective']) - ref['objective']) / max(abs(ref['objective']), 1e-300):.2e})")
    if not close_rel(ref["penalty"], float(got["penalty"]), floor=1e-20 + slack / ref["_kappa"]):
        problems.append(f"penalty {got['penalty']} vs {ref['penalty']!r}")
    for col in ("status", "assembles"):
        mine = str(ref[col]).lower()
        if got.get(col) != mine:
            problems.append(f"{col} {got.get(col)} vs {mine}")
    at_lock = ref["_right"]["march_ends_at_lock"]
    for col in COLUMNS_ANGLE:
        if col not in got:
            continue
        # max_err_deg is the right turn's under turns = "both" when that is the worse.
        from_right = "right" in col or (col == "max_err_deg" and ref[col] != ref["max_err_left_deg"])
        tol = lock_tol if (from_right and at_lock) else angle_tol
        g, r = float(got[col]), ref[col]
        if "transmission" in col and abs(math.cos(math.radians(g)) - math.cos(math.radians(r))) <= 4.5e-16:
            continue  # near toggle acos is ill-conditioned: one ulp of cos 0 is 8.5e-7 deg
        if abs(g - r) > tol:
            problems.append(f"{col} {got[col]} vs {ref[col]!r} (diff {float(got[col]) - ref[col]:.2e})")
    w = float(got["worst_inner_deg"])
    if abs(w - ref["worst_inner_deg"]) > angle_tol:
        # a tie between sweep points: fine if my error at the binary's point is my maximum too
        left = ref["_left"]
        j = int(np.argmin(np.abs(left["inner"] - w)))
        if abs(abs(left["err"][j]) - ref["max_err_left_deg"]) > angle_tol:
            problems.append(f"worst_inner_deg {w} vs {ref['worst_inner_deg']!r}")
    if "right_locks" in got and got["right_locks"] != str(ref["right_locks"]).lower():
        problems.append(f"right_locks {got['right_locks']} vs {str(ref['right_locks']).lower()}")
    return "; ".join(problems) or None


def draw_designs(mech, t, rng, uniform, assembled, vehicle, settings):
    """`uniform` designs uniform in the default bounds, then up to `assembled` more drawn by
    rejection (uniform until one assembles over the left sweep, at most 5000 draws each)."""
    lo, hi = np.array(mech.lower, float), np.array(mech.upper, float)
    designs = [rng.uniform(lo, hi) for _ in range(uniform)]
    for _ in range(assembled):
        for _ in range(5000):
            x = rng.uniform(lo, hi)
            if Model(mech, x, t, vehicle, replace(settings, sweep_points=41)).left_sweep()["closes"].all():
                designs.append(x)
                break
    return designs


def check_row(binary, mech, x, t, settings, with_mech, args):
    """Compare one design with the binary. Returns (reference, binary row, problem or None, tie)
    or None when the binary rejects `--mechanism` (skipped)."""
    got, err = binary.evaluate(mech, x, t, settings, with_mech)
    if got is None and with_mech and "--mechanism" in err:
        return None
    ref = Model(mech, x, t, Vehicle(), settings).metrics()
    if got is None:
        return ref, None, "binary failed: " + err, False
    problem = compare(ref, got, args.angle_tol, args.lock_tol)
    if problem and ref["right_locks"] and ref["right_reach_deg"] > 0:
        for variant in ("below", "above"):  # the last right target's ulp (Model.right_sweep)
            alt = Model(mech, x, t, Vehicle(), settings).metrics(last_target=variant)
            if compare(alt, got, args.angle_tol, args.lock_tol) is None:
                return alt, got, None, True
    return ref, got, problem, False


def run_check(args) -> int:
    """`check`: every configuration of each mechanism, turns left, both (and both with a
    floor), random designs; one summary line per mechanism and configuration."""
    rng = np.random.default_rng(args.seed)
    variants = [Settings(turns="left"), Settings(turns="both")]
    if args.floor is not None:
        variants.append(Settings(turns="both", min_transmission_deg=args.floor))
    first_failure, total, skipped_any = None, 0, []
    with tempfile.TemporaryDirectory(prefix="mechanism-reference-", dir="/tmp") as tmp:
        binary = Binary(args.binary, tmp)
        for name in args.mechanisms.split(","):
            mech = MECHANISMS[name]
            # the six-bar also through today's interface (no --mechanism, no `mechanism` field)
            for with_mech in [True] + ([False] if name == "six_bar" else []):
                label = name + ("" if with_mech else " (no --mechanism)")
                for t in mech.configurations():
                    crng = np.random.default_rng(rng.integers(2**63))
                    designs = draw_designs(mech, t, crng, args.designs, args.assembled, Vehicle(), Settings())
                    rows = bad = ties = slacked = 0
                    statuses: dict[str, int] = {}
                    dev = dict(dF=0.0, err=0.0, right=0.0, right_lock=0.0, trans=0.0)
                    skipped = None
                    for x in designs:
                        for settings in variants:
                            out = check_row(binary, mech, x, t, settings, with_mech, args)
                            if out is None:
                                skipped = "binary rejects --mechanism"
                                break
                            ref, got, problem, tie = out
                            rows, ties = rows + 1, ties + tie
                            statuses[ref["status"]] = statuses.get(ref["status"], 0) + 1
                            if got is not None:
                                slacked += not close_rel(ref["objective"], float(got["objective"]))
                                dev["dF"] = max(dev["dF"], abs(float(got["objective"]) - ref["objective"])
                                                / max(abs(ref["objective"]), 1e-300))
                                dev["err"] = max(dev["err"], abs(float(got["max_err_deg"]) - ref["max_err_deg"]))
                                key = "right_lock" if ref["_right"]["march_ends_at_lock"] else "right"
                                dev[key] = max(dev[key], abs(float(got["max_err_right_deg"]) - ref["max_err_right_deg"]))
                                dev["trans"] = max(dev["trans"], abs(float(got["min_transmission_deg"])
                                                                     - ref["min_transmission_deg"]))
                            if problem:
                                bad += 1
                                if first_failure is None:
                                    first_failure = (
                                        f"{label} config {','.join(map(str, t))} turns={settings.turns} "
                                        f"floor={settings.min_transmission_deg}\n  design "
                                        f"{','.join(repr(float(v)) for v in x)}\n  {problem}")
                        if skipped:
                            break
                    if skipped:
                        print(f"{label:28s} SKIPPED ({skipped}: the Rust side has not landed)", flush=True)
                        skipped_any.append(label)
                        break
                    total += rows
                    cfg = ",".join(f"{v:+d}" for v in t)
                    st = " ".join(f"{k}={v}" for k, v in sorted(statuses.items()))
                    print(f"{label:28s} ({cfg:8s}) {rows:4d} rows {bad:3d} disagree {ties:2d} ulp-ties {slacked:2d} F-by-bound | "
                          f"max rel dF {dev['dF']:.1e}, |d| max_err {dev['err']:.1e}, right {dev['right']:.1e} "
                          f"(at a lock {dev['right_lock']:.1e}), min_trans {dev['trans']:.1e} deg | {st}",
                          flush=True)
    if first_failure:
        print("FIRST DISAGREEMENT: " + first_failure)
        return 1
    print(f"all {total} compared rows agree" + (f"; skipped: {', '.join(skipped_any)}" if skipped_any else ""))
    return 0


# ----------------------------------------------------------------------------------------------
# optimum: best least-squares F by multistart
# ----------------------------------------------------------------------------------------------


def run_optimum(args) -> int:
    """`optimum`: the least F (eq. 12) within the mechanism's default bounds (docs/model.md), by
    `starts` multistarts of scipy's least_squares (trf, bounds; the Jacobian by forward
    differences, evaluated as one batch) from uniform points, the best few then polished to
    tight tolerances. Prints F, the design and its metrics."""
    from scipy.optimize import least_squares

    mech = MECHANISMS[args.mechanism]
    t = tuple(int(v) for v in args.config.split(","))
    if len(t) != mech.signs:
        raise SystemExit(f"{mech.name} has {mech.signs} signs, --config gives {len(t)}")
    settings = Settings(turns=args.turns, min_transmission_deg=args.floor)
    vehicle = Vehicle()
    lo, hi = np.array(mech.lower, float), np.array(mech.upper, float)
    fixed = {}
    for item in filter(None, args.fixed.split(",")):
        k, v = item.split("=")
        fixed[mech.index(k.strip())] = float(v)
    free = [i for i in range(len(lo)) if i not in fixed]
    lo_f, hi_f = lo[free], hi[free]

    def full(z):
        z = np.atleast_2d(z)
        x = np.empty((z.shape[0], len(lo)))
        x[:, free] = z
        for i, v in fixed.items():
            x[:, i] = v
        return x

    def fun(z):
        return batch_residuals(mech, full(z), t, vehicle, settings)[0]

    def jac(z):
        h = np.sqrt(np.finfo(float).eps) * np.maximum(1.0, np.abs(z))
        h = np.where(z + h > hi_f, -h, h)  # stay inside the bounds
        r = batch_residuals(mech, full(np.vstack([z, z + np.diag(h)])), t, vehicle, settings)
        return ((r[1:] - r[0]) / h[:, None]).T

    def fit(z0, tight):
        tol = dict(xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=3000) if tight else dict(max_nfev=200)
        sol = least_squares(fun, z0, jac=jac, bounds=(lo_f, hi_f), method="trf", x_scale="jac", **tol)
        return float(np.sum(fun(sol.x) ** 2)), sol.x

    rng = np.random.default_rng(args.seed)
    found = sorted((fit(rng.uniform(lo_f, hi_f), False) for _ in range(args.starts)), key=lambda r: r[0])
    polished = sorted((fit(z, True) for _, z in found[:args.polish]), key=lambda r: r[0])
    best_f, best_z = polished[0]
    x = full(best_z)[0]
    m = Model(mech, x, t, vehicle, settings).metrics()
    basin = sum(1 for f, _ in found if f <= best_f * 1.01)
    print(f"{mech.name} config {','.join(map(str, t))} turns {args.turns} floor {args.floor} "
          f"fixed {args.fixed or '-'}: {args.starts} starts, best {args.polish} polished")
    print(f"F = {m['objective']:.10e}  (penalty {m['penalty']:.3e}; {basin} of {args.starts} starts within 1 %)")
    print("design " + ", ".join(f"{n}={float(v)!r}" for n, v in zip(mech.variables, x)))
    print("design_csv " + ",".join(repr(float(v)) for v in x))
    print(f"status {m['status']}, max_err_deg {m['max_err_deg']:.6f}, max_err_right_deg {m['max_err_right_deg']:.6f}, "
          f"min_transmission_deg {m['min_transmission_deg']:.4f} (right {m['min_transmission_right_deg']:.4f}), "
          f"right_locks {str(m['right_locks']).lower()}, straight_outer_deg {m['straight_outer_deg']:.6f}")
    at_bound = [n for n, v, a, b in zip(mech.variables, x, lo, hi) if min(v - a, b - v) < 1e-6 * (b - a)]
    print("at bounds: " + (", ".join(at_bound) or "none"))
    others = [f for f, _ in polished[1:] if f > best_f * (1 + 1e-6)]
    if others:
        print("other polished minima: " + ", ".join(f"{f:.6e}" for f in others[:5]))
    return 0


def run_evaluate(args) -> int:
    mech = MECHANISMS[args.mechanism]
    t = tuple(int(v) for v in args.config.split(","))
    x = [float(v) for v in args.design.split(",")]
    m = Model(mech, x, t, Vehicle(), Settings(turns=args.turns, min_transmission_deg=args.floor)).metrics()
    cols = [k for k in m if not k.startswith("_")]
    print(",".join(cols))
    print(",".join(repr(m[k]) if isinstance(m[k], float) else str(m[k]).lower() for k in cols))
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="mode", required=True)
    c = sub.add_parser("check", help="compare with `steerbench evaluate` on random designs")
    c.add_argument("--binary", required=True)
    c.add_argument("--designs", type=int, default=20, help="uniform designs per configuration")
    c.add_argument("--assembled", type=int, default=None,
                   help="extra designs per configuration that assemble (rejection); default designs/2")
    c.add_argument("--seed", type=int, default=2018)
    c.add_argument("--floor", default="35", help="floor of the third variant (turns both); 'none' to skip it")
    c.add_argument("--mechanisms", default="six_bar,four_bar,rack_pinion")
    c.add_argument("--angle-tol", type=float, default=1e-9, help="degrees")
    c.add_argument("--lock-tol", type=float, default=1e-4,
                   help="degrees, right-turn columns of a sweep that ends at a lock pose: there the pose is a "
                        "square-root singularity of the lock angle, which two bisections to the last "
                        "closing float place a few ulps apart (seen: up to 1.4e-5 deg)")
    o = sub.add_parser("optimum", help="best least-squares F by multistart least_squares")
    o.add_argument("--mechanism", required=True, choices=sorted(MECHANISMS))
    o.add_argument("--config", required=True)
    o.add_argument("--turns", default="both", choices=["left", "both"])
    o.add_argument("--floor", type=float, default=None)
    o.add_argument("--fixed", default="", help="e.g. e=0")
    o.add_argument("--starts", type=int, default=300)
    o.add_argument("--polish", type=int, default=10, help="how many of the best starts to polish")
    o.add_argument("--seed", type=int, default=1)
    e = sub.add_parser("evaluate", help="the reference's row for one design")
    e.add_argument("--mechanism", default="six_bar", choices=sorted(MECHANISMS))
    e.add_argument("--design", required=True)
    e.add_argument("--config", required=True)
    e.add_argument("--turns", default="left", choices=["left", "both"])
    e.add_argument("--floor", type=float, default=None)
    argv = list(sys.argv[1:] if argv is None else argv)
    # `--config -1,-1,-1` / `--design -3,...`: glue values that start with '-' to their option
    for i in range(len(argv) - 1):
        if argv[i] in ("--config", "--design") and argv[i + 1].startswith("-"):
            argv[i:i + 2] = [argv[i] + "=" + argv[i + 1], ""]
    args = ap.parse_args([a for a in argv if a != ""])
    if args.mode == "check":
        args.floor = None if args.floor == "none" else float(args.floor)
        if args.assembled is None:
            args.assembled = args.designs // 2
        return run_check(args)
    if args.mode == "optimum":
        return run_optimum(args)
    return run_evaluate(args)


if __name__ == "__main__":
    sys.exit(main())
