//! The rendering of the report: the numbers of [`analysis`](super::analysis) as GitHub markdown
//! (`summary.md`) and a booktabs LaTeX fragment (`summary.tex`) from the same cells, with numbers
//! at fixed significant digits. `summary.md` opens with `## Headline`; the per-configuration
//! tables follow as an appendix. No table is wider than nine columns, so each fits a page.
//!
//! This file holds the cells, the headline, the best designs and the two documents; the
//! per-configuration tables are [`scenario`], the blocks and tables they are written as
//! [`document`].

mod document;
mod scenario;

use super::analysis::{
    GroupStats, LeftOut, ScenarioSummary, Summary, Test, Verdict, find_pair, key_label,
};
use super::format::{configuration_label, sig};
use super::stats::{self, PMethod};
use super::{FAILED_RUN_PENALTY_DEG, Source, design_cells, design_columns, figures};
use crate::model::Configuration;
pub use document::tex_escape;
use document::{Block, Table};
use scenario::scenario_blocks;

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
/// 2.75°)`; ok runs of a minimax solver that stopped uncertified are counted:
/// `(30/30 ok, 3 uncertified)`.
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
    let uncertified = if g.uncertified == 0 {
        String::new()
    } else {
        format!(", {} uncertified", g.uncertified)
    };
    format!(
        "{} [{}, {}] ({}/{} ok{failed}{uncertified}{locks})",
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
             is reported but is not what they optimize. \"k uncertified\" beside an error counts the \
             ok runs whose certificate gap (minimax_gap_deg) is more than 1e-4° from zero: \
             positive where the minimax stage stopped on its budget while its linearized problem \
             still promised progress, negative where its linearized constraints still pushed the \
             design off at a cost in error; either way the design is not shown to be a local \
             minimax optimum (docs/solvers.md#sqp).",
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
