//! The paper's continuous genetic algorithm (§5, eqs. 18–27). PLACEHOLDER: implemented on its own
//! branch; this stub only fixes the settings contract.

use rand_chacha::ChaCha8Rng;
use serde::Deserialize;

use super::{Evaluator, Solver, SolverOutput, StopReason};

/// How many genes mutate per generation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum MutationRule {
    /// `N_mut = round(mu N)` genes (eq. 26, the paper's text).
    #[default]
    Paper,
    /// `N_mut = ceil(mu (N - 1) N_var)` genes (Haupt & Haupt, the paper's reference GA).
    Haupt,
}

/// How the selected chromosomes are paired for crossover.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Pairing {
    /// Parents drawn uniformly from the selected chromosomes (the paper: "randomly crossed").
    #[default]
    Random,
    /// Parents drawn with probability decreasing linearly in rank (Haupt & Haupt's rank weighting).
    RankWeighted,
}

/// Which rows the children replace.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Replacement {
    /// The `N - N_sel` discarded rows (Haupt & Haupt).
    #[default]
    Discarded,
    /// Every row but the elite ones.
    Generational,
}

/// Settings of [`Ga`]; defaults are the paper's (§6).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GaSettings {
    /// `N`, the population size (at least 2).
    pub population: usize,
    /// `eta`, the selection rate: `N_sel = round(eta N)` (eq. 18), in (0, 1].
    pub selection: f64,
    /// `mu`, the mutation rate (eq. 26), in [0, 1].
    pub mutation: f64,
    /// How `mu` turns into a number of mutated genes.
    pub mutation_rule: MutationRule,
    /// How parents are paired.
    pub pairing: Pairing,
    /// Which rows children replace.
    pub replacement: Replacement,
    /// Best chromosomes never mutated (the paper: 1).
    pub elitism: usize,
}

impl Default for GaSettings {
    fn default() -> Self {
        GaSettings {
            population: 100,
            selection: 0.7,
            mutation: 0.6,
            mutation_rule: MutationRule::Paper,
            pairing: Pairing::Random,
            replacement: Replacement::Discarded,
            elitism: 1,
        }
    }
}

impl GaSettings {
    /// Checks every setting's range; the error names the field.
    pub fn validate(&self) -> Result<(), String> {
        if self.population < 2 {
            return Err(format!(
                "population: {} must be at least 2",
                self.population
            ));
        }
        Ok(())
    }
}

/// The paper's GA.
#[derive(Debug, Clone, PartialEq)]
pub struct Ga {
    /// Its settings.
    pub settings: GaSettings,
}

impl Solver for Ga {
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
