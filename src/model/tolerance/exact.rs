//! The exact first-order model of a built linkage ([`FirstOrder::exact`]): the gradients
//! `d eps_k / d p_j` of the adjusted nominal built linkage's errors in its built dimensions, by
//! forward propagation through the chain and implicit differentiation of the toe re-set.
//!
//! # The chain at a fixed sweep parameter
//!
//! The built linkage's chain from `C1` to `C2` (eqs. 3–8) is differentiated exactly by
//! [`Linkage::tangent_pose`] (src/model/tangent.rs), each built length, the pivot `B` and the left
//! arm angle `beta_L` seeded as parameters, and the adjustable tie rod's length `L` as one of its
//! own. With `u = C2 - A2` and `theta = atan2(u)`, eq. 10 `delta_o = theta - beta_R` gives
//!
//! ```text
//! d delta_o / d q = (u_x dC2_y/dq - u_y dC2_x/dq) / |u|^2 - [q = beta_R]      (degrees)
//! ```
//!
//! at a fixed left-wheel angle, for every parameter `q` (`beta_R` enters the linkage only through
//! eq. 10). The left arm points at `phi = delta_i - beta_L + 180` (eq. 4) and `beta_L` enters
//! nowhere else, so `d theta / d phi = -d delta_o / d beta_L` at fixed `L`.
//!
//! # The toe re-set
//!
//! Under `adjust = "toe"` the rod's length is the closed form of the module docs of
//! `tolerance.rs`, `L(p) = |T(p) - P(p)|` with `T = A2 + a_R (cos beta_R, sin beta_R)` and `P` the
//! rod's fixed end straight ahead (`delta_i = 0`, upstream of the rod, so independent of `L`).
//! Differentiated (src/model/alignment.rs):
//!
//! ```text
//! dL/dp_j = (T - P)^T (dT/dp_j - dP/dp_j) / L,
//! dT = (cos beta_R, sin beta_R) da_R + a_R (-sin beta_R, cos beta_R) dbeta_R
//! ```
//!
//! with `dP/dp_j` the straight-ahead pose's tangent. The adjusted linkage's `delta_o` at a fixed
//! left-wheel angle then moves by the total derivative `D_j = d delta_o/d p_j + (d delta_o/d L)
//! dL/dp_j`; the rod's own built dimension is overwritten by the re-set, so its gradient is 0.
//! Without the adjustment `D_j = d delta_o / d p_j` and the rod is a dimension like the others.
//!
//! # The errors
//!
//! As src/model/sweep_error.rs differentiates them at their fixed sweep parameters: a left-turn
//! point `d eps/dp_j = -D_j`; a right-turn point at its fixed inner angle `iota_j` (the left
//! wheel at `lambda_j` with `delta_o(lambda_j; p) = -iota_j`) `d eps/dp_j = d lambda_j/dp_j =
//! -D_j / (d theta/d phi)`; a right-turn point the metrics' search left at its left-wheel angle
//! `d eps/dp_j = -delta_oA'(-delta_o) D_j` (eq. 30 differentiated).
//!
//! # A right turn that locks
//!
//! Where the right turn locks, its points are at `iota_j = reach j / (n_s - 1)` and the reach
//! moves with the linkage (src/model/sweep_error.rs's linearization holds it; the analysis's
//! sensitivities do not): `eps_j = delta_oA(iota_j) + lambda_j` with `delta_o(lambda_j) =
//! -iota_j` gives
//!
//! ```text
//! d eps_j/dp = delta_oA'(iota_j) d iota_j/dp - (D + d iota_j/dp) / (d theta/d phi),
//! d iota_j/dp = (j / (n_s - 1)) d reach/dp
//! ```
//!
//! The reach is the right wheel's largest inner angle `-delta_o` over the march. Where it is at
//! a marched step (a fixed left-wheel angle), `d reach = -D` there. Where it is at the lock
//! `delta_i*`, a triangle is flat, `Q = 0` (tangent.rs's notation): along `Q(delta_i*(p), p) = 0`
//! its height `gamma = sqrt(Q)` stays 0, so the chain there is differentiated with `gamma` and
//! `d gamma` held at 0 (as [`triangulate_tangent`](super::super::tangent::triangulate_tangent)
//! does where a triangle is open, [`LOCK_STEP_DEG`] past the lock), the row `g = -Q S` gives
//! `d delta_i*/dp = -(dg/dp) / (dg/d delta_i)`, and `d reach = -(D + (d theta/d phi)
//! d delta_i*)`; the last point, at the lock itself, has `d eps = delta_oA'(reach) d reach +
//! d delta_i*`. Every `d/d delta_i` is `-d/d beta_L` at fixed `L`.
//!
//! The tangent chain has [`PARAMS`] columns; a mechanism's dimensions are seeded a few at a time
//! (the rod and `beta_L` in every pass, the others [`PER_PASS`] at a time, the rest of the
//! linkage's quantities into a column that is not read), so the six-bar's eleven take two passes
//! over the nominal sweep, against the `2n = 22` further sweeps of the central differences.

use std::f64::consts::PI;

use nalgebra::{SMatrix, Vector2};

use super::super::kinematics::Length;
use super::super::mechanism::Linkage;
use super::super::metrics;
use super::super::objective::{Objective, Turns};
use super::super::tangent::{PARAMS, Seeds};
use super::{Adjust, FirstOrder, built, nominal};
use crate::model::design::Design;

/// The column every quantity not seeded in a pass goes to (never read).
const UNUSED: usize = PARAMS - 1;

/// The adjustable tie rod's length `L`.
const ROD: usize = PARAMS - 2;

/// The left arm angle `beta_L` (also `-phi`).
const BETA_LEFT: usize = PARAMS - 3;

/// Other dimensions seeded per pass (columns `0..PER_PASS`).
const PER_PASS: usize = PARAMS - 3;

/// Smallest `|d theta / d phi|` divided by (as src/model/sweep_error.rs).
const MIN_SLOPE: f64 = 1e-12;

/// Which quantity of a [`Linkage`] a built dimension is (docs/model.md#built-dimensions).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Quantity {
    Length(Length),
    CrankBase,
    PivotX,
    PivotY,
    RackLength,
    RackHeight,
    BetaLeft,
    BetaRight,
}

fn quantity(name: &str) -> Quantity {
    match name {
        "a_L" => Quantity::Length(Length::ArmLeft),
        "a_R" => Quantity::Length(Length::ArmRight),
        "b" | "b_L" => Quantity::Length(Length::TieLeft),
        "b_R" => Quantity::Length(Length::TieRight),
        "c_L" => Quantity::Length(Length::CrankLeft),
        "c_R" => Quantity::Length(Length::CrankRight),
        "d" => Quantity::CrankBase,
        "B_x" => Quantity::PivotX,
        "B_y" => Quantity::PivotY,
        "r" => Quantity::RackLength,
        "h" => Quantity::RackHeight,
        "beta_L" => Quantity::BetaLeft,
        "beta_R" => Quantity::BetaRight,
        other => panic!("no linkage quantity for the built dimension {other:?}"),
    }
}

/// Seeds with `beta_L` at [`BETA_LEFT`], the rod at [`ROD`], each of `pass` (dimension, column)
/// at its column and everything else at [`UNUSED`].
fn seeds(rod: Length, pass: &[(Quantity, usize)]) -> Seeds<PARAMS> {
    let mut seeds = Seeds {
        arm_left: UNUSED,
        arm_right: UNUSED,
        tie_left: UNUSED,
        tie_right: UNUSED,
        crank_left: UNUSED,
        crank_right: UNUSED,
        crank_base: UNUSED,
        rack_length: UNUSED,
        rack_height: UNUSED,
        beta_left: BETA_LEFT,
        beta_right: UNUSED,
        pivot: SMatrix::zeros(),
    };
    let set = |seeds: &mut Seeds<PARAMS>, q: Quantity, column: usize| match q {
        Quantity::Length(length) => match length {
            Length::ArmLeft => seeds.arm_left = column,
            Length::ArmRight => seeds.arm_right = column,
            Length::TieLeft => seeds.tie_left = column,
            Length::TieRight => seeds.tie_right = column,
            Length::CrankLeft => seeds.crank_left = column,
            Length::CrankRight => seeds.crank_right = column,
            Length::Unit => {}
        },
        Quantity::CrankBase => seeds.crank_base = column,
        Quantity::PivotX => seeds.pivot[(0, column)] = 1.0,
        Quantity::PivotY => seeds.pivot[(1, column)] = 1.0,
        Quantity::RackLength => seeds.rack_length = column,
        Quantity::RackHeight => seeds.rack_height = column,
        Quantity::BetaLeft => seeds.beta_left = column,
        Quantity::BetaRight => seeds.beta_right = column,
    };
    set(&mut seeds, Quantity::Length(rod), ROD);
    for &(q, column) in pass {
        set(&mut seeds, q, column);
    }
    seeds
}

/// `d delta_o / d q` (degrees per unit) for every column of `seeds`, at the left-wheel angle
/// `left_deg`, the rod's length held (module docs).
fn outer_gradient(linkage: &Linkage, seeds: &Seeds<PARAMS>, left_deg: f64) -> [f64; PARAMS] {
    let (s, c) = left_deg.to_radians().sin_cos();
    let pose = linkage.tangent_pose(seeds, s, c);
    let u = pose.c2.value - linkage.right_kingpin;
    let scale = 180.0 / PI / u.norm_squared();
    let mut d: [f64; PARAMS] =
        std::array::from_fn(|q| (u.x * pose.c2.grad[(1, q)] - u.y * pose.c2.grad[(0, q)]) * scale);
    d[seeds.beta_right] -= 1.0;
    d
}

/// `dL / d q` of the toe re-set (module docs) for every column of `seeds`.
fn rod_gradient(linkage: &Linkage, seeds: &Seeds<PARAMS>) -> [f64; PARAMS] {
    let rod = linkage.mechanism.adjustable_tie_rod();
    let pose = linkage.tangent_pose(seeds, 0.0, 1.0);
    let fixed = pose.node(rod.fixed_end);
    let target = linkage.aligned_arm_end();
    let w = target - fixed.value;
    let length = w.norm();
    let along = Vector2::new(linkage.cos_beta_right, linkage.sin_beta_right);
    let mut dt = SMatrix::<f64, 2, PARAMS>::zeros();
    for r in 0..2 {
        dt[(r, seeds.arm_right)] += along[r];
    }
    let across = Vector2::new(-linkage.sin_beta_right, linkage.cos_beta_right)
        * (linkage.arm_right * PI / 180.0);
    for r in 0..2 {
        dt[(r, seeds.beta_right)] += across[r];
    }
    std::array::from_fn(|q| {
        (w.x * (dt[(0, q)] - fixed.grad[(0, q)]) + w.y * (dt[(1, q)] - fixed.grad[(1, q)])) / length
    })
}

/// `d delta_o / d q` and the gradient of the assembly row that is flat, just past a lock at
/// `lock_deg` (where that triangle's height is 0 and held so: module docs), or `None` when no row
/// is open there.
fn lock_gradients(
    linkage: &Linkage,
    seeds: &Seeds<PARAMS>,
    lock_deg: f64,
) -> Option<([f64; PARAMS], [f64; PARAMS])> {
    let past = lock_deg - LOCK_STEP_DEG;
    let (s, c) = past.to_radians().sin_cos();
    let pose = linkage.tangent_pose(seeds, s, c);
    let (_, row) = pose
        .rows
        .iter()
        .filter(|(g, _)| *g > 0.0)
        .max_by(|a, b| a.0.total_cmp(&b.0))?;
    let u = pose.c2.value - linkage.right_kingpin;
    let scale = 180.0 / PI / u.norm_squared();
    let mut d: [f64; PARAMS] =
        std::array::from_fn(|q| (u.x * pose.c2.grad[(1, q)] - u.y * pose.c2.grad[(0, q)]) * scale);
    d[seeds.beta_right] -= 1.0;
    Some((d, std::array::from_fn(|q| row[q])))
}

/// How far past a lock (degrees of the left wheel) its flat triangle is differentiated.
const LOCK_STEP_DEG: f64 = 1e-9;

/// `delta_oA'(iota)` (eq. 30 differentiated; per degree per degree), `iota` in degrees.
fn ackermann_slope(ratio: f64, iota_deg: f64) -> f64 {
    let (sn, cs) = iota_deg.to_radians().sin_cos();
    1.0 / (sn * sn + (ratio * sn + cs) * (ratio * sn + cs))
}

/// `1 / v`, `v` kept at least [`MIN_SLOPE`] in magnitude.
fn safe_inverse(v: f64) -> f64 {
    1.0 / if v.abs() < MIN_SLOPE {
        MIN_SLOPE.copysign(v)
    } else {
        v
    }
}

/// How the error of a sweep point follows `delta_o` (module docs).
#[derive(Debug, Clone, Copy)]
enum Point {
    /// A left-turn point.
    Left,
    /// Right-turn point `j` at its inner angle `iota_j = reach j / (n_s - 1)` (degrees).
    RightAtInner(usize, f64),
    /// The right turn's last point, at the lock.
    RightAtLock,
    /// A right-turn point at its left-wheel angle, with `delta_oA'(-delta_o)`.
    RightAtLeft(f64),
}

impl FirstOrder {
    /// The model of design `x` with exact gradients (module docs of `exact.rs`): one built
    /// linkage, its sweep, and the tangent chain at each sweep point.
    pub fn exact(objective: &Objective, x: &Design, adjust: Adjust) -> FirstOrder {
        let mechanism = objective.mechanism();
        let p0 = nominal(objective, x);
        let linkage = built(objective, &p0, adjust);
        let settings = objective.settings();
        let points = settings.sweep_points.max(2);
        let sweep = metrics::sweep_linkage(objective, &linkage, points);
        let max_inner = objective.vehicle().max_inner_deg;
        let ratio = objective.vehicle().track_ratio();
        let both = settings.turns == Turns::Both;
        // The sweep's points as src/model/sweep_error.rs tells them apart.
        let mut samples: Vec<(f64, f64, Point)> = sweep
            .left
            .iter()
            .map(|p| (p.left_deg, p.error_deg, Point::Left))
            .collect();
        let locks = both && sweep.right_locks;
        if both {
            let reach = sweep
                .right
                .iter()
                .map(|p| p.inner_deg)
                .fold(0.0_f64, f64::max);
            let reach = if sweep.right_locks { reach } else { max_inner };
            let last = sweep.right.len() - 1;
            for (j, p) in sweep.right.iter().enumerate() {
                let target = reach * j as f64 / (points - 1) as f64;
                let kind = if j == last && sweep.right_ends_at_lock && locks {
                    Point::RightAtLock
                } else if (p.inner_deg - target).abs() <= 1e-9 * max_inner.max(1.0) {
                    Point::RightAtInner(j, target)
                } else {
                    Point::RightAtLeft(ackermann_slope(ratio, -p.right_deg))
                };
                samples.push((p.left_deg, p.error_deg, kind));
            }
        }
        // Where a locking right turn's reach is set: its last point.
        let reach_at = sweep.right.last().map(|p| (p.left_deg, p.inner_deg));
        let names = mechanism.built_dimensions();
        let rod = mechanism.adjustable_tie_rod().length;
        let toe = adjust == Adjust::Toe;
        let quantities: Vec<Quantity> = names.iter().map(|n| quantity(n)).collect();
        // The dimensions other than the rod and beta_L, a pass at a time.
        let others: Vec<usize> = (0..names.len())
            .filter(|&j| {
                quantities[j] != Quantity::Length(rod) && quantities[j] != Quantity::BetaLeft
            })
            .collect();
        let mut gradients = vec![vec![0.0; samples.len()]; names.len()];
        let chunks: Vec<&[usize]> = if others.is_empty() {
            vec![&[]]
        } else {
            others.chunks(PER_PASS).collect()
        };
        for (pass, chunk) in chunks.into_iter().enumerate() {
            let seeded: Vec<(Quantity, usize)> = chunk
                .iter()
                .enumerate()
                .map(|(c, &j)| (quantities[j], c))
                .collect();
            let seeds = seeds(rod, &seeded);
            // (dimension, column) read in this pass: the chunk, and beta_L and the rod once.
            let mut read: Vec<(usize, usize)> =
                chunk.iter().enumerate().map(|(c, &j)| (j, c)).collect();
            if pass == 0 {
                for (j, q) in quantities.iter().enumerate() {
                    if *q == Quantity::BetaLeft {
                        read.push((j, BETA_LEFT));
                    } else if *q == Quantity::Length(rod) {
                        read.push((j, ROD));
                    }
                }
            }
            let dl = if toe {
                rod_gradient(&linkage, &seeds)
            } else {
                [0.0; PARAMS]
            };
            // The total derivative of a quantity with gradient `d` (the rod's length re-set).
            let total = |d: &[f64; PARAMS], column: usize| -> f64 {
                if toe && column == ROD {
                    // The re-set overwrites the rod's built length.
                    0.0
                } else if toe {
                    d[column] + d[ROD] * dl[column]
                } else {
                    d[column]
                }
            };
            // d reach / d q and, at a lock, d delta_i* / d q (module docs).
            let mut dreach = [0.0; PARAMS];
            let mut dlock = [0.0; PARAMS];
            if let (true, Some((reach_left, _))) = (locks, reach_at) {
                let lock = if sweep.right_ends_at_lock {
                    lock_gradients(&linkage, &seeds, reach_left)
                } else {
                    None
                };
                match lock {
                    Some((d, dg)) => {
                        let dtheta_dphi = -d[BETA_LEFT];
                        let dg_dphi = -dg[BETA_LEFT];
                        for &(_, c) in &read {
                            dlock[c] = -total(&dg, c) * safe_inverse(dg_dphi);
                            dreach[c] = -(total(&d, c) + dtheta_dphi * dlock[c]);
                        }
                    }
                    None => {
                        let d = outer_gradient(&linkage, &seeds, reach_left);
                        for &(_, c) in &read {
                            dreach[c] = -total(&d, c);
                        }
                    }
                }
            }
            for (k, &(left_deg, _, kind)) in samples.iter().enumerate() {
                let d = outer_gradient(&linkage, &seeds, left_deg);
                for &(j, c) in &read {
                    gradients[j][k] = match kind {
                        _ if toe && c == ROD => 0.0,
                        Point::Left => -total(&d, c),
                        Point::RightAtInner(i, iota) => {
                            // iota_j = reach j / (n_s - 1) moves with a locking reach.
                            let diota = dreach[c] * i as f64 / (points - 1) as f64;
                            ackermann_slope(ratio, iota) * diota
                                - (total(&d, c) + diota) * safe_inverse(-d[BETA_LEFT])
                        }
                        Point::RightAtLock => {
                            let iota = reach_at.map_or(0.0, |r| r.1);
                            ackermann_slope(ratio, iota) * dreach[c] + dlock[c]
                        }
                        Point::RightAtLeft(slope) => -slope * total(&d, c),
                    };
                }
            }
        }
        FirstOrder {
            nominal: p0,
            left: points.min(samples.len()),
            errors: samples.iter().map(|s| s.1).collect(),
            gradients,
        }
    }
}
