//! Chains: stages sharing one run's budget, each starting from the previous stage's best.
//!
//! A chain reports the best design that any of its stages found, judged by its last stage's
//! objective (docs/objective.md). For a least-squares last stage that is the best `F` the run evaluated
//! (the [`Evaluator`] keeps it across stages). A minimax last stage is handed, after the previous
//! stage's candidates, every earlier stage's result as a start; a minimax solver evaluates the
//! dense sweep at every start it is handed and never prefers a design worse than the best of them
//! (see `sqp::minimax`), so its preference is the best by its objective of all stages.

use rand_chacha::ChaCha8Rng;

use super::{Evaluator, ObjectiveKind, Solver, SolverOutput, StopReason};

/// A pipeline of solvers sharing one budget by `shares`.
pub struct Chain {
    /// The stages with their shares of the budget (summing to 1).
    pub stages: Vec<(Box<dyn Solver + Send + Sync>, f64)>,
}

impl Solver for Chain {
    /// Stage `i` may use evaluations up to the cumulative share of the budget; the last stage
    /// takes whatever is left, so what a stage that converged early leaves of its share moves on
    /// to the stages after it (a solver that converged, as `nelder_mead` may). Each stage starts from the previous stage's candidates
    /// (and, for a minimax stage, every earlier stage's result after them).
    fn solve(
        &self,
        evaluator: &mut Evaluator<'_>,
        rng: &mut ChaCha8Rng,
        starts: &[Vec<f64>],
    ) -> SolverOutput {
        let budget = evaluator.limit();
        let mut cumulative = 0.0;
        let mut candidates = starts.to_vec();
        let mut results: Vec<Vec<f64>> = Vec::new();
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
            let mut stage_starts = candidates.clone();
            if stage.objective_kind() == ObjectiveKind::Minimax {
                for result in &results {
                    if !stage_starts.contains(result) {
                        stage_starts.push(result.clone());
                    }
                }
            }
            let output = stage.solve(evaluator, rng, &stage_starts);
            stop = output.stop;
            if !output.candidates.is_empty() {
                candidates = output.candidates;
            } else if let Some((_, best)) = evaluator.best() {
                candidates = vec![best.to_vec()];
            }
            if let Some((_, result)) = evaluator.result() {
                results.push(result.to_vec());
            }
        }
        evaluator.set_limit(budget);
        SolverOutput { stop, candidates }
    }

    /// The last stage's: the chain is judged by it.
    fn objective_kind(&self) -> ObjectiveKind {
        self.stages
            .last()
            .map_or(ObjectiveKind::LeastSquares, |(stage, _)| {
                stage.objective_kind()
            })
    }
}
