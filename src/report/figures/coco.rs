//! COCO-style views (Hansen et al., "COCO: performance assessment", arXiv:1605.03560, §2–4) from
//! the exact anytime data of `anytime.csv` ([`crate::experiment::anytime`]):
//!
//! - **Runtime ECDF** per configuration (`ecdf-<slug>.svg`) and over all configurations
//!   (`ecdf-all.svg`): for each solver, the fraction of (run, target) pairs whose target was hit
//!   within a number of evaluations. The targets of a configuration are [`TARGETS`] consecutive
//!   values of the grid `T_k = 10^(k/8)` of `F` (eq. 12), from the hardest one any run of the
//!   configuration hit upwards (6.25 decades of `F`). A pair counts as hit at the exact first
//!   evaluation whose best-so-far `F` is `<= T_k`, whatever the run's final status: the rule of
//!   the ERT table, applied by the same function ([`analysis::f_attempt`]). The aggregate pools
//!   every configuration's pairs.
//! - **ERT against target** (`ert-<slug>.svg`): `ERT(T) = (sum over runs of the evaluations spent
//!   until the hit, or all of them without one) / (number of hits)` (COCO's expected running time,
//!   [`stats::ert`], as in the table), drawn where some run hit `T`.
//! - **Fixed-budget error** (`fixed-budget-<slug>.svg`): the median and interquartile range of the
//!   max structural error over the runs whose design at the budget is ok, at the fixed budgets of
//!   the table and by its rule ([`analysis::budget_cell`]): the best-so-far design at 1e3, 1e4,
//!   1e5 evaluations below the manifest's budget, and at the budget the run's result at its end
//!   (`runs.csv`).
//!
//! A configuration without a target row (no run ever reached `F <= 100`) has no targets, and one
//! without an ok design no fixed-budget curve: their figures say so instead of drawing empty axes.

use std::collections::BTreeMap;

use plotters::prelude::*;

use super::style;
use crate::experiment::anytime::{K_MAX, target};
use crate::experiment::records::RunRecord;
use crate::report::analysis::{self, F_TARGET_RULE_SHORT};
use crate::report::{ConfigurationResults, Group, stats};

/// `F` targets per configuration.
pub const TARGETS: i32 = 50;

/// Printed height of every COCO figure.
const HEIGHT: u32 = 600;

/// The grid indices of a configuration's targets: [`TARGETS`] from the hardest any run hit
/// ([`analysis::hardest_f_target`], where the ERT table's start) upwards (capped at [`K_MAX`]);
/// empty without a target row.
pub fn target_indices(groups: &[Group]) -> Vec<i32> {
    match analysis::hardest_f_target(groups) {
        Some(k) => (k..=(k + TARGETS - 1).min(K_MAX)).collect(),
        None => Vec::new(),
    }
}

/// The (run, target) pairs of a group as attempts ([`analysis::f_attempt`]).
fn attempts(group: &Group, targets: &[i32]) -> Vec<Vec<stats::Attempt>> {
    group
        .runs
        .iter()
        .zip(&group.anytime)
        .map(|(run, rows)| {
            targets
                .iter()
                .map(|&k| analysis::f_attempt(run, rows, k))
                .collect()
        })
        .collect()
}

/// The note of a configuration without `ok` runs.
fn no_ok<X, Y>(chart: &style::Chart<'_, '_, X, Y>, groups: &[Group]) -> Result<(), String>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let runs: Vec<&RunRecord> = groups.iter().flat_map(|g| &g.runs).collect();
    style::note_centre(chart, &super::convergence::no_ok_note(&runs))
}

/// The note of a configuration whose runs never reached an `F` target (`F <= 100`).
fn no_target<X, Y>(chart: &style::Chart<'_, '_, X, Y>, groups: &[Group]) -> Result<(), String>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let runs = groups.iter().map(|g| g.runs.len()).sum::<usize>();
    let lines = vec![
        "no run reached an F target here".to_string(),
        format!(
            "(the grid's easiest is F <= {}; {runs} runs)",
            target(K_MAX)
        ),
    ];
    style::note_centre(chart, &lines)
}

/// The largest run total of some groups (at least 10).
fn x_max<'g>(groups: impl Iterator<Item = &'g Group>) -> f64 {
    groups
        .flat_map(|g| g.runs.iter().map(|r| r.evaluations))
        .max()
        .unwrap_or(1)
        .max(10) as f64
}

/// An ECDF chart: one step curve per `(solver, look index, hits)`.
fn ecdf_chart(
    title: &str,
    subtitle: &str,
    x_max: f64,
    curves: &[(String, usize, Vec<Option<u64>>)],
    empty: Option<&[Group]>,
) -> Result<String, String> {
    let labels: Vec<&str> = if empty.is_some() {
        Vec::new()
    } else {
        curves.iter().map(|c| c.0.as_str()).collect()
    };
    style::legend_figure(
        HEIGHT,
        (title, subtitle),
        &labels,
        ((1.0..x_max * 1.2).log_scale(), 0.0..1.02),
        (
            "objective evaluations",
            "fraction of (run, target) pairs hit",
        ),
        |chart, key| {
            match empty {
                Some(groups) => no_target(chart, groups)?,
                None => {
                    let mut entries = Vec::new();
                    for (k, (solver, index, hits)) in curves.iter().enumerate() {
                        let total = hits.len().max(1) as f64;
                        let mut times: Vec<f64> =
                            hits.iter().flatten().map(|&h| h.max(1) as f64).collect();
                        times.sort_by(f64::total_cmp);
                        let mut points = vec![(1.0, 0.0)];
                        for (j, t) in times.iter().enumerate() {
                            points.push((*t, j as f64 / total));
                            points.push((*t, (j + 1) as f64 / total));
                        }
                        let end = points.last().expect("never empty").1;
                        points.push((x_max, end));
                        debug_assert!((stats::ecdf_at(hits, x_max) - end).abs() < 1e-12);
                        let look = style::look(*index);
                        style::curve(chart, &points, &look, k as f64 / curves.len() as f64)?;
                        entries.push((solver.clone(), look));
                    }
                    style::legend_below(key, &entries)?;
                }
            }
            Ok(())
        },
    )
}

/// "50 targets F = 10^(-4.38) to 10^(1.75); hit: best-so-far F <= target, whatever the final
/// status".
fn targets_label(targets: &[i32]) -> String {
    let exponent = |k: i32| super::super::format::sig(f64::from(k) / 8.0, 3);
    format!(
        "{} targets 10^({}) to 10^({}); {F_TARGET_RULE_SHORT}",
        targets.len(),
        exponent(targets[0]),
        exponent(*targets.last().expect("non-empty"))
    )
}

/// The runtime ECDF of one configuration.
pub fn ecdf(
    label: &str,
    groups: &[Group],
    index: &dyn Fn(&str) -> usize,
) -> Result<String, String> {
    let targets = target_indices(groups);
    let title = format!("Runtime ECDF, t = {label}");
    if targets.is_empty() {
        return ecdf_chart(&title, "", x_max(groups.iter()), &[], Some(groups));
    }
    let curves: Vec<(String, usize, Vec<Option<u64>>)> = groups
        .iter()
        .map(|g| {
            let hits = attempts(g, &targets)
                .into_iter()
                .flatten()
                .map(|a| a.hit)
                .collect();
            (g.solver.clone(), index(&g.solver), hits)
        })
        .collect();
    ecdf_chart(
        &title,
        &targets_label(&targets),
        x_max(groups.iter()),
        &curves,
        None,
    )
}

/// The runtime ECDF over all configurations with an `ok` run, each with its own targets.
pub fn ecdf_all(
    configurations: &[ConfigurationResults],
    solvers: &[String],
) -> Result<String, String> {
    let mut pooled: BTreeMap<usize, Vec<Option<u64>>> = BTreeMap::new();
    let mut used = 0;
    for c in configurations {
        let targets = target_indices(&c.groups);
        if targets.is_empty() {
            continue;
        }
        used += 1;
        for g in &c.groups {
            let i = solvers.iter().position(|s| s == &g.solver).unwrap_or(0);
            pooled
                .entry(i)
                .or_default()
                .extend(attempts(g, &targets).into_iter().flatten().map(|a| a.hit));
        }
    }
    let curves: Vec<(String, usize, Vec<Option<u64>>)> = pooled
        .into_iter()
        .map(|(i, hits)| (solvers[i].clone(), i, hits))
        .collect();
    let groups: Vec<Group> = configurations
        .iter()
        .flat_map(|c| c.groups.iter().cloned())
        .collect();
    let subtitle = format!(
        "{used} of {} configurations (those with a target hit), {TARGETS} F targets each",
        configurations.len()
    );
    ecdf_chart(
        "Runtime ECDF over configurations",
        &subtitle,
        x_max(groups.iter()),
        &curves,
        (used == 0).then_some(&groups[..]),
    )
}

/// COCO's expected running time of attempts at one target ([`stats::ert`], the table's); `None`
/// without a hit.
pub fn expected_running_time(attempts: &[stats::Attempt]) -> Option<f64> {
    Some(stats::ert(attempts)).filter(|e| e.is_finite())
}

/// ERT against target for one configuration.
pub fn ert(label: &str, groups: &[Group], index: &dyn Fn(&str) -> usize) -> Result<String, String> {
    let targets = target_indices(groups);
    let curves: Vec<style::Series<(f64, f64)>> = groups
        .iter()
        .map(|g| {
            let runs = attempts(g, &targets);
            let points = targets
                .iter()
                .enumerate()
                .filter_map(|(j, &k)| {
                    let column: Vec<stats::Attempt> = runs.iter().map(|r| r[j]).collect();
                    expected_running_time(&column).map(|ert| (target(k), ert))
                })
                .collect();
            (g.solver.clone(), index(&g.solver), points)
        })
        .collect();
    let title = format!("ERT against target, t = {label}");
    let subtitle = if targets.is_empty() {
        String::new()
    } else {
        format!("harder targets to the left; {F_TARGET_RULE_SHORT}")
    };
    let all = curves.iter().flat_map(|c| c.2.iter());
    let (f_lo, f_hi) = match (targets.first(), targets.last()) {
        (Some(&a), Some(&b)) => (target(a) / 1.3, target(b) * 1.3),
        _ => (1e-6, 1.0),
    };
    let y_hi = all.clone().map(|p| p.1).fold(10.0, f64::max) * 2.0;
    let y_lo = all.map(|p| p.1).fold(f64::INFINITY, f64::min).max(1.0) / 2.0;
    let y_lo = if y_lo.is_finite() { y_lo } else { 1.0 };
    let labels: Vec<&str> = if targets.is_empty() {
        Vec::new()
    } else {
        curves.iter().map(|c| c.0.as_str()).collect()
    };
    style::legend_figure(
        HEIGHT,
        (&title, &subtitle),
        &labels,
        ((f_lo..f_hi).log_scale(), style::log_axis(y_lo, y_hi)),
        ("target F (eq. 12)", "ERT (evaluations)"),
        |chart, key| {
            if targets.is_empty() {
                no_target(chart, groups)?;
            } else {
                let mut entries = Vec::new();
                for (k, (solver, i, points)) in curves.iter().enumerate() {
                    let look = style::look(*i);
                    style::curve(chart, points, &look, k as f64 / curves.len() as f64)?;
                    entries.push((solver.clone(), look));
                }
                style::legend_below(key, &entries)?;
            }
            Ok(())
        },
    )
}

/// Fixed-budget error against budget for one configuration, at `budgets`
/// ([`analysis::fixed_budgets`]; the last is each run's end).
pub fn fixed_budget(
    label: &str,
    groups: &[Group],
    budgets: &[u64],
    index: &dyn Fn(&str) -> usize,
) -> Result<String, String> {
    // Per solver: (budget, q1, median, q3) of the ok designs there, by the table's rule.
    let curves: Vec<style::Series<(f64, f64, f64, f64)>> = groups
        .iter()
        .map(|g| {
            let points = (0..budgets.len())
                .filter_map(|j| {
                    let (_, errors) = analysis::budget_cell(g, budgets, j);
                    let errors: Vec<f64> = errors.iter().map(|e| e.min(180.0)).collect();
                    (!errors.is_empty()).then(|| {
                        let s = stats::Summary::of(&errors);
                        (budgets[j] as f64, s.q1, s.median, s.q3)
                    })
                })
                .collect();
            (g.solver.clone(), index(&g.solver), points)
        })
        .collect();
    let ok = curves.iter().any(|c| !c.2.is_empty());
    let final_q3 = curves
        .iter()
        .filter_map(|c| c.2.last().map(|p| p.3))
        .fold(0.0, f64::max);
    let top = (4.0 * final_q3).clamp(1.0, 180.0);
    let bottom = curves
        .iter()
        .flat_map(|c| c.2.iter().map(|p| p.1))
        .fold(f64::INFINITY, f64::min);
    let (y_lo, y_hi) = super::log_range(bottom / 1.3, top, 1e-6);
    let x_hi = x_max(groups.iter()) * 1.5;
    let title = format!("Fixed-budget error, t = {label}");
    let subtitle = "median, IQR over runs with an ok design then; at the budget: the run's result";
    let labels: Vec<&str> = if ok {
        curves.iter().map(|c| c.0.as_str()).collect()
    } else {
        Vec::new()
    };
    style::legend_figure(
        HEIGHT,
        (&title, subtitle),
        &labels,
        ((500.0..x_hi).log_scale(), style::log_axis(y_lo, y_hi)),
        (
            "budget (objective evaluations)",
            "max structural error |ε| (deg)",
        ),
        |chart, key| {
            if !ok {
                no_ok(chart, groups)?;
            } else {
                let clamp = |y: f64| y.clamp(y_lo, y_hi);
                let mut entries = Vec::new();
                let n = curves.len() as f64;
                for (k, (solver, i, points)) in curves.iter().enumerate() {
                    let look = style::look(*i);
                    // Whiskers from q1 to q3, nudged apart so that solvers do not hide each other.
                    let nudge = 1.0 + 0.04 * (k as f64 - 0.5 * (n - 1.0));
                    for p in points {
                        chart
                            .draw_series(std::iter::once(PathElement::new(
                                vec![(p.0 * nudge, clamp(p.1)), (p.0 * nudge, clamp(p.3))],
                                look.colour.mix(0.6).stroke_width(style::upx(3.0)),
                            )))
                            .map_err(style::fail)?;
                    }
                    let median: Vec<(f64, f64)> =
                        points.iter().map(|p| (p.0 * nudge, clamp(p.2))).collect();
                    style::curve(chart, &median, &look, 0.0)?;
                    style::markers(chart, &median, &look)?;
                    entries.push((solver.clone(), look));
                }
                style::legend_below(key, &entries)?;
            }
            Ok(())
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::records::{AnytimeRecord, Table};

    fn run(replicate: u64, status: &str) -> RunRecord {
        let header = RunRecord::HEADER.split(",tol_").next().expect("a header");
        let text = format!(
            "{header}\nga,-1,-1,-1,{replicate},1,1000,1.0,0.001,0.1,0.1,,0.1,50,true,\
             10,40,12,12,0,280,{status},{replicate},ga,budget,0,0,0,40,false,50,0,least_squares,,,six_bar,,\n"
        );
        csv::Reader::from_reader(text.as_bytes())
            .deserialize()
            .next()
            .unwrap()
            .unwrap()
    }

    fn hit(replicate: u64, k: i32, evaluations: u64) -> AnytimeRecord {
        let text = format!(
            "{}\nga,-1,-1,-1,{replicate},{replicate},target,{},,{evaluations},{},,\n",
            AnytimeRecord::HEADER,
            target(k),
            target(k)
        );
        csv::Reader::from_reader(text.as_bytes())
            .deserialize()
            .next()
            .unwrap()
            .unwrap()
    }

    /// Two `ok` runs and a `flipped` one whose smaller `F` counts as hit and sets the hardest
    /// target all the same.
    fn group() -> Group {
        Group {
            solver: "ga".into(),
            runs: vec![run(0, "ok"), run(1, "ok"), run(2, "flipped")],
            traces: vec![Vec::new(); 3],
            anytime: vec![
                vec![hit(0, 0, 1), hit(0, -8, 50), hit(0, -16, 400)],
                vec![hit(1, 0, 3), hit(1, -8, 700)],
                vec![hit(2, 0, 1), hit(2, -8, 2), hit(2, -40, 5)],
            ],
        }
    }

    #[test]
    fn targets_start_at_the_hardest_hit_of_any_run_whatever_its_status() {
        // The flipped run's F <= 1e-5 (k = -40) is a hit by the table's rule, and the hardest.
        let targets = target_indices(&[group()]);
        assert_eq!(targets.first(), Some(&-40));
        assert_eq!(targets.last(), Some(&9));
        assert_eq!(targets.len(), 50);
        let g = group();
        let at = [-16, -8, 0, 8];
        let hits = |run: usize| -> Vec<Option<u64>> {
            attempts(&g, &at)[run].iter().map(|a| a.hit).collect()
        };
        assert_eq!(hits(0), vec![Some(400), Some(50), Some(1), None]);
        assert_eq!(hits(2), vec![None, Some(2), Some(1), None]);
    }

    #[test]
    fn ert_spends_every_evaluation_of_a_run_without_a_hit() {
        let g = group();
        let runs = attempts(&g, &[-16, -8, 8]);
        let column = |j: usize| runs.iter().map(|r| r[j]).collect::<Vec<_>>();
        // F <= 0.01: one hit at 400; the other two spend 1000 each: (400 + 2000) / 1.
        assert_eq!(expected_running_time(&column(0)), Some(2400.0));
        // F <= 0.1: hits at 50, 700 and the flipped run's 2 (its final status does not matter).
        assert_eq!(expected_running_time(&column(1)), Some(752.0 / 3.0));
        // F <= 10 was hit by no run here.
        assert_eq!(expected_running_time(&column(2)), None);
    }
}
