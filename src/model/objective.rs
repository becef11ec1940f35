//! The objective of eqs. 12–17 and its exact derivatives.
//!
//! `F(x) = sum_k f_k^2 + kappa P(x)` with the Ackermann residual of eq. 2,
//! `f_k = sin(delta_i,k - delta_o,k) - (w/l) sin(delta_i,k) sin(delta_o,k)`, and the penalty
//! `P = sum_k sum_j max(0, g_j,k)^2` of eqs. 13–14 on the assembly constraints of eq. 15 (plus, when
//! asked for, a transmission-angle floor at the mechanism's joints, docs/model.md#transmission-joints,
//! and under alignment the rod's reach row `max(0, g_L)^2`, docs/model.md#alignment), written once for
//! every mechanism over its [`Linkage`]: the chain between `C1` and `C2` is the mechanism's, the
//! rest is here.
//!
//! The residual is linear in `(sin delta_o, cos delta_o)`, which are read off the unit vector
//! along `C2 - A2` (eq. 10): with the sines and cosines of the precision angles computed once per
//! problem and those of `beta` once per evaluation, an evaluation costs square roots and
//! arithmetic only. The same objective is exposed as a residual vector `r` with `|r|^2 = F`, and
//! its Jacobian is derived by hand, triangle by triangle (see [`super::tangent`]).

// Lane loops index several arrays in lockstep; iterators over one of them would hide that.
#![allow(clippy::needless_range_loop)]

use nalgebra::{DMatrix, DVector, SMatrix, Vector2};
use serde::{Deserialize, Serialize};

use super::alignment::{ALIGNED_DEG, Alignment, reach_row, reach_row_gradient};
use super::design::{BETA, Design, N_VARS};
use super::kinematics::Poses;
use super::mechanism::{Linkage, Mechanism, ObjectiveTerms, PrecisionLanes};
use super::tangent::{PARAMS, SOLVED_ROD, Seeds, TangentPose, unit_row};
use super::{Configuration, Vehicle};

/// Which turning directions the objective's precision points cover (docs/objective.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Turns {
    /// Left turns only, `delta_i` in `[0, delta_i,max]` (the paper's).
    #[default]
    Left,
    /// Left and right turns: the left precision points, plus right-turn points at which the left
    /// (outer) wheel stands at the Ackermann outer angle of each left point's inner angle.
    Both,
}

impl Turns {
    /// The manifest spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            Turns::Left => "left",
            Turns::Both => "both",
        }
    }
}

/// Settings of the objective and of the metrics' sweep (manifest `[objective]`, docs/manifest.md).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObjectiveSettings {
    /// `n`, precision points per turning direction, evenly spaced on `[0, delta_i,max]` inclusive.
    pub precision_points: usize,
    /// `kappa`, the penalty constant of eq. 12.
    pub penalty: f64,
    /// Turning directions optimized.
    pub turns: Turns,
    /// Points of the dense sweep on which metrics are computed.
    pub sweep_points: usize,
    /// Optional floor on the four transmission angles of docs/model.md#transmission-joints (degrees), added to the
    /// penalty at every precision point of every turning direction optimized.
    pub min_transmission_deg: Option<f64>,
    /// How a design is assembled before it is evaluated (docs/model.md#alignment).
    pub alignment: Alignment,
}

impl Default for ObjectiveSettings {
    /// docs/metrics.md defaults: `n = 21`, `kappa = 1e3`, left turns, 401 sweep points, no floor.
    fn default() -> Self {
        ObjectiveSettings {
            precision_points: 21,
            penalty: 1e3,
            turns: Turns::Left,
            sweep_points: 401,
            min_transmission_deg: None,
            alignment: Alignment::None,
        }
    }
}

/// The precision angles `delta_i,k` in degrees (docs/objective.md): `n` points evenly spaced on
/// `[0, delta_i,max]` inclusive; with [`Turns::Both`] also `n - 1` right-turn points
/// `-delta_oA(delta_i,k)`, `k >= 1`, where the right wheel should stand at `-delta_i,k`.
pub fn precision_angles_deg(vehicle: &Vehicle, settings: &ObjectiveSettings) -> Vec<f64> {
    let n = settings.precision_points.max(1);
    let left: Vec<f64> = if n == 1 {
        vec![vehicle.max_inner_deg]
    } else {
        (0..n)
            .map(|k| vehicle.max_inner_deg * k as f64 / (n - 1) as f64)
            .collect()
    };
    let mut angles = left.clone();
    if settings.turns == Turns::Both {
        angles.extend(
            left.iter()
                .filter(|&&inner| inner > 0.0)
                .map(|&inner| -vehicle.ackermann_outer_rad(inner.to_radians()).to_degrees()),
        );
    }
    angles
}

/// Precision points evaluated side by side by [`Objective::breakdown`]: the lanes of
/// [`Linkage::poses`].
pub use super::kinematics::LANES;

fn precision_lanes(precision: &[(f64, f64)]) -> Vec<PrecisionLanes> {
    precision
        .chunks(LANES)
        .map(|chunk| {
            let last = *chunk.last().expect("chunks are never empty");
            let point = |l: usize| chunk.get(l).copied().unwrap_or(last);
            PrecisionLanes {
                sin: std::array::from_fn(|l| point(l).0),
                cos: std::array::from_fn(|l| point(l).1),
                weight: std::array::from_fn(|l| if l < chunk.len() { 1.0 } else { 0.0 }),
            }
        })
        .collect()
}

/// `F` split into its parts (eq. 12).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Breakdown {
    /// `F = ackermann + kappa * penalty`.
    pub objective: f64,
    /// `sum_k f_k^2` (eq. 2 summed).
    pub ackermann: f64,
    /// `P` of eq. 13 (not multiplied by `kappa`).
    pub penalty: f64,
}

/// The residual vector, the constraints and their Jacobians at one design (all with respect to the
/// eight entries of the union design vector `[a, b, c, d, e, beta, r, h]`, `beta` in degrees; the
/// columns of variables the mechanism does not have are 0).
#[derive(Debug, Clone, PartialEq)]
pub struct Linearization {
    /// `r = [f_1..f_m, sqrt(kappa) max(0, g_j,k)..., sqrt(kappa) max(0, q_j,k)..., sqrt(kappa)
    /// max(0, g_L)]`, `|r|^2 = F` (the last only under alignment with a reach row).
    pub residuals: DVector<f64>,
    /// `dr/dx`, one row per residual.
    pub jacobian: DMatrix<f64>,
    /// Constraints that must be `<= 0`: the assembly rows `g_j,k` of eq. 15 (point-major, the
    /// mechanism's rows per point: three for the six-bar), then the transmission terms
    /// `q_j,k = |cos mu_j,k| - cos(mu_min)` when a floor is set (point-major, one per joint of the
    /// mechanism), then the alignment's reach row `g_L` where it has one
    /// ([`Objective::reach_variable`]).
    pub constraints: DVector<f64>,
    /// `d constraints / dx`.
    pub constraint_jacobian: DMatrix<f64>,
    /// `d f_k / d beta` of each Ackermann residual (eq. 2, per degree) with the adjustable tie
    /// rod held at its length: the rate at which the residual moves as both arms turn together
    /// on the same linkage. It is the Jacobian's `beta` column without alignment; under
    /// `alignment = "toe"` that column also carries the rod's re-set (`dL / d beta`), which this
    /// leaves out (the dense sweep's `d delta_o / d delta_i` needs the linkage held fixed,
    /// sweep_error.rs).
    pub arm_angle_rates: DVector<f64>,
    /// `d constraint / d beta` of each constraint row (per degree), the rod held at its length:
    /// as [`Linearization::arm_angle_rates`] for the rows. A right-turn point of the dense sweep
    /// holds the right wheel, not the left, so its rows move with the left-wheel angle too
    /// (`d beta = -d delta_i` on one linkage, sweep_error.rs).
    pub constraint_angle_rates: DVector<f64>,
}

/// The objective of one problem: a vehicle, a configuration and the objective settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Objective {
    vehicle: Vehicle,
    configuration: Configuration,
    /// `(sin delta_i,k, cos delta_i,k)`, computed once.
    precision: Vec<(f64, f64)>,
    /// The same, [`LANES`] points at a time, the last chunk padded with zero weights.
    lanes: Vec<PrecisionLanes>,
    precision_deg: Vec<f64>,
    kappa: f64,
    sqrt_kappa: f64,
    /// `cos(mu_min)`: a transmission angle folded into [0, 90] is at least `mu_min` exactly when
    /// `|cos mu| <= cos(mu_min)`.
    transmission_cos_limit: Option<f64>,
    track_ratio: f64,
    /// The settings it was made from (the turning directions and the sweep of the metrics).
    settings: ObjectiveSettings,
    /// [`Objective::reach_variable`], fixed by the mechanism and the settings: found once, not
    /// on every evaluation.
    reach_variable: Option<usize>,
}

impl Objective {
    /// The objective of `configuration` on `vehicle` under `settings`.
    pub fn new(
        vehicle: Vehicle,
        settings: &ObjectiveSettings,
        configuration: Configuration,
    ) -> Objective {
        let precision_deg = precision_angles_deg(&vehicle, settings);
        let precision: Vec<(f64, f64)> = precision_deg
            .iter()
            .map(|d| d.to_radians().sin_cos())
            .collect();
        let lanes = precision_lanes(&precision);
        let rod = configuration.mechanism().adjustable_tie_rod();
        let reach_variable = (settings.alignment == Alignment::Toe && rod.replaces.is_none())
            .then(|| Seeds::design(&vehicle).length(rod.length))
            .flatten();
        Objective {
            reach_variable,
            vehicle,
            configuration,
            precision,
            lanes,
            precision_deg,
            kappa: settings.penalty,
            sqrt_kappa: settings.penalty.sqrt(),
            transmission_cos_limit: settings
                .min_transmission_deg
                .map(|deg| deg.to_radians().cos()),
            track_ratio: vehicle.track_ratio(),
            settings: *settings,
        }
    }

    /// The same objective (vehicle, configuration, `kappa`, constraints) at other input angles
    /// `delta_i` (degrees, left wheel; negative in a right turn) instead of the precision points:
    /// the constraints and residuals of eqs. 2 and 13–15 on a dense sweep.
    pub fn at_angles(&self, angles_deg: &[f64]) -> Objective {
        let precision: Vec<(f64, f64)> = angles_deg
            .iter()
            .map(|d| d.to_radians().sin_cos())
            .collect();
        Objective {
            lanes: precision_lanes(&precision),
            precision,
            precision_deg: angles_deg.to_vec(),
            ..self.clone()
        }
    }

    /// The settings it was made from.
    pub fn settings(&self) -> &ObjectiveSettings {
        &self.settings
    }

    /// The vehicle.
    pub fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }

    /// The assembly configuration.
    pub fn configuration(&self) -> Configuration {
        self.configuration
    }

    /// The mechanism (the configuration's).
    pub fn mechanism(&self) -> Mechanism {
        self.configuration.mechanism()
    }

    /// The precision angles in degrees.
    pub fn precision_deg(&self) -> &[f64] {
        &self.precision_deg
    }

    /// The transmission-angle floor (degrees), if any.
    pub fn min_transmission_deg(&self) -> Option<f64> {
        self.settings.min_transmission_deg
    }

    /// `kappa`.
    pub fn kappa(&self) -> f64 {
        self.kappa
    }

    /// Transmission terms per precision point: one per joint when a floor is set, else none.
    fn transmission_terms(&self) -> usize {
        self.mechanism().joints().len() * usize::from(self.transmission_cos_limit.is_some())
    }

    /// Length of the residual vector: one Ackermann residual and the mechanism's assembly terms
    /// per precision point (three for the six-bar), plus one transmission term per joint and point
    /// when a floor is set, plus the alignment's reach row where it has one.
    pub fn residual_count(&self) -> usize {
        self.precision.len() * (1 + self.constraint_rows() + self.transmission_terms())
            + self.reach_rows()
    }

    /// Length of the constraint vector of [`Linearization::constraints`].
    pub fn constraint_count(&self) -> usize {
        self.precision.len() * (self.constraint_rows() + self.transmission_terms())
            + self.reach_rows()
    }

    /// The design variable holding the adjustable rod's design length `b` where the alignment's
    /// reach bounds the solved rod (docs/model.md#alignment): under [`Alignment::Toe`], for a rod
    /// that keeps a design variable of its own (not the four-bar's, whose `b` it replaces).
    pub fn reach_variable(&self) -> Option<usize> {
        self.reach_variable
    }

    /// The reach row's count: 1 where [`Objective::reach_variable`] is, else 0.
    fn reach_rows(&self) -> usize {
        usize::from(self.reach_variable().is_some())
    }

    /// The indices into [`Linearization::constraints`] of precision point `k`'s rows: its
    /// assembly rows, then its transmission terms.
    pub fn point_constraint_rows(&self, k: usize) -> impl Iterator<Item = usize> + use<> {
        let (rows, terms, n) = (
            self.constraint_rows(),
            self.transmission_terms(),
            self.precision.len(),
        );
        (rows * k..rows * (k + 1)).chain(rows * n + terms * k..rows * n + terms * (k + 1))
    }

    /// Assembly rows per precision point.
    fn constraint_rows(&self) -> usize {
        self.mechanism().constraint_rows()
    }

    /// How designs are assembled (docs/model.md#alignment).
    pub fn alignment(&self) -> Alignment {
        self.settings.alignment
    }

    /// The linkage of design `x` as it is assembled: the nominal linkage, its adjustable tie rod
    /// re-set under [`Alignment::Toe`] (docs/model.md#alignment). Every evaluation of a design
    /// (F, its Jacobian, the sweeps, the metrics, minimax and the tolerance analysis's nominal)
    /// starts here.
    #[inline]
    pub fn linkage(&self, x: &Design) -> Linkage {
        let mut linkage = Linkage::new(&self.vehicle, x, self.configuration);
        if self.settings.alignment == Alignment::Toe {
            linkage.align_toe();
        }
        linkage
    }

    /// The design as recorded: under alignment, the variable the re-set rod replaces (the
    /// four-bar's `b`) holds the solved length; otherwise `x` itself.
    pub fn recorded_design(&self, x: &Design) -> Design {
        let mut design = *x;
        if self.settings.alignment == Alignment::Toe {
            let rod = self.mechanism().adjustable_tie_rod();
            if let Some(i) = rod.replaces {
                design[i] = self.linkage(x).length(rod.length);
            }
        }
        design
    }

    /// The adjustable tie rod's length as assembled: solved under alignment, as designed
    /// otherwise (cm).
    pub fn aligned_rod_length(&self, x: &Design) -> f64 {
        let rod = self.mechanism().adjustable_tie_rod();
        self.linkage(x).length(rod.length)
    }

    /// Whether design `x` aligns (docs/model.md#alignment): always without alignment; under
    /// [`Alignment::Toe`] when the re-set linkage points straight ahead (its branch lands on the
    /// aligned arm end) and, where the rod keeps a design variable of its own, the solved length
    /// lies within [`ALIGNMENT_REACH`] of the design length.
    pub fn aligns(&self, x: &Design) -> bool {
        if self.settings.alignment == Alignment::None {
            return true;
        }
        let rod = self.mechanism().adjustable_tie_rod();
        let aligned = self.linkage(x);
        let within = self
            .reach_variable()
            .is_none_or(|i| reach_row(aligned.length(rod.length), x[i]) <= 0.0);
        within && aligned.straight_outer_deg().abs() <= ALIGNED_DEG
    }

    /// `F(x)` (eq. 17): the hot path of every solver.
    #[inline]
    pub fn value(&self, x: &Design) -> f64 {
        self.breakdown(x).objective
    }

    /// `F(x)` with its Ackermann and penalty parts. The precision points are taken [`LANES`] at a
    /// time (padded with zero-weight copies of the last point), and the sums are accumulated in
    /// point order, so the value does not depend on how the compiler vectorizes.
    #[inline]
    pub fn breakdown(&self, x: &Design) -> Breakdown {
        let linkage = self.linkage(x);
        let (ackermann, mut penalty) = self.point_sums(&linkage);
        if let Some(i) = self.reach_variable() {
            let rod = self.mechanism().adjustable_tie_rod();
            penalty += reach_row(linkage.length(rod.length), x[i]).max(0.0).powi(2);
        }
        Breakdown {
            objective: finite_or_max(ackermann + self.kappa * penalty),
            ackermann: finite_or_max(ackermann),
            penalty: finite_or_max(penalty),
        }
    }

    /// `(sum_k f_k^2, P)` over the precision points of `linkage` (eqs. 12–15 and the floor),
    /// without the design's reach row.
    #[inline]
    fn point_sums(&self, linkage: &Linkage) -> (f64, f64) {
        let terms = ObjectiveTerms {
            lanes: &self.lanes,
            track_ratio: self.track_ratio,
            transmission_cos_limit: self.transmission_cos_limit,
        };
        // One dynamic call: the mechanism's own copy of the loop, its chain inlined.
        self.mechanism().model().objective_sums(linkage, &terms)
    }

    /// `P` of the precision points alone, without the reach row, which belongs to the design
    /// and not to a point: what a dense sweep's points add to a design's penalty
    /// (`sweep_error.rs`; the minimax merit adds it to `F`'s, which holds the reach row once).
    pub fn point_penalty(&self, x: &Design) -> f64 {
        finite_or_max(self.point_sums(&self.linkage(x)).1)
    }

    /// The residual vector `r` with `|r|^2 = F` (layout in [`Linearization::residuals`]).
    pub fn residuals(&self, x: &Design) -> DVector<f64> {
        self.linearize(x).residuals
    }

    /// The constraint rows `<= 0` (layout in [`Linearization::constraints`]). They are read off
    /// the linearization, so the rows are stated once; a caller that needs them is rare (the
    /// minimax exchange's second-order correction).
    pub fn constraints(&self, x: &Design) -> DVector<f64> {
        self.linearize(x).constraints
    }

    /// Residuals, constraints and both Jacobians, exact, by forward propagation of derivatives
    /// through eqs. 3–10 (see [`super::tangent`]).
    pub fn linearize(&self, x: &Design) -> Linearization {
        let n = self.precision.len();
        let rows = self.constraint_rows();
        let terms = self.transmission_terms();
        let mut residuals = DVector::zeros(self.residual_count());
        let mut jacobian = DMatrix::zeros(self.residual_count(), N_VARS);
        let mut constraints = DVector::zeros(self.constraint_count());
        let mut constraint_jacobian = DMatrix::zeros(self.constraint_count(), N_VARS);
        let mut arm_angle_rates = DVector::zeros(n);
        let mut constraint_angle_rates = DVector::zeros(self.constraint_count());

        let linkage = self.linkage(x);
        let rod = self.mechanism().adjustable_tie_rod();
        let aligned = self.settings.alignment == Alignment::Toe;
        let seeds = if aligned {
            Seeds::aligned(&self.vehicle, rod.length)
        } else {
            Seeds::design(&self.vehicle)
        };
        let dbeta_rad = unit_row::<PARAMS>(seeds.beta_right) * std::f64::consts::PI / 180.0;
        let joints = self.mechanism().joints();
        // docs/model.md#alignment: dL = (T - P)^T (dT - dP) / L with P the rod's fixed end and T
        // the aligned arm end, both straight ahead; a chain row folds its rod column into the
        // design's by the chain rule. Without alignment a row is its design columns as they are.
        let rod_gradient = aligned.then(|| {
            let straight = linkage.tangent_pose(&seeds, 0.0, 1.0);
            let fixed = straight.node(rod.fixed_end);
            let (cb, sb) = (linkage.cos_beta_right, linkage.sin_beta_right);
            let target = linkage.aligned_arm_end();
            let dtarget = Vector2::new(cb, sb) * unit_row::<PARAMS>(seeds.arm_right)
                + linkage.arm_right * Vector2::new(-sb, cb) * dbeta_rad;
            let offset = target - fixed.value;
            let length = offset.norm().max(f64::MIN_POSITIVE);
            let mut d = offset.transpose() * (dtarget - fixed.grad) / length;
            d[SOLVED_ROD] = 0.0;
            d
        });
        let fold = |row: &ParamGradient| -> RowGradient {
            match &rod_gradient {
                None => RowGradient::from_fn(|_, j| row[j]),
                Some(d) => RowGradient::from_fn(|_, j| row[j] + row[SOLVED_ROD] * d[j]),
            }
        };

        // One dynamic call: the mechanism's own loop over the points, its chain inlined.
        let visit = &mut |k: usize, pose: &TangentPose<PARAMS>| {
            let (sin_inner, cos_inner) = self.precision[k];
            let c2 = pose.c2;

            // eq. 10 without atan2: (cos theta, sin theta) is the unit vector along C2 - A2 and
            // theta = delta_o + beta_R.
            let arm = c2.value - linkage.right_kingpin;
            let length_sq = arm.norm_squared();
            let (unit, dunit) = if length_sq > 0.0 {
                let length = length_sq.sqrt();
                let unit = arm / length;
                let projector = SMatrix::<f64, 2, 2>::identity() - unit * unit.transpose();
                (unit, projector * c2.grad * (1.0 / length))
            } else {
                (Vector2::new(1.0, 0.0), SMatrix::<f64, 2, PARAMS>::zeros())
            };
            let (cb, sb) = (linkage.cos_beta_right, linkage.sin_beta_right);
            let sin_outer = unit.y * cb - unit.x * sb;
            let cos_outer = unit.x * cb + unit.y * sb;
            let dsin_outer = dunit.row(1) * cb - dunit.row(0) * sb - cos_outer * dbeta_rad;
            let dcos_outer = dunit.row(0) * cb + dunit.row(1) * sb + sin_outer * dbeta_rad;

            // eq. 2.
            residuals[k] = sin_inner * cos_outer
                - cos_inner * sin_outer
                - self.track_ratio * sin_inner * sin_outer;
            let dresidual =
                sin_inner * dcos_outer - (cos_inner + self.track_ratio * sin_inner) * dsin_outer;
            jacobian.set_row(k, &fold(&dresidual));
            // Both arms' angle is the one design variable beta (Seeds::design and ::aligned).
            arm_angle_rates[k] = dresidual[BETA];

            // eqs. 13-15 as residuals sqrt(kappa) max(0, g).
            for (j, (g, dg)) in pose.rows.into_iter().take(rows).enumerate() {
                let row = rows * k + j;
                constraint_angle_rates[row] = dg[BETA];
                let dg = fold(&dg);
                constraints[row] = g;
                constraint_jacobian.set_row(row, &dg);
                if g > 0.0 {
                    residuals[n + row] = self.sqrt_kappa * g;
                    jacobian.set_row(n + row, &(self.sqrt_kappa * dg));
                }
            }

            if let Some(limit) = self.transmission_cos_limit {
                // cos mu = u.v / N at each joint of docs/model.md#transmission-joints (the value from
                // Linkage::transmission_cosines), N = |tie rod| |link| from the built lengths, so
                // d cos mu = (u^T dv + v^T du) / N - cos mu dN / N.
                let lanes = Poses::<1> {
                    c1x: [pose.c1.value.x],
                    c1y: [pose.c1.value.y],
                    m1x: [pose.m1.value.x],
                    m1y: [pose.m1.value.y],
                    m2x: [pose.m2.value.x],
                    m2y: [pose.m2.value.y],
                    c2x: [c2.value.x],
                    c2y: [c2.value.y],
                    g: pose.rows.map(|(g, _)| [g]),
                };
                let cosines = linkage.transmission_cosines(&lanes);
                for (j, joint) in joints.iter().enumerate() {
                    let (at, end, other) = (
                        pose.node(joint.at),
                        pose.node(joint.tie_rod_end),
                        pose.node(joint.link_end),
                    );
                    let u = end.value - at.value;
                    let v = other.value - at.value;
                    let ddot = u.transpose() * (other.grad - at.grad)
                        + v.transpose() * (end.grad - at.grad);
                    let length_row = |length| {
                        seeds
                            .length(length)
                            .map_or(ParamGradient::zeros(), unit_row::<PARAMS>)
                    };
                    let (tie, dtie) = (linkage.length(joint.tie_rod), length_row(joint.tie_rod));
                    let (link, dlink) = (linkage.length(joint.link), length_row(joint.link));
                    let lengths = linkage.joint_lengths(joint).max(f64::MIN_POSITIVE);
                    let cos_mu = cosines[j][0];
                    let dcos_mu = (ddot - cos_mu * (link * dtie + tie * dlink)) / lengths;
                    let q = cos_mu.abs() - limit;
                    let dq_fixed_rod = cos_mu.signum() * dcos_mu;
                    let dq = fold(&dq_fixed_rod);
                    let row = terms * k + j;
                    constraint_angle_rates[rows * n + row] = dq_fixed_rod[BETA];
                    constraints[rows * n + row] = q;
                    constraint_jacobian.set_row(rows * n + row, &dq);
                    if q > 0.0 {
                        residuals[(1 + rows) * n + row] = self.sqrt_kappa * q;
                        jacobian.set_row((1 + rows) * n + row, &(self.sqrt_kappa * dq));
                    }
                }
            }
        };
        self.mechanism()
            .model()
            .tangent_poses(&linkage, &seeds, &self.precision, visit);
        // The alignment's reach row g_L = ((L - b) / b)^2 - R^2 (docs/model.md#alignment), after
        // every point's rows; it does not move with the input angle (its angle rate 0).
        if let (Some(i), Some(d)) = (self.reach_variable(), &rod_gradient) {
            let (g, dg_dl, dg_db) = reach_row_gradient(linkage.length(rod.length), x[i]);
            let dg = RowGradient::from_fn(|_, j| dg_dl * d[j] + if j == i { dg_db } else { 0.0 });
            let row = self.constraint_count() - 1;
            constraints[row] = g;
            constraint_jacobian.set_row(row, &dg);
            if g > 0.0 {
                let last = self.residual_count() - 1;
                residuals[last] = self.sqrt_kappa * g;
                jacobian.set_row(last, &(self.sqrt_kappa * dg));
            }
        }
        debug_assert_eq!(residuals.len(), (1 + rows + terms) * n + self.reach_rows());
        Linearization {
            residuals,
            jacobian,
            constraints,
            constraint_jacobian,
            arm_angle_rates,
            constraint_angle_rates,
        }
    }
}

/// A gradient row with respect to the union design vector.
type RowGradient = super::tangent::Gradient<N_VARS>;

/// A gradient row with respect to the chain's parameters (the design and the solved rod).
type ParamGradient = super::tangent::Gradient<PARAMS>;

/// A value that overflowed (only designs with lengths beyond about 1e75 cm overflow a squared
/// length times `kappa`) reads as the largest finite number, so that every comparison of solvers
/// still works and nothing downstream meets a NaN.
#[inline(always)]
fn finite_or_max(value: f64) -> f64 {
    if value.is_nan() {
        f64::MAX
    } else {
        value.min(f64::MAX)
    }
}
