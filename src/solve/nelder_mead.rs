//! argmin's Nelder–Mead with seeded restarts. PLACEHOLDER: implemented on its own branch; this
//! stub only fixes the settings contract.

use rand_chacha::ChaCha8Rng;
use serde::Deserialize;

use super::{Evaluator, Solver, SolverOutput, StopReason};

/// Settings of [`NelderMead`].
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NelderMeadSettings {
    /// Edge of the initial simplex as a fraction of each variable's range, in (0, 1].
    pub initial_step: f64,
    /// The simplex has collapsed (restart) when the standard deviation of its values falls below
    /// this, > 0.
    pub restart_tolerance: f64,
}

impl Default for NelderMeadSettings {
    fn default() -> Self {
        NelderMeadSettings {
            initial_step: 0.1,
            restart_tolerance: 1e-12,
        }
    }
}

impl NelderMeadSettings {
    /// Checks every setting's range; the error names the field.
    pub fn validate(&self) -> Result<(), String> {
        Ok(())
    }
}

/// argmin's `NelderMead`, restarted until the budget is spent.
#[derive(Debug, Clone, PartialEq)]
pub struct NelderMead {
    /// Its settings.
    pub settings: NelderMeadSettings,
}

impl Solver for NelderMead {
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
