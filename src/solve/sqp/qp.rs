//! The QP of one step (SPEC §4, the step of the module docs): the bounds of the scaled step `u`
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
    pub(super) fn solve_qp(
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
}
