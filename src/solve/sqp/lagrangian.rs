//! The exchange's model of the Lagrangian's Hessian (`minimax.rs`, "The exchange"): with the
//! QP's multipliers `w_j` of the active error rows (their signed sum is `1 / M` in magnitude),
//! the Lagrangian of the epigraph problem has the gradient `g = sum_j w_j E_j S` in the scaled
//! variables, and after an accepted scaled step `s` its change `y = g(z + S s) - g(z)` (same
//! weights) updates `B` by Powell's damped BFGS (Nocedal & Wright, *Numerical Optimization*, 2nd
//! ed., 2006, Procedure 18.2):
//!
//! ```text
//! theta = 1                              if s'y >= 0.2 s'Bs
//!         0.8 s'Bs / (s'Bs - s'y)        otherwise
//! r     = theta y + (1 - theta) B s
//! B    <- B - B s s' B / s'Bs + r r' / s'r
//! ```
//!
//! so `s'r >= 0.2 s'Bs > 0` and `B` stays positive definite. The first update starts from
//! `B = (y'y / s'y) I` (their eq. 6.20). Hand-rolled: a few lines of nalgebra; the argmin BFGS
//! solver keeps its inverse-Hessian update inside its executor, not as a function to call.

use nalgebra::{DMatrix, DVector};

/// An accepted step, kept until the sweep is linearized at its end: the scaled step `s` and the
/// Lagrangian's gradient `sum_j w_j E_j S` at its start, with the weights `w_j` of the QP that
/// chose it.
pub(super) struct Moved {
    step: Vec<f64>,
    weights: Vec<(usize, f64)>,
    gradient: Vec<f64>,
}

impl Moved {
    pub(super) fn new(
        from: &[f64],
        to: &[f64],
        ranges: &[f64],
        weights: Vec<(usize, f64)>,
        scaled_errors: &DMatrix<f64>,
    ) -> Moved {
        let step = from
            .iter()
            .zip(to)
            .zip(ranges)
            .map(|((a, b), s)| (b - a) / s)
            .collect();
        let gradient = lagrangian_gradient(&weights, scaled_errors);
        Moved {
            step,
            weights,
            gradient,
        }
    }

    /// Powell's damped BFGS update of the Lagrangian Hessian `B` (scaled variables) with `s`
    /// and `y = sum_j w_j (E_j(z + d) - E_j(z)) S` (Nocedal & Wright, Numerical Optimization,
    /// 2nd ed., Procedure 18.2): where `s'y < 0.2 s'Bs`, `y` is replaced by `theta y + (1 -
    /// theta) B s` so that `B` stays positive definite. The first update starts from
    /// `B = (y'y / s'y) I` (their eq. 6.20; `|y| / |s|` when `s'y <= 0`).
    pub(super) fn update(self, hessian: &mut DMatrix<f64>, scaled_errors: &DMatrix<f64>) {
        if self.weights.is_empty() {
            return;
        }
        let n = self.step.len();
        let s = DVector::from_vec(self.step);
        let after = lagrangian_gradient(&self.weights, scaled_errors);
        let y = DVector::from_iterator(n, after.iter().zip(&self.gradient).map(|(a, b)| a - b));
        let (ss, yy, sy) = (s.dot(&s), y.dot(&y), s.dot(&y));
        if ss <= 0.0 || yy <= 0.0 || !ss.is_finite() || !yy.is_finite() {
            return;
        }
        if hessian.iter().all(|v| *v == 0.0) {
            let scale = if sy > 0.0 { yy / sy } else { (yy / ss).sqrt() };
            hessian.fill_with_identity();
            hessian.scale_mut(scale);
        }
        let bs = &*hessian * &s;
        let sbs = s.dot(&bs);
        if sbs.is_nan() || sbs <= 0.0 {
            return;
        }
        let theta = if sy >= 0.2 * sbs {
            1.0
        } else {
            0.8 * sbs / (sbs - sy)
        };
        let r = &y * theta + &bs * (1.0 - theta);
        let sr = s.dot(&r);
        if !(sr > 0.0 && sr.is_finite()) {
            return;
        }
        *hessian += &r * r.transpose() / sr - &bs * bs.transpose() / sbs;
    }
}

/// `sum_j w_j E_j S` over the weighted rows.
fn lagrangian_gradient(weights: &[(usize, f64)], scaled_errors: &DMatrix<f64>) -> Vec<f64> {
    let mut g = vec![0.0; scaled_errors.ncols()];
    for &(j, w) in weights {
        for (i, gi) in g.iter_mut().enumerate() {
            *gi += w * scaled_errors[(j, i)];
        }
    }
    g
}

/// `u' H u`.
pub(super) fn quadratic_form(h: &DMatrix<f64>, u: &[f64]) -> f64 {
    let n = u.len();
    (0..n)
        .map(|i| u[i] * (0..n).map(|k| h[(i, k)] * u[k]).sum::<f64>())
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A step `s` from the origin with one error row per variable, row `j` carrying the
    /// Lagrangian gradient's `j`-th component `before[j]` on column `j`, each weighted 1.
    fn moved(step: &[f64], before: &[f64]) -> Moved {
        let weights: Vec<(usize, f64)> = (0..step.len()).map(|j| (j, 1.0)).collect();
        Moved::new(
            &vec![0.0; step.len()],
            step,
            &vec![1.0; step.len()],
            weights,
            &DMatrix::from_diagonal(&DVector::from_column_slice(before)),
        )
    }

    /// The update satisfies the secant equation `B s = y` when the curvature condition holds
    /// (`s'y >= 0.2 s'Bs`, no damping), on a quadratic `1/2 z'Az` with a hand-made `A`, whose
    /// gradient difference is exactly `A s`; `B` stays symmetric positive definite.
    #[test]
    fn undamped_updates_meet_the_secant_equation_of_a_quadratic() {
        let a = DMatrix::from_row_slice(2, 2, &[4.0, 1.0, 1.0, 3.0]);
        let mut hessian = DMatrix::zeros(2, 2);
        let mut z = DVector::from_vec(vec![0.3, -0.2]);
        for step in [[0.1, 0.0], [0.0, 0.1], [0.05, 0.05], [0.1, -0.02]] {
            let s = DVector::from_column_slice(&step);
            let g = &a * &z;
            let after = &a * (&z + &s);
            // Row j of the error matrix carries the gradient's j-th component on column j.
            let m = moved(&step, g.as_slice());
            m.update(&mut hessian, &DMatrix::from_diagonal(&after));
            let bs = &hessian * &s;
            let y = &a * &s;
            assert!((bs - y).norm() <= 1e-12, "B s = y after step {step:?}");
            z += s;
        }
        assert!((hessian[(0, 1)] - hessian[(1, 0)]).abs() <= 1e-12);
        assert!(hessian.clone().cholesky().is_some());
    }

    /// Where the curvature condition fails (a concave direction, `s'y < 0`), Powell's damping
    /// keeps `B` positive definite and meets the secant equation for the damped `r = theta y +
    /// (1 - theta) B s` with `theta = 0.8 s'Bs / (s'Bs - s'y)`, so `s'r = 0.2 s'Bs`.
    #[test]
    fn damped_updates_keep_the_hessian_positive_definite() {
        let mut hessian = DMatrix::from_row_slice(2, 2, &[2.0, 0.0, 0.0, 1.0]);
        let s = [0.1, 0.1];
        let before = [0.0, 0.0];
        // y = (-0.3, 0.05): s'y = -0.025 < 0.
        let after = DMatrix::from_diagonal(&DVector::from_vec(vec![-0.3, 0.05]));
        let sbs = 0.1 * 0.1 * 2.0 + 0.1 * 0.1;
        moved(&s, &before).update(&mut hessian, &after);
        let sv = DVector::from_column_slice(&s);
        let bs = &hessian * &sv;
        assert!((sv.dot(&bs) - 0.2 * sbs).abs() <= 1e-15, "s'Bs = 0.2 s'B0s");
        assert!(hessian.clone().cholesky().is_some(), "{hessian}");
    }
}
