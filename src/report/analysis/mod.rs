//! Every number of the report, computed from the CSV: per solver and scenario (a configuration;
//! the key can carry sweep values too) the counts, the order statistics of `F` (all runs) and of
//! the max structural error (ok runs only, with the count beside), success rates at error targets,
//! ERT at `F` targets and the error at fixed budgets (both from the exact `anytime.csv`); per pair
//! the test, its Holm-adjusted p and a verdict; the headline; one ranking across scenarios.
//!
//! Rules, stated once here and in the summary's methods line:
//! - Scores (lower is better) are the max structural error of an ok run and
//!   [`FAILED_RUN_PENALTY_DEG`] for a failed one, compared at the error resolution: scores within
//!   it tie ([`stats::resolve`]).
//! - Error targets are [`ERROR_TARGETS_DEG`] and the scenario's own best: the least error of an
//!   ok run there, runs within the error resolution of it counting as reaching it.
//! - Two solvers are compared only when each has at least one ok run in the scenario; otherwise
//!   the verdict is `not_comparable` and no test is run (nor counted in Holm's family).
//! - Paired (every run of each has a run of the other with the same replicate and seed): the
//!   Wilcoxon signed-rank test, its direction the Hodges–Lehmann estimate of `score(a) - score(b)`.
//!   Unpaired: the Mann–Whitney U test, its direction `A12`. Both take their p from the
//!   permutation distribution given the ties where there are ties or few runs ([`stats`]). Holm
//!   within each scenario; verdicts at [`ALPHA`]. A `no_difference` whose test could not reach
//!   [`ALPHA`] with any arrangement of its scores (smallest attainable p above it; Tarone 1990) is
//!   marked as such ([`Pairwise::undetectable`]).
//! - A scenario has a usable design when its best solver's median score is at most
//!   `usable_err_deg` ([`ReportSettings`]); the ranking's Friedman blocks are the scenarios where
//!   every solver ran and a usable design exists, and Friedman's test needs two of them.
//!
//! This file holds the keys, the per-solver statistics, the scenarios, the headline, the ranking
//! and the [`Summary`]; the comparison of two solvers is [`pairwise`], the anytime numbers
//! ([`F` targets](targets) and fixed budgets) [`targets`], how designs hold when built [`built`],
//! all re-exported here.

mod built;
mod pairwise;
mod targets;

use std::collections::BTreeMap;

use super::format::{configuration_label, sig};
use super::stats::{self, Resolution};
use super::{
    ERROR_TARGETS_DEG, FAILED_RUN_PENALTY_DEG, Group, Results, Source, bucket, configuration_slug,
    failed, is_ok, run_order, score, succeeds,
};
use crate::experiment::anytime;
use crate::experiment::manifest::ReportSettings;
use crate::experiment::records::RunRecord;
use crate::model::{Metrics, Status, Turns};
use crate::solve::gap_certifies;

pub use crate::report::results::Key;
pub use built::{Built, BuiltBox, BuiltStats, most_robust};
pub use pairwise::{Pairwise, Test, Verdict, correct, find_pair, pairwise, pairwise_on};
pub use targets::{
    BudgetCell, F_TARGET_RULE, F_TARGET_RULE_SHORT, at_budget, budget_cell, design_at_budget,
    f_attempt, f_hit, fixed_budgets, hardest_f_target,
};

/// Multiples of the best `F` of a scenario (rounded up to the `anytime` grid) at which ERT is
/// reported: three decades above it, two, one, and the best itself.
pub const F_TARGET_DECADES: [i32; 4] = [3, 2, 1, 0];

/// The label of a scenario key: the configuration, then any swept values.
pub fn key_label(key: &Key) -> String {
    let mut label = configuration_label(key.configuration);
    for (field, value) in &key.sweep {
        label.push_str(&format!(", {field} = {value}"));
    }
    label
}

/// A scenario key as a file-name or LaTeX-label part: the configuration's slug, then each swept
/// value (`m1m1m1`, `m1m1m1-objective-min_transmission_deg-35`).
pub fn key_slug(key: &Key) -> String {
    let mut slug = configuration_slug(key.configuration);
    for (field, value) in &key.sweep {
        slug.push_str(&format!("-{}-{value}", field.replace('.', "-")));
    }
    slug
}

/// The error resolution as a [`Resolution`].
pub fn error_resolution(settings: &ReportSettings) -> Resolution {
    Resolution {
        absolute: settings.error_resolution_deg,
        relative: 0.0,
    }
}

/// The statistics of one solver in one scenario.
#[derive(Debug, Clone)]
pub struct GroupStats {
    /// Solver label.
    pub solver: String,
    /// Number of runs.
    pub runs: usize,
    /// Ok runs ([`is_ok`]: status `ok`, solver not failed).
    pub ok: usize,
    /// Runs whose solver failed ([`failed`]), whatever their design's status.
    pub failed: usize,
    /// Runs with status `flipped` (solver not failed).
    pub flipped: usize,
    /// Runs with status `unassembled` (solver not failed).
    pub unassembled: usize,
    /// Runs with status `below_floor` (solver not failed).
    pub below_floor: usize,
    /// Runs with status `unaligned` (solver not failed; only under `alignment = "toe"`).
    pub unaligned: usize,
    /// Evaluations used (`runs.csv` `evaluations`) over all runs.
    pub evaluations: stats::Summary,
    /// Runs that used fewer evaluations than the budget (the solver stopped early).
    pub stopped_early: usize,
    /// Best objective `F` over all runs (what the solver minimizes, whatever the status).
    pub objective: stats::Summary,
    /// `max_err_deg` over the ok runs.
    pub error: stats::Summary,
    /// Bootstrap 95 % CI of the median `max_err_deg` of the ok runs.
    pub error_ci: (f64, f64),
    /// Successful runs (ok, error at most the target) at each error target.
    pub successes: Vec<usize>,
    /// ERT (evaluations) at each `F` target of the scenario.
    pub ert: Vec<f64>,
    /// Runs that reached each `F` target.
    pub f_hits: Vec<usize>,
    /// The error at each fixed budget of the summary.
    pub at_budget: Vec<BudgetCell>,
    /// Median score (see the module docs).
    pub median_score: f64,
    /// Ok runs whose design locks on right turns (`right_locks`).
    pub right_locks: usize,
    /// Median `right_reach_deg` (how far the right wheel turns as the inner wheel before it locks)
    /// of those runs; `NaN` without one.
    pub right_lock_deg: f64,
    /// Ok runs of a minimax solver that stopped uncertified: a certificate gap
    /// (`minimax_gap_deg`) that [`gap_certifies`] rejects (beyond 1e-4 deg of zero, either sign)
    /// or none stated, so their error is not a local optimum's (docs/solvers.md#sqp).
    pub uncertified: usize,
}

/// What an ok run is compared on: its max structural error (the score's), or another measure of
/// its design ([`worst_case_value`]); `None` where the run has none.
pub type Value = fn(&RunRecord) -> Option<f64>;

/// An ok run's max structural error: what [`score`] ranks.
pub fn error_value(run: &RunRecord) -> Option<f64> {
    Some(run.max_err_deg)
}

/// An ok run's worst case when built (`tol_worst_err_deg`); `None` when it was not analysed.
pub fn worst_case_value(run: &RunRecord) -> Option<f64> {
    run.tol_worst_err_deg
}

/// Ok runs with a value, and all runs, of a group.
fn ok_count(group: &Group, value: Value) -> (usize, usize) {
    (ok_values(&group.runs, value).len(), group.runs.len())
}

/// The values of the ok runs that have one.
fn ok_values(runs: &[RunRecord], value: Value) -> Vec<f64> {
    runs.iter().filter(|r| is_ok(r)).filter_map(value).collect()
}

impl GroupStats {
    /// The statistics of a group.
    pub fn of(
        group: &Group,
        error_targets: &[(String, f64)],
        f_targets: &[(String, i32)],
        budgets: &[u64],
    ) -> GroupStats {
        let count = |s: Status| {
            group
                .runs
                .iter()
                .filter(|r| r.status == s && !failed(r))
                .count()
        };
        let objectives: Vec<f64> = group.runs.iter().map(|r| r.objective).collect();
        let errors = ok_values(&group.runs, error_value);
        let successes = error_targets
            .iter()
            .map(|(_, t)| group.runs.iter().filter(|r| succeeds(r, *t)).count())
            .collect();
        let attempts = |k: i32| -> Vec<stats::Attempt> {
            group
                .runs
                .iter()
                .zip(&group.anytime)
                .map(|(r, rows)| f_attempt(r, rows, k))
                .collect()
        };
        let ert = f_targets
            .iter()
            .map(|(_, k)| stats::ert(&attempts(*k)))
            .collect();
        let f_hits = f_targets
            .iter()
            .map(|(_, k)| attempts(*k).iter().filter(|a| a.hit.is_some()).count())
            .collect();
        let at_budget = (0..budgets.len())
            .map(|j| budget_cell(group, budgets, j).0)
            .collect();
        let used: Vec<f64> = group.runs.iter().map(|r| r.evaluations as f64).collect();
        let budget = budgets.last().copied().unwrap_or(u64::MAX);
        let reach: Vec<f64> = group
            .runs
            .iter()
            .filter(|r| is_ok(r) && r.right_locks)
            .map(|r| r.right_reach_deg)
            .collect();
        GroupStats {
            solver: group.solver.clone(),
            runs: group.runs.len(),
            ok: group.runs.iter().filter(|r| is_ok(r)).count(),
            failed: group.runs.iter().filter(|r| failed(r)).count(),
            flipped: count(Status::Flipped),
            unassembled: count(Status::Unassembled),
            below_floor: count(Status::BelowFloor),
            unaligned: count(Status::Unaligned),
            evaluations: stats::Summary::of(&used),
            stopped_early: group.runs.iter().filter(|r| r.evaluations < budget).count(),
            objective: stats::Summary::of(&objectives),
            error: stats::Summary::of(&errors),
            error_ci: stats::bootstrap_median_ci(&errors),
            successes,
            ert,
            f_hits,
            at_budget,
            median_score: stats::median(&group.runs.iter().map(score).collect::<Vec<_>>()),
            right_locks: reach.len(),
            right_lock_deg: stats::median(&reach),
            uncertified: group
                .runs
                .iter()
                .filter(|r| {
                    is_ok(r) && matches!(r.objective_kind.as_str(), "minimax" | "robust_minimax")
                })
                .filter(|r| !r.minimax_gap_deg.is_some_and(gap_certifies))
                .count(),
        }
    }
}

/// The headline of one scenario: its best solver and those not significantly worse.
#[derive(Debug, Clone, PartialEq)]
pub struct Headline {
    /// Index (into the scenario's groups) of the best solver: lowest median score (ties within the
    /// resolution broken by more ok runs, then manifest order), among solvers with an ok run.
    pub best: Option<usize>,
    /// Other solvers with an ok run that the best does not beat (Holm, tie-aware).
    pub not_worse: Vec<usize>,
    /// True when the best solver's median score is at most `usable_err_deg`: the scenario has a
    /// usable design.
    pub usable: bool,
}

/// The tables of one scenario.
#[derive(Debug, Clone)]
pub struct ScenarioSummary {
    /// What it is about.
    pub key: Key,
    /// The error targets (label, degrees): [`ERROR_TARGETS_DEG`], then the scenario's best.
    pub error_targets: Vec<(String, f64)>,
    /// The `F` targets (label, grid index) of ERT.
    pub f_targets: Vec<(String, i32)>,
    /// One row per solver.
    pub groups: Vec<GroupStats>,
    /// Every pair of solvers, in solver order, Holm-corrected within the scenario.
    pub pairs: Vec<Pairwise>,
    /// The headline.
    pub headline: Headline,
    /// How the designs hold when built; `None` when the report has no tolerance columns.
    pub built: Option<Built>,
    /// The variables that the ok results sit on a bound of (`runs.csv` `on_bounds`), each with
    /// its count of ok runs, in variable order, and the ok runs; empty when none does.
    pub on_bounds: (Vec<(String, usize)>, usize),
}

/// How many of `runs` have each variable on a bound (their `on_bounds`), in the order of the
/// union design vector.
fn on_bounds_counts(runs: &[&RunRecord]) -> Vec<(String, usize)> {
    crate::model::VARIABLE_NAMES
        .iter()
        .map(|&name| {
            let n = runs
                .iter()
                .filter(|r| r.on_bounds.split(';').any(|v| v == name))
                .count();
            (name.to_string(), n)
        })
        .filter(|&(_, n)| n > 0)
        .collect()
}

impl ScenarioSummary {
    /// The comparison of two solvers (in either order) and whether it is stored as `(a, b)`.
    pub fn pair(&self, a: &str, b: &str) -> Option<(&Pairwise, bool)> {
        find_pair(&self.pairs, a, b)
    }
}

/// The best design of a configuration, re-evaluated.
#[derive(Debug, Clone)]
pub struct BestDesign {
    /// The configuration and sweep point.
    pub key: Key,
    /// The run that found it.
    pub run: RunRecord,
    /// Its metrics, recomputed from the design and the manifest.
    pub metrics: Metrics,
}

/// Why a scenario is not a block of the ranking.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LeftOut {
    /// Some solver has no runs there.
    MissingSolver,
    /// No solver has an ok run there.
    NoOkRun,
    /// The best solver's median score is above `usable_err_deg`.
    NotUsable,
}

/// One ranking across scenarios.
#[derive(Debug, Clone, PartialEq)]
pub struct Ranking {
    /// The solvers.
    pub solvers: Vec<String>,
    /// Scenarios used as Friedman blocks: every solver has runs there and the best solver's
    /// median score is at most `usable_err_deg` (a usable design).
    pub blocks: usize,
    /// The other scenarios, with the reason, in scenario order.
    pub left_out: Vec<(Key, LeftOut)>,
    /// Friedman's test on the median scores (resolved), when there are two solvers and two blocks.
    pub friedman: Option<stats::Friedman>,
    /// Per solver: pairwise verdicts won, tied (no difference), lost, not comparable.
    pub record: Vec<[usize; 4]>,
}

/// Everything `summary.md`, `summary.tex`, `stats.csv` and `comparisons.csv` show.
#[derive(Debug, Clone)]
pub struct Summary {
    /// Manifest name.
    pub name: String,
    /// Manifest description.
    pub description: String,
    /// The folders read.
    pub sources: Vec<Source>,
    /// Budget per run (evaluations).
    pub budget: u64,
    /// Number of runs in `runs.csv`.
    pub runs: usize,
    /// The resolutions and the usable error.
    pub settings: ReportSettings,
    /// True when the objective covers left turns only (`turns = "left"`): a design's right-turn
    /// lock is then invisible to its status, and the headline states it.
    pub left_turns_only: bool,
    /// Fixed budgets of the fixed-budget table (the fixed budgets below the manifest's, then it).
    pub budgets: Vec<u64>,
    /// Per scenario.
    pub scenarios: Vec<ScenarioSummary>,
    /// The ranking across scenarios.
    pub ranking: Ranking,
    /// Best design per configuration.
    pub best: Vec<BestDesign>,
    /// Solvers whose runs minimize the dense-sweep max error instead of `F` (`objective_kind =
    /// minimax`, docs/objective.md#minimax-over-the-dense-sweep), in order of first appearance: the tables mark them.
    pub minimax_solvers: Vec<String>,
    /// Solvers whose runs minimize the first-order worst case over the tolerance box
    /// (`objective_kind = robust_minimax`, docs/tolerance.md#the-robust-refinement): marked too.
    pub robust_solvers: Vec<String>,
    /// The tolerance box of the `tol_` columns; `None` when no run has them (then no scenario
    /// has [`ScenarioSummary::built`]).
    pub built_box: Option<BuiltBox>,
}

/// The `F` targets of a scenario: [`F_TARGET_DECADES`] decades above its best `F` seen rounded
/// up to the grid ([`hardest_f_target`]; 8 grid steps a decade), without repeats.
fn f_targets(groups: &[Group]) -> Vec<(String, i32)> {
    let Some(hardest) = hardest_f_target(groups) else {
        return Vec::new();
    };
    let mut out: Vec<(String, i32)> = Vec::new();
    for j in F_TARGET_DECADES {
        let k = (hardest + 8 * j).min(anytime::K_MAX);
        if out.iter().all(|(_, other)| *other != k) {
            out.push((format!("F ≤ {}", sig(anytime::target(k), 3)), k));
        }
    }
    out
}

/// The error targets of a scenario: [`ERROR_TARGETS_DEG`], then its best, the least error of an
/// ok run there (labelled `best 0.0901°`), reached by the runs within `resolution_deg` of it.
fn error_targets(groups: &[Group], resolution_deg: f64) -> Vec<(String, f64)> {
    let mut targets: Vec<(String, f64)> = ERROR_TARGETS_DEG
        .iter()
        .map(|&t| (format!("{t}°"), t))
        .collect();
    let best = groups
        .iter()
        .flat_map(|g| &g.runs)
        .filter(|r| is_ok(r) && r.max_err_deg.is_finite())
        .map(|r| r.max_err_deg)
        .min_by(f64::total_cmp);
    if let Some(best) = best {
        targets.push((format!("best {}°", sig(best, 3)), best + resolution_deg));
    }
    targets
}

/// The headline of a scenario.
fn headline(
    groups: &[GroupStats],
    pairs: &[Pairwise],
    resolution: Resolution,
    usable_err_deg: f64,
) -> Headline {
    let mut candidates: Vec<usize> = (0..groups.len()).filter(|&i| groups[i].ok > 0).collect();
    // Sorting needs a total order, which "within the resolution of each other" is not (it is not
    // transitive): median scores tie when they fall in one resolution-wide bucket.
    let resolved = |x: f64| bucket(x, resolution.absolute);
    candidates.sort_by(|&i, &j| {
        let (si, sj) = (groups[i].median_score, groups[j].median_score);
        resolved(si)
            .total_cmp(&resolved(sj))
            .then(groups[j].ok.cmp(&groups[i].ok))
            .then(i.cmp(&j))
    });
    let Some(&best) = candidates.first() else {
        return Headline {
            best: None,
            not_worse: Vec::new(),
            usable: false,
        };
    };
    let name = &groups[best].solver;
    let not_worse = candidates[1..]
        .iter()
        .copied()
        .filter(|&i| {
            let other = &groups[i].solver;
            !pairs.iter().any(|p| {
                (p.a == *name && p.b == *other && p.verdict == Verdict::ABetter)
                    || (p.b == *name && p.a == *other && p.verdict == Verdict::BBetter)
            })
        })
        .collect();
    Headline {
        best: Some(best),
        not_worse,
        usable: groups[best].median_score <= usable_err_deg,
    }
}

/// The ranking across scenarios.
fn ranking(solvers: &[String], scenarios: &[ScenarioSummary], resolution: Resolution) -> Ranking {
    let mut blocks = Vec::new();
    let mut left_out = Vec::new();
    for s in scenarios {
        let medians: Option<Vec<f64>> = solvers
            .iter()
            .map(|name| {
                s.groups
                    .iter()
                    .find(|g| &g.solver == name)
                    .map(|g| g.median_score)
            })
            .collect();
        let why = match (medians, s.headline.best) {
            (None, _) => LeftOut::MissingSolver,
            (Some(_), None) => LeftOut::NoOkRun,
            (Some(m), Some(_)) if s.headline.usable => {
                blocks.push(stats::resolve(&m, resolution));
                continue;
            }
            (Some(_), Some(_)) => LeftOut::NotUsable,
        };
        left_out.push((s.key.clone(), why));
    }
    let mut record = vec![[0usize; 4]; solvers.len()];
    let index: BTreeMap<&str, usize> = solvers
        .iter()
        .enumerate()
        .map(|(i, s)| (s.as_str(), i))
        .collect();
    for s in scenarios {
        for p in &s.pairs {
            let (Some(&a), Some(&b)) = (index.get(p.a.as_str()), index.get(p.b.as_str())) else {
                continue;
            };
            let (ra, rb) = match p.verdict {
                Verdict::ABetter => (0, 2),
                Verdict::BBetter => (2, 0),
                Verdict::NoDifference => (1, 1),
                Verdict::NotComparable => (3, 3),
            };
            record[a][ra] += 1;
            record[b][rb] += 1;
        }
    }
    Ranking {
        solvers: solvers.to_vec(),
        blocks: blocks.len(),
        left_out,
        // One block ranks the solvers once: nothing for a test across configurations to test.
        friedman: if solvers.len() >= 2 && blocks.len() >= 2 {
            stats::friedman(&blocks)
        } else {
            None
        },
        record,
    }
}

impl Summary {
    /// Computes every table of a results folder (or folders).
    pub fn of(results: &Results) -> Summary {
        let resolution = error_resolution(&results.settings);
        let budgets = fixed_budgets(results.manifest.budget);
        let grouped = results.grouped();
        let built_box = BuiltBox::of(results);
        let scenarios: Vec<ScenarioSummary> = grouped
            .iter()
            .map(|c| {
                let f_targets = f_targets(&c.groups);
                let error_targets = error_targets(&c.groups, results.settings.error_resolution_deg);
                let groups: Vec<GroupStats> = c
                    .groups
                    .iter()
                    .map(|g| GroupStats::of(g, &error_targets, &f_targets, &budgets))
                    .collect();
                let mut pairs = Vec::new();
                for (i, a) in c.groups.iter().enumerate() {
                    for b in &c.groups[i + 1..] {
                        pairs.push(pairwise(a, b, resolution));
                    }
                }
                correct(&mut pairs);
                let headline =
                    headline(&groups, &pairs, resolution, results.settings.usable_err_deg);
                let built = built_box
                    .map(|_| Built::of(&c.groups, headline.best, &results.settings, resolution));
                let ok_runs: Vec<&RunRecord> = c
                    .groups
                    .iter()
                    .flat_map(|g| &g.runs)
                    .filter(|r| is_ok(r))
                    .collect();
                ScenarioSummary {
                    key: c.key(),
                    error_targets,
                    f_targets,
                    groups,
                    pairs,
                    headline,
                    built,
                    on_bounds: (on_bounds_counts(&ok_runs), ok_runs.len()),
                }
            })
            .collect();
        let best = grouped
            .iter()
            .filter_map(|c| {
                let run = c
                    .groups
                    .iter()
                    .flat_map(|g| &g.runs)
                    .min_by(|a, b| run_order(a, b, &results.settings))?
                    .clone();
                let metrics = results.metrics(&run)?;
                Some(BestDesign {
                    key: c.key(),
                    run,
                    metrics,
                })
            })
            .collect();
        let ranking = ranking(&results.solvers(), &scenarios, resolution);
        Summary {
            name: results.manifest.name.clone(),
            description: results.manifest.description.clone(),
            sources: results.sources.clone(),
            budget: results.manifest.budget,
            runs: results.runs.len(),
            settings: results.settings,
            left_turns_only: results.manifest.objective.turns == Turns::Left,
            budgets,
            scenarios,
            ranking,
            best,
            minimax_solvers: minimax_solvers(results),
            robust_solvers: solvers_minimizing(results, "robust_minimax"),
            built_box,
        }
    }
}

/// The solvers (in order of first appearance) with a run whose `objective_kind` is `minimax`.
fn minimax_solvers(results: &Results) -> Vec<String> {
    solvers_minimizing(results, "minimax")
}

/// The solvers (in order of first appearance) with a run whose `objective_kind` is `kind`.
fn solvers_minimizing(results: &Results, kind: &str) -> Vec<String> {
    let mut solvers: Vec<String> = Vec::new();
    for run in &results.runs {
        if run.objective_kind == kind && !solvers.contains(&run.solver) {
            solvers.push(run.solver.clone());
        }
    }
    solvers
}

/// `FAILED_RUN_PENALTY_DEG` as the rendering prints it.
pub fn failed_score_label() -> String {
    format!("{FAILED_RUN_PENALTY_DEG}")
}
