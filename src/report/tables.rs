//! The rendering of the report: the numbers of [`analysis`](super::analysis) as GitHub markdown
//! (`summary.md`) and a booktabs LaTeX fragment (`summary.tex`) from the same cells, with numbers
//! at fixed significant digits. `summary.md` opens with `## Headline`; the per-configuration
//! tables follow as an appendix. No table is wider than nine columns, so each fits a page.

use super::analysis::{
    Built, BuiltBox, GroupStats, LeftOut, Pairwise, ScenarioSummary, Summary, Test, Verdict,
    find_pair, key_label, key_slug,
};
use super::format::{configuration_label, sig};
use super::stats::{self, PMethod};
use super::{FAILED_RUN_PENALTY_DEG, Source, design_cells, design_columns, figures};
use crate::experiment::records::RunRecord;
use crate::model::Configuration;

/// A rank statistic (a multiple of 1/2): an integer, or one decimal.
pub fn half(x: f64) -> String {
    let x = x + 0.0;
    if x.fract() == 0.0 {
        format!("{x:.0}")
    } else {
        format!("{x:.1}")
    }
}

/// The evaluations a solver's runs used: `100000 [12504, 100003]` (median [min, max]), followed by
/// `; 12 stopped early` when some used fewer than the budget.
fn evaluations_cell(g: &GroupStats) -> String {
    let e = &g.evaluations;
    let early = if g.stopped_early == 0 {
        String::new()
    } else {
        format!("; {} stopped early", g.stopped_early)
    };
    // Whole evaluations (a median of two may end in .5): an overshoot of 3 shows.
    format!(
        "{} [{}, {}]{early}",
        half(e.median),
        half(e.min),
        half(e.max)
    )
}

/// A median with its CI and the count it is over: `0.123 [0.1, 0.2] (27/30 ok)`; when the
/// objective covers left turns only, the ok runs whose design locks on right turns follow, with
/// their median lock angle: `(30/30 ok, locks right at 2.75°)`, `(30/30 ok, 28 lock right at
/// 2.75°)`.
fn median_cell(summary: &Summary, g: &GroupStats) -> String {
    // Failed runs (the solver raised) are counted apart from the ok ones, never among them.
    let failed = if g.failed == 0 {
        String::new()
    } else {
        format!(", {} failed", g.failed)
    };
    if g.ok == 0 {
        return format!("— (0/{} ok{failed})", g.runs);
    }
    let locks = if !summary.left_turns_only || g.right_locks == 0 {
        String::new()
    } else if g.right_locks == g.ok {
        format!(", locks right at {}°", sig(g.right_lock_deg, 3))
    } else {
        format!(
            ", {} lock right at {}°",
            g.right_locks,
            sig(g.right_lock_deg, 3)
        )
    };
    format!(
        "{} [{}, {}] ({}/{} ok{failed}{locks})",
        sig(g.error.median, 4),
        sig(g.error_ci.0, 3),
        sig(g.error_ci.1, 3),
        g.ok,
        g.runs
    )
}

/// A two-sided p-value as the tables print it: bare when the permutation distribution was counted
/// completely, `0.0123 ± 4.1e-4 (MC)` for a Monte Carlo estimate with its standard error,
/// `0.0407 (normal)` for the normal approximation.
pub fn p_cell(test: &Test) -> String {
    let p = sig(test.p(), 3);
    match test.method() {
        PMethod::Exact => p,
        PMethod::MonteCarlo { standard_error } => {
            format!("{p} ± {} (MC)", sig(standard_error, 2))
        }
        PMethod::Normal => format!("{p} (normal)"),
    }
}

/// A folder of a combined report: `results/paper (30 replicates per solver and configuration,
/// all 8 configurations, 10 solvers, master seed 2018, 2400 runs)`.
fn source_label(source: &Source) -> String {
    let configurations = if source.configurations.len() == Configuration::all().len() {
        format!("all {} configurations", source.configurations.len())
    } else {
        let labels: Vec<String> = source
            .configurations
            .iter()
            .map(|c| configuration_label(*c))
            .collect();
        format!(
            "{} configuration(s): {}",
            source.configurations.len(),
            labels.join(", ")
        )
    };
    format!(
        "{} ({} replicates per solver and configuration, {configurations}, {} solver(s), master \
         seed {}, {} runs)",
        source.dir.display(),
        source.replicates,
        source.solvers,
        source.seed,
        source.runs
    )
}

/// A solver's label in the tables: marked `[minimax]` when it minimizes the dense-sweep max error
/// instead of `F` (docs/solvers.md), so that no reader takes it for a better optimizer of `F`.
fn shown(summary: &Summary, solver: &str) -> String {
    if summary.minimax_solvers.iter().any(|s| s == solver) {
        format!("{solver} [minimax]")
    } else if summary.robust_solvers.iter().any(|s| s == solver) {
        format!("{solver} [robust]")
    } else {
        solver.to_string()
    }
}

/// The methods lines shared by both renderings.
fn preamble(summary: &Summary) -> Vec<String> {
    let targets: Vec<String> = super::ERROR_TARGETS_DEG
        .iter()
        .map(|t| format!("{t}°"))
        .collect();
    let mut lines = Vec::new();
    if let [only] = summary.sources.as_slice() {
        lines.push(format!(
            "Experiment `{}`: {} runs; budget {} evaluations per run; {} replicates per solver \
             and configuration; master seed {}.",
            summary.name, summary.runs, summary.budget, only.replicates, only.seed
        ));
    } else {
        let folders: Vec<String> = summary.sources.iter().map(source_label).collect();
        lines.push(format!(
            "Experiment `{}`: {} runs; budget {} evaluations per run.",
            summary.name, summary.runs, summary.budget
        ));
        lines.push(format!(
            "Combined from {} results folders sharing one problem: {}.",
            summary.sources.len(),
            folders.join("; ")
        ));
    }
    let marked = [
        (
            &summary.minimax_solvers,
            "Marked [minimax]: {} minimize the dense-sweep max structural error among designs that \
             meet every constraint on the sweep (objective_kind = minimax, docs/objective.md#minimax-over-the-dense-sweep), not F; their F \
             is reported but is not what they optimize.",
        ),
        (
            &summary.robust_solvers,
            "Marked [robust]: {} minimize the first-order worst case of the built, aligned linkage \
             over the tolerance box (objective_kind = robust_minimax, docs/tolerance.md#the-robust-refinement), \
             not F; the right tie rod is re-set at alignment, so their max error as designed (not \
             aligned) can be large: read them by the table of how the designs hold when built.",
        ),
    ];
    for (solvers, text) in marked {
        if !solvers.is_empty() {
            let names: Vec<String> = solvers.iter().map(|s| format!("`{s}`")).collect();
            lines.push(text.replacen("{}", &names.join(", "), 1));
        }
    }
    lines.push(format!(
        "Error targets (max structural error): {}, and each configuration's best (the least error \
         of an ok run there; runs within the error resolution of it reach it).",
        targets.join(", ")
    ));
    lines.push(if summary.left_turns_only {
        "Max structural error (max_err_deg): over the dense sweep of left turns, the only turns \
         the objective covers."
            .to_string()
    } else {
        "Max structural error (max_err_deg): over the dense sweeps of both turns the objective \
         covers, the worse of left (max_err_left_deg) and right (max_err_right_deg); every \
         ranking, median, target and trace here uses it."
            .to_string()
    });
    // Folders are named by position, not path: the report reads the same wherever it is written.
    let old: Vec<usize> = (0..summary.sources.len())
        .filter(|&i| summary.sources[i].left_traces)
        .collect();
    if !old.is_empty() {
        let which = if summary.sources.len() == 1 {
            "this folder".to_string()
        } else {
            let numbers: Vec<String> = old.iter().map(|i| format!("folder {}", i + 1)).collect();
            numbers.join(", ")
        };
        lines.push(format!(
            "Written before max_err_deg covered both turns: {which}. Its runs' errors are read as \
             the worse of its max_err_deg (then left turns alone) and max_err_right_deg, but its \
             traces and anytime rows hold left-turn errors, so the hitting times, the convergence \
             figures and the fixed-budget errors below budget see left turns alone: rerun it to \
             measure them over both."
        ));
    }
    lines.push(format!(
        "Methods. Error statistics (median, IQR, {}-resample bootstrap 95 % CI of the median, \
         ChaCha8 seed {}) are over ok runs only, with the count beside them; F statistics over all \
         runs. A run's score is its max structural error if ok, {FAILED_RUN_PENALTY_DEG} if \
         flipped, unassembled or below the transmission floor, or if its solver failed (raised; failures tie). Scores within {} degrees tie (single-linkage \
         classes; the best design is chosen with F within {} relative tied too): tied pairs are dropped by the Wilcoxon test and share \
         ranks elsewhere. Two solvers are compared only when each has an ok run (else \
         not_comparable). Runs paired by replicate seed: Wilcoxon signed-rank, direction from the \
         Hodges–Lehmann estimate; unpaired: Mann–Whitney U, direction from A12 = P(A < B) + 0.5 \
         P(tie). Both take p from the permutation distribution of their statistic given the tie \
         classes whenever a tie or a zero difference exists or a sample is smaller than {} (every \
         arrangement counted; beyond {} table cells a {}-draw Monte Carlo estimate, ChaCha8 seed \
         {}, shown with its standard error), else from the normal approximation with tie and \
         continuity correction; a no_difference whose smallest attainable p exceeds alpha (no \
         arrangement of its scores could have been significant) says so: too few untied pairs, \
         or runs, to detect a difference, or every pair ties. Holm correction within each \
         configuration, alpha = {}. ERT (COCO aRT) at F targets and the error at fixed budgets come from the \
         exact anytime data (anytime.csv), not the thinned trace.",
        stats::BOOTSTRAP_RESAMPLES,
        stats::BOOTSTRAP_SEED,
        sig(summary.settings.error_resolution_deg, 3),
        sig(summary.settings.objective_resolution, 3),
        stats::PERMUTATION_BELOW_N,
        sig(stats::ENUMERATION_LIMIT as f64, 2),
        stats::PERMUTATION_RESAMPLES,
        stats::PERMUTATION_SEED,
        super::ALPHA
    ));
    lines
}

/// The headline: per configuration the best solver and those not significantly worse, then the
/// ranking across configurations.
fn headline_blocks(summary: &Summary, figures: &[String]) -> Vec<Block> {
    let mut blocks = vec![Block::Section("Headline".into())];
    let rows = summary
        .scenarios
        .iter()
        .map(|s| {
            let label = key_label(&s.key);
            match s.headline.best {
                None => vec![
                    label,
                    "— (no solver has an ok run)".into(),
                    String::new(),
                    String::new(),
                ],
                Some(best) => {
                    let g = &s.groups[best];
                    let cell = |i: usize| {
                        let g = &s.groups[i];
                        format!("{} {}", shown(summary, &g.solver), median_cell(summary, g))
                    };
                    let others: Vec<String> =
                        s.headline.not_worse.iter().map(|&i| cell(i)).collect();
                    let success = g
                        .successes
                        .iter()
                        .zip(&s.error_targets)
                        .map(|(n, (l, _))| format!("{n}/{} ≤ {l}", g.runs))
                        .collect::<Vec<_>>()
                        .join(", ");
                    let robust = robust_note(summary, s, best);
                    if !s.headline.usable {
                        vec![
                            label,
                            format!("no usable design (best: {}){robust}", cell(best)),
                            success,
                            "—".into(),
                        ]
                    } else {
                        vec![
                            label,
                            format!("{}{robust}", cell(best)),
                            success,
                            if others.is_empty() {
                                "none".into()
                            } else {
                                others.join("; ")
                            },
                        ]
                    }
                }
            }
        })
        .collect();
    let locks = if summary.left_turns_only {
        " The objective covers left turns only, so a design's status does not see right turns: \
         \"locks right at X°\" marks ok runs whose design locks on a right turn, X the median of \
         how far the right wheel turns, as the inner wheel, before it locks."
    } else {
        ""
    };
    let robust = if summary.built_box.is_some() {
        " Where another solver's designs hold better when built (the lowest median worst case \
         over the tolerance box, tol_worst_err_deg, over its ok runs; medians within the error \
         resolution tie, and a tie goes to the best solver), it is named beside the best, with \
         the paired comparison of their worst cases (Holm-adjusted)."
    } else {
        ""
    };
    blocks.push(Block::Table(Table {
        caption: format!(
            "Per configuration: the best solver (lowest median score; ties within the resolution \
             go to more ok runs) with its median max structural error over ok runs, 95 % CI and \
             ok count; its successes at the error targets; and every other solver with an ok run \
             that it does not beat significantly (Holm-adjusted, tie-aware). A configuration \
             whose best median score exceeds usable_err_deg = {}° has no usable design.{locks}\
             {robust}",
            sig(summary.settings.usable_err_deg, 3)
        ),
        label: "tab:headline".into(),
        header: [
            "t",
            "best solver: median err [CI] (ok)",
            "successes",
            "not significantly worse",
        ]
        .map(String::from)
        .to_vec(),
        rows,
    }));
    // Results on a bound of the search box (runs.csv `on_bounds`): the box may be too small.
    let on_bounds: Vec<String> = summary
        .scenarios
        .iter()
        .filter(|s| !s.on_bounds.0.is_empty())
        .map(|s| {
            let (counts, ok) = &s.on_bounds;
            let each: Vec<String> = counts
                .iter()
                .map(|(name, n)| format!("`{name}` in {n} of {ok}"))
                .collect();
            format!("t = {}: {}", key_label(&s.key), each.join(", "))
        })
        .collect();
    if !on_bounds.is_empty() {
        blocks.push(Block::Text(format!(
            "On a bound of the search box (ok runs whose result has the variable within 1e-9 of \
             a bound's width, runs.csv on_bounds): {}. A result on a bound may be cut short by \
             the box: widen [bounds] there.",
            on_bounds.join("; ")
        )));
    }
    let r = &summary.ranking;
    let mut text = format!(
        "Ranking across {} configuration(s) where every solver ran and a usable design exists \
         (the best solver's median score at most {}°; median score per configuration, ties \
         within the resolution share ranks; 1 is best).",
        r.blocks,
        sig(summary.settings.usable_err_deg, 3)
    );
    let mut reasons: Vec<(&str, Vec<String>)> = Vec::new();
    for (key, why) in &r.left_out {
        let reason = match why {
            LeftOut::MissingSolver => "not every solver ran",
            LeftOut::NoOkRun => "no ok run",
            LeftOut::NotUsable => "no usable design",
        };
        match reasons.iter_mut().find(|(r, _)| *r == reason) {
            Some((_, keys)) => keys.push(key_label(key)),
            None => reasons.push((reason, vec![key_label(key)])),
        }
    }
    for (reason, keys) in &reasons {
        text.push_str(&format!(" Left out ({reason}): {}.", keys.join("; ")));
    }
    if r.friedman.is_none() && r.solvers.len() >= 2 {
        text.push_str(&format!(
            " No Friedman test: it needs two or more configurations (here {}).",
            r.blocks
        ));
    }
    if let Some(f) = &r.friedman {
        let order: Vec<usize> = {
            let mut o: Vec<usize> = (0..r.solvers.len()).collect();
            o.sort_by(|&i, &j| f.mean_ranks[i].total_cmp(&f.mean_ranks[j]).then(i.cmp(&j)));
            o
        };
        text.push_str(&format!(
            " Best mean rank: {} ({}). Friedman test (tie-corrected): Q = {}, df = {}, p = {}.",
            r.solvers[order[0]],
            sig(f.mean_ranks[order[0]], 3),
            sig(f.statistic, 4),
            f.df,
            sig(f.p, 3)
        ));
    }
    blocks.push(Block::Text(text));
    blocks.push(Block::Table(Table {
        caption:
            "Ranking: mean rank (Friedman blocks as above) and the pairwise verdicts of every \
                  configuration counted per solver."
                .into(),
        label: "tab:ranking".into(),
        header: [
            "solver",
            "mean rank",
            "wins",
            "ties",
            "losses",
            "not comparable",
        ]
        .map(String::from)
        .to_vec(),
        rows: r
            .solvers
            .iter()
            .enumerate()
            .map(|(i, name)| {
                let [w, t, l, n] = r.record[i];
                vec![
                    name.clone(),
                    r.friedman
                        .as_ref()
                        .map_or("—".into(), |f| sig(f.mean_ranks[i], 3)),
                    w.to_string(),
                    t.to_string(),
                    l.to_string(),
                    n.to_string(),
                ]
            })
            .collect(),
    }));
    blocks.extend(figure(
        figures,
        figures::ECDF_ALL,
        "Runtime ECDF over the F targets of every configuration, pooled",
    ));
    blocks
}

/// The headline's words on the most robust solver of a scenario when it is not the `best`:
/// `; most robust when built: ga (median worst case 1.113° at ±0.05 cm / ±0.1°, 4/4 ok; worst
/// case significantly below de's, Holm p = 0.0312)`. Empty without tolerance columns.
fn robust_note(summary: &Summary, s: &ScenarioSummary, best: usize) -> String {
    let (Some(built), Some(bx)) = (&s.built, &summary.built_box) else {
        return String::new();
    };
    let Some(robust) = built.robust.filter(|&r| r != best) else {
        return String::new();
    };
    let g = &built.groups[robust];
    let other = &built.groups[best].solver;
    let test = find_pair(&built.pairs, &g.solver, other).map_or(String::new(), |(p, forward)| {
        let holm = p
            .p_holm
            .map_or(String::new(), |q| format!(", Holm p = {}", sig(q, 3)));
        let (won, lost) = if forward {
            (Verdict::ABetter, Verdict::BBetter)
        } else {
            (Verdict::BBetter, Verdict::ABetter)
        };
        match p.verdict {
            v if v == won => format!("; worst case significantly below {other}'s{holm}"),
            v if v == lost => format!("; worst case significantly above {other}'s{holm}"),
            Verdict::NoDifference => {
                format!("; worst case not significantly below {other}'s{holm}")
            }
            _ => String::new(),
        }
    });
    format!(
        "; most robust when built: {} (median worst case {}° at {}, {}/{} ok{test})",
        shown(summary, &g.solver),
        sig(g.median_worst, 4),
        bx.label(),
        g.analysed,
        g.runs
    )
}

/// An image of `figures/<file>` with its alternative text, when the report wrote that figure.
fn figure(figures: &[String], file: &str, alt: &str) -> Option<Block> {
    figures.iter().any(|f| f == file).then(|| Block::Figure {
        file: file.to_string(),
        alt: alt.to_string(),
    })
}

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
fn scenario_blocks(summary: &Summary, s: &ScenarioSummary, figures: &[String]) -> Vec<Block> {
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
            super::analysis::F_TARGET_DECADES,
            super::analysis::F_TARGET_RULE,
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

/// The best-design tables (the paper's Table 2 analogue), split in two to fit a page.
fn best_blocks(summary: &Summary, figures: &[String]) -> Vec<Block> {
    let mut mechanisms: Vec<crate::model::Mechanism> =
        summary.best.iter().map(|b| b.run.mechanism).collect();
    mechanisms.dedup();
    let columns = design_columns(&mechanisms);
    let mut header: Vec<String> = ["t", "solver", "replicate"].map(String::from).to_vec();
    header.extend(
        columns
            .iter()
            .map(|&i| crate::model::VARIABLE_NAMES[i].to_string()),
    );
    let mut blocks = vec![
        Block::Section("Best design per configuration (Table 2 analogue)".into()),
        Block::Table(Table {
            caption: "Best design of each configuration (lowest score: ok first, then max \
                      structural error, then F). Lengths in cm, beta in degrees."
                .into(),
            label: "tab:best".into(),
            header,
            rows: summary
                .best
                .iter()
                .map(|b| {
                    let mut row = vec![
                        key_label(&b.key),
                        b.run.solver.clone(),
                        b.run.replicate.to_string(),
                    ];
                    row.extend(design_cells(&b.run, &columns, 5));
                    row
                })
                .collect(),
        }),
        Block::Table(Table {
            caption: "The metrics of those designs, recomputed from the design and the \
                      manifest (degrees)."
                .into(),
            label: "tab:best-metrics".into(),
            header: [
                "t",
                "F",
                "max err",
                "at delta_i",
                "rms err",
                "max err right",
                "right locks",
                "min transmission",
                "status",
            ]
            .map(String::from)
            .to_vec(),
            rows: summary
                .best
                .iter()
                .map(|b| {
                    let m = &b.metrics;
                    vec![
                        key_label(&b.key),
                        sig(m.objective, 4),
                        sig(m.max_err_deg, 4),
                        sig(m.worst_inner_deg, 3),
                        sig(m.rms_err_deg, 4),
                        sig(m.max_err_right_deg, 4),
                        if m.right_locks { "yes" } else { "no" }.to_string(),
                        sig(m.min_transmission_deg, 3),
                        m.status.as_str().to_string(),
                    ]
                })
                .collect(),
        }),
    ];
    let [error, delta, linkage] = figures::CHOSEN_FIGURES;
    for (file, alt) in [
        (
            linkage,
            "Fig. 5 analogue: the linkage of the chosen run (named in the figure)",
        ),
        (
            delta,
            "Fig. 6 analogue: the outer wheel's angle against the inner wheel's",
        ),
        (
            error,
            "Fig. 7 analogue: the structural error against the inner wheel's angle",
        ),
    ] {
        blocks.extend(figure(figures, file, alt));
    }
    blocks
}

/// Every block of the document after the preamble, in order; `figures` are the files the report
/// wrote under `figures/`, each shown under the table it illustrates.
fn blocks(summary: &Summary, figures: &[String]) -> Vec<Block> {
    let mut blocks = headline_blocks(summary, figures);
    blocks.push(Block::Section("Appendix: per-configuration tables".into()));
    for s in &summary.scenarios {
        blocks.extend(scenario_blocks(summary, s, figures));
    }
    blocks.extend(best_blocks(summary, figures));
    blocks
}

/// `summary.md`: GitHub markdown, with the `figures` the report wrote (file names under
/// `figures/`) as relative images under the tables they illustrate.
pub fn markdown(summary: &Summary, figures: &[String]) -> String {
    let mut out = format!("# Results: {}\n\n", summary.name);
    if !summary.description.is_empty() {
        out.push_str(&format!("{}\n\n", summary.description));
    }
    for line in preamble(summary) {
        out.push_str(&format!("{line}\n\n"));
    }
    if summary.runs == 0 {
        out.push_str("No runs in `runs.csv`.\n");
        return out;
    }
    for block in blocks(summary, figures) {
        match block {
            Block::Section(title) => out.push_str(&format!("## {title}\n\n")),
            Block::Subsection(title) => out.push_str(&format!("### {title}\n\n")),
            Block::Text(text) => out.push_str(&format!("{text}\n\n")),
            Block::Table(table) => out.push_str(&table.markdown()),
            Block::Figure { file, alt } => out.push_str(&image(&alt, &file)),
        }
    }
    out
}

/// A relative Markdown image of `figures/<file>`: `![alt](figures/file)`, a paragraph of its own.
pub fn image(alt: &str, file: &str) -> String {
    format!("![{alt}](figures/{file})\n\n")
}

/// `summary.tex`: a LaTeX fragment (booktabs tables) to `\input`. The figures are SVG, which
/// LaTeX does not include without a converter, so the fragment has tables only.
pub fn latex(summary: &Summary) -> String {
    let mut out = format!(
        "% steerbench report of experiment {}; generated by `steerbench report`.\n\
         % Needs \\usepackage{{booktabs}}.\n\n",
        tex_escape(&summary.name)
    );
    for line in preamble(summary) {
        out.push_str(&format!("{}\n\n", tex_escape(&line)));
    }
    if summary.runs == 0 {
        out.push_str("No runs.\n");
        return out;
    }
    for block in blocks(summary, &[]) {
        match block {
            Block::Section(title) => {
                out.push_str(&format!("\\subsection*{{{}}}\n\n", tex_escape(&title)))
            }
            Block::Subsection(title) => {
                out.push_str(&format!("\\subsubsection*{{{}}}\n\n", tex_escape(&title)))
            }
            Block::Text(text) => out.push_str(&format!("{}\n\n", tex_escape(&text))),
            Block::Table(table) => out.push_str(&table.latex()),
            Block::Figure { .. } => {}
        }
    }
    out
}

/// A piece of the document.
enum Block {
    Section(String),
    Subsection(String),
    Text(String),
    Table(Table),
    /// An image of `figures/<file>` (Markdown only).
    Figure {
        file: String,
        alt: String,
    },
}

/// A table as cells.
struct Table {
    caption: String,
    label: String,
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Table {
    fn markdown(&self) -> String {
        let mut out = format!("{}\n\n", self.caption);
        let line = |cells: &[String]| format!("| {} |\n", cells.join(" | "));
        out.push_str(&line(&self.header));
        let align: Vec<String> = self
            .header
            .iter()
            .enumerate()
            .map(|(i, _)| if i == 0 { ":--" } else { "--:" }.to_string())
            .collect();
        out.push_str(&line(&align));
        if self.rows.is_empty() {
            let mut empty = vec!["(none)".to_string()];
            empty.resize(self.header.len(), String::new());
            out.push_str(&line(&empty));
        }
        for row in &self.rows {
            out.push_str(&line(row));
        }
        out.push('\n');
        out
    }

    fn latex(&self) -> String {
        let columns: String = std::iter::once('l')
            .chain(std::iter::repeat_n(
                'r',
                self.header.len().saturating_sub(1),
            ))
            .collect();
        let line = |cells: &[String]| {
            let escaped: Vec<String> = cells.iter().map(|c| tex_escape(c)).collect();
            format!("{} \\\\\n", escaped.join(" & "))
        };
        let mut out = String::from("\\begin{table}[htbp]\n\\centering\n\\scriptsize\n");
        out.push_str(&format!("\\caption{{{}}}\n", tex_escape(&self.caption)));
        out.push_str(&format!("\\label{{{}}}\n", self.label));
        out.push_str(&format!("\\begin{{tabular}}{{{columns}}}\n\\toprule\n"));
        out.push_str(&line(&self.header));
        out.push_str("\\midrule\n");
        for row in &self.rows {
            out.push_str(&line(row));
        }
        out.push_str("\\bottomrule\n\\end{tabular}\n\\end{table}\n\n");
        out
    }
}

/// Text made safe for LaTeX: its special characters escaped and the report's few Unicode symbols
/// written as math.
pub fn tex_escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for ch in text.chars() {
        match ch {
            '\\' => out.push_str("\\textbackslash{}"),
            '&' | '%' | '$' | '#' | '_' | '{' | '}' => {
                out.push('\\');
                out.push(ch);
            }
            '~' => out.push_str("\\textasciitilde{}"),
            '^' => out.push_str("\\textasciicircum{}"),
            '`' => {}
            '°' => out.push_str("$^\\circ$"),
            '∞' => out.push_str("$\\infty$"),
            '≤' => out.push_str("$\\le$"),
            '–' => out.push_str("--"),
            '—' => out.push_str("---"),
            '<' => out.push_str("$<$"),
            '>' => out.push_str("$>$"),
            _ => out.push(ch),
        }
    }
    out
}
