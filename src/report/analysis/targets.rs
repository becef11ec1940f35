//! The anytime numbers of the report, from `anytime.csv`: a run's hitting time of grid target
//! `k` of [`anytime`](crate::experiment::anytime) (the first evaluation whose best-so-far `F` is
//! at most the target, whatever the final status) and its ERT attempt, the hardest target any run
//! hit, and the designs at the fixed budgets (the grid's budgets below the manifest's, then each
//! run's end) with their ok counts and median error.

use crate::experiment::anytime;
use crate::experiment::records::{AnytimeRecord, RunRecord};
use crate::model::Status;
use crate::report::stats;
use crate::report::{Group, is_ok};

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
