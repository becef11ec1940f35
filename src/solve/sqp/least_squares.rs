//! The least-squares objective: the Gauss–Newton step of eq. 12 and its local run (the
//! `least_squares` QP of the module docs).
//!
//! # The closed-form path
//!
//! Write the QP's objective in `u` as `1/2 u' H u + g' u` with `H = w (J_A S)'(J_A S) + mu I` and
//! `g = w (J_A S)' r_A` (`w = 2 / F(z)`, the scaling of the module docs). The QP is convex, so a
//! point that satisfies its KKT conditions is its solution. Let `A` be a set of step components
//! held at one of their bounds `l_i <= u_i <= h_i` and `F` the rest; `u_F` solves
//! `H_FF u_F = -(g_F + H_FA u_A)` (a Cholesky solve, `H` being positive definite). If `u_F` lies
//! strictly inside its bounds, every held component's gradient `(H u + g)_i` pushes against its
//! bound (`<= 0` at `h_i`, `>= 0` at `l_i`), and no linearized constraint row is violated
//! (`(c_i + C_i S u) / n_i <= tau_i / n_i`), then `(u, sigma = 0)` is the QP's solution: `u` is
//! the minimum over the box (KKT of the box QP) and lies in the smaller feasible set, and the
//! slack costs `rho_s sigma >= 0`. The held set starts empty (the Levenberg–Marquardt /
//! Gauss–Newton step itself) and takes in, a few times at most, the components that leave their
//! box; whenever any of these checks fails the step is left to clarabel.
//!
//! # The QP's working set
//!
//! Constraint generation (the module docs of `sqp`) starts each QP from the rows that bound the
//! local run's previous QP solution, then the rows the box optimum violates, the most violated
//! first. Along a local run the binding rows change little from step to step (a rejected step
//! keeps the linearization and only shrinks the region), so this usually needs one clarabel
//! solve: on `paper` (-1, -1, 1), (-1, 1, 1), (1, -1, 1), (1, 1, 1), (1, 1, -1), four replicates
//! each, 1.34 solves per QP step with 11.2 rows each before, 1.05 with 9.5 rows after. The
//! working set changes only how the QP's solution is found: every generated QP's solution is
//! the full QP's (within clarabel's tolerances).

use nalgebra::{DMatrix, DVector};

use super::qp::StepData;
use super::{Refinement, Sqp, SqpObjective};
use crate::solve::{Evaluator, FreeLinearization, Problem};

/// How a least-squares step may be computed (the agreement tests and the bench compare them).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepMethod {
    /// The closed form when it is the QP's solution, else the QP by constraint generation (what
    /// the solver uses).
    Fastest,
    /// The QP by constraint generation (`qp.rs`), never the closed form.
    Qp,
    /// One QP with every constraint row that can bind (the reference).
    QpEveryRow,
}

/// How a least-squares step was computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepPath {
    /// By the Cholesky solve of the module docs (the KKT conditions checked).
    ClosedForm,
    /// By clarabel.
    Qp,
}

/// One least-squares step.
#[derive(Debug, Clone)]
pub struct LeastSquaresStep {
    /// The scaled step `u`.
    pub u: Vec<f64>,
    /// How it was computed.
    pub path: StepPath,
    /// The constraint rows that bind at the QP's solution (empty on the closed-form path): the
    /// `binding` to hand the next step of the same local run.
    pub binding: Vec<usize>,
}

/// The quadratic model `1/2 u' H u + g' u` of one least-squares step in the scaled step.
pub(super) struct Quadratic {
    pub(super) h: DMatrix<f64>,
    pub(super) g: DVector<f64>,
}

impl Sqp {
    /// The least-squares step at `z` (the scaled step, how it was computed and the rows that bind
    /// at it), or `None` when the QP fails. `method` says which paths are allowed; `binding` are
    /// the rows that bound the local run's previous QP step (module docs, "The QP's working
    /// set"; empty at a run's first step). Public for the agreement tests and the bench.
    pub fn least_squares_step(
        &self,
        problem: &Problem,
        z: &[f64],
        lin: &FreeLinearization,
        radius: f64,
        method: StepMethod,
        binding: &[usize],
    ) -> Option<LeastSquaresStep> {
        let data = self.step_data(problem, z, lin, radius);
        let model = self.quadratic(problem, lin);
        // The rows that bound the previous step, then those the box optimum violates, start the
        // QP's working set; when the box optimum violates none, it is the QP's solution.
        let mut initial = binding.to_vec();
        if method != StepMethod::QpEveryRow
            && let Some((u, inside)) = box_step(&model, &data)
        {
            let violated = violated_rows(&data, &u);
            if method == StepMethod::Fastest && inside && violated.is_empty() {
                return Some(LeastSquaresStep {
                    u: u.iter().copied().collect(),
                    path: StepPath::ClosedForm,
                    binding: Vec::new(),
                });
            }
            initial.extend(violated.into_iter().filter(|r| !binding.contains(r)));
        }
        let n = z.len();
        let nv = n + 1;
        let mut p = DMatrix::zeros(nv, nv);
        p.view_mut((0, 0), (n, n)).copy_from(&model.h);
        let mut q: Vec<f64> = model.g.iter().copied().collect();
        q.push(self.settings.slack_penalty);
        let solution = self.solve_qp(
            &data,
            &p,
            &q,
            &[],
            &initial,
            method == StepMethod::QpEveryRow,
        )?;
        Some(LeastSquaresStep {
            u: solution.v[..n].to_vec(),
            path: StepPath::Qp,
            binding: solution.binding,
        })
    }

    /// `H` and `g` of the least-squares step at the linearization `lin`.
    pub(super) fn quadratic(&self, problem: &Problem, lin: &FreeLinearization) -> Quadratic {
        let n_p = problem.objective().precision_deg().len();
        let scaled = self.scaled_ackermann_jacobian(problem, lin);
        let residual = lin.linearization.residuals.rows(0, n_p);
        // The objective is divided by F/2 so that it is of order one whatever F is (clarabel's
        // gap tolerances are absolute as well as relative).
        let weight = 2.0 / lin.objective.max(f64::MIN_POSITIVE);
        let mut h = scaled.transpose() * &scaled * weight;
        for i in 0..h.nrows() {
            h[(i, i)] += self.settings.regularization;
        }
        let g = scaled.transpose() * residual * weight;
        Quadratic { h, g }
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
        // The scales of the step, constant over the run.
        let ranges = Self::ranges(problem);
        let lin = evaluator.linearize(&z);
        let value = lin.objective;
        // The rows that bound the last QP step (a closed-form step keeps them: the next QP is
        // likely to meet the same boundary).
        let mut binding = Vec::new();
        let (mut refinement, lin) = self.trust_region(
            evaluator,
            z,
            value,
            value,
            lin,
            |z, lin, radius, merit| {
                let step = self.least_squares_step(
                    problem,
                    z,
                    lin,
                    radius,
                    StepMethod::Fastest,
                    &binding,
                )?;
                if step.path == StepPath::Qp {
                    binding = step.binding;
                }
                let u = step.u;
                let d = DVector::from_iterator(u.len(), u.iter().zip(&ranges).map(|(u, s)| u * s));
                let predicted = merit - Self::model_value(problem, lin, &d);
                Some((u, predicted))
            },
            |_, value| value,
            |evaluator, z| evaluator.linearize(z),
            self.settings.objective == SqpObjective::LeastSquares,
        );
        refinement.lin = lin;
        refinement
    }
}

/// The rows of `data` that the step `u` (with `sigma = 0`) violates, the most violated first.
fn violated_rows(data: &StepData, u: &DVector<f64>) -> Vec<usize> {
    let mut violated: Vec<(f64, usize)> = (0..data.rows.nrows())
        .map(|r| (data.excess(r, u.as_slice(), 0.0), r))
        .filter(|&(e, _)| e > 0.0)
        .collect();
    violated.sort_by(|a, b| b.0.total_cmp(&a.0));
    violated.into_iter().map(|(_, r)| r).collect()
}

/// The minimum of the least-squares model over the box alone (module docs), with whether every
/// component not held at a bound lies strictly inside it; `None` when the active-set method
/// does not end (or a Cholesky solve fails).
///
/// The primal active-set method for the box (Nocedal & Wright, Numerical Optimization, 2nd ed.,
/// Algorithm 16.3) from `u = 0`, which is in the box: solve for the free components with the held
/// ones fixed, move towards that point until a bound blocks (and hold it), and when the point is
/// reached release a held component whose multiplier has the wrong sign, until none has.
/// Hand-written: a few lines on a 6 x 6 system; no maintained crate offers a dense box QP.
fn box_step(model: &Quadratic, data: &StepData) -> Option<(DVector<f64>, bool)> {
    let n = model.g.len();
    let mut u = DVector::<f64>::zeros(n);
    let mut held: Vec<bool> = (0..n)
        .map(|i| data.lower[i] == 0.0 || data.upper[i] == 0.0)
        .collect();
    // True once the free components sit at their solution (a full step was taken).
    let mut stationary = false;
    for _ in 0..4 * n + 4 {
        let free: Vec<usize> = (0..n).filter(|&i| !held[i]).collect();
        let gradient = &model.h * &u + &model.g;
        // The step p on the free components: H_FF p_F = -gradient_F.
        let mut p = DVector::<f64>::zeros(n);
        if !free.is_empty() && !stationary {
            let h_ff = DMatrix::from_fn(free.len(), free.len(), |a, b| model.h[(free[a], free[b])]);
            let rhs = DVector::from_fn(free.len(), |a, _| -gradient[free[a]]);
            let p_f = h_ff.cholesky()?.solve(&rhs);
            for (a, &i) in free.iter().enumerate() {
                p[i] = p_f[a];
            }
        }
        if !p.iter().all(|v| v.is_finite()) {
            return None;
        }
        if stationary || free.is_empty() {
            // Stationary on the free components: optimal when every held one pushes against its
            // bound (multiplier -gradient >= 0 at an upper bound, <= 0 at a lower one).
            let wrong = (0..n)
                .filter(|&i| held[i])
                .map(|i| {
                    let at_upper = u[i] >= data.upper[i];
                    let wrongness = if at_upper { gradient[i] } else { -gradient[i] };
                    (i, wrongness)
                })
                .filter(|&(_, w)| w > 0.0)
                .max_by(|a, b| a.1.total_cmp(&b.1));
            match wrong {
                Some((i, _)) => {
                    held[i] = false;
                    stationary = false;
                }
                None => {
                    let inside =
                        (0..n).all(|i| held[i] || (data.lower[i] < u[i] && u[i] < data.upper[i]));
                    return Some((u, inside));
                }
            }
            continue;
        }
        // The longest fraction of the step inside the box, and the bound that blocks it.
        let mut alpha = 1.0;
        let mut blocking = None;
        for &i in &free {
            let limit = if p[i] > 0.0 {
                (data.upper[i] - u[i]) / p[i]
            } else if p[i] < 0.0 {
                (data.lower[i] - u[i]) / p[i]
            } else {
                f64::INFINITY
            };
            if limit < alpha {
                alpha = limit;
                blocking = Some(i);
            }
        }
        u += alpha * &p;
        match blocking {
            Some(i) => {
                u[i] = if p[i] > 0.0 {
                    data.upper[i]
                } else {
                    data.lower[i]
                };
                held[i] = true;
            }
            None => stationary = true,
        }
    }
    None
}
