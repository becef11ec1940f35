//! The QP of one step (docs/solvers.md, the step of the module docs): the bounds of the scaled step `u`
//! (bounds and trust region combined), the normalized, targeted constraint rows with the elastic
//! slack, and any extra rows an objective adds (the minimax epigraph), solved by clarabel.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT::NonnegativeConeT,
};
use nalgebra::DMatrix;

use super::Sqp;
use crate::solve::{FreeLinearization, Problem};

/// The data of one step's QP in the scaled step `u` (`d = S u`), shared by both objectives.
pub(super) struct StepData {
    /// Lower and upper bounds of `u` (bounds and trust region combined).
    pub(super) lower: Vec<f64>,
    pub(super) upper: Vec<f64>,
    /// Normalized constraint rows `C_i S / n_i` and right-hand sides `(tau_i - c_i) / n_i`.
    pub(super) rows: DMatrix<f64>,
    pub(super) rhs: Vec<f64>,
    /// The normalization `n_i` of each row.
    pub(super) norms: Vec<f64>,
}

impl StepData {
    /// Moves each row's model by `r_i` (unnormalized, in the units of `c_i`): the row becomes
    /// `c_i + r_i + C_i S u <= tau_i`, the second-order correction's form (`minimax.rs`).
    pub(super) fn shift(&mut self, correction: &[f64]) {
        for ((rhs, norm), r) in self.rhs.iter_mut().zip(&self.norms).zip(correction) {
            *rhs -= r / norm;
        }
    }

    /// How far the step `u` with slack `sigma` violates constraint row `i`, relative to its
    /// right-hand side `b`: `(C_i u - sigma - b) / (1 + |b|)` (positive when violated; the rows
    /// are dimensionless). Only the first `n` entries of `u` (the step) are read.
    pub(super) fn excess(&self, i: usize, u: &[f64], sigma: f64) -> f64 {
        let lhs: f64 = (0..self.lower.len())
            .map(|j| self.rows[(i, j)] * u[j])
            .sum::<f64>()
            - sigma;
        (lhs - self.rhs[i]) / (1.0 + self.rhs[i].abs())
    }
}

/// A dropped row counts as violated at a generated QP's solution when its left-hand side exceeds
/// the right-hand side `b` by more than this times `1 + |b|` (clarabel's feasibility tolerance,
/// `tol_feas = 1e-8`, is of the same order; the rows are dimensionless).
pub(super) const ROW_TOLERANCE: f64 = 1e-9;

/// At most this many of the most violated rows join the working set per solve (measured: the
/// module docs, "Constraint generation").
const ROWS_ADDED: usize = 10;

/// A row binds at a QP's solution when its left-hand side is within this times `1 + |b|` of the
/// right-hand side `b` (clarabel's gap and feasibility tolerances are 1e-8).
const BINDING_TOLERANCE: f64 = 1e-7;

/// The solution of one step's QP.
pub(super) struct QpSolution {
    /// `v = (u, extra variables..., sigma)`.
    pub(super) v: Vec<f64>,
    /// The constraint rows (indices into [`StepData::rows`]) that bind at `v`: the working set
    /// to start the next QP of the same local run from (its active set changes little from step
    /// to step).
    pub(super) binding: Vec<usize>,
    /// The multipliers (clarabel's duals, `>= 0`) of the extra rows, in their order: what the
    /// exchange's Lagrangian Hessian is updated with (`minimax.rs`).
    pub(super) extra_duals: Vec<f64>,
}

impl Sqp {
    /// Bounds of `u` and the normalized, targeted constraint rows at `z`.
    pub(super) fn step_data(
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
        // The assembly rows come first, point-major (objective.rs), each a squared length less
        // the square of its mechanism's scale link (eq. 15; the six-bar's l1^2 - b^2,
        // l2^2 - d^2, l3^2 - b^2): divided by that square they are relative. The transmission
        // terms after them are dimensionless already.
        let scales = problem.objective().mechanism().row_scales();
        let assembly = scales.len() * problem.objective().precision_deg().len();
        let m = constraints.len();
        let mut rows = DMatrix::zeros(m, n);
        let mut rhs = vec![0.0; m];
        let mut norms = vec![1.0; m];
        for i in 0..m {
            let norm = if i < assembly {
                let length = x[scales[i % scales.len()]];
                (length * length).max(1e-12)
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
            norms[i] = norm;
        }
        StepData {
            lower,
            upper,
            rows,
            rhs,
            norms,
        }
    }

    /// The constraint rows that some step inside the box can violate (a row that none can is
    /// redundant: leaving it out changes nothing but the size of the QP; most rows once the
    /// region is small).
    pub(super) fn rows_that_can_bind(data: &StepData) -> Vec<usize> {
        let n = data.lower.len();
        (0..data.rows.nrows())
            .filter(|&i| {
                let worst: f64 = (0..n)
                    .map(|j| {
                        let a = data.rows[(i, j)];
                        (a * data.lower[j]).max(a * data.upper[j])
                    })
                    .sum();
                worst > data.rhs[i]
            })
            .collect()
    }

    /// Solves `min 1/2 v' P v + q' v` subject to the bound rows on `u`, `extra` rows
    /// `E v <= e` and the constraint rows with the slack, where `v = (u, extra variables..., sigma)`
    /// with `sigma` the last variable. Returns `v` with the rows that bind there, or `None` when
    /// clarabel does not solve it.
    ///
    /// By constraint generation (module docs, "Constraint generation"): clarabel solves the QP
    /// with a working set of the constraint rows only, starting from the first [`ROWS_ADDED`] of
    /// `initial` (rows the caller expects to bind, the likeliest first) or, when that is
    /// empty, the [`ROWS_ADDED`] rows `u = 0` violates most; after each solve the (at most
    /// [`ROWS_ADDED`]) rows violated most at its solution, by more than [`ROW_TOLERANCE`], join
    /// the set for another solve, until none is. With `every_row`, one QP with every row that
    /// can bind (the reference the generated QP is tested against).
    pub(super) fn solve_qp(
        &self,
        data: &StepData,
        p_upper: &DMatrix<f64>,
        q: &[f64],
        extra: &[(Vec<f64>, f64)],
        initial: &[usize],
        every_row: bool,
    ) -> Option<QpSolution> {
        let sigma = q.len() - 1;
        let candidates = Self::rows_that_can_bind(data);
        let violation = |i: usize, v: &[f64]| data.excess(i, v, v[sigma]);
        let solution = |(v, extra_duals): (Vec<f64>, Vec<f64>), set: &[usize]| {
            let binding = set
                .iter()
                .copied()
                .filter(|&i| violation(i, &v) >= -BINDING_TOLERANCE)
                .collect();
            QpSolution {
                v,
                binding,
                extra_duals,
            }
        };
        if every_row {
            let solved = self.solve_with_rows(data, p_upper, q, extra, &candidates)?;
            return Some(solution(solved, &candidates));
        }
        let mut in_set = vec![false; data.rows.nrows()];
        let add = |in_set: &mut Vec<bool>, rows: &[usize], v: &[f64]| {
            let mut worst: Vec<(f64, usize)> = rows
                .iter()
                .filter(|&&i| !in_set[i])
                .map(|&i| (violation(i, v), i))
                .filter(|&(e, _)| e > ROW_TOLERANCE)
                .collect();
            worst.sort_by(|a, b| b.0.total_cmp(&a.0));
            worst.truncate(ROWS_ADDED);
            for &(_, i) in &worst {
                in_set[i] = true;
            }
            !worst.is_empty()
        };
        if initial.is_empty() {
            add(&mut in_set, &candidates, &vec![0.0; q.len()]);
        } else {
            for &i in initial.iter().take(ROWS_ADDED) {
                in_set[i] = true;
            }
        }
        loop {
            let set: Vec<usize> = candidates.iter().copied().filter(|&i| in_set[i]).collect();
            let solved = self.solve_with_rows(data, p_upper, q, extra, &set)?;
            if !add(&mut in_set, &candidates, &solved.0) {
                return Some(solution(solved, &set));
            }
        }
    }

    /// One clarabel QP with the constraint rows `kept` (indices into `data.rows`): its solution
    /// and the duals of the extra rows.
    fn solve_with_rows(
        &self,
        data: &StepData,
        p_upper: &DMatrix<f64>,
        q: &[f64],
        extra: &[(Vec<f64>, f64)],
        kept: &[usize],
    ) -> Option<(Vec<f64>, Vec<f64>)> {
        let nv = q.len();
        let n = data.lower.len();
        let sigma = nv - 1;
        // The rows of `A v <= b` in order: the bounds (`u_i <= upper_i`, `-u_i <= -lower_i`),
        // the extra rows, the constraint rows kept, and `-sigma <= 0`. `A` is written
        // densely (at most a few hundred entries) and read column by column into the CSC
        // arrays, already in CSC order: no triplet sort.
        let m = 2 * n + extra.len() + kept.len() + 1;
        let mut dense = DMatrix::zeros(m, nv);
        let mut b = Vec::with_capacity(m);
        for i in 0..n {
            dense[(2 * i, i)] = 1.0;
            dense[(2 * i + 1, i)] = -1.0;
            b.push(data.upper[i]);
            b.push(-data.lower[i]);
        }
        for (k, (coefficients, rhs)) in extra.iter().enumerate() {
            for (j, &v) in coefficients.iter().enumerate() {
                dense[(2 * n + k, j)] = v;
            }
            b.push(*rhs);
        }
        for (k, &i) in kept.iter().enumerate() {
            let row = 2 * n + extra.len() + k;
            for j in 0..n {
                dense[(row, j)] = data.rows[(i, j)];
            }
            dense[(row, sigma)] = -1.0;
            b.push(data.rhs[i]);
        }
        dense[(m - 1, sigma)] = -1.0;
        b.push(0.0);
        let p = upper_triangle_csc(p_upper);
        let a = dense_csc(&dense);
        if !b
            .iter()
            .chain(q)
            .chain(&p.nzval)
            .chain(&a.nzval)
            .all(|v| v.is_finite())
        {
            return None;
        }
        // Measured settings (callgrind; the sqp module docs, "Clarabel settings").
        let settings = DefaultSettings {
            verbose: false,
            iterative_refinement_enable: false,
            ..DefaultSettings::default()
        };
        let cones = [NonnegativeConeT(m)];
        let mut solver = DefaultSolver::new(&p, q, &a, &b, &cones, settings).ok()?;
        solver.solve();
        match solver.solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {
                let v = solver.solution.x.clone();
                let duals = solver.solution.z[2 * n..2 * n + extra.len()].to_vec();
                v.iter().all(|x| x.is_finite()).then_some((v, duals))
            }
            _ => None,
        }
    }
}

/// The nonzeros of a dense matrix in CSC form (column by column, rows ascending).
fn dense_csc(dense: &DMatrix<f64>) -> CscMatrix<f64> {
    csc_of(dense, |_, _| true)
}

/// The nonzeros of the upper triangle of a square matrix in CSC form.
fn upper_triangle_csc(square: &DMatrix<f64>) -> CscMatrix<f64> {
    csc_of(square, |i, j| i <= j)
}

fn csc_of(dense: &DMatrix<f64>, keep: impl Fn(usize, usize) -> bool) -> CscMatrix<f64> {
    let (m, n) = dense.shape();
    let mut colptr = Vec::with_capacity(n + 1);
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    colptr.push(0);
    for j in 0..n {
        for i in 0..m {
            let v = dense[(i, j)];
            if v != 0.0 && keep(i, j) {
                rowval.push(i);
                nzval.push(v);
            }
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(m, n, colptr, rowval, nzval)
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeMap;

    use nalgebra::{DMatrix, DVector};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    use super::super::{Sqp, SqpSettings};
    use crate::model::{Configuration, Objective, ObjectiveSettings, Turns, Vehicle};
    use crate::solve::{Evaluator, Problem};

    /// `experiments/transmission.toml`'s problem in configuration (1, -1, -1): both turns, the
    /// 35-degree floor at all four joints, `e = 0` (287 constraint rows).
    fn transmission_problem() -> Problem {
        let settings = ObjectiveSettings {
            turns: Turns::Both,
            min_transmission_deg: Some(35.0),
            ..ObjectiveSettings::default()
        };
        let configuration = Configuration::new([1, -1, -1]).expect("signs");
        let objective = Objective::new(Vehicle::default(), &settings, configuration);
        let (lower, upper) = crate::model::Mechanism::PAPER.default_bounds();
        Problem::new(objective, &lower, &upper, &BTreeMap::from([(4, 0.0)]))
    }

    /// Constraint generation returns the QP's solution: on seeded random points (half of them
    /// refined points, where the floor rows bind) and radii, the generated solution meets every
    /// row within 1e-8, its slack agrees with that of one clarabel QP with every row within 1e-8
    /// and its objective `1/2 u' H u + g' u + rho_s sigma` within clarabel's gap tolerance (1e-8
    /// relative, so 1e-7 here, plus the price of an unused slack's 1e-10); and the steps agree as far as the objective's curvature pins them (the model is
    /// nearly flat along some directions, `mu = 1e-10`, where two solutions of equal objective
    /// may differ).
    #[test]
    fn generated_qp_agrees_with_the_qp_of_every_row() {
        let problem = transmission_problem();
        let solver = Sqp {
            settings: SqpSettings::default(),
        };
        let mut generator = ChaCha8Rng::seed_from_u64(5);
        let mut compared = 0;
        let mut binding = 0;
        for trial in 0..60 {
            let mut z = problem.random_point(&mut generator);
            if trial % 2 == 1 {
                let mut evaluator = Evaluator::new(&problem, 400);
                z = solver.refine(&mut evaluator, &z).z;
            }
            let radius = [0.3, 0.1, 0.01, 1e-3][trial % 4];
            let mut evaluator = Evaluator::new(&problem, 100);
            let lin = evaluator.linearize(&z);
            let data = solver.step_data(&problem, &z, &lin, radius);
            let model = solver.quadratic(&problem, &lin);
            let n = z.len();
            let mut p = DMatrix::zeros(n + 1, n + 1);
            p.view_mut((0, 0), (n, n)).copy_from(&model.h);
            let mut q: Vec<f64> = model.g.iter().copied().collect();
            q.push(solver.settings.slack_penalty);
            let reference = solver
                .solve_qp(&data, &p, &q, &[], &[], true)
                .expect("clarabel solves it")
                .v;
            let generated = solver
                .solve_qp(&data, &p, &q, &[], &[], false)
                .expect("clarabel solves it");
            let binding_rows = generated.binding.clone();
            let generated = generated.v;
            // The objective with the slack clamped at zero (clarabel leaves an unused slack about
            // 1e-11 either side of it, far inside its feasibility tolerance 1e-8).
            let price = solver.settings.slack_penalty;
            let objective = |v: &[f64]| {
                let u = DVector::from_column_slice(&v[..n]);
                0.5 * u.dot(&(&model.h * &u)) + model.g.dot(&u) + price * v[n].max(0.0)
            };
            let (s_ref, s_gen) = (reference[n].max(0.0), generated[n].max(0.0));
            assert!(
                (s_ref - s_gen).abs() <= 1e-8 * (1.0 + s_ref),
                "trial {trial}: slack {s_gen:e} (generated) vs {s_ref:e} (every row)"
            );
            let (f_ref, f_gen) = (objective(&reference), objective(&generated));
            let tolerance = 1e-7 * (1.0 + f_ref.abs()) + price * 1e-10;
            assert!(
                (f_ref - f_gen).abs() <= tolerance,
                "trial {trial}: objective {f_gen:e} (generated) vs {f_ref:e} (every row)"
            );
            // A working set started from other rows (those that bind at the solution, as the
            // next step of a local run starts, or rows spread over the whole list) ends at a
            // solution of the same QP.
            let spread: Vec<usize> = (0..data.rows.nrows()).rev().step_by(7).collect();
            for initial in [binding_rows, spread] {
                let again = solver
                    .solve_qp(&data, &p, &q, &[], &initial, false)
                    .expect("clarabel solves it")
                    .v;
                let f_again = objective(&again);
                assert!(
                    (f_ref - f_again).abs() <= tolerance,
                    "trial {trial}: objective {f_again:e} from working set {initial:?} vs {f_ref:e}"
                );
            }
            let sigma = generated[n];
            for r in 0..data.rows.nrows() {
                let lhs: f64 = (0..n).map(|j| data.rows[(r, j)] * generated[j]).sum();
                assert!(
                    lhs - sigma <= data.rhs[r] + 1e-8 * (1.0 + data.rhs[r].abs()),
                    "trial {trial}: row {r} violated"
                );
            }
            // Curvature: the model is convex with Hessian H, so f(v) - f(v*) >= 1/2 du' H du for
            // the feasible generated v and the optimum v* (with the slack's share).
            let dv =
                DVector::from_iterator(n + 1, generated.iter().zip(&reference).map(|(a, b)| a - b));
            assert!(
                0.5 * dv.dot(&(&p * &dv)) <= (f_gen - f_ref).abs() + 1e-7 * (1.0 + f_ref.abs()),
                "trial {trial}: steps {generated:?} vs {reference:?}"
            );
            let active = (0..data.rows.nrows())
                .filter(|&r| {
                    let lhs: f64 = (0..n).map(|j| data.rows[(r, j)] * reference[j]).sum();
                    lhs - reference[n] >= data.rhs[r] - 1e-6
                })
                .count();
            if active > 0 {
                binding += 1;
            }
            compared += 1;
        }
        assert_eq!(compared, 60);
        assert!(binding >= 10, "only {binding} steps with a binding row");
    }
}
