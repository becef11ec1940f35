//! The least-squares objective: the Gauss–Newton step of eq. 12 and its local run (the
//! `least_squares` QP of the module docs).

use nalgebra::{DMatrix, DVector};

use super::{Refinement, Sqp};
use crate::solve::{Evaluator, FreeLinearization, Problem};

impl Sqp {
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

    /// One least-squares local run from `z` (in bounds).
    pub(super) fn least_squares_run(
        &self,
        evaluator: &mut Evaluator<'_>,
        z: Vec<f64>,
    ) -> Refinement {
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
}
