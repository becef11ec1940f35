//! argmin's particle swarm, seeded. PLACEHOLDER: implemented on its own branch; this stub only
//! fixes the settings contract.

use rand_chacha::ChaCha8Rng;
use serde::Deserialize;

use super::{Evaluator, Solver, SolverOutput, StopReason};

/// Settings of [`Pso`]; defaults are argmin's (Zambrano-Bigiarini et al., SPSO 2011).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PsoSettings {
    /// Swarm size (at least 2).
    pub particles: usize,
    /// Inertia factor.
    pub inertia: f64,
    /// Cognitive (own best) acceleration factor.
    pub cognitive: f64,
    /// Social (swarm best) acceleration factor.
    pub social: f64,
}

impl Default for PsoSettings {
    fn default() -> Self {
        PsoSettings {
            particles: 40,
            inertia: 1.0 / (2.0 * std::f64::consts::LN_2),
            cognitive: 0.5 + std::f64::consts::LN_2,
            social: 0.5 + std::f64::consts::LN_2,
        }
    }
}

impl PsoSettings {
    /// Checks every setting's range; the error names the field.
    pub fn validate(&self) -> Result<(), String> {
        Ok(())
    }
}

/// argmin's `ParticleSwarm`.
#[derive(Debug, Clone, PartialEq)]
pub struct Pso {
    /// Its settings.
    pub settings: PsoSettings,
}

impl Solver for Pso {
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
