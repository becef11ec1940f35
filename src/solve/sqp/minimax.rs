//! The minimax objective of docs/objective.md#minimax-over-the-dense-sweep by an exchange method: the largest structural error `|eps|`
//! (eq. 31) over the dense sweep, among designs that assemble and meet the constraints at every
//! sweep point.
//!
//! # The objective and the merit
//!
//! At a point `z` the dense sweep ([`crate::model::sweep_error`]) gives the errors `eps_j(z)` at
//! the `m` sweep points (both turns when `turns = "both"`), `M(z) = max_j |eps_j(z)|` (the metric
//! the run reports), and `P_s(z)`, the penalty of eq. 13 at the sweep points and at the precision
//! points (zero exactly when the linkage assembles and meets the objective's constraints, the
//! transmission floor among them, at every sweep point and every precision point, where docs/model.md#transmission-joints
//! states the floor; a right turn that locks before its last precision point violates an
//! assembly constraint there). `F` and `P` at the precision points come from one evaluation.
//! Steps are accepted on the exact-penalty merit
//!
//! ```text
//! Phi(z) = M(z) + rho_v sqrt(P_s(z))
//! ```
//!
//! so a start that violates a constraint slightly (a least-squares optimum a hair outside the
//! transmission floor) is restored by the steps, never rejected; once feasible, `Phi = M`.
//!
//! # The step (the exchange)
//!
//! The active set `A` at `z` is every local maximum of `|eps_j|` along each turn's sweep (ends
//! included) with `|eps_j| >= (1 - delta) M(z)`, together with its two sweep neighbours (so that
//! an extremum that moves by one sweep point is still modelled). With the exact gradients
//! `E_j = d eps_j / dz` of the dense sweep and its constraint rows `c_i + C_i d <= tau_i` at every
//! sweep point and precision point (normalized and targeted as in least squares, with the same elastic slack
//! `sigma`; `qp.rs`), each step solves the epigraph QP
//!
//! ```text
//! minimize_{u, t, sigma}  t / M(z) + 1/2 u' (B + mu I) u + rho_s sigma
//! subject to              -t <= eps_j + E_j S u <= t                 (j in A)
//!                         the bounds, trust region and constraint rows of least squares
//! ```
//!
//! `B` is a quasi-Newton model of the Lagrangian's Hessian `sum_j w_j d^2 eps_j / du^2` (scaled
//! variables), with `w_j` the QP's multiplier of `eps_j + E_j S u <= t` less that of
//! `-(eps_j + E_j S u) <= t` (clarabel's duals; they sum to `1 / M` in magnitude): zero at the
//! start of a local run (the step is then the linear exchange's), updated after each accepted step
//! by Powell's damped BFGS with `s` the scaled step and `y = sum_j w_j (E_j(z + S s) - E_j(z)) S`
//! (Nocedal & Wright 2006, Procedure 18.2), so it stays positive definite. Without it a minimax
//! optimum with fewer than `n_free + 1` active extrema (a valley of `M`, where curvature and not
//! the active set fixes the answer) is approached linearly: the committed paper (-1, 1, -1) run
//! spent its whole share at a region of 3.9e-4 on the valley's floor.
//!
//! Its model of the merit is `Phi_m(u) = max_{j in A} |eps_j + E_j S u| + rho_v
//! sqrt(sum_i max(0, c_i + C_i S u)^2) + 1/2 M(z) u' B u` over every sweep constraint row. A trial
//! point is evaluated on the whole dense sweep and accepted on the ratio of the merit's actual
//! reduction `Phi(z) - Phi(z + S u)` to the predicted `Phi(z) - Phi_m(u)`, with the trust-region
//! rules of least squares. A trial that gains less than `good_ratio` of its prediction is first
//! corrected to second order (Fletcher 1987, sec. 14.4): each active error's model is moved by
//! what the trial showed its linearization missed, `r_j = eps_j(z + S u) - (eps_j + E_j S u)`,
//! and so is each constraint row that bounds the step (the QP's working set at `u`), `r_i =
//! c_i(z + S u) - (c_i + C_i S u)` (the trial's rows at its own constraint angles, which a
//! right-turn sample moves with the design as its linearized row does), the QP solved again at `z` and that trial (one more dense sweep) taken instead when its
//! merit is lower, judged against the first prediction. The active errors bend apart along a
//! valley, so a step that equalizes their linear models overshoots some of them; the correction
//! equalizes them to second order and lets the region grow. Along an active constraint (a
//! transmission floor, the rod's reach) a step that follows the row's tangent leaves it at
//! second order, by some 1e-6, which the merit's `rho_v sqrt(P_s)` prices at 1e-3 deg, the
//! step's whole gain: without the rows' correction the aligned six-bar (1, -1, -1) under the
//! 35 deg floor crawled 1e-3 deg per linearization and ended uncertified in 27 of 30 seeds of
//! the committed `mechanisms-aligned` (the GA's chain). After an accepted step the sweep is linearized
//! there and the active set rebuilt from its sweep, so extrema that appear enter and points that
//! stopped being extrema leave. A start whose least-squares run ends where an exchange already
//! began is not exchanged again.
//!
//! # The certificate
//!
//! At each point where a QP is solved, `gap = M(z) - max_{j in A} |eps_j + E_j S u|` (degrees):
//! how much the linearized problem still promised there (negative where the QP gave up error to
//! meet its linearized constraints; a result is certified when `|gap| <= 1e-4` deg,
//! [`crate::solve::gap_certifies`]). A local run ends when the predicted
//! reduction is below `tolerance Phi(z)` with the step inside the region (stationary; then the gap
//! is about zero), or when the region falls below `min_radius`. The result's gap and its number of
//! active extrema (local maxima within [`ACTIVE_EXTREMUM_TOLERANCE`] of `M`; about `n_free + 1`
//! of alternating sign at a healthy optimum) are stated to the [`Evaluator`] with the result.
//!
//! # The chain rule and the costs
//!
//! Every start handed in is assessed on the dense sweep first, so the preferred design is never
//! worse by this objective than the best start (a chain hands a minimax stage every earlier
//! stage's result: `chain.rs`). Starts are assessed even when the budget is spent (a chain's
//! earlier results must be judged), so the stage may overshoot by `1 + ceil(m / n)` evaluations
//! per start. Then each start (up to `starts`, then random points) is refined by least squares and
//! by the exchange. Costs, all through the [`Evaluator`]: a trial (or a corrected trial) is `F`
//! (one evaluation) and a dense sweep (`ceil(m / n)`); a correction's constraint rows at the
//! trial, when a row bounds the step, as many again; a linearization of the sweep `n_free (ceil(m / n) + 1)` (the
//! sweep's rows and the precision points').
//!
//! The sweep is the metrics' grid, so the objective is exactly the reported `max_err_deg` (and
//! `max_err_right_deg`); extrema are not polished between grid points, since docs/solvers.md defines the
//! objective on the `sweep_points` grid.

use nalgebra::{DMatrix, DVector};
use rand_chacha::ChaCha8Rng;

use super::lagrangian::{Moved, quadratic_form};
use super::robust::{Robust, RobustRows};
use super::trust_region::trial_point;
use super::{Sqp, SqpObjective, add_candidate};
use crate::model::sweep_error::{DenseSweep, SweepLinearization, Turn, constraint_angles_deg};
use crate::solve::{
    ACTIVE_EXTREMUM_TOLERANCE, Certificate, Evaluator, FreeLinearization, Problem, SolverOutput,
    StopReason,
};

/// A point of a minimax run: the free variables, `F` and the dense sweep there.
#[derive(Debug, Clone)]
struct Assessed {
    z: Vec<f64>,
    value: f64,
    sweep: DenseSweep,
    /// `P` at the sweep points and at the precision points.
    penalty: f64,
    /// `M(z) - model max` of the last QP solved here (NaN when none was).
    gap: f64,
    /// The robust criterion's model at `z` (`robust_minimax` only).
    robust: Option<Robust>,
}

impl Assessed {
    /// Evaluates `F`, the dense sweep and (`robust_minimax`) the first-order model at `z`
    /// (counted).
    fn at(evaluator: &mut Evaluator<'_>, z: Vec<f64>, robust: bool) -> Assessed {
        let breakdown = evaluator.breakdown(&z);
        let sweep = evaluator.dense_sweep(&z);
        let robust = robust.then(|| Robust::at(evaluator, &z));
        Assessed {
            z,
            value: breakdown.objective,
            penalty: sweep.penalty + breakdown.penalty,
            sweep,
            gap: f64::NAN,
            robust,
        }
    }

    /// What the exchange minimizes at this point: `M(z)`, or the robust criterion's maximum.
    fn criterion(&self) -> f64 {
        match &self.robust {
            None => self.sweep.max_abs_deg,
            Some(r) => r.max,
        }
    }

    /// The criterion's value at each sample, with the sample's turn.
    fn samples(&self) -> (Vec<f64>, Vec<Turn>) {
        match &self.robust {
            None => self
                .sweep
                .samples
                .iter()
                .map(|s| (s.error_deg.abs(), s.turn))
                .unzip(),
            Some(r) => (r.worst.clone(), r.turns()),
        }
    }

    /// True when the design meets every constraint at every sweep and precision point.
    fn feasible(&self) -> bool {
        self.penalty == 0.0 && self.sweep.max_abs_deg.is_finite() && self.criterion().is_finite()
    }

    /// The certificate of this point.
    fn certificate(&self) -> Certificate {
        Certificate {
            gap_deg: self.gap,
            active_extrema: active_extrema(self, ACTIVE_EXTREMUM_TOLERANCE).len(),
        }
    }
}

/// The sample indices of the local maxima of the criterion (`|eps|` for minimax) along each
/// turn's sweep within `band` of its maximum (ends count as local maxima against their one
/// neighbour).
fn active_extrema(point: &Assessed, band: f64) -> Vec<usize> {
    let (v, turn) = point.samples();
    extrema_of(&v, &turn, (1.0 - band) * point.criterion())
}

/// [`active_extrema`] of the sample values `v` and their turns, above `floor`.
fn extrema_of(v: &[f64], turn: &[Turn], floor: f64) -> Vec<usize> {
    let same_turn = |a: usize, b: usize| turn[a] == turn[b];
    (0..v.len())
        .filter(|&j| {
            let e = v[j];
            let below = j == 0 || !same_turn(j - 1, j) || v[j - 1] <= e;
            let above = j + 1 == v.len() || !same_turn(j + 1, j) || v[j + 1] < e;
            e >= floor && below && above
        })
        .collect()
}

/// The active set of the step: the extrema above the band with their neighbours in the same turn.
fn active_set(point: &Assessed, band: f64) -> Vec<usize> {
    let (v, turn) = point.samples();
    let mut set: Vec<usize> = Vec::new();
    for j in extrema_of(&v, &turn, (1.0 - band) * point.criterion()) {
        for k in [j.wrapping_sub(1), j, j + 1] {
            if k < v.len() && turn[k] == turn[j] && !set.contains(&k) {
                set.push(k);
            }
        }
    }
    set.sort_unstable();
    set
}

/// A solved exchange QP: the scaled step, the linear model's maximum over the active set, the
/// model merit (with the curvature term), the constraint rows binding at the step and the
/// Lagrangian weights of the active error rows.
struct ExchangeStep {
    u: Vec<f64>,
    model_max: f64,
    model_merit: f64,
    binding: Vec<usize>,
    weights: Vec<(usize, f64)>,
}

/// The second-order terms of one exchange QP: the Lagrangian's Hessian model `B` (scaled
/// variables; zero for the linear exchange), the second-order correction `r_j` of the active
/// errors, in the order of [`active_set`], and `r_i` of the constraint rows, in their order (both
/// empty for a first trial), all from the module docs.
#[derive(Clone, Copy)]
struct SecondOrder<'a> {
    hessian: &'a DMatrix<f64>,
    correction: &'a [f64],
    constraint_correction: &'a [f64],
}

impl<'a> SecondOrder<'a> {
    /// The terms of a first trial: the curvature model alone.
    fn first(hessian: &'a DMatrix<f64>) -> SecondOrder<'a> {
        SecondOrder {
            hessian,
            correction: &[],
            constraint_correction: &[],
        }
    }
}

/// The linear model `eps_j + E_j S u` of sample `j`'s error after the scaled step `u`.
fn linear_error(point: &Assessed, state: &State, j: usize, u: &[f64]) -> f64 {
    let row = state.scaled_errors.row(j);
    point.sweep.samples[j].error_deg + (0..u.len()).map(|i| row[i] * u[i]).sum::<f64>()
}

/// The constraint rows' linear model `c + C S u` after the scaled step `u` (`ranges` the
/// diagonal of `S`), in the units of `c`.
fn model_rows(state: &State, u: &[f64], ranges: &[f64]) -> DVector<f64> {
    let l = &state.constraints.linearization;
    let d = DVector::from_iterator(u.len(), u.iter().zip(ranges).map(|(u, s)| u * s));
    &l.constraints + &l.constraint_jacobian * d
}

/// The linearization state of a point: the sweep's error rows in the scaled step and its
/// constraint rows as least squares reads them.
struct State {
    /// `E_j S`, one row per sample.
    scaled_errors: DMatrix<f64>,
    /// The sweep's constraints and their Jacobian (free columns), in the form `qp.rs` takes.
    constraints: FreeLinearization,
    /// The problem whose precision points are the sweep's constraint angles (what `step_data`
    /// reads the rows' normalization from), built once per point rather than once per QP.
    sweep_problem: Problem,
    /// The robust criterion's rows (`robust_minimax` only).
    robust: Option<RobustRows>,
}

impl Sqp {
    /// The merit `Phi` of a point (see the module docs).
    fn minimax_merit(&self, point: &Assessed) -> f64 {
        if !point.sweep.max_abs_deg.is_finite() || !point.criterion().is_finite() {
            return f64::INFINITY;
        }
        point.criterion() + self.settings.violation_price * point.penalty.sqrt()
    }

    /// The sweep linearized at `point` (counted).
    fn minimax_state(&self, evaluator: &mut Evaluator<'_>, point: &Assessed) -> State {
        let problem = evaluator.problem();
        let SweepLinearization {
            mut error_gradients,
            linearization,
        } = evaluator.linearize_sweep(&point.z, &point.sweep);
        for (j, s) in Self::ranges(problem).iter().enumerate() {
            error_gradients.column_mut(j).scale_mut(*s);
        }
        let angles = constraint_angles_deg(problem.objective(), &point.sweep);
        let ranges = Self::ranges(problem);
        let robust = point
            .robust
            .as_ref()
            .map(|r| r.linearize(evaluator, &point.z, &ranges));
        State {
            robust,
            scaled_errors: error_gradients,
            constraints: FreeLinearization {
                objective: point.value,
                linearization,
            },
            sweep_problem: problem.with_objective(problem.objective().at_angles(&angles)),
        }
    }

    /// The step at `point` within `radius`: the scaled step, the model max over the active set,
    /// the model merit and the constraint rows that bind at the step, or `None` when clarabel
    /// does not solve the QP. `binding` are the rows that bound the run's previous QP (its
    /// working set starts from them, as in least squares: `least_squares.rs`, "The QP's working
    /// set").
    fn exchange_step(
        &self,
        problem: &Problem,
        point: &Assessed,
        state: &State,
        radius: f64,
        binding: &[usize],
        SecondOrder {
            hessian,
            correction,
            constraint_correction,
        }: SecondOrder<'_>,
    ) -> Option<ExchangeStep> {
        let n = point.z.len();
        let mut data = self.step_data(&state.sweep_problem, &point.z, &state.constraints, radius);
        data.shift(constraint_correction);
        let active = active_set(point, self.settings.exchange_band);
        // v = (u, t, sigma), and for the robust criterion (u, t, s, sigma) with the auxiliary
        // variables s of its absolute values (`robust.rs`).
        let auxiliary = state.robust.as_ref().map_or(0, |r| r.auxiliary(&active));
        let nv = n + 2 + auxiliary;
        let mut p = DMatrix::zeros(nv, nv);
        p.view_mut((0, 0), (n, n)).copy_from(hessian);
        for i in 0..n {
            p[(i, i)] += self.settings.regularization;
        }
        let mut q = vec![0.0; nv];
        q[n] = 1.0 / point.criterion().max(f64::MIN_POSITIVE);
        q[nv - 1] = self.settings.slack_penalty;
        let extra = match &state.robust {
            Some(rows) => rows.epigraph(&active, n, nv),
            None => {
                let mut extra = Vec::with_capacity(2 * active.len());
                for (k, &j) in active.iter().enumerate() {
                    // eps_j + E_j S u <= t and -(eps_j + E_j S u) <= t (eps_j moved by the
                    // second-order correction r_j, when one is given).
                    let r = correction.get(k).copied().unwrap_or(0.0);
                    let eps = point.sweep.samples[j].error_deg + r;
                    let mut plus = vec![0.0; nv];
                    let mut minus = vec![0.0; nv];
                    for i in 0..n {
                        plus[i] = state.scaled_errors[(j, i)];
                        minus[i] = -state.scaled_errors[(j, i)];
                    }
                    plus[n] = -1.0;
                    minus[n] = -1.0;
                    extra.push((plus, -eps));
                    extra.push((minus, eps));
                }
                extra
            }
        };
        let solution = self.solve_qp(&data, &p, &q, &extra, binding, false)?;
        let v = solution.v;
        let u = v[..n].to_vec();
        let model_max = match &state.robust {
            Some(rows) => rows.model_max(&active, &u),
            None => active
                .iter()
                .map(|&j| linear_error(point, state, j, &u).abs())
                .fold(0.0_f64, f64::max),
        };
        // The constraints' model violation in the units of P (unnormalized), over every row.
        let model_constraints = model_rows(state, &u, &Self::ranges(problem));
        let shifted = |i: usize| constraint_correction.get(i).copied().unwrap_or(0.0);
        let violation: f64 = model_constraints
            .iter()
            .enumerate()
            .map(|(i, c)| (c + shifted(i)).max(0.0).powi(2))
            .sum::<f64>()
            .sqrt();
        // The curvature term of the QP's objective in degrees (the objective is `t / M`).
        let curvature = 0.5 * quadratic_form(hessian, &u) * point.criterion();
        // The Lagrangian's weight of each error row: the multiplier of `eps_j + E_j S u <= t`
        // less that of `-(eps_j + E_j S u) <= t` (the robust criterion's rows are not these).
        let weights = match &state.robust {
            Some(_) => Vec::new(),
            None => active
                .iter()
                .enumerate()
                .map(|(k, &j)| {
                    (
                        j,
                        solution.extra_duals[2 * k] - solution.extra_duals[2 * k + 1],
                    )
                })
                .collect(),
        };
        Some(ExchangeStep {
            u,
            model_max,
            model_merit: model_max + self.settings.violation_price * violation + curvature,
            binding: solution.binding,
            weights,
        })
    }

    /// The second-order correction of a step `u` whose trial fell short of its model (Fletcher,
    /// Practical Methods of Optimization, 2nd ed., sec. 14.4): each active error's model is moved
    /// by what the trial showed its linearization missed, `r_j = eps_j(z + S u) - eps_j(z) - E_j
    /// S u`, each row's that bounds the step likewise, and the QP solved again at `z`; the corrected trial (counted) is then judged
    /// against the first step's prediction. The active errors' curvatures differ in sign along a
    /// valley of the max, so a linear model that equalizes them overshoots some: without the
    /// correction the region stays where that miss is a third of the step's gain, and the run
    /// crawls (on the paper's (-1, 1, -1), 4.7e-3 cm of `a` per linearization).
    #[allow(clippy::too_many_arguments)]
    fn corrected_trial(
        &self,
        evaluator: &mut Evaluator<'_>,
        problem: &Problem,
        point: &Assessed,
        state: &State,
        radius: f64,
        hessian: &DMatrix<f64>,
        (u, binding): (&[f64], &[usize]),
        trial: &Assessed,
    ) -> Option<Assessed> {
        let correction: Vec<f64> = active_set(point, self.settings.exchange_band)
            .into_iter()
            .map(|j| trial.sweep.samples[j].error_deg - linear_error(point, state, j, u))
            .collect();
        let ranges = Self::ranges(problem);
        // The rows that bound the step (the QP's working set at `u`) are corrected; the others
        // may move freely and need none, so a step that no row bounds costs no rows.
        let constraint_correction: Vec<f64> = if binding.is_empty() {
            Vec::new()
        } else {
            // The trial's rows at its own constraint angles: a right-turn sample holds the right
            // wheel, so its left-wheel angle moves with the design, as its linearized row does.
            let angles = constraint_angles_deg(problem.objective(), &trial.sweep);
            let at_trial = problem.objective().at_angles(&angles);
            let rows = evaluator.constraints_at(&trial.z, &at_trial);
            let predicted = model_rows(state, u, &ranges);
            if rows.len() != predicted.len() {
                return None;
            }
            let mut correction = vec![0.0; rows.len()];
            for &i in binding {
                correction[i] = rows[i] - predicted[i];
            }
            correction
        };
        if !correction
            .iter()
            .chain(&constraint_correction)
            .all(|r| r.is_finite())
        {
            return None;
        }
        let second = SecondOrder {
            hessian,
            correction: &correction,
            constraint_correction: &constraint_correction,
        };
        let step = self.exchange_step(problem, point, state, radius, &[], second)?;
        let z = trial_point(problem, &point.z, &step.u, &ranges);
        Some(Assessed::at(evaluator, z, false))
    }

    /// The certificate gap at `point` (`M` minus the model maximum of the exchange's QP there,
    /// within `initial_radius`; module docs, "The certificate"), after one linearization of its
    /// sweep (counted; it may overshoot the budget by that much); `NaN` when clarabel fails.
    fn certificate_gap(&self, evaluator: &mut Evaluator<'_>, point: &Assessed) -> f64 {
        let problem = evaluator.problem();
        let state = self.minimax_state(evaluator, point);
        let flat = DMatrix::zeros(point.z.len(), point.z.len());
        self.exchange_step(
            problem,
            point,
            &state,
            self.settings.initial_radius,
            &[],
            SecondOrder::first(&flat),
        )
        .map_or(f64::NAN, |step| point.criterion() - step.model_max)
    }

    /// One exchange run from `start`; returns the best feasible point it met (if any) and where
    /// it ended.
    fn exchange_run(
        &self,
        evaluator: &mut Evaluator<'_>,
        start: Assessed,
    ) -> (Option<Assessed>, Assessed) {
        let problem = evaluator.problem();
        let ranges = Self::ranges(problem);
        let settings = &self.settings;
        let mut point = start;
        let mut merit = self.minimax_merit(&point);
        let mut best = point.feasible().then(|| point.clone());
        if !merit.is_finite() {
            return (best, point);
        }
        let mut radius = settings.initial_radius;
        let mut binding = Vec::new();
        let n = point.z.len();
        let mut hessian = DMatrix::zeros(n, n);
        let mut moved: Option<Moved> = None;
        'outer: while !evaluator.exhausted() {
            let state = self.minimax_state(evaluator, &point);
            if let Some(m) = moved.take() {
                m.update(&mut hessian, &state.scaled_errors);
            }
            while !evaluator.exhausted() {
                let Some(ExchangeStep {
                    u,
                    model_max,
                    model_merit,
                    binding: bound,
                    weights,
                }) = self.exchange_step(
                    problem,
                    &point,
                    &state,
                    radius,
                    &binding,
                    SecondOrder::first(&hessian),
                )
                else {
                    radius *= settings.shrink;
                    if radius < settings.min_radius {
                        break 'outer;
                    }
                    continue;
                };
                binding = bound;
                point.gap = point.criterion() - model_max;
                if let Some(b) = best.as_mut().filter(|b| b.z == point.z) {
                    b.gap = point.gap;
                }
                let predicted = merit - model_merit;
                let step_norm = u.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
                let on_boundary = step_norm >= 0.99 * radius;
                if predicted <= settings.tolerance * merit.max(f64::MIN_POSITIVE) {
                    if !on_boundary {
                        break 'outer;
                    }
                    radius *= settings.shrink;
                } else {
                    let trial_z = trial_point(problem, &point.z, &u, &ranges);
                    let mut trial = Assessed::at(evaluator, trial_z, point.robust.is_some());
                    let mut trial_merit = self.minimax_merit(&trial);
                    let mut ratio = (merit - trial_merit) / predicted;
                    if ratio < settings.good_ratio
                        && !weights.is_empty()
                        && trial.sweep.max_abs_deg.is_finite()
                        && !evaluator.exhausted()
                        && let Some(corrected) = self.corrected_trial(
                            evaluator,
                            problem,
                            &point,
                            &state,
                            radius,
                            &hessian,
                            (&u, &binding),
                            &trial,
                        )
                    {
                        let corrected_merit = self.minimax_merit(&corrected);
                        if corrected_merit < trial_merit {
                            trial = corrected;
                            trial_merit = corrected_merit;
                            ratio = (merit - trial_merit) / predicted;
                        }
                    }
                    let (accepted, next) =
                        settings.judge(ratio, merit, trial_merit, on_boundary, radius);
                    radius = next;
                    if accepted {
                        moved = Some(Moved::new(
                            &point.z,
                            &trial.z,
                            &ranges,
                            weights,
                            &state.scaled_errors,
                        ));
                        if trial.feasible()
                            && best
                                .as_ref()
                                .is_none_or(|b| trial.criterion() < b.criterion())
                        {
                            best = Some(trial.clone());
                        }
                        point = trial;
                        merit = trial_merit;
                        if radius < settings.min_radius {
                            break 'outer;
                        }
                        continue 'outer;
                    }
                }
                if radius < settings.min_radius {
                    break 'outer;
                }
            }
        }
        (best, point)
    }

    /// The minimax solver: assess every start, then least squares and the exchange from each start
    /// (up to `starts`, then random points) until the budget is spent; prefer the best feasible
    /// point met, with its certificate.
    pub(super) fn solve_minimax(
        &self,
        evaluator: &mut Evaluator<'_>,
        rng: &mut ChaCha8Rng,
        starts: &[Vec<f64>],
    ) -> SolverOutput {
        let problem = evaluator.problem();
        let ranges = Self::ranges(problem);
        let robust = self.settings.objective == SqpObjective::RobustMinimax;
        let mut best: Option<Assessed> = None;
        let mut assessed: Vec<Vec<f64>> = Vec::new();
        for start in starts {
            let z = problem.clamp(start);
            if assessed.contains(&z) {
                continue;
            }
            assessed.push(z.clone());
            let point = Assessed::at(evaluator, z, robust);
            if point.feasible() {
                prefer(evaluator, &mut best, point);
            }
        }
        let mut given = assessed.iter().take(self.settings.starts);
        let mut candidates: Vec<(f64, Vec<f64>)> = Vec::new();
        // The points an exchange was resumed from (without least squares first).
        let mut resumed: Vec<Vec<f64>> = Vec::new();
        // The points an exchange began from.
        let mut exchanged: Vec<Vec<f64>> = Vec::new();
        while !evaluator.exhausted() {
            // An uncertified best (an assessed start never refined, or the best of a run that
            // ended elsewhere) is refined by the exchange itself before any further start.
            let resume = best
                .as_ref()
                .filter(|b| !b.certificate().certified() && !resumed.contains(&b.z))
                .cloned();
            let from = if let Some(b) = resume {
                resumed.push(b.z.clone());
                b
            } else {
                let start = match given.next() {
                    Some(z) => z.clone(),
                    None => problem.random_point(rng),
                };
                let local = self.least_squares_run(evaluator, start);
                if evaluator.exhausted() {
                    break;
                }
                Assessed::at(evaluator, local.z, robust)
            };
            if exchanged.contains(&from.z) {
                // A least-squares run that ended where an exchange already began (the chain's
                // least-squares result handed in and refined again) would repeat that exchange.
                continue;
            }
            exchanged.push(from.z.clone());
            let (found, end) = self.exchange_run(evaluator, from);
            if let Some(point) = found {
                add_candidate(&mut candidates, &ranges, point.criterion(), &point.z);
                let gap = if end.z == point.z { end.gap } else { point.gap };
                prefer(evaluator, &mut best, Assessed { gap, ..point });
            }
        }
        if let Some(b) = best.as_mut().filter(|b| b.gap.is_nan()) {
            // The budget ended before a QP was solved at the result: one more linearization
            // states its certificate (what the linearized problem still promises there).
            b.gap = self.certificate_gap(evaluator, b);
            evaluator.certify(b.certificate());
        }
        let mut candidates: Vec<Vec<f64>> = candidates.into_iter().map(|(_, z)| z).collect();
        if let Some(b) = &best {
            candidates.retain(|z| *z != b.z);
            candidates.insert(0, b.z.clone());
        }
        if candidates.is_empty()
            && let Some((_, z)) = evaluator.result()
        {
            candidates.push(z.to_vec());
        }
        SolverOutput {
            stop: StopReason::Budget,
            candidates,
        }
    }
}

/// States `point` as the run's result if it is the first feasible one or beats `best` on the
/// dense-sweep maximum, or is `best` itself with a certificate computed since (an exchange
/// resumed there).
fn prefer(evaluator: &mut Evaluator<'_>, best: &mut Option<Assessed>, point: Assessed) {
    if best.as_ref().is_none_or(|b| {
        point.criterion() < b.criterion() || (point.z == b.z && !point.gap.is_nan())
    }) {
        evaluator.prefer(point.value, &point.z);
        evaluator.certify(point.certificate());
        *best = Some(point);
    }
}
