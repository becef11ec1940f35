//! The structural error of eq. 31 on the metrics' dense sweep, with its exact gradient in the
//! design, and the objective's constraints at the same sweep points.
//!
//! # The error and its parametrization
//!
//! The sweep is the metrics' own ([`metrics::left_sweep`], [`metrics::sweep`]): `n_s` points per
//! turning direction, the left turn at fixed left-wheel angles `delta_i,j = j delta_i,max /
//! (n_s - 1)`, the right turn at fixed right-wheel (inner) angles `iota_j` (the left-wheel angle
//! `lambda_j(x)` that reaches each is found by the metrics' root search). The errors are the
//! metrics' values, copied, so they are identical by construction:
//!
//! ```text
//! left:   eps_j = delta_oA(delta_i,j) - delta_o(delta_i,j; x)          (eq. 31)
//! right:  eps_j = delta_oA(iota_j) + lambda_j(x),  delta_o(lambda_j(x); x) = -iota_j
//! ```
//!
//! (in the right turn the right wheel is inner and the left wheel, at `lambda_j < 0`, is outer;
//! docs/objective.md). Their gradients at the same fixed parameter:
//!
//! ```text
//! left:   d eps_j / dx = -d delta_o / dx
//! right:  d eps_j / dx = d lambda_j / dx = -(d delta_o / dx) / (d delta_o / d delta_i)
//! ```
//!
//! where `d delta_o / dx` comes from the exact Jacobian of the residual of eq. 2 at the sweep
//! angle (`f` depends on `x` only through `delta_o` at a fixed `delta_i`, so
//! `d delta_o / dx = (d f / dx) / (d f / d delta_o)` with
//! `d f / d delta_o = -cos(delta_i - delta_o) - (w/l) sin(delta_i) cos(delta_o)`), and
//! `d delta_o / d delta_i = -(d delta_o / d beta) - 1` (degrees per degree): the left arm's angle
//! is `phi = delta_i - beta + 180` (eq. 4), `beta` enters the linkage only through `phi` and
//! through `delta_o = theta - beta` (eq. 10), so `d theta / d phi = d delta_o / d delta_i` and
//! `d delta_o / d beta = -d theta / d phi - 1`, all on one linkage: under `alignment = "toe"`
//! `beta` also sets the adjustable tie rod's length (docs/model.md#alignment), so the rate used
//! here is `beta`'s with the rod held at its length ([`Linearization::arm_angle_rates`]), not the
//! Jacobian's `beta` column. A right-turn point at which the metrics' search
//! found no bracket (straight ahead the right wheel already stands past its target) keeps its
//! left-wheel angle fixed; the metrics compare that pose with Ackermann at the right wheel's own
//! angle, `eps = delta_oA(-delta_o) + delta_i`, so `d eps / dx = -delta_oA'(-delta_o) d delta_o /
//! dx` (eq. 30 differentiated).
//!
//! # The constraints
//!
//! The objective's own constraint rows (assembly, eq. 15, and the transmission floor when one is
//! set) at the sweep's left-wheel angles, through [`Objective::at_angles`]: whatever the
//! objective's definition of a constraint, the sweep uses the same one. Their Jacobian is taken
//! at the sweep's own parameter: a right-turn point holds the right wheel at `iota_j`, so its rows
//! `c(lambda_j(x); x)` move with the left-wheel angle too,
//!
//! ```text
//! d c / dx = (d c / dx at lambda_j) + (d c / d lambda) d lambda_j / dx,   d c / d lambda = -d c / d beta
//! ```
//!
//! (`beta`'s rate with the rod held, [`Linearization::constraint_angle_rates`]; `d lambda_j / dx`
//! is the point's error row). Without that term the floor's rows at the end of a right turn, where
//! the transmission angle changes fastest, point the wrong way. `P` at the sweep (eq. 13
//! at the sweep points) is zero exactly when the design assembles and meets the floor at every
//! sweep point. The linearization also carries the rows at the objective's precision points
//! (after the sweep's), where docs/manifest.md#sweep states the floor: a design that locks in a right turn
//! before the last right-turn precision point violates an assembly row there.
//!
//! The model knows nothing of solvers: counting what this costs is the caller's business.

use nalgebra::DMatrix;

use super::design::{Design, N_VARS};
use super::metrics::{self, SweepPoint};
use super::objective::{Linearization, Objective, Turns};

/// Which turn a sweep sample belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Turn {
    /// A left turn (the left wheel inner).
    Left,
    /// A right turn (the right wheel inner).
    Right,
}

/// One point of the dense sweep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepSample {
    /// Its turn.
    pub turn: Turn,
    /// Its position in its turn's sweep (from 0).
    pub index: usize,
    /// Left-wheel angle `delta_i` (degrees; negative in a right turn).
    pub left_deg: f64,
    /// Right-wheel angle `delta_o` (degrees).
    pub right_deg: f64,
    /// Inner-wheel angle of its turn (degrees).
    pub inner_deg: f64,
    /// Structural error `eps` (eq. 31, degrees), as the metrics report it.
    pub error_deg: f64,
    /// True when the error's parameter is the inner-wheel angle of a right turn (the left-wheel
    /// angle then moves with `x`); false for a left-turn point and an unbracketed right one.
    fixed_inner: bool,
}

/// The dense sweep of one design in the turning directions an objective covers.
#[derive(Debug, Clone, PartialEq)]
pub struct DenseSweep {
    /// The samples: the left turn, then (with `turns = "both"`) the right turn.
    pub samples: Vec<SweepSample>,
    /// `max |eps|` over the samples (degrees): the minimax objective of docs/objective.md#minimax-over-the-dense-sweep.
    pub max_abs_deg: f64,
    /// `P` (eq. 13, without `kappa`) at the samples' left-wheel angles (its points' terms; the
    /// design's reach row is `F`'s: [`Objective::point_penalty`]).
    pub penalty: f64,
    /// The least transmission angle over the samples, as the metrics measure it (degrees).
    pub min_transmission_deg: f64,
    /// With `turns = "both"`: the right wheel never reaches `delta_i,max` (docs/objective.md).
    pub right_locks: bool,
}

impl DenseSweep {
    /// True when the design assembles and meets the objective's constraints at every sample (a
    /// right turn that locks is swept up to its lock, docs/metrics.md; the precision points' constraints,
    /// which a lock before the last right-turn precision point violates, are the objective's).
    pub fn feasible(&self) -> bool {
        self.penalty == 0.0 && self.max_abs_deg.is_finite()
    }

    /// The samples' left-wheel angles (degrees), in order.
    pub fn left_angles_deg(&self) -> Vec<f64> {
        self.samples.iter().map(|s| s.left_deg).collect()
    }
}

/// The dense sweep of `x` with the objective's `sweep_points` per direction, in the directions of
/// its `turns` setting.
pub fn dense_sweep(objective: &Objective, x: &Design) -> DenseSweep {
    let settings = objective.settings();
    let points = settings.sweep_points.max(2);
    let (left, right, right_locks) = match settings.turns {
        Turns::Left => (metrics::left_sweep(objective, x, points), Vec::new(), false),
        Turns::Both => {
            let sweep = metrics::sweep(objective, x, points);
            (sweep.left, sweep.right, sweep.right_locks)
        }
    };
    let max_inner = objective.vehicle().max_inner_deg;
    let reach = right.iter().map(|p| p.inner_deg).fold(0.0_f64, f64::max);
    let reach = if right_locks { reach } else { max_inner };
    let sample = |turn: Turn, index: usize, p: &SweepPoint| {
        let fixed_inner = turn == Turn::Right && {
            // The metrics aim right-turn point j at the inner angle reach j / (n_s - 1).
            let target = reach * index as f64 / (points - 1) as f64;
            (p.inner_deg - target).abs() <= 1e-9 * max_inner.max(1.0)
        };
        SweepSample {
            turn,
            index,
            left_deg: p.left_deg,
            right_deg: p.right_deg,
            inner_deg: p.inner_deg,
            error_deg: p.error_deg,
            fixed_inner,
        }
    };
    let samples: Vec<SweepSample> = left
        .iter()
        .enumerate()
        .map(|(j, p)| sample(Turn::Left, j, p))
        .chain(
            right
                .iter()
                .enumerate()
                .map(|(j, p)| sample(Turn::Right, j, p)),
        )
        .collect();
    let max_abs_deg = samples
        .iter()
        .map(|s| s.error_deg.abs())
        .fold(0.0_f64, f64::max);
    let min_transmission_deg = left
        .iter()
        .chain(&right)
        .map(SweepPoint::min_transmission_deg)
        .fold(90.0_f64, f64::min);
    let angles: Vec<f64> = samples.iter().map(|s| s.left_deg).collect();
    let penalty = objective.at_angles(&angles).point_penalty(x);
    DenseSweep {
        samples,
        max_abs_deg,
        penalty,
        min_transmission_deg,
        right_locks,
    }
}

/// The exact linearization of a dense sweep of `x`: the gradient of every sample's error and the
/// objective's constraints with their Jacobian at every sample.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepLinearization {
    /// `d eps_j / dx`, one row per sample, one column per entry of the union design vector
    /// (eq. 16 widened, docs/model.md; degrees per unit, `beta` in
    /// degrees).
    pub error_gradients: DMatrix<f64>,
    /// The objective's linearization at [`constraint_angles_deg`] (its constraints are the
    /// sweep's constraint rows, then the precision points').
    pub linearization: Linearization,
}

/// Smallest `|d f / d delta_o|` (and `|d delta_o / d delta_i|`) divided by.
const MIN_SLOPE: f64 = 1e-12;

/// The angles (degrees, left wheel) of the constraint rows of [`linearize_sweep`]: the samples'
/// left-wheel angles, then the objective's precision points.
pub fn constraint_angles_deg(objective: &Objective, sweep: &DenseSweep) -> Vec<f64> {
    let mut angles = sweep.left_angles_deg();
    angles.extend_from_slice(objective.precision_deg());
    angles
}

/// The linearization of `sweep` (made by [`dense_sweep`] at `x`): error rows at the samples,
/// constraint rows at [`constraint_angles_deg`].
pub fn linearize_sweep(
    objective: &Objective,
    x: &Design,
    sweep: &DenseSweep,
) -> SweepLinearization {
    let angles = constraint_angles_deg(objective, sweep);
    let at_angles = objective.at_angles(&angles);
    let mut linearization = at_angles.linearize(x);
    let ratio = objective.vehicle().track_ratio();
    let safe = |v: f64| {
        if v.abs() < MIN_SLOPE {
            MIN_SLOPE.copysign(v)
        } else {
            v
        }
    };
    let mut error_gradients = DMatrix::zeros(sweep.samples.len(), N_VARS);
    for (k, s) in sweep.samples.iter().enumerate() {
        let inner = s.left_deg.to_radians();
        let outer = s.right_deg.to_radians();
        // d f / d delta_o of eq. 2 (per radian).
        let df_douter = safe(-(inner - outer).cos() - ratio * inner.sin() * outer.cos());
        // d delta_o / dx in degrees per unit (beta's column per degree).
        let douter: Vec<f64> = (0..N_VARS)
            .map(|j| (linearization.jacobian[(k, j)] / df_douter).to_degrees())
            .collect();
        let row: Vec<f64> = match (s.turn, s.fixed_inner) {
            (Turn::Left, _) => douter.iter().map(|v| -v).collect(),
            (Turn::Right, true) => {
                // The linkage held as it is (under alignment its rod too): beta's rate at a fixed
                // rod, not the Jacobian's column, which also carries the rod's re-set.
                let douter_dbeta = (linearization.arm_angle_rates[k] / df_douter).to_degrees();
                let douter_dinner = safe(-douter_dbeta - 1.0);
                douter.iter().map(|v| -v / douter_dinner).collect()
            }
            (Turn::Right, false) => {
                // The metrics compare this pose with Ackermann at the right wheel's own angle
                // `iota = -delta_o`: `eps = delta_oA(iota) + delta_i`, with `delta_oA'(t) = 1 /
                // (sin^2 t + ((w/l) sin t + cos t)^2)` (eq. 30 differentiated).
                let (sn, cs) = (-outer).sin_cos();
                let slope = 1.0 / (sn * sn + (ratio * sn + cs) * (ratio * sn + cs));
                douter.iter().map(|v| -slope * v).collect()
            }
        };
        if s.turn == Turn::Right && s.fixed_inner {
            // The point holds the right wheel: its left-wheel angle lambda moves with x, and so
            // do its constraints, d c / dx = (d c / dx at lambda) + (d c / d lambda) d lambda / dx
            // with d c / d lambda = -d c / d beta (the rod held) and d lambda / dx the error row.
            for c in at_angles.point_constraint_rows(k) {
                let rate = -linearization.constraint_angle_rates[c];
                for (j, v) in row.iter().enumerate() {
                    linearization.constraint_jacobian[(c, j)] += rate * v;
                }
            }
        }
        for (j, v) in row.into_iter().enumerate() {
            error_gradients[(k, j)] = v;
        }
    }
    SweepLinearization {
        error_gradients,
        linearization,
    }
}
