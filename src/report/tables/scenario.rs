//! The appendix tables of one configuration (a scenario of the summary): per solver its runs,
//! statuses and medians, its budget and target tables, the pairwise verdicts with the tests behind
//! them (signed-rank or Mann–Whitney, Holm-adjusted p, Hodges–Lehmann, `A12`), and, with a
//! tolerance box, how its designs hold when built.

use super::document::{Block, Table};
use super::{evaluations_cell, figure, half, p_cell, shown};
use crate::experiment::records::RunRecord;
use crate::report::FAILED_RUN_PENALTY_DEG;
use crate::report::analysis::{
    self, Built, BuiltBox, GroupStats, Pairwise, ScenarioSummary, Summary, Test, key_label,
    key_slug,
};
use crate::report::figures;
use crate::report::format::sig;
use crate::report::stats;
/// One row per solver of a scenario: its label, then the cells `cells` makes of its statistics.
fn solver_rows(
    summary: &Summary,
    s: &ScenarioSummary,
    cells: impl Fn(&GroupStats) -> Vec<String>,
) -> Vec<Vec<String>> {
    s.groups
        .iter()
        .map(|g| {
            let mut row = vec![shown(summary, &g.solver)];
            row.extend(cells(g));
            row
        })
        .collect()
}

/// The appendix tables of one configuration.
pub(super) fn scenario_blocks(
    summary: &Summary,
    s: &ScenarioSummary,
    figures: &[String],
) -> Vec<Block> {
    let label = key_label(&s.key);
    let slug = key_slug(&s.key);
    let mut blocks = vec![Block::Subsection(format!("Configuration t = {label}"))];
    // A column of failed runs (the solver raised) only where there are some, in place of the F
    // IQR (in stats.csv), so that the table keeps nine columns.
    let any_failed = s.groups.iter().any(|g| g.failed > 0);
    let mut header: Vec<String> = ["solver", "runs", "ok"].map(String::from).to_vec();
    if any_failed {
        header.push("failed".into());
    }
    // Likewise a column of unaligned runs only under alignment, where some are.
    let any_unaligned = s.groups.iter().any(|g| g.unaligned > 0);
    header.extend(["flipped", "unassembled"].map(String::from));
    if any_unaligned {
        header.push("unaligned".into());
    }
    header.extend(["below floor", "F median"].map(String::from));
    let with_iqr = !any_failed && !any_unaligned;
    if with_iqr {
        header.push("F IQR".into());
    }
    header.push("F min".into());
    blocks.push(Block::Table(Table {
        caption: format!(
            "Configuration {label}: run counts by status{} and the best objective F over all runs \
             (median, {}min; the largest, often a failed run's, is in stats.csv).",
            if any_failed {
                " (failed: the solver raised, whatever its design's status; the other columns \
                 count the rest, so that they add up to the runs)"
            } else {
                ""
            },
            if with_iqr {
                "IQR of type-7 quartiles, "
            } else {
                ""
            }
        ),
        label: format!("tab:counts-{slug}"),
        header,
        rows: solver_rows(summary, s, |g| {
            let mut row = vec![g.runs.to_string(), g.ok.to_string()];
            if any_failed {
                row.push(g.failed.to_string());
            }
            row.extend([g.flipped.to_string(), g.unassembled.to_string()]);
            if any_unaligned {
                row.push(g.unaligned.to_string());
            }
            row.extend([g.below_floor.to_string(), sig(g.objective.median, 4)]);
            if with_iqr {
                row.push(sig(g.objective.iqr(), 3));
            }
            row.push(sig(g.objective.min, 4));
            row
        }),
    }));
    blocks.push(Block::Table(Table {
        caption: format!(
            "Configuration {label}: max structural error (degrees) over the ok runs only: median, \
             95 % bootstrap CI of the median, IQR, min, max."
        ),
        label: format!("tab:error-{slug}"),
        header: [
            "solver",
            "ok",
            "err median",
            "err 95% CI",
            "err IQR",
            "err min",
            "err max",
        ]
        .map(String::from)
        .to_vec(),
        rows: solver_rows(summary, s, |g| {
            vec![
                format!("{}/{}", g.ok, g.runs),
                sig(g.error.median, 4),
                if g.ok == 0 {
                    "—".into()
                } else {
                    format!("[{}, {}]", sig(g.error_ci.0, 3), sig(g.error_ci.1, 3))
                },
                sig(g.error.iqr(), 3),
                sig(g.error.min, 4),
                sig(g.error.max, 4),
            ]
        }),
    }));
    let mut header = vec!["solver".to_string()];
    header.extend(
        s.error_targets
            .iter()
            .map(|(l, _)| format!("success ≤ {l}")),
    );
    blocks.push(Block::Table(Table {
        caption: format!(
            "Configuration {label}: successes (final design ok and max error at most the target) \
             out of the runs."
        ),
        label: format!("tab:success-{slug}"),
        header,
        rows: solver_rows(summary, s, |g| {
            g.successes
                .iter()
                .map(|n| format!("{n}/{}", g.runs))
                .collect()
        }),
    }));
    let mut header = vec!["solver".to_string()];
    header.extend(s.f_targets.iter().map(|(l, _)| format!("ERT {l}")));
    header.push("evaluations used".into());
    blocks.push(Block::Table(Table {
        caption: format!(
            "Configuration {label}: ERT (COCO aRT: evaluations of all runs until they first reach \
             the target or stop, over the runs that reach it; ∞ when none does) at F targets \
             {:?} decades above the best F seen here, rounded up to the anytime grid \
             10^(k/8); exact first-hitting evaluations from anytime.csv; runs reaching the \
             target in parentheses. The rule, the figures' too: {} (F is what every solver \
             minimizes; whether its designs are usable is the success table's question). \
             Evaluations used: median [min, max] over the runs (runs.csv), against the budget \
             of {}; a solver that stops early spends less, the runs stopped before the budget \
             after a semicolon.",
            analysis::F_TARGET_DECADES,
            analysis::F_TARGET_RULE,
            sig(summary.budget as f64, 3)
        ),
        label: format!("tab:ert-{slug}"),
        header,
        rows: solver_rows(summary, s, |g| {
            let mut row: Vec<String> = g
                .ert
                .iter()
                .zip(&g.f_hits)
                .map(|(e, n)| format!("{} ({n}/{})", sig(*e, 3), g.runs))
                .collect();
            row.push(evaluations_cell(g));
            row
        }),
    }));
    let [convergence, ecdf, ert, fixed_budget] =
        figures::SCENARIO_FIGURES.map(|prefix| figures::scenario_file(prefix, &s.key));
    blocks.extend(figure(
        figures,
        &ert,
        &format!("ERT against the F target, t = {label}"),
    ));
    blocks.extend(figure(
        figures,
        &ecdf,
        &format!("Runtime ECDF over 50 F targets, t = {label}"),
    ));
    let mut header = vec!["solver".to_string()];
    let last = summary.budgets.len().saturating_sub(1);
    header.extend(summary.budgets.iter().enumerate().map(|(j, b)| {
        if j == last {
            format!("err at end ({})", sig(*b as f64, 3))
        } else {
            format!("err at {}", sig(*b as f64, 3))
        }
    }));
    blocks.push(Block::Table(Table {
        caption: format!(
            "Configuration {label}: fixed budgets: median max structural error (degrees) over \
             the runs whose design at that budget is ok, with their count. Before the budget \
             the design is the best-so-far (lowest F) one (anytime.csv); at the end, and at a \
             budget a run stopped before, the run's result as runs.csv records it (a chain's \
             last stage's, a minimax solver's preferred design), also where its last step \
             overshot the budget by a few evaluations."
        ),
        label: format!("tab:budget-{slug}"),
        header,
        rows: solver_rows(summary, s, |g| {
            g.at_budget
                .iter()
                .map(|c| format!("{} ({}/{})", sig(c.median_err, 4), c.ok, c.runs))
                .collect()
        }),
    }));
    blocks.extend(figure(
        figures,
        &fixed_budget,
        &format!("Max structural error of the best-so-far design at fixed budgets, t = {label}"),
    ));
    blocks.extend(figure(
        figures,
        &convergence,
        &format!("Best-so-far max structural error against evaluations, t = {label}"),
    ));
    blocks.push(verdicts_table(
        format!(
            "Configuration {label}: pairwise verdicts (a_better: A has lower scores; \
             not_comparable: a solver without an ok run, nothing tested)."
        ),
        format!("tab:verdicts-{slug}"),
        "median err",
        &s.pairs,
    ));
    blocks.push(tests_table(
        format!(
            "Configuration {label}: the tests behind the verdicts: Wilcoxon signed-rank (paired \
             by replicate seed; V = W+ of A - B, tied pairs dropped) or Mann–Whitney U (U of A); \
             p from the complete permutation distribution given the ties unless marked (MC: \
             Monte Carlo ± its standard error; normal: the normal approximation); \
             Holm-adjusted within the configuration; Hodges–Lehmann estimate of A - B (degrees, \
             paired); A12 above 0.5 favours A."
        ),
        format!("tab:tests-{slug}"),
        &s.pairs,
    ));
    if let (Some(built), Some(bx)) = (&s.built, &summary.built_box) {
        blocks.extend(built_blocks(summary, s, built, bx, figures));
    }
    blocks
}

/// The pairwise verdicts of `pairs`, their medians headed `median` (`median err A`).
fn verdicts_table(caption: String, label: String, median: &str, pairs: &[Pairwise]) -> Block {
    let mut header: Vec<String> = ["A", "B", "ok A", "ok B"].map(String::from).to_vec();
    header.extend([
        format!("{median} A"),
        format!("{median} B"),
        "verdict".into(),
    ]);
    Block::Table(Table {
        caption,
        label,
        header,
        rows: pairs.iter().map(verdict_row).collect(),
    })
}

/// The tests behind the verdicts of `pairs`.
fn tests_table(caption: String, label: String, pairs: &[Pairwise]) -> Block {
    Block::Table(Table {
        caption,
        label,
        header: [
            "A",
            "B",
            "test",
            "n",
            "statistic",
            "p",
            "p (Holm)",
            "HL A-B",
            "A12",
        ]
        .map(String::from)
        .to_vec(),
        rows: pairs.iter().map(test_row).collect(),
    })
}

/// How the designs of one scenario hold when built: per solver its best and median designs with
/// their tolerance columns, the worst-case figure, and the worst-case comparisons.
fn built_blocks(
    summary: &Summary,
    s: &ScenarioSummary,
    built: &Built,
    bx: &BuiltBox,
    figures: &[String],
) -> Vec<Block> {
    let label = key_label(&s.key);
    let slug = key_slug(&s.key);
    let deg = |x: Option<f64>| x.map_or_else(|| "—".to_string(), |x| sig(x, 4));
    let design = |name: &str, run: &Option<RunRecord>| -> Vec<String> {
        let mut cells = vec![name.to_string()];
        match run {
            None => cells.extend(std::iter::repeat_n("—".to_string(), 5)),
            Some(r) => cells.extend([
                r.replicate.to_string(),
                sig(r.max_err_deg, 4),
                deg(r.tol_nominal_err_deg),
                deg(r.tol_worst_err_deg),
                deg(r.tol_p95_err_deg),
            ]),
        }
        cells
    };
    let rows = built
        .groups
        .iter()
        .flat_map(|g| {
            [("best", &g.best), ("median", &g.median)].map(|(name, run)| {
                let mut row = vec![
                    shown(summary, &g.solver),
                    format!("{}/{}", g.analysed, g.runs),
                    sig(g.median_worst, 4),
                ];
                row.extend(design(name, run));
                row
            })
        })
        .collect();
    let samples = match bx {
        BuiltBox::Stated(t) => format!(" of {} samples", t.samples),
        _ => String::new(),
    };
    let bx_label = bx.label();
    let mut blocks = vec![Block::Table(Table {
        caption: format!(
            "Configuration {label}: how the designs hold when built, over the tolerance box \
             {bx_label} ({}; docs/tolerance.md). Per solver, its best design (the \
             ok run the report ranks first: lowest score, then F) and its median design (the \
             lower median of its ok runs in that order: of n, the one at (n - 1) / 2 from 0), \
             each with its max err as designed (max_err_deg), built (the built linkage at the \
             nominal dimensions, tol_nominal_err_deg), worst case (the largest max error found \
             over the box, tol_worst_err_deg) and p95 (the Monte Carlo 95th percentile{samples}, \
             tol_p95_err_deg); ok analysed: the ok runs whose design was analysed, out of the \
             runs; median worst case: over them. Degrees.",
            bx.adjustment()
        ),
        label: format!("tab:built-{slug}"),
        header: [
            "solver",
            "ok analysed",
            "median worst case",
            "design",
            "replicate",
            "max err",
            "built",
            "worst case",
            "p95",
        ]
        .map(String::from)
        .to_vec(),
        rows,
    })];
    blocks.extend(figure(
        figures,
        &figures::scenario_file(figures::TOLERANCE_FIGURE, &s.key),
        &format!("Worst case when built against the error built exactly and aligned, t = {label}"),
    ));
    blocks.push(verdicts_table(
        format!(
            "Configuration {label}: pairwise verdicts on the worst case when built over \
             {bx_label}: tol_worst_err_deg of an ok run, {FAILED_RUN_PENALTY_DEG} for a failed \
             one, tied, tested and Holm-adjusted (within the configuration, a family apart from \
             the error's) as the scores are; ok: the ok runs analysed (a_better: A's worst cases \
             are lower; not_comparable: a solver without an analysed ok run, or with an ok run \
             not analysed)."
        ),
        format!("tab:built-verdicts-{slug}"),
        "median worst",
        &built.pairs,
    ));
    blocks.push(tests_table(
        format!(
            "Configuration {label}: the tests behind the worst-case verdicts, as for the scores \
             (Hodges–Lehmann estimate of A - B in degrees of worst case)."
        ),
        format!("tab:built-tests-{slug}"),
        &built.pairs,
    ));
    blocks
}

/// The cells of a verdict row.
fn verdict_row(c: &Pairwise) -> Vec<String> {
    vec![
        c.a.clone(),
        c.b.clone(),
        format!("{}/{}", c.ok_a.0, c.ok_a.1),
        format!("{}/{}", c.ok_b.0, c.ok_b.1),
        sig(c.median_a, 4),
        sig(c.median_b, 4),
        c.verdict_label(),
    ]
}

/// The cells of a test row.
fn test_row(c: &Pairwise) -> Vec<String> {
    let dash = || "—".to_string();
    let (name, n, statistic) = match c.test {
        Some(Test::Wilcoxon(w)) => ("Wilcoxon".to_string(), w.n.to_string(), half(w.w_plus)),
        Some(Test::MannWhitney(m)) => (
            "Mann–Whitney".to_string(),
            format!("{}+{}", m.n1, m.n2),
            half(m.u1),
        ),
        None => (dash(), dash(), dash()),
    };
    vec![
        c.a.clone(),
        c.b.clone(),
        name,
        n,
        statistic,
        c.test.as_ref().map_or_else(dash, p_cell),
        c.p_holm.map_or_else(dash, |p| sig(p, 3)),
        c.hodges_lehmann.map_or_else(dash, |h| sig(h, 3)),
        c.a12.map_or_else(dash, |a| {
            format!("{} ({})", sig(a, 3), stats::a12_magnitude(a))
        }),
    ]
}
