//! From `[[solver]]` tables to solvers: each table's settings are read into its solver's settings
//! struct (unknown fields refused, every range checked), chains are resolved to their stages.

use std::path::Path;

use serde::de::DeserializeOwned;

use super::manifest::context::{Context, ManifestError, field_of_message};
use super::manifest::solver_tables::SolverEntry;
use crate::solve::Solver;
use crate::solve::chain::Chain;
use crate::solve::cmaes::{Cmaes, CmaesSettings};
use crate::solve::de::{De, DeSettings};
use crate::solve::ga::{Ga, GaSettings};
use crate::solve::nelder_mead::{NelderMead, NelderMeadSettings};
use crate::solve::pso::{Pso, PsoSettings};
use crate::solve::random_search::{RandomSearch, RandomSearchSettings};
use crate::solve::sqp::{Sqp, SqpObjective, SqpSettings};

/// A solver of the manifest with its settings.
#[derive(Debug, Clone, PartialEq)]
pub enum SolverKind {
    /// The paper's GA.
    Ga(GaSettings),
    /// argmin's Nelder–Mead.
    NelderMead(NelderMeadSettings),
    /// argmin's particle swarm.
    Pso(PsoSettings),
    /// Sequential QP refinement.
    Sqp(SqpSettings),
    /// Differential evolution (scipy's semantics).
    De(DeSettings),
    /// CMA-ES with restarts.
    Cmaes(CmaesSettings),
    /// Uniform random search.
    RandomSearch(RandomSearchSettings),
    /// A chain of the solvers at these indices (into the manifest's solvers), with budget shares.
    Chain {
        /// Indices of the stages.
        stages: Vec<usize>,
        /// Shares of the budget, summing to 1.
        shares: Vec<f64>,
    },
}

/// A named solver of the manifest.
#[derive(Debug, Clone, PartialEq)]
pub struct SolverSpec {
    /// The CSV label.
    pub name: String,
    /// What it is.
    pub kind: SolverKind,
}

/// The settings of a chain table.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct ChainSettings {
    stages: Vec<String>,
    shares: Vec<f64>,
}

/// Reads every `[[solver]]` table's settings; `source` is the manifest text for error locations.
pub fn specs(
    path: &Path,
    source: &str,
    entries: &[SolverEntry],
) -> Result<Vec<SolverSpec>, ManifestError> {
    let ctx = Context::new(path, source);
    let mut specs = Vec::with_capacity(entries.len());
    for (i, entry) in entries.iter().enumerate() {
        let kind = match entry.kind.as_str() {
            "ga" => SolverKind::Ga(settings(&ctx, i, entry, GaSettings::validate)?),
            "nelder_mead" => {
                SolverKind::NelderMead(settings(&ctx, i, entry, NelderMeadSettings::validate)?)
            }
            "pso" => SolverKind::Pso(settings(&ctx, i, entry, PsoSettings::validate)?),
            "sqp" => SolverKind::Sqp(settings(&ctx, i, entry, SqpSettings::validate)?),
            "de" => SolverKind::De(settings(&ctx, i, entry, DeSettings::validate)?),
            "cmaes" => SolverKind::Cmaes(settings(&ctx, i, entry, CmaesSettings::validate)?),
            "random_search" => {
                SolverKind::RandomSearch(settings(&ctx, i, entry, RandomSearchSettings::validate)?)
            }
            "chain" => chain(&ctx, i, entry, entries)?,
            other => unreachable!("the manifest admits only known kinds, not {other}"),
        };
        specs.push(SolverSpec {
            name: entry.name.clone(),
            kind,
        });
    }
    Ok(specs)
}

/// Deserializes and validates one table's settings.
fn settings<T: DeserializeOwned>(
    ctx: &Context<'_>,
    index: usize,
    entry: &SolverEntry,
    validate: impl Fn(&T) -> Result<(), String>,
) -> Result<T, ManifestError> {
    let value: T = toml::Value::Table(entry.settings.clone())
        .try_into()
        .map_err(|e: toml::de::Error| {
            let message = e.message().trim().to_string();
            let key = field_of_message(&message)
                .filter(|k| entry.settings.contains_key(k.as_str()))
                .or_else(|| failing_key::<T>(&entry.settings));
            match key {
                Some(key) => ctx.key_error(
                    &entry.span,
                    &key,
                    &format!("solver[{index}].{key}"),
                    message,
                ),
                None => ctx.key_error(&entry.span, "kind", &format!("solver[{index}]"), message),
            }
        })?;
    validate(&value).map_err(|message| {
        // A solver's message is `key: what is wrong`; the key becomes the error's field.
        let (key, what) = message.split_once(':').unwrap_or(("", message.as_str()));
        let key = key.trim();
        ctx.key_error(
            &entry.span,
            key,
            &format!("solver[{index}].{key}"),
            what.trim(),
        )
    })?;
    Ok(value)
}

/// The first key whose value alone fails to deserialize (settings default every other field), to
/// locate a type error that serde reports without naming the key.
fn failing_key<T: DeserializeOwned>(table: &toml::Table) -> Option<String> {
    table.iter().find_map(|(key, value)| {
        let mut single = toml::Table::new();
        single.insert(key.clone(), value.clone());
        toml::Value::Table(single)
            .try_into::<T>()
            .is_err()
            .then(|| key.clone())
    })
}

fn chain(
    ctx: &Context<'_>,
    index: usize,
    entry: &SolverEntry,
    entries: &[SolverEntry],
) -> Result<SolverKind, ManifestError> {
    let field = |key: &str| format!("solver[{index}].{key}");
    let raw: ChainSettings = settings(ctx, index, entry, |_: &ChainSettings| Ok(()))?;
    if raw.stages.is_empty() {
        return Err(ctx.key_error(
            &entry.span,
            "stages",
            &field("stages"),
            "a chain needs stages",
        ));
    }
    let mut stages = Vec::new();
    for name in &raw.stages {
        let position = entries
            .iter()
            .position(|e| &e.name == name)
            .ok_or_else(|| {
                ctx.key_error(
                    &entry.span,
                    "stages",
                    &field("stages"),
                    format!("no solver is named {name:?}"),
                )
            })?;
        if entries[position].kind == "chain" {
            return Err(ctx.key_error(
                &entry.span,
                "stages",
                &field("stages"),
                format!("stage {name:?} is itself a chain; chains do not nest"),
            ));
        }
        stages.push(position);
    }
    if raw.shares.len() != stages.len() {
        return Err(ctx.key_error(
            &entry.span,
            "shares",
            &field("shares"),
            format!("{} shares for {} stages", raw.shares.len(), stages.len()),
        ));
    }
    if raw.shares.iter().any(|&s| !(s > 0.0 && s <= 1.0)) {
        return Err(ctx.key_error(
            &entry.span,
            "shares",
            &field("shares"),
            "every share must lie in (0, 1]",
        ));
    }
    let total: f64 = raw.shares.iter().sum();
    if (total - 1.0).abs() > 1e-9 {
        return Err(ctx.key_error(
            &entry.span,
            "shares",
            &field("shares"),
            format!("the shares sum to {total}, not 1"),
        ));
    }
    Ok(SolverKind::Chain {
        stages,
        shares: raw.shares,
    })
}

impl SolverSpec {
    /// The solver itself; `all` are the manifest's solvers, which a chain's stages index.
    pub fn build(&self, all: &[SolverSpec]) -> Box<dyn Solver + Send + Sync> {
        match &self.kind {
            SolverKind::Ga(s) => Box::new(Ga {
                settings: s.clone(),
            }),
            SolverKind::NelderMead(s) => Box::new(NelderMead {
                settings: s.clone(),
            }),
            SolverKind::Pso(s) => Box::new(Pso {
                settings: s.clone(),
            }),
            SolverKind::Sqp(s) => Box::new(Sqp {
                settings: s.clone(),
            }),
            SolverKind::De(s) => Box::new(De {
                settings: s.clone(),
            }),
            SolverKind::Cmaes(s) => Box::new(Cmaes {
                settings: s.clone(),
            }),
            SolverKind::RandomSearch(s) => Box::new(RandomSearch {
                settings: s.clone(),
            }),
            SolverKind::Chain { stages, shares } => Box::new(Chain {
                stages: stages
                    .iter()
                    .zip(shares)
                    .map(|(&i, &share)| (all[i].build(all), share))
                    .collect(),
            }),
        }
    }

    /// True for an `sqp` with `objective = "robust_minimax"` (which needs a `[tolerance]` table).
    pub fn minimizes_robust_worst_case(&self) -> bool {
        matches!(&self.kind, SolverKind::Sqp(s) if s.objective == SqpObjective::RobustMinimax)
    }

    /// The manifest kind.
    pub fn kind_name(&self) -> &'static str {
        match self.kind {
            SolverKind::Ga(_) => "ga",
            SolverKind::NelderMead(_) => "nelder_mead",
            SolverKind::Pso(_) => "pso",
            SolverKind::Sqp(_) => "sqp",
            SolverKind::De(_) => "de",
            SolverKind::Cmaes(_) => "cmaes",
            SolverKind::RandomSearch(_) => "random_search",
            SolverKind::Chain { .. } => "chain",
        }
    }
}
