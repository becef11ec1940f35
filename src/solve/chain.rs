//! Chains: stages sharing one run's budget, each starting from the previous stage's best.

use rand_chacha::ChaCha8Rng;

use super::{Evaluator, Solver, SolverOutput, StopReason};

/// A pipeline of solvers sharing one budget by `shares`.
pub struct Chain {
    /// The stages with their shares of the budget (summing to 1).
    pub stages: Vec<(Box<dyn Solver + Send + Sync>, f64)>,
}

impl Solver for Chain {
    /// Stage `i` may use evaluations up to the cumulative share of the budget; the last stage
    /// takes whatever is left. Each stage starts from the previous stage's candidates.
    fn solve(
        &self,
        evaluator: &mut Evaluator<'_>,
        rng: &mut ChaCha8Rng,
        starts: &[Vec<f64>],
    ) -> SolverOutput {
        let budget = evaluator.limit();
        let mut cumulative = 0.0;
        let mut candidates = starts.to_vec();
        let mut stop = StopReason::Budget;
        for (i, (stage, share)) in self.stages.iter().enumerate() {
            cumulative += share;
            let limit = if i + 1 == self.stages.len() {
                budget
            } else {
                ((budget as f64 * cumulative).round() as u64).min(budget)
            };
            evaluator.set_limit(limit.max(evaluator.used()));
            evaluator.clear_preference();
            let output = stage.solve(evaluator, rng, &candidates);
            stop = output.stop;
            if !output.candidates.is_empty() {
                candidates = output.candidates;
            } else if let Some((_, best)) = evaluator.best() {
                candidates = vec![best.to_vec()];
            }
        }
        evaluator.set_limit(budget);
        SolverOutput { stop, candidates }
    }
}
