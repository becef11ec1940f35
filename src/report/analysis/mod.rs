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

use std::collections::BTreeMap;

use super::format::{configuration_label, sig};
use super::stats::{self, MannWhitney, PMethod, Resolution, Wilcoxon};
use super::{
    ALPHA, ERROR_TARGETS_DEG, FAILED_RUN_PENALTY_DEG, Group, Results, Source, bucket,
    configuration_slug, failed, is_ok, run_order, score, score_with, succeeds,
};
use crate::experiment::anytime;
use crate::experiment::manifest::ReportSettings;
use crate::experiment::records::{AnytimeRecord, RunRecord};
use crate::model::tolerance::{Adjust, Tolerance};
use crate::model::{Configuration, Metrics, Status, Turns};

/// Multiples of the best `F` of a scenario (rounded up to the `anytime` grid) at which ERT is
/// reported: three decades above it, two, one, and the best itself.
pub const F_TARGET_DECADES: [i32; 4] = [3, 2, 1, 0];

/// What a row of the report is about: a configuration and, for a sweep, the swept values (dotted
/// field, value as written); empty without a sweep.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub struct Key {
    /// The configuration.
    pub configuration: Configuration,
    /// Swept fields and their values.
    pub sweep: Vec<(String, String)>,
}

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

/// The designs of a solver's runs at a fixed budget ([`design_at_budget`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BudgetCell {
    /// Runs with a design by the budget.
    pub runs: usize,
    /// Of them, runs whose design was ok then.
    pub ok: usize,
    /// Median max error of those ok designs (`NaN` without one).
    pub median_err: f64,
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
}

/// The verdict of a comparison (`comparisons.csv` spelling by [`Verdict::as_str`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// `a` has lower scores.
    ABetter,
    /// `b` has lower scores.
    BBetter,
    /// No significant difference at [`ALPHA`] after Holm.
    NoDifference,
    /// Either has no ok run: nothing was tested.
    NotComparable,
}

impl Verdict {
    /// The CSV spelling.
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::ABetter => "a_better",
            Verdict::BBetter => "b_better",
            Verdict::NoDifference => "no_difference",
            Verdict::NotComparable => "not_comparable",
        }
    }
}

/// The test behind a comparison.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Test {
    /// Paired runs: Wilcoxon signed-rank on the resolved differences.
    Wilcoxon(Wilcoxon),
    /// Unpaired runs: Mann–Whitney U on the resolved scores.
    MannWhitney(MannWhitney),
}

impl Test {
    /// Its two-sided p-value.
    pub fn p(&self) -> f64 {
        match self {
            Test::Wilcoxon(w) => w.p,
            Test::MannWhitney(m) => m.p,
        }
    }

    /// Its name.
    pub fn name(&self) -> &'static str {
        match self {
            Test::Wilcoxon(_) => "wilcoxon",
            Test::MannWhitney(_) => "mann_whitney",
        }
    }

    /// How its p-value was computed.
    pub fn method(&self) -> PMethod {
        match self {
            Test::Wilcoxon(w) => w.method,
            Test::MannWhitney(m) => m.method,
        }
    }

    /// The smallest two-sided p-value any arrangement of its scores gives.
    pub fn min_attainable_p(&self) -> f64 {
        match self {
            Test::Wilcoxon(w) => w.min_attainable_p,
            Test::MannWhitney(m) => m.min_attainable_p,
        }
    }
}

/// A comparison of two solvers in one scenario.
#[derive(Debug, Clone)]
pub struct Pairwise {
    /// First solver.
    pub a: String,
    /// Second solver.
    pub b: String,
    /// Ok runs with a value (every ok run, for the error) and all runs of `a`.
    pub ok_a: (usize, usize),
    /// Ok runs with a value and all runs of `b`.
    pub ok_b: (usize, usize),
    /// Median value (max error, or what [`pairwise_on`] compares) of the ok runs of `a` (`NaN`
    /// without one).
    pub median_a: f64,
    /// Median value of the ok runs of `b`.
    pub median_b: f64,
    /// True when the runs pair up by replicate and seed.
    pub paired: bool,
    /// Number of pairs (0 when unpaired).
    pub pairs: usize,
    /// The test, when comparable.
    pub test: Option<Test>,
    /// Holm-adjusted p of the test.
    pub p_holm: Option<f64>,
    /// Hodges–Lehmann estimate of `score(a) - score(b)` (paired only; degrees).
    pub hodges_lehmann: Option<f64>,
    /// `A12 = P(score(a) < score(b)) + 0.5 P(tie)`, on resolved scores (when comparable).
    pub a12: Option<f64>,
    /// The verdict.
    pub verdict: Verdict,
    /// True when both have an ok run, each with a value ([`pairwise_on`]): a pair that is not is
    /// `not_comparable` and untested.
    pub comparable: bool,
}

impl Pairwise {
    /// Why a `no_difference` says nothing, when it says nothing: its test's smallest attainable p
    /// exceeds [`ALPHA`], so no arrangement of these scores could have been significant (Tarone
    /// 1990). `None` for any other verdict or a test that could have rejected.
    pub fn undetectable(&self) -> Option<String> {
        let test = self.test?;
        let least = test.min_attainable_p();
        if self.verdict != Verdict::NoDifference || least <= ALPHA {
            return None;
        }
        let least = sig(least, 3);
        Some(match test {
            Test::Wilcoxon(w) if w.n == 0 => {
                format!("every pair ties: nothing to test, smallest attainable p = {least}")
            }
            Test::Wilcoxon(w) => format!(
                "too few untied pairs to detect a difference: {} of {}, smallest attainable p = \
                 {least}",
                w.n,
                w.n + w.zeros
            ),
            Test::MannWhitney(m) => format!(
                "too few runs to detect a difference given their ties: {} and {}, smallest \
                 attainable p = {least}",
                m.n1, m.n2
            ),
        })
    }

    /// The verdict's CSV spelling, followed by [`Pairwise::undetectable`]'s reason when there is
    /// one: `no_difference (too few untied pairs to detect a difference: 3 of 30, ...)`.
    pub fn verdict_label(&self) -> String {
        match self.undetectable() {
            Some(why) => format!("{} ({why})", self.verdict.as_str()),
            None => self.verdict.as_str().to_string(),
        }
    }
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

/// The runs of two groups paired by (replicate, seed), as indices `(in a, in b)`, when every run
/// of each has exactly one partner; `None` otherwise.
fn pairing(a: &Group, b: &Group) -> Option<Vec<(usize, usize)>> {
    if a.runs.len() != b.runs.len() {
        return None;
    }
    a.runs
        .iter()
        .enumerate()
        .map(|(i, run)| {
            let mut partners = b
                .runs
                .iter()
                .enumerate()
                .filter(|(_, o)| o.replicate == run.replicate && o.seed == run.seed);
            let (j, _) = partners.next()?;
            if partners.next().is_some() {
                return None;
            }
            Some((i, j))
        })
        .collect()
}

/// Compares two groups on their scores (no correction yet; the verdict is set by [`correct`]).
pub fn pairwise(a: &Group, b: &Group, resolution: Resolution) -> Pairwise {
    pairwise_on(a, b, resolution, error_value)
}

/// [`pairwise`] on another value of an ok run, scored by [`score_with`] (failed runs at the
/// penalty, as in [`pairwise`]); the medians are of the ok runs' values. Two groups are
/// comparable when each has an ok run and every ok run of both has a value.
pub fn pairwise_on(a: &Group, b: &Group, resolution: Resolution, value: Value) -> Pairwise {
    let (ok_a, ok_b) = (ok_count(a, value), ok_count(b, value));
    let scores = |g: &Group| -> Option<Vec<f64>> {
        g.runs.iter().map(|r| score_with(r, value(r))).collect()
    };
    let (scores_a, scores_b) = (scores(a), scores(b));
    let comparable = ok_a.0 > 0 && ok_b.0 > 0 && scores_a.is_some() && scores_b.is_some();
    let pairing = pairing(a, b);
    let mut out = Pairwise {
        a: a.solver.clone(),
        b: b.solver.clone(),
        ok_a,
        ok_b,
        median_a: stats::median(&ok_values(&a.runs, value)),
        median_b: stats::median(&ok_values(&b.runs, value)),
        paired: pairing.is_some(),
        pairs: pairing.as_ref().map_or(0, Vec::len),
        test: None,
        p_holm: None,
        hodges_lehmann: None,
        a12: None,
        verdict: Verdict::NotComparable,
        comparable,
    };
    let (true, Some(scores_a), Some(scores_b)) = (comparable, scores_a, scores_b) else {
        return out;
    };
    let pooled = stats::resolve(&[scores_a.clone(), scores_b.clone()].concat(), resolution);
    let (ra, rb) = pooled.split_at(scores_a.len());
    out.a12 = stats::a12_lower_better(ra, rb);
    match pairing {
        Some(pairs) => {
            let x: Vec<f64> = pairs.iter().map(|&(i, _)| scores_a[i]).collect();
            let y: Vec<f64> = pairs.iter().map(|&(_, j)| scores_b[j]).collect();
            let d = stats::resolved_differences(&x, &y, resolution);
            out.hodges_lehmann = Some(stats::hodges_lehmann(&d) + 0.0);
            out.test = stats::wilcoxon_of_differences(&d).map(Test::Wilcoxon);
        }
        None => out.test = stats::mann_whitney_u(ra, rb).map(Test::MannWhitney),
    }
    out
}

/// Holm-corrects the tests of a family of comparisons (the comparable ones) and sets each verdict:
/// significant at [`ALPHA`] in the direction of the test's own estimate (Hodges–Lehmann when
/// paired, `A12` when not); a zero estimate is no difference.
pub fn correct(family: &mut [Pairwise]) {
    let tested: Vec<(usize, f64)> = family
        .iter()
        .enumerate()
        .filter_map(|(i, c)| c.test.map(|t| (i, t.p())))
        .collect();
    let adjusted = stats::holm(&tested.iter().map(|(_, p)| *p).collect::<Vec<_>>());
    for ((i, _), p) in tested.iter().zip(adjusted) {
        let c = &mut family[*i];
        c.p_holm = Some(p);
        let direction = match c.test {
            Some(Test::Wilcoxon(_)) => -c.hodges_lehmann.unwrap_or(0.0),
            _ => c.a12.unwrap_or(0.5) - 0.5,
        };
        c.verdict = if p > ALPHA || direction == 0.0 {
            Verdict::NoDifference
        } else if direction > 0.0 {
            Verdict::ABetter
        } else {
            Verdict::BBetter
        };
    }
    for c in family.iter_mut().filter(|c| c.test.is_none()) {
        c.verdict = if c.comparable {
            Verdict::NoDifference
        } else {
            Verdict::NotComparable
        };
    }
}

/// The rule by which a run reaches an `F` target, as the ERT table's caption and the ECDF and
/// ERT figures state it ([`f_attempt`] applies it).
pub const F_TARGET_RULE: &str = "a run reaches an F target when its recorded best-so-far F is at \
     most the target, whatever its final design's status";

/// The same rule, short enough for a figure's subtitle.
pub const F_TARGET_RULE_SHORT: &str = "hit: best-so-far F <= target, whatever the final status";

/// The hitting time of grid target `k` of a run, from its `anytime.csv` rows.
pub fn f_hit(rows: &[AnytimeRecord], k: i32) -> Option<u64> {
    let t = anytime::target(k);
    rows.iter()
        .find(|r| r.kind == "target" && r.target_objective == Some(t))
        .map(|r| r.evaluations)
}

/// The attempt of a run at grid target `k` of `F`, by [`F_TARGET_RULE`]: hit at the first
/// evaluation whose best-so-far `F` is at most `T_k` (its `anytime.csv` target row), whatever the
/// status of the run's final design; otherwise it spent all its evaluations. The one rule of the
/// ERT table and of the ECDF and ERT figures.
pub fn f_attempt(run: &RunRecord, rows: &[AnytimeRecord], k: i32) -> stats::Attempt {
    stats::Attempt {
        hit: f_hit(rows, k),
        evaluations: run.evaluations,
    }
}

/// The grid index of the hardest `F` target any run of the groups hit (the least `target` row;
/// its `T_k` is the best `F` seen rounded up to the grid), whatever the runs' statuses; `None`
/// without a target row. The ERT table's targets and the figures' start from it.
pub fn hardest_f_target(groups: &[Group]) -> Option<i32> {
    groups
        .iter()
        .flat_map(|g| g.anytime.iter().flatten())
        .filter(|r| r.kind == "target")
        .filter_map(|r| r.target_objective)
        .map(anytime::index_at_or_above)
        .min()
}

/// The row of the best-so-far design at `budget` (the run's end once it has stopped).
pub fn at_budget(rows: &[AnytimeRecord], budget: u64) -> Option<&AnytimeRecord> {
    rows.iter()
        .filter(|r| r.kind == "budget" && r.budget.is_some_and(|b| b <= budget))
        .max_by_key(|r| r.budget)
}

/// A run's design at a fixed budget as `(ok, max_err_deg)`: at the run's end (`end`, the last
/// column of the fixed-budget table), or at a budget it did not pass (it stopped before), its
/// result as `runs.csv` records it (ok by [`is_ok`]; for a chain the last stage's result, for a
/// minimax solver its preferred design); before that, the best-so-far (lowest `F`) design of
/// `anytime.csv`'s budget row with the largest budget not above it. `None` when the run had
/// evaluated nothing by then. The one rule of the fixed-budget table and figure.
pub fn design_at_budget(
    run: &RunRecord,
    rows: &[AnytimeRecord],
    budget: u64,
    end: bool,
) -> Option<(bool, f64)> {
    if end || run.evaluations <= budget {
        return Some((is_ok(run), run.max_err_deg));
    }
    let row = at_budget(rows, budget)?;
    Some((row.status == Some(Status::Ok), row.max_err_deg?))
}

/// The budgets of the fixed-budget table and figure: [`anytime::FIXED_BUDGETS`] below the
/// manifest's `budget`, then `budget` itself, which stands for each run's end ([`budget_cell`]).
pub fn fixed_budgets(budget: u64) -> Vec<u64> {
    let mut budgets: Vec<u64> = anytime::FIXED_BUDGETS
        .iter()
        .copied()
        .filter(|&b| b < budget)
        .collect();
    budgets.push(budget);
    budgets
}

/// The designs of a group's runs at the `j`-th of `budgets` (the last is the run's end):
/// [`design_at_budget`] of each run, summarized.
pub fn budget_cell(group: &Group, budgets: &[u64], j: usize) -> (BudgetCell, Vec<f64>) {
    let end = j + 1 == budgets.len();
    let designs: Vec<(bool, f64)> = group
        .runs
        .iter()
        .zip(&group.anytime)
        .filter_map(|(run, rows)| design_at_budget(run, rows, budgets[j], end))
        .collect();
    let ok: Vec<f64> = designs.iter().filter(|d| d.0).map(|d| d.1).collect();
    (
        BudgetCell {
            runs: designs.len(),
            ok: ok.len(),
            median_err: stats::median(&ok),
        },
        ok,
    )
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

/// The comparison of two solvers among `pairs` (in either order) and whether it is stored as
/// `(a, b)`.
pub fn find_pair<'p>(pairs: &'p [Pairwise], a: &str, b: &str) -> Option<(&'p Pairwise, bool)> {
    pairs.iter().find_map(|p| {
        if p.a == a && p.b == b {
            Some((p, true))
        } else if p.a == b && p.b == a {
            Some((p, false))
        } else {
            None
        }
    })
}

/// The tolerance box of a report's `tol_` columns, as its folders' manifests state it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BuiltBox {
    /// Every folder with a `[tolerance]` table states this one.
    Stated(Tolerance),
    /// No folder's manifest has the table (the columns came from elsewhere).
    Unstated,
    /// The folders' tables differ.
    Differing,
}

impl BuiltBox {
    /// The box of `results`' tolerance columns; `None` when no run has `tol_worst_err_deg`.
    pub fn of(results: &Results) -> Option<BuiltBox> {
        if !results.runs.iter().any(|r| r.tol_worst_err_deg.is_some()) {
            return None;
        }
        let boxes: Vec<Tolerance> = results.sources.iter().filter_map(|s| s.tolerance).collect();
        Some(match boxes.split_first() {
            None => BuiltBox::Unstated,
            Some((first, rest)) if rest.iter().all(|t| t == first) => BuiltBox::Stated(*first),
            Some(_) => BuiltBox::Differing,
        })
    }

    /// The box as the headline, captions and figures name it: `±0.05 cm / ±0.1°`.
    pub fn label(&self) -> String {
        match self {
            BuiltBox::Stated(t) => format!("±{} cm / ±{}°", t.length, t.angle),
            BuiltBox::Unstated => "the box in manifest.toml".into(),
            BuiltBox::Differing => "the boxes in the folders' manifest.toml (they differ)".into(),
        }
    }

    /// What was done to a built linkage before it was measured, for the captions.
    pub fn adjustment(&self) -> &'static str {
        match self {
            BuiltBox::Stated(t) if t.adjust == Adjust::None => "as built, not adjusted",
            BuiltBox::Stated(_) => "after the toe adjustment",
            _ => "after the adjustment its manifest names",
        }
    }
}

/// How one solver's designs hold when built, in one scenario: the `tol_` columns of its ok runs.
#[derive(Debug, Clone)]
pub struct BuiltStats {
    /// Solver label.
    pub solver: String,
    /// Number of runs.
    pub runs: usize,
    /// Ok runs whose design was analysed over the box.
    pub analysed: usize,
    /// Its best design: the ok run first in [`run_order`], the run the report ranks best.
    pub best: Option<RunRecord>,
    /// Its median design: the lower median of its ok runs in [`run_order`] (of `n`, the one at
    /// `(n - 1) / 2` from 0), so that it is one real design, not an average of two.
    pub median: Option<RunRecord>,
    /// Median `tol_worst_err_deg` over the analysed ok runs (`NaN` without one).
    pub median_worst: f64,
}

impl BuiltStats {
    /// The statistics of a group.
    pub fn of(group: &Group, settings: &ReportSettings) -> BuiltStats {
        let mut ok: Vec<&RunRecord> = group.runs.iter().filter(|r| is_ok(r)).collect();
        ok.sort_by(|a, b| run_order(a, b, settings));
        let worst = ok_values(&group.runs, worst_case_value);
        BuiltStats {
            solver: group.solver.clone(),
            runs: group.runs.len(),
            analysed: worst.len(),
            best: ok.first().map(|r| (*r).clone()),
            median: ok.get(ok.len().saturating_sub(1) / 2).map(|r| (*r).clone()),
            median_worst: stats::median(&worst),
        }
    }
}

/// How the designs of one scenario hold when built.
#[derive(Debug, Clone)]
pub struct Built {
    /// One row per solver, in the scenario's order.
    pub groups: Vec<BuiltStats>,
    /// Every pair compared on the worst case ([`pairwise_on`] with [`worst_case_value`]),
    /// Holm-corrected within the scenario as a family of its own.
    pub pairs: Vec<Pairwise>,
    /// The most robust solver ([`most_robust`]), when one has an analysed ok run.
    pub robust: Option<usize>,
}

impl Built {
    /// The designs of one scenario, `best` the index of its headline's best solver.
    fn of(
        groups: &[Group],
        best: Option<usize>,
        settings: &ReportSettings,
        resolution: Resolution,
    ) -> Built {
        let stats: Vec<BuiltStats> = groups.iter().map(|g| BuiltStats::of(g, settings)).collect();
        let mut pairs = Vec::new();
        for (i, a) in groups.iter().enumerate() {
            for b in &groups[i + 1..] {
                pairs.push(pairwise_on(a, b, resolution, worst_case_value));
            }
        }
        correct(&mut pairs);
        let robust = most_robust(&stats, best, resolution);
        Built {
            groups: stats,
            pairs,
            robust,
        }
    }
}

/// The most robust solver: the lowest median worst case over its analysed ok runs, medians in one
/// bucket of the error resolution tying; a tie goes to the headline's `best` (the most accurate
/// is then also the most robust), then to more analysed runs, then to the manifest's order.
pub fn most_robust(
    groups: &[BuiltStats],
    best: Option<usize>,
    resolution: Resolution,
) -> Option<usize> {
    let resolved = |i: usize| bucket(groups[i].median_worst, resolution.absolute);
    (0..groups.len())
        .filter(|&i| groups[i].analysed > 0)
        .min_by(|&i, &j| {
            resolved(i)
                .total_cmp(&resolved(j))
                .then((Some(j) == best).cmp(&(Some(i) == best)))
                .then(groups[j].analysed.cmp(&groups[i].analysed))
                .then(i.cmp(&j))
        })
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
