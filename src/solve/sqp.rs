//! Sequential local refinement by convex QPs solved by clarabel (SPEC §4), with multistart.
//!
//! # The step
//!
//! At an iterate `z` (the free variables) let `s_i = upper_i - lower_i` be each variable's range,
//! `S = diag(s)`, and write the step as `d = S u`, so that the trust-region radius `Delta` is a
//! fraction of each range. The linearization of the objective (eqs. 2, 12–15) gives the Ackermann
//! residuals `r_A` (eq. 2, one per precision point) with their Jacobian `J_A`, and the constraints
//! `c_i <= 0` with their Jacobian rows `C_i`: the assembly constraints `g_jk = l_j^2 - r_1^2` of
//! eq. 15 (three per precision point) and, when a floor is set, the transmission terms. Each
//! constraint is normalized by `n_i` (the squared link length `r_1^2` at `z` for an assembly
//! constraint, 1 for a transmission term) so that all rows are dimensionless.
//!
//! `least_squares` (the Gauss–Newton model of `F`, eq. 12, without the penalty residuals, which
//! vanish wherever the linkage assembles):
//!
//! ```text
//! minimize_{u, sigma}  1/2 |r_A + J_A S u|^2 + 1/2 mu |u|^2 + rho_s sigma
//! subject to           max(-Delta, (lower_i - z_i)/s_i) <= u_i <= min(Delta, (upper_i - z_i)/s_i)
//!                      (c_i + C_i S u) / n_i <= tau_i / n_i + sigma      (every constraint i)
//!                      sigma >= 0
//! ```
//!
//! `minimax` (the largest structural error at the precision points, eq. 31, in epigraph form):
//!
//! ```text
//! minimize_{u, t, sigma}  t + 1/2 mu |u|^2 + rho_s sigma
//! subject to              -t <= eps_k + E_k S u <= t                      (every precision point k)
//!                         the same bounds, trust region and constraint rows
//! ```
//!
//! with `eps_k = delta_oA,k - delta_o,k` in degrees (eq. 31, `delta_oA` of eq. 30) and
//! `E_k = -(180/pi) d delta_o,k / dx`. The angle's gradient comes from the exact Jacobian of the
//! residual of eq. 2: `f` depends on `x` only through `delta_o` at a fixed `delta_i`, so
//! `d delta_o / dx = (d f / dx) / (d f / d delta_o)` with
//! `d f / d delta_o = -cos(delta_i - delta_o) - (w/l) sin(delta_i) cos(delta_o)` (radians).
//!
//! The assembly target `tau_i` keeps the linkage assembling with a relative margin `m`
//! (`tau_i = -m n_i`), except where the current point already lies inside the margin band
//! (`-m n_i < c_i <= 0`), where the linearization only asks not to get worse (`tau_i = c_i`, so
//! `u = 0` stays feasible). The single elastic slack `sigma`, priced at `rho_s`, makes every QP
//! feasible: where the linearized constraints and the trust region cannot all hold (a point that
//! does not assemble, a small region), the step reduces the worst normalized violation as far as
//! the region allows instead of failing. `mu` is a tiny regularization that keeps `P` positive
//! definite.
//!
//! # Acceptance
//!
//! `least_squares` accepts on `rho = (F(z) - F(z + d)) / (m(0) - m(d))`, where `F` is the objective
//! (eq. 12) evaluated through the [`Evaluator`] and `m(d) = |r_A + J_A d|^2 + kappa sum_i
//! max(0, c_i + C_i d)^2` is the Gauss–Newton model of the whole `F` (eqs. 12–14 linearized;
//! `m(0) = F(z)`). `minimax` accepts on the actual vs. predicted reduction of
//! `M(z) = max_k |eps_k(z)|`, the model being `max_k |eps_k + E_k d|`; a trial point that does not
//! assemble at every precision point (positive penalty) is rejected. The region grows by `grow`
//! after a good step (`rho > good_ratio` with the step on the region's boundary), shrinks by
//! `shrink` after a poor one (`rho < poor_ratio`) and after a rejected step (`rho < accept_ratio`)
//! or a QP that clarabel does not solve (a status other than `Solved` / `AlmostSolved`).
//!
//! A local run has converged when the radius falls below `min_radius`, or when the predicted
//! reduction is below `tolerance` times the merit and the step lies inside the region (the model
//! is stationary). Then the solver restarts from the next start handed in (up to `starts` of
//! them), then from random points drawn from the run's generator, until the budget is spent.
//! In `minimax` mode each start is first refined by `least_squares` (the smooth problem, whose
//! optimum is a good start for the nonsmooth one) and then, if it assembles, by `minimax`.
//!
//! Costs: one linearization is `n_free` evaluations, each trial point one. A rejected step reuses
//! the linearization. The solver checks [`Evaluator::exhausted`] before every linearization and
//! every trial point, so it overshoots its budget by less than one step (`n_free + 1`).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT::NonnegativeConeT,
};
use nalgebra::{DMatrix, DVector};
use rand_chacha::ChaCha8Rng;
use serde::Deserialize;

use super::{Evaluator, FreeLinearization, Problem, Solver, SolverOutput, StopReason};
use crate::model::kinematics::wrap_deg;
use crate::model::{Linkage, Objective, Vehicle};

/// What each step minimizes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum SqpObjective {
    /// The Gauss–Newton model `1/2 |r + J d|^2` of the residuals (the objective `F`).
    #[default]
    LeastSquares,
    /// `max_k |eps_k|` at the precision points, in epigraph form (the metric the paper reports).
    Minimax,
}

/// Settings of [`Sqp`].
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SqpSettings {
    /// What each step minimizes.
    pub objective: SqpObjective,
    /// Initial trust-region radius (infinity norm) as a fraction of each variable's range
    /// (default 0.1; in `(0, max_radius]`).
    pub initial_radius: f64,
    /// Starts taken from a previous chain stage's best distinct designs (default 3).
    pub starts: usize,
    /// Largest trust-region radius, as a fraction of each range (default 0.5; in `(0, 1]`).
    pub max_radius: f64,
    /// A local run has converged when the radius falls below this (default 1e-9; in
    /// `(0, initial_radius)`).
    pub min_radius: f64,
    /// Smallest ratio of actual to predicted reduction for which a step is accepted (default
    /// 1e-4; in `[0, poor_ratio)`).
    pub accept_ratio: f64,
    /// Below this ratio the region shrinks (default 0.25; in `(accept_ratio, good_ratio)`).
    pub poor_ratio: f64,
    /// Above this ratio, with the step on the region's boundary, the region grows (default 0.75;
    /// in `(poor_ratio, 1)`).
    pub good_ratio: f64,
    /// Factor by which the region grows (default 2; `> 1`).
    pub grow: f64,
    /// Factor by which the region shrinks (default 0.25; in `(0, 1)`).
    pub shrink: f64,
    /// Assembly margin: the linearized constraints ask `g <= -margin r_1^2`, a fraction of the
    /// squared link length (default 1e-6; in `[0, 0.5]`).
    pub margin: f64,
    /// Price `rho_s` of the elastic slack of the linearized constraints (default 1e4; finite,
    /// `> 0`).
    pub slack_penalty: f64,
    /// Relative predicted reduction below which the model is stationary (default 1e-10; in
    /// `[0, 1)`).
    pub tolerance: f64,
    /// Regularization `mu` of the step (default 1e-10; finite, `>= 0`).
    pub regularization: f64,
}

impl Default for SqpSettings {
    fn default() -> Self {
        SqpSettings {
            objective: SqpObjective::LeastSquares,
            initial_radius: 0.1,
            starts: 3,
            max_radius: 0.5,
            min_radius: 1e-9,
            accept_ratio: 1e-4,
            poor_ratio: 0.25,
            good_ratio: 0.75,
            grow: 2.0,
            shrink: 0.25,
            margin: 1e-6,
            slack_penalty: 1e4,
            tolerance: 1e-10,
            regularization: 1e-10,
        }
    }
}

impl SqpSettings {
    /// Checks every setting's range; the error names the field.
    pub fn validate(&self) -> Result<(), String> {
        fn check(name: &str, value: f64, ok: bool, range: &str) -> Result<(), String> {
            if value.is_finite() && ok {
                Ok(())
            } else {
                Err(format!("{name}: {value} must be {range}"))
            }
        }
        let s = self;
        check(
            "max_radius",
            s.max_radius,
            s.max_radius > 0.0 && s.max_radius <= 1.0,
            "in (0, 1]",
        )?;
        check(
            "initial_radius",
            s.initial_radius,
            s.initial_radius > 0.0 && s.initial_radius <= s.max_radius,
            &format!("in (0, max_radius = {}]", s.max_radius),
        )?;
        check(
            "min_radius",
            s.min_radius,
            s.min_radius > 0.0 && s.min_radius < s.initial_radius,
            &format!("in (0, initial_radius = {})", s.initial_radius),
        )?;
        check(
            "accept_ratio",
            s.accept_ratio,
            s.accept_ratio >= 0.0 && s.accept_ratio < s.poor_ratio,
            &format!("in [0, poor_ratio = {})", s.poor_ratio),
        )?;
        check(
            "poor_ratio",
            s.poor_ratio,
            s.poor_ratio > 0.0 && s.poor_ratio < s.good_ratio,
            &format!("in (0, good_ratio = {})", s.good_ratio),
        )?;
        check(
            "good_ratio",
            s.good_ratio,
            s.good_ratio > 0.0 && s.good_ratio < 1.0,
            "in (0, 1)",
        )?;
        check("grow", s.grow, s.grow > 1.0, "greater than 1")?;
        check(
            "shrink",
            s.shrink,
            s.shrink > 0.0 && s.shrink < 1.0,
            "in (0, 1)",
        )?;
        check(
            "margin",
            s.margin,
            s.margin >= 0.0 && s.margin <= 0.5,
            "in [0, 0.5]",
        )?;
        check(
            "slack_penalty",
            s.slack_penalty,
            s.slack_penalty > 0.0,
            "positive",
        )?;
        check(
            "tolerance",
            s.tolerance,
            s.tolerance >= 0.0 && s.tolerance < 1.0,
            "in [0, 1)",
        )?;
        check(
            "regularization",
            s.regularization,
            s.regularization >= 0.0,
            "non-negative",
        )?;
        Ok(())
    }
}

/// Sequential QP refinement with multistart.
#[derive(Debug, Clone, PartialEq)]
pub struct Sqp {
    /// Its settings.
    pub settings: SqpSettings,
}

/// Two local optima closer than this (infinity norm, as a fraction of each range) are one.
const DISTINCT: f64 = 1e-4;

/// Candidates handed back at most.
const MAX_CANDIDATES: usize = 8;

/// Smallest `|d f / d delta_o|` the angle gradient divides by.
const MIN_ANGLE_SLOPE: f64 = 1e-9;

/// Where one local run ([`Sqp::refine`]) ended.
#[derive(Debug, Clone)]
pub struct Refinement {
    /// The final iterate (free variables).
    pub z: Vec<f64>,
    /// `F` there.
    pub value: f64,
    /// Its merit: `F` for least squares, `max_k |eps_k|` (degrees, at the precision points) for
    /// minimax (infinite if it does not assemble there).
    pub merit: f64,
    /// QPs solved (steps tried, accepted or not).
    pub steps: usize,
    /// True when the run converged (rather than ran out of budget).
    pub converged: bool,
    /// The linearization at `z`, when one was made there.
    lin: Option<FreeLinearization>,
}

/// The data of one step's QP in the scaled step `u` (`d = S u`), shared by both objectives.
struct StepData {
    /// Lower and upper bounds of `u` (bounds and trust region combined).
    lower: Vec<f64>,
    upper: Vec<f64>,
    /// Normalized constraint rows `C_i S / n_i` and right-hand sides `(tau_i - c_i) / n_i`.
    rows: DMatrix<f64>,
    rhs: Vec<f64>,
}

impl Sqp {
    /// The ranges `s_i` of the free variables.
    fn ranges(problem: &Problem) -> Vec<f64> {
        problem
            .lower()
            .iter()
            .zip(problem.upper())
            .map(|(lo, hi)| hi - lo)
            .collect()
    }

    /// Bounds of `u` and the normalized, targeted constraint rows at `z`.
    fn step_data(
        &self,
        problem: &Problem,
        z: &[f64],
        lin: &FreeLinearization,
        radius: f64,
    ) -> StepData {
        let ranges = Self::ranges(problem);
        let n = z.len();
        let mut lower = vec![0.0; n];
        let mut upper = vec![0.0; n];
        for i in 0..n {
            let s = ranges[i];
            if s > 0.0 {
                lower[i] = (-radius).max((problem.lower()[i] - z[i]) / s).min(0.0);
                upper[i] = radius.min((problem.upper()[i] - z[i]) / s).max(0.0);
            } else {
                // An empty range: u_i moves nothing (d_i = 0 u_i); the regularization pins it.
                lower[i] = -radius;
                upper[i] = radius;
            }
        }
        let constraints = &lin.linearization.constraints;
        let jac = &lin.linearization.constraint_jacobian;
        let x = problem.design(z);
        let assembly = 3 * problem.objective().precision_deg().len();
        let m = constraints.len();
        let mut rows = DMatrix::zeros(m, n);
        let mut rhs = vec![0.0; m];
        for i in 0..m {
            // eq. 15: g_1 = l1^2 - b^2, g_2 = l2^2 - d^2, g_3 = l3^2 - b^2.
            let norm = if i < assembly {
                let radius = if i % 3 == 1 { x[3] } else { x[1] };
                (radius * radius).max(1e-12)
            } else {
                1.0
            };
            let c = constraints[i];
            let band = -self.settings.margin * norm;
            let target = if c > band && c <= 0.0 { c } else { band };
            for j in 0..n {
                rows[(i, j)] = jac[(i, j)] * ranges[j] / norm;
            }
            rhs[i] = (target - c) / norm;
        }
        StepData {
            lower,
            upper,
            rows,
            rhs,
        }
    }

    /// Solves `min 1/2 v' P v + q' v` subject to the bound rows on `u`, `extra` rows
    /// `E v <= e` and the constraint rows with the slack, where `v = (u, extra variables..., sigma)`
    /// with `sigma` the last variable. Returns `v`, or `None` when clarabel does not solve it.
    fn solve_qp(
        &self,
        data: &StepData,
        p_upper: &DMatrix<f64>,
        q: &[f64],
        extra: &[(Vec<f64>, f64)],
    ) -> Option<Vec<f64>> {
        let nv = q.len();
        let n = data.lower.len();
        let sigma = nv - 1;
        let mut pi = Vec::new();
        let mut pj = Vec::new();
        let mut pv = Vec::new();
        for j in 0..nv {
            for i in 0..=j {
                let v = p_upper[(i, j)];
                if v != 0.0 {
                    pi.push(i);
                    pj.push(j);
                    pv.push(v);
                }
            }
        }
        let mut ai = Vec::new();
        let mut aj = Vec::new();
        let mut av = Vec::new();
        let mut b = Vec::new();
        let mut row = 0;
        let mut push = |entries: &[(usize, f64)], rhs: f64, b: &mut Vec<f64>| {
            for &(j, v) in entries {
                if v != 0.0 {
                    ai.push(row);
                    aj.push(j);
                    av.push(v);
                }
            }
            b.push(rhs);
            row += 1;
        };
        for i in 0..n {
            push(&[(i, 1.0)], data.upper[i], &mut b);
            push(&[(i, -1.0)], -data.lower[i], &mut b);
        }
        for (coefficients, rhs) in extra {
            let entries: Vec<(usize, f64)> = coefficients.iter().copied().enumerate().collect();
            push(&entries, *rhs, &mut b);
        }
        for i in 0..data.rows.nrows() {
            // A row that no step inside the box can violate is redundant: leaving it out changes
            // nothing but the size of the QP (most rows, once the trust region is small).
            let worst: f64 = (0..n)
                .map(|j| {
                    let a = data.rows[(i, j)];
                    (a * data.lower[j]).max(a * data.upper[j])
                })
                .sum();
            if worst <= data.rhs[i] {
                continue;
            }
            let mut entries: Vec<(usize, f64)> = (0..n).map(|j| (j, data.rows[(i, j)])).collect();
            entries.push((sigma, -1.0));
            push(&entries, data.rhs[i], &mut b);
        }
        push(&[(sigma, -1.0)], 0.0, &mut b);
        let m = b.len();
        if !b
            .iter()
            .chain(q)
            .chain(&pv)
            .chain(&av)
            .all(|v| v.is_finite())
        {
            return None;
        }
        let p = CscMatrix::new_from_triplets(nv, nv, pi, pj, pv);
        let a = CscMatrix::new_from_triplets(m, nv, ai, aj, av);
        let settings = DefaultSettings {
            verbose: false,
            ..DefaultSettings::default()
        };
        let cones = [NonnegativeConeT(m)];
        let mut solver = DefaultSolver::new(&p, q, &a, &b, &cones, settings).ok()?;
        solver.solve();
        match solver.solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {
                let v = solver.solution.x.clone();
                v.iter().all(|x| x.is_finite()).then_some(v)
            }
            _ => None,
        }
    }

    /// The least-squares step `u` (scaled) at `z`, or `None` when the QP fails.
    fn least_squares_step(
        &self,
        problem: &Problem,
        z: &[f64],
        lin: &FreeLinearization,
        radius: f64,
    ) -> Option<Vec<f64>> {
        let data = self.step_data(problem, z, lin, radius);
        let n = z.len();
        let n_p = problem.objective().precision_deg().len();
        let scaled = self.scaled_ackermann_jacobian(problem, lin);
        let residual = lin.linearization.residuals.rows(0, n_p);
        // The objective is divided by F/2 so that it is of order one whatever F is (clarabel's
        // gap tolerances are absolute as well as relative).
        let weight = 2.0 / lin.objective.max(f64::MIN_POSITIVE);
        let nv = n + 1;
        let mut p = DMatrix::zeros(nv, nv);
        p.view_mut((0, 0), (n, n))
            .copy_from(&(scaled.transpose() * &scaled * weight));
        for i in 0..n {
            p[(i, i)] += self.settings.regularization;
        }
        let gradient = scaled.transpose() * residual * weight;
        let mut q: Vec<f64> = gradient.iter().copied().collect();
        q.push(self.settings.slack_penalty);
        let v = self.solve_qp(&data, &p, &q, &[])?;
        Some(v[..n].to_vec())
    }

    /// `J_A S`: the Ackermann rows of the Jacobian in the scaled step.
    fn scaled_ackermann_jacobian(
        &self,
        problem: &Problem,
        lin: &FreeLinearization,
    ) -> DMatrix<f64> {
        let n_p = problem.objective().precision_deg().len();
        let ranges = Self::ranges(problem);
        let mut scaled = lin.linearization.jacobian.rows(0, n_p).into_owned();
        for (j, s) in ranges.iter().enumerate() {
            scaled.column_mut(j).scale_mut(*s);
        }
        scaled
    }

    /// The Gauss–Newton model `m(d)` of the whole `F` (eqs. 12–14 linearized) at the step `d`.
    fn model_value(problem: &Problem, lin: &FreeLinearization, d: &DVector<f64>) -> f64 {
        let n_p = problem.objective().precision_deg().len();
        let l = &lin.linearization;
        let ackermann = l.residuals.rows(0, n_p) + l.jacobian.rows(0, n_p) * d;
        let constraints = &l.constraints + &l.constraint_jacobian * d;
        let penalty: f64 = constraints.iter().map(|c| c.max(0.0).powi(2)).sum();
        ackermann.norm_squared() + problem.objective().kappa() * penalty
    }

    /// The trust-region loop shared by both objectives, from `z` with `F = value`, merit `merit`
    /// and the linearization state `state` there. `step(z, state, radius, merit)` solves the QP
    /// and returns the scaled step with its predicted reduction of the merit (`None` when clarabel
    /// fails); `merit_of(trial, F)` is the merit of a trial point; `linearize` makes the state at
    /// an accepted point (counting its evaluations).
    #[allow(clippy::too_many_arguments)]
    fn trust_region<S>(
        &self,
        evaluator: &mut Evaluator<'_>,
        mut z: Vec<f64>,
        mut value: f64,
        mut merit: f64,
        mut state: S,
        step: impl Fn(&[f64], &S, f64, f64) -> Option<(Vec<f64>, f64)>,
        merit_of: impl Fn(&[f64], f64) -> f64,
        linearize: impl Fn(&mut Evaluator<'_>, &[f64]) -> S,
    ) -> (Refinement, Option<S>) {
        let problem = evaluator.problem();
        let ranges = Self::ranges(problem);
        let settings = &self.settings;
        let mut radius = settings.initial_radius;
        let mut steps = 0;
        let mut converged = false;
        let mut current = Some(state);
        while !evaluator.exhausted() {
            let Some(at) = current.as_ref() else {
                // A step was accepted: linearize there.
                state = linearize(evaluator, &z);
                current = Some(state);
                continue;
            };
            steps += 1;
            let outcome = step(&z, at, radius, merit);
            let mut accepted = false;
            if let Some((u, predicted)) = outcome {
                let step_norm = u.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
                let on_boundary = step_norm >= 0.99 * radius;
                if predicted <= settings.tolerance * merit.abs().max(f64::MIN_POSITIVE) {
                    if !on_boundary {
                        // The model is stationary inside the region.
                        converged = true;
                        break;
                    }
                    radius *= settings.shrink;
                } else {
                    let trial = problem.clamp(
                        &z.iter()
                            .zip(u.iter().zip(&ranges))
                            .map(|(z, (u, s))| z + u * s)
                            .collect::<Vec<_>>(),
                    );
                    let trial_value = evaluator.value(&trial);
                    let trial_merit = merit_of(&trial, trial_value);
                    let ratio = (merit - trial_merit) / predicted;
                    if ratio >= settings.accept_ratio && trial_merit < merit {
                        if ratio > settings.good_ratio && on_boundary {
                            radius = (radius * settings.grow).min(settings.max_radius);
                        } else if ratio < settings.poor_ratio {
                            radius *= settings.shrink;
                        }
                        z = trial;
                        value = trial_value;
                        merit = trial_merit;
                        accepted = true;
                    } else {
                        radius *= settings.shrink;
                    }
                }
            } else {
                // clarabel did not solve the QP: a smaller region is a better-conditioned QP.
                radius *= settings.shrink;
            }
            if radius < settings.min_radius {
                converged = true;
                if accepted {
                    current = None;
                }
                break;
            }
            if accepted {
                current = None;
            }
        }
        let refinement = Refinement {
            z,
            value,
            merit,
            steps,
            converged,
            lin: None,
        };
        (refinement, current)
    }

    /// One least-squares local run from `z` (in bounds).
    fn least_squares_run(&self, evaluator: &mut Evaluator<'_>, z: Vec<f64>) -> Refinement {
        let problem = evaluator.problem();
        let lin = evaluator.linearize(&z);
        let value = lin.objective;
        let (mut refinement, lin) = self.trust_region(
            evaluator,
            z,
            value,
            value,
            lin,
            |z, lin, radius, merit| {
                let u = self.least_squares_step(problem, z, lin, radius)?;
                let d = DVector::from_iterator(
                    u.len(),
                    u.iter().zip(Self::ranges(problem)).map(|(u, s)| u * s),
                );
                let predicted = merit - Self::model_value(problem, lin, &d);
                Some((u, predicted))
            },
            |_, value| value,
            |evaluator, z| evaluator.linearize(z),
        );
        refinement.lin = lin;
        refinement
    }

    /// One minimax local run from where a least-squares run ended.
    fn minimax_run(&self, evaluator: &mut Evaluator<'_>, start: Refinement) -> Refinement {
        let problem = evaluator.problem();
        let objective = problem.objective();
        let merit = structural_errors(problem, &start.z).map_or(f64::INFINITY, |e| max_abs(&e));
        if !merit.is_finite() || objective.breakdown(&problem.design(&start.z)).penalty > 0.0 {
            // It does not assemble: the structural error means nothing.
            return Refinement {
                merit: f64::INFINITY,
                ..start
            };
        }
        if evaluator.exhausted() {
            return Refinement { merit, ..start };
        }
        let lin = match start.lin {
            Some(lin) => lin,
            None => evaluator.linearize(&start.z),
        };
        let model = angle_model(problem, &start.z, &lin);
        let (mut refinement, state) = self.trust_region(
            evaluator,
            start.z,
            start.value,
            merit,
            (lin, model),
            |z, (lin, (eps, slopes)), radius, merit| {
                let u = self.minimax_step(problem, z, lin, eps, slopes, radius, merit)?;
                let n = u.len();
                let predicted_max = (0..eps.len())
                    .map(|k| (eps[k] + (0..n).map(|j| slopes[(k, j)] * u[j]).sum::<f64>()).abs())
                    .fold(0.0_f64, f64::max);
                Some((u, merit - predicted_max))
            },
            |trial, _| {
                if objective.breakdown(&problem.design(trial)).penalty > 0.0 {
                    f64::INFINITY
                } else {
                    structural_errors(problem, trial).map_or(f64::INFINITY, |e| max_abs(&e))
                }
            },
            |evaluator, z| {
                let lin = evaluator.linearize(z);
                let model = angle_model(problem, z, &lin);
                (lin, model)
            },
        );
        refinement.steps += start.steps;
        refinement.lin = state.map(|(lin, _)| lin);
        refinement
    }

    /// The minimax step `u` (scaled) at `z`, or `None` when the QP fails.
    #[allow(clippy::too_many_arguments)]
    fn minimax_step(
        &self,
        problem: &Problem,
        z: &[f64],
        lin: &FreeLinearization,
        eps: &[f64],
        slopes: &DMatrix<f64>,
        radius: f64,
        merit: f64,
    ) -> Option<Vec<f64>> {
        let n = z.len();
        let data = self.step_data(problem, z, lin, radius);
        // v = (u, t, sigma).
        let nv = n + 2;
        let mut p = DMatrix::zeros(nv, nv);
        for i in 0..n {
            p[(i, i)] = self.settings.regularization;
        }
        // t is priced at 1/M(z), so that the objective is of order one.
        let mut q = vec![0.0; nv];
        q[n] = 1.0 / merit.max(f64::MIN_POSITIVE);
        q[n + 1] = self.settings.slack_penalty;
        let mut extra = Vec::with_capacity(2 * eps.len());
        for k in 0..eps.len() {
            // eps_k + E_k S u <= t and -(eps_k + E_k S u) <= t.
            let mut plus = vec![0.0; nv];
            let mut minus = vec![0.0; nv];
            for j in 0..n {
                plus[j] = slopes[(k, j)];
                minus[j] = -slopes[(k, j)];
            }
            plus[n] = -1.0;
            minus[n] = -1.0;
            extra.push((plus, -eps[k]));
            extra.push((minus, eps[k]));
        }
        let v = self.solve_qp(&data, &p, &q, &extra)?;
        Some(v[..n].to_vec())
    }

    /// One local run from `start` (clamped into the bounds): least squares to convergence, then,
    /// in `minimax` mode and if it assembles, minimax. Stops early when the budget is spent.
    pub fn refine(&self, evaluator: &mut Evaluator<'_>, start: &[f64]) -> Refinement {
        let start = evaluator.problem().clamp(start);
        let local = self.least_squares_run(evaluator, start);
        match self.settings.objective {
            SqpObjective::LeastSquares => local,
            SqpObjective::Minimax => self.minimax_run(evaluator, local),
        }
    }
}

/// `eps_k = delta_oA,k - delta_o,k` (eq. 31, degrees) at the precision points, or `None` when some
/// triangle does not close there (the angle would mean nothing).
fn structural_errors(problem: &Problem, z: &[f64]) -> Option<Vec<f64>> {
    let objective: &Objective = problem.objective();
    let vehicle = objective.vehicle();
    let x = problem.design(z);
    let linkage = Linkage::new(vehicle, &x, objective.configuration());
    objective
        .precision_deg()
        .iter()
        .map(|&inner| {
            let (s, c) = inner.to_radians().sin_cos();
            let pose = linkage.pose(s, c);
            pose.closes()
                .then(|| precision_error(vehicle, inner, linkage.outer_deg(&pose)).0)
        })
        .collect()
}

fn max_abs(values: &[f64]) -> f64 {
    values.iter().fold(0.0_f64, |m, v| m.max(v.abs()))
}

/// `eps_k` (degrees; the pose's angle even where a triangle does not close) and the rows
/// `E_k S` of the linearized structural error in the scaled step: `E_k = -(180/pi) J_f,k /
/// (d f_k / d delta_o,k)` (eqs. 2 and 31).
/// The structural error at a precision point (degrees) and its derivative with respect to
/// `delta_o`, in the wheels of that turn as the metrics measure it (SPEC §3): for a left turn
/// (`delta_i >= 0`) `eps = delta_oA(delta_i) - delta_o` (eq. 31), so `d eps / d delta_o = -1`; for
/// a right-turn point (`delta_i < 0`) the right wheel is inner and the left wheel outer, so
/// `eps = A(-delta_o) + delta_i` with `A` the Ackermann outer angle of eq. 30, and
/// `d eps / d delta_o = -A'(-delta_o)`, `A'(t) = 1 / (sin^2 t + ((w/l) sin t + cos t)^2)`.
fn precision_error(vehicle: &Vehicle, inner_deg: f64, outer_deg: f64) -> (f64, f64) {
    if inner_deg >= 0.0 {
        let ackermann = vehicle
            .ackermann_outer_rad(inner_deg.to_radians())
            .to_degrees();
        (wrap_deg(ackermann - outer_deg), -1.0)
    } else {
        let right_inner = (-outer_deg).to_radians();
        let ackermann = vehicle.ackermann_outer_rad(right_inner).to_degrees();
        let (s, c) = right_inner.sin_cos();
        let k = vehicle.track_ratio();
        let slope = 1.0 / (s * s + (k * s + c) * (k * s + c));
        (wrap_deg(ackermann + inner_deg), -slope)
    }
}

fn angle_model(problem: &Problem, z: &[f64], lin: &FreeLinearization) -> (Vec<f64>, DMatrix<f64>) {
    let objective = problem.objective();
    let vehicle = objective.vehicle();
    let ratio = vehicle.track_ratio();
    let x = problem.design(z);
    let linkage = Linkage::new(vehicle, &x, objective.configuration());
    let ranges = Sqp::ranges(problem);
    let n = z.len();
    let precision = objective.precision_deg();
    let mut eps = Vec::with_capacity(precision.len());
    let mut slopes = DMatrix::zeros(precision.len(), n);
    for (k, &inner_deg) in precision.iter().enumerate() {
        let inner = inner_deg.to_radians();
        let (s, c) = inner.sin_cos();
        let pose = linkage.pose(s, c);
        let outer_deg = linkage.outer_deg(&pose);
        let outer = outer_deg.to_radians();
        let (error, derror_douter) = precision_error(vehicle, inner_deg, outer_deg);
        eps.push(error);
        // d f / d delta_o of eq. 2.
        let slope = -(inner - outer).cos() - ratio * s * outer.cos();
        let slope = if slope.abs() < MIN_ANGLE_SLOPE {
            MIN_ANGLE_SLOPE.copysign(slope)
        } else {
            slope
        };
        for j in 0..n {
            let dangle = lin.linearization.jacobian[(k, j)] / slope;
            slopes[(k, j)] = derror_douter * dangle.to_degrees() * ranges[j];
        }
    }
    (eps, slopes)
}

/// Adds a local optimum to the candidates (sorted by merit, distinct).
fn add_candidate(candidates: &mut Vec<(f64, Vec<f64>)>, ranges: &[f64], merit: f64, z: &[f64]) {
    if !merit.is_finite() {
        return;
    }
    let close = |other: &[f64]| {
        other
            .iter()
            .zip(z)
            .zip(ranges)
            .all(|((a, b), s)| (a - b).abs() <= DISTINCT * s.max(f64::MIN_POSITIVE))
    };
    if let Some(i) = candidates.iter().position(|(_, other)| close(other)) {
        if merit < candidates[i].0 {
            candidates.remove(i);
        } else {
            return;
        }
    }
    let at = candidates.partition_point(|(m, _)| *m <= merit);
    candidates.insert(at, (merit, z.to_vec()));
    candidates.truncate(MAX_CANDIDATES);
}

impl Solver for Sqp {
    fn solve(
        &self,
        evaluator: &mut Evaluator<'_>,
        rng: &mut ChaCha8Rng,
        starts: &[Vec<f64>],
    ) -> SolverOutput {
        let problem = evaluator.problem();
        if problem.dimension() == 0 {
            // Nothing to move: one evaluation of the only point (a linearization would be free,
            // and multistart would never spend the budget).
            if !evaluator.exhausted() {
                evaluator.value(&[]);
            }
            return SolverOutput {
                stop: StopReason::Converged,
                candidates: vec![Vec::new()],
            };
        }
        let ranges = Self::ranges(problem);
        let mut given = starts.iter().take(self.settings.starts);
        let mut candidates: Vec<(f64, Vec<f64>)> = Vec::new();
        // Minimax: the best by max error, with its F, stated to the evaluator as the result.
        let mut minimax_best: Option<(f64, f64, Vec<f64>)> = None;
        while !evaluator.exhausted() {
            let start = match given.next() {
                Some(z) => problem.clamp(z),
                None => problem.random_point(rng),
            };
            let local = self.refine(evaluator, &start);
            add_candidate(&mut candidates, &ranges, local.merit, &local.z);
            if self.settings.objective == SqpObjective::Minimax
                && local.merit.is_finite()
                && minimax_best
                    .as_ref()
                    .is_none_or(|(merit, _, _)| local.merit < *merit)
            {
                evaluator.prefer(local.value, &local.z);
                minimax_best = Some((local.merit, local.value, local.z));
            }
        }
        let mut candidates: Vec<Vec<f64>> = candidates.into_iter().map(|(_, z)| z).collect();
        if candidates.is_empty()
            && let Some((_, best)) = evaluator.best()
        {
            candidates.push(best.to_vec());
        }
        SolverOutput {
            stop: StopReason::Budget,
            candidates,
        }
    }
}
