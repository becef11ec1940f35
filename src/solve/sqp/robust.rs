//! The robust criterion of `objective = "robust_minimax"` (docs/tolerance.md#the-robust-refinement):
//! the first-order worst case over the tolerance box, largest over the dense sweep,
//!
//! ```text
//! R(z) = max_k R_k(z),   R_k = |eps_k| + sum_j w_j |g_kj|,   g_kj = d eps_k / d p_j
//! ```
//!
//! with `eps_k` the signed error (eq. 31) of the adjusted nominal built linkage of the design at
//! sweep point `k`, `p` its built dimensions and `w_j` the box's half-widths
//! ([`FirstOrder`]: `g` by central differences in `p`). The exchange of `minimax.rs` minimizes
//! `R` as it minimizes `M`, each absolute value becoming epigraph rows: with the step `u` and
//! auxiliary variables `s_kj`, for every active `k`,
//!
//! ```text
//! +-(eps_k + E_k S u) + sum_j w_j s_kj <= t,     +-(g_kj + G_kj S u) <= s_kj   (w_j > 0)
//! ```
//!
//! where `E_k = d eps_k / dz` and `G_kj = d g_kj / dz` (the toe adjustment differentiated
//! through, as it is part of `eps`) come from forward differences of the model in each free
//! variable, of step [`DESIGN_STEP`] of its range, towards the inside of the box. Costs: a model
//! is `1 + 2n` built-linkage sweeps, each counted as one dense sweep; a linearization is one model
//! per free variable, beside the exact sweep linearization of the constraint rows.

use nalgebra::DMatrix;

use crate::model::sweep_error::Turn;
use crate::model::tolerance::{Adjust, FirstOrder};
use crate::solve::Evaluator;

/// Forward-difference step of the design derivatives, as a fraction of each variable's range
/// (large against the rounding of the central differences in `p`, 1e-16 / 1e-4, and small
/// against the curvature of `eps`).
pub const DESIGN_STEP: f64 = 1e-6;

/// The robust criterion at a point.
#[derive(Debug, Clone)]
pub(super) struct Robust {
    /// The first-order model of the built linkage.
    pub(super) model: FirstOrder,
    /// `R_k` at each sweep point (degrees).
    pub(super) worst: Vec<f64>,
    /// `R = max_k R_k`, infinite when some `R_k` is not finite (degrees).
    pub(super) max: f64,
    /// The half-widths `w_j`.
    widths: Vec<f64>,
    /// The adjustment the model is made with.
    adjust: Adjust,
}

impl Robust {
    /// The criterion at `z` (counted: [`Evaluator::first_order`]).
    pub(super) fn at(evaluator: &mut Evaluator<'_>, z: &[f64]) -> Robust {
        let problem = evaluator.problem();
        let tolerance = *problem
            .tolerance()
            .expect("robust_minimax needs the problem's tolerance box (the manifest requires it)");
        let widths = tolerance.widths(problem.objective().mechanism());
        let model = evaluator.first_order(z, tolerance.adjust);
        let worst: Vec<f64> = (0..model.errors.len())
            .map(|k| model.worst(k, &widths))
            .collect();
        let max = if worst.iter().all(|r| r.is_finite()) {
            worst.iter().copied().fold(0.0_f64, f64::max)
        } else {
            f64::INFINITY
        };
        Robust {
            model,
            worst,
            max,
            widths,
            adjust: tolerance.adjust,
        }
    }

    /// The turn of each sweep point.
    pub(super) fn turns(&self) -> Vec<Turn> {
        (0..self.worst.len())
            .map(|k| {
                if k < self.model.left {
                    Turn::Left
                } else {
                    Turn::Right
                }
            })
            .collect()
    }

    /// The rows of the criterion linearized at `z` in the scaled step `u` (`d = S u`, `ranges`
    /// the diagonal of `S`): one model per free variable (counted).
    pub(super) fn linearize(
        &self,
        evaluator: &mut Evaluator<'_>,
        z: &[f64],
        ranges: &[f64],
    ) -> RobustRows {
        let problem = evaluator.problem();
        let (points, dims, n) = (self.worst.len(), self.widths.len(), z.len());
        let mut error_rows = DMatrix::from_element(points, n, f64::NAN);
        let mut gradient_rows = vec![DMatrix::from_element(points, n, f64::NAN); dims];
        for i in 0..n {
            let mut h = DESIGN_STEP * ranges[i];
            if z[i] + h > problem.upper()[i] {
                h = -h;
            }
            let mut moved = z.to_vec();
            moved[i] += h;
            let other = evaluator.first_order(&moved, self.adjust);
            if other.errors.len() != points {
                continue; // a sweep of another length: the rows stay NaN, the QP fails, the region shrinks
            }
            // d/du_i = (d/dz_i) s_i.
            let scale = ranges[i] / h;
            for k in 0..points {
                error_rows[(k, i)] = (other.errors[k] - self.model.errors[k]) * scale;
                for (j, rows) in gradient_rows.iter_mut().enumerate() {
                    rows[(k, i)] = (other.gradients[j][k] - self.model.gradients[j][k]) * scale;
                }
            }
        }
        RobustRows {
            errors: self.model.errors.clone(),
            gradients: self.model.gradients.clone(),
            loose: (0..dims).filter(|&j| self.widths[j] > 0.0).collect(),
            widths: self.widths.clone(),
            error_rows,
            gradient_rows,
        }
    }
}

/// The robust criterion linearized at a point (module docs).
pub(super) struct RobustRows {
    /// `eps_k`.
    errors: Vec<f64>,
    /// `g_kj`, one column (over `k`) per dimension `j`.
    gradients: Vec<Vec<f64>>,
    /// `w_j`.
    widths: Vec<f64>,
    /// The dimensions with a positive half-width (the others add nothing to `R_k`).
    loose: Vec<usize>,
    /// `E_k S`, one row per sweep point.
    error_rows: DMatrix<f64>,
    /// `G_kj S`, one matrix (rows over `k`) per dimension `j`.
    gradient_rows: Vec<DMatrix<f64>>,
}

impl RobustRows {
    /// How many auxiliary variables `s_kj` the active set needs.
    pub(super) fn auxiliary(&self, active: &[usize]) -> usize {
        active.len() * self.loose.len()
    }

    /// The epigraph rows `(coefficients, rhs)` of the active set over `v = (u, t, s, sigma)` of
    /// `nv` entries, `u` of `n`: `coefficients . v <= rhs`.
    pub(super) fn epigraph(&self, active: &[usize], n: usize, nv: usize) -> Vec<(Vec<f64>, f64)> {
        let loose = &self.loose;
        let mut rows = Vec::with_capacity(2 * active.len() * (1 + loose.len()));
        for (a, &k) in active.iter().enumerate() {
            let s = |jj: usize| n + 1 + a * loose.len() + jj;
            for sign in [1.0, -1.0] {
                // sign (eps_k + E_k S u) + sum_j w_j s_kj - t <= 0.
                let mut row = vec![0.0; nv];
                for (i, r) in row.iter_mut().take(n).enumerate() {
                    *r = sign * self.error_rows[(k, i)];
                }
                row[n] = -1.0;
                for (jj, &j) in loose.iter().enumerate() {
                    row[s(jj)] = self.widths[j];
                }
                rows.push((row, -sign * self.errors[k]));
            }
            for (jj, &j) in loose.iter().enumerate() {
                for sign in [1.0, -1.0] {
                    // sign (g_kj + G_kj S u) - s_kj <= 0.
                    let mut row = vec![0.0; nv];
                    for (i, r) in row.iter_mut().take(n).enumerate() {
                        *r = sign * self.gradient_rows[j][(k, i)];
                    }
                    row[s(jj)] = -1.0;
                    rows.push((row, -sign * self.gradients[j][k]));
                }
            }
        }
        rows
    }

    /// The model's largest `R_k` over the active set at the scaled step `u`.
    pub(super) fn model_max(&self, active: &[usize], u: &[f64]) -> f64 {
        let at = |row: nalgebra::DMatrixView<'_, f64>, base: f64| -> f64 {
            base + (0..u.len()).map(|i| row[i] * u[i]).sum::<f64>()
        };
        active
            .iter()
            .map(|&k| {
                at(self.error_rows.row(k).as_view(), self.errors[k]).abs()
                    + self
                        .loose
                        .iter()
                        .map(|&j| {
                            self.widths[j]
                                * at(self.gradient_rows[j].row(k).as_view(), self.gradients[j][k])
                                    .abs()
                        })
                        .sum::<f64>()
            })
            .fold(0.0_f64, f64::max)
    }
}
