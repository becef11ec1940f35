//! The glue both argmin solvers (Nelder–Mead, particle swarm) share.
//!
//! argmin calls the cost function through `&self` and knows nothing of our budget, so the
//! [`Evaluator`] sits in a `RefCell` ([`Shared`]) reached by both the cost function
//! ([`BoxCost`]) and a wrapper solver ([`Budgeted`]) whose termination test reads the
//! evaluator's count.
//!
//! Budget: once the evaluator is spent, the cost function returns `+inf` *without* evaluating
//! (argmin must get a number: a cost error would abort it and lose its state), and the wrapper
//! stops argmin before its next iteration. So no evaluation is ever made beyond the budget (no
//! overshoot at all), the points argmin scored `+inf` are never recorded, and the rest of the
//! interrupted iteration does no work.

use std::cell::RefCell;

use argmin::core::{
    CostFunction, Error, KV, Problem as ArgminProblem, Solver as ArgminSolver, State,
    TerminationReason, TerminationStatus,
};

use super::{CANDIDATES, Evaluator};

/// The evaluator and the best point of the current argmin run, shared by the cost function and
/// the [`Budgeted`] wrapper.
pub(super) struct Shared<'p> {
    pub(super) evaluator: Evaluator<'p>,
    /// The best `F` and (clamped, evaluated) point of the current argmin run.
    pub(super) run_best: Option<(f64, Vec<f64>)>,
}

impl<'p> Shared<'p> {
    pub(super) fn new(evaluator: Evaluator<'p>) -> RefCell<Shared<'p>> {
        RefCell::new(Shared {
            evaluator,
            run_best: None,
        })
    }
}

/// The cost argmin minimizes, one rule for every start: `F` at the point clamped into the box
/// plus `bound_penalty * sum_i ((z_i - clamp(z)_i) / (upper_i - lower_i))^2`. Inside the box it
/// is `F` itself; outside it exceeds `F` at the clamped image, so every minimizer lies in the box
/// and a simplex that steps out is pulled back. The evaluator only ever sees the clamped point
/// (one evaluation per cost call).
pub(super) struct BoxCost<'c, 'p> {
    pub(super) shared: &'c RefCell<Shared<'p>>,
    pub(super) bound_penalty: f64,
}

impl CostFunction for BoxCost<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, z: &Vec<f64>) -> Result<f64, Error> {
        let mut shared = self.shared.borrow_mut();
        if shared.evaluator.exhausted() {
            // Not evaluated, never recorded; argmin is stopped before its next iteration.
            return Ok(f64::INFINITY);
        }
        let problem = shared.evaluator.problem();
        let y = problem.clamp(z);
        let distance2: f64 = z
            .iter()
            .zip(&y)
            .zip(problem.lower().iter().zip(problem.upper()))
            .map(|((zi, yi), (lo, hi))| ((zi - yi) / (hi - lo)).powi(2))
            .sum();
        let value = shared.evaluator.value(&y);
        if shared
            .run_best
            .as_ref()
            .is_none_or(|(best, _)| value < *best)
        {
            shared.run_best = Some((value, y));
        }
        Ok(value + self.bound_penalty * distance2)
    }
}

/// An argmin solver that stops as soon as the shared evaluator's budget is spent; otherwise
/// exactly the inner solver (its own stopping rules included).
pub(super) struct Budgeted<'c, 'p, S> {
    pub(super) inner: S,
    pub(super) shared: &'c RefCell<Shared<'p>>,
}

impl<O, I: State, S: ArgminSolver<O, I>> ArgminSolver<O, I> for Budgeted<'_, '_, S> {
    fn name(&self) -> &str {
        self.inner.name()
    }

    fn init(&mut self, problem: &mut ArgminProblem<O>, state: I) -> Result<(I, Option<KV>), Error> {
        self.inner.init(problem, state)
    }

    fn next_iter(
        &mut self,
        problem: &mut ArgminProblem<O>,
        state: I,
    ) -> Result<(I, Option<KV>), Error> {
        self.inner.next_iter(problem, state)
    }

    fn terminate_internal(&mut self, state: &I) -> TerminationStatus {
        if self.shared.borrow().evaluator.exhausted() {
            return TerminationStatus::Terminated(TerminationReason::SolverExit(
                "evaluation budget spent".into(),
            ));
        }
        self.inner.terminate_internal(state)
    }
}

/// Sorts `(F, point)` pairs best first and keeps up to [`CANDIDATES`] distinct points, `first`
/// (the evaluator's best) ahead of them.
pub(super) fn distinct_candidates(
    first: Option<&[f64]>,
    mut pool: Vec<(f64, Vec<f64>)>,
) -> Vec<Vec<f64>> {
    pool.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut candidates: Vec<Vec<f64>> = first.map(|z| vec![z.to_vec()]).unwrap_or_default();
    for (_, z) in pool {
        if candidates.len() >= CANDIDATES {
            break;
        }
        if !candidates.contains(&z) {
            candidates.push(z);
        }
    }
    candidates
}
