//! Sequential local refinement by convex QPs solved by clarabel. PLACEHOLDER: implemented on its
//! own branch; this stub only fixes the settings contract.

use rand_chacha::ChaCha8Rng;
use serde::Deserialize;

use super::{Evaluator, Solver, SolverOutput, StopReason};

/// What each step minimizes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum SqpObjective {
    /// The Gauss–Newton model `1/2 |r + J d|^2` of the residuals (the objective `F`).
    #[default]
    LeastSquares,
    /// `max_k |eps_k|` at the precision points, in epigraph form (the metric the paper reports).
    Minimax,
}

/// Settings of [`Sqp`].
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SqpSettings {
    /// What each step minimizes.
    pub objective: SqpObjective,
    /// Initial trust-region radius (infinity norm) as a fraction of each variable's range.
    pub initial_radius: f64,
    /// Starts taken from a previous chain stage's best distinct designs.
    pub starts: usize,
}

impl Default for SqpSettings {
    fn default() -> Self {
        SqpSettings {
            objective: SqpObjective::LeastSquares,
            initial_radius: 0.1,
            starts: 3,
        }
    }
}

impl SqpSettings {
    /// Checks every setting's range; the error names the field.
    pub fn validate(&self) -> Result<(), String> {
        Ok(())
    }
}

/// Sequential QP refinement with multistart.
#[derive(Debug, Clone, PartialEq)]
pub struct Sqp {
    /// Its settings.
    pub settings: SqpSettings,
}

impl Solver for Sqp {
    fn solve(
        &self,
        _evaluator: &mut Evaluator<'_>,
        _rng: &mut ChaCha8Rng,
        _starts: &[Vec<f64>],
    ) -> SolverOutput {
        SolverOutput {
            stop: StopReason::Converged,
            candidates: Vec::new(),
        }
    }
}
