//! The reporting layer: one or more results folders (docs/results-folder.md) in, tables, machine-readable
//! statistics and figures out.
//!
//! The report reads only the folders — `manifest.toml` (the manifest as run), `runs.csv`,
//! `trace.csv` and `anytime.csv` — and never a run in memory, so `steerbench report DIR` can
//! regenerate it at any time. Several folders are read as one experiment when they share the
//! problem (vehicle, objective, bounds, budget; [`problem_difference`]); a solver label found in
//! more than one of them is suffixed `@folder`.
//!
//! Module map: [`results`] reads the folders (re-exported here), [`analysis`] computes every number, [`tables`] renders them as Markdown and LaTeX,
//! [`machine`] writes `stats.csv` and `comparisons.csv`, [`compare`] is `steerbench compare`,
//! [`figures`] draws the SVGs, [`stats`] holds the statistical procedures, and
//! [`format`](mod@format) writes numbers and configurations for all of them. The best designs are
//! re-evaluated from their CSV variables with the manifest's vehicle and objective settings. The
//! output is byte-identical between calls: groups are ordered by the manifest (then by name),
//! numbers are printed with fixed significant digits, and the bootstrap is seeded.

pub mod analysis;
pub mod compare;
pub mod design_sheet;
pub mod figures;
pub mod format;
pub mod iohprofiler;
pub mod machine;
pub mod results;
pub mod stats;
pub mod sweep;
pub mod tables;

use std::fs;
use std::path::{Path, PathBuf};

use crate::experiment::manifest::ReportSettings;
use crate::experiment::records::RunRecord;
use crate::model::{Configuration, Mechanism, Status};

pub use results::{
    ConfigurationResults, Group, Results, Source, configuration_of, problem_difference,
};

/// The error targets (degrees of max structural error) at which success rates are reported,
/// besides each configuration's best error ([`analysis`]): the paper's 0.9 degrees, then 0.5 and
/// 0.1.
pub const ERROR_TARGETS_DEG: [f64; 3] = [0.9, 0.5, 0.1];

/// The score of a `flipped`, `unassembled` or `below_floor` run in the rank tests and `A12` (degrees). A
/// structural error never exceeds 180 degrees, so every failed run ranks as worse than every `ok`
/// run, and failed runs tie among themselves (their errors mean nothing).
pub const FAILED_RUN_PENALTY_DEG: f64 = 1000.0;

/// Significance level of the verdicts of [`compare`] (on Holm-adjusted p-values).
pub const ALPHA: f64 = 0.05;

/// The design columns (indices into the union design vector, in its order) of a report over
/// `mechanisms`: every variable one of them has (the six-bar's `a, b, c, d, e, beta`).
pub fn design_columns(mechanisms: &[Mechanism]) -> Vec<usize> {
    (0..crate::model::N_VARS)
        .filter(|&i| mechanisms.iter().any(|m| m.has_variable(i)))
        .collect()
}

/// A run's design in `columns` to `digits` significant digits, `–` where its mechanism has no
/// such variable.
pub fn design_cells(run: &RunRecord, columns: &[usize], digits: usize) -> Vec<String> {
    let x = run.design();
    columns
        .iter()
        .map(|&i| {
            if run.mechanism.has_variable(i) {
                format::sig(x[i], digits)
            } else {
                "–".to_string()
            }
        })
        .collect()
}

/// A configuration as a file-name part: the six-bar's `(-1,-1,-1)` is `m1m1m1`, `(1,-1,-1)` is
/// `p1m1m1`; another mechanism's signs follow its name (`four_bar_m1`).
pub fn configuration_slug(configuration: Configuration) -> String {
    let signs: String = configuration
        .used_signs()
        .iter()
        .map(|&s| if s < 0 { "m1" } else { "p1" })
        .collect();
    // The paper's mechanism keeps the short names its figures always had.
    let mechanism = configuration.mechanism();
    if mechanism == Mechanism::PAPER {
        signs
    } else {
        format!("{}_{signs}", mechanism.name())
    }
}

/// The score the rank tests and `A12` compare (lower is better): `max_err_deg` for an ok run
/// ([`is_ok`]; a non-finite error counts as 180 degrees), [`FAILED_RUN_PENALTY_DEG`] for any
/// other (`flipped`, `unassembled`, `below_floor`, or a failed solver).
pub fn score(run: &RunRecord) -> f64 {
    score_with(run, Some(run.max_err_deg)).expect("an error to score")
}

/// The score of a run with `value` in place of an ok run's max error, by [`score`]'s rule: so
/// that another measure of an ok run (its worst case when built) is compared as the error is.
/// `None` for an ok run without a value.
pub fn score_with(run: &RunRecord, value: Option<f64>) -> Option<f64> {
    if !is_ok(run) {
        return Some(FAILED_RUN_PENALTY_DEG);
    }
    value.map(|v| if v.is_finite() { v } else { 180.0 })
}

/// Order of runs from best to worst: by [`score`], then objective, each compared at the report's
/// resolution, then solver, replicate and plan position, so that the best run is unique whatever
/// the ties. Sorting needs a total order, which "within the resolution of each other" is not (it
/// is not transitive), so values are compared by their resolution-wide bucket: `floor(score /
/// error_resolution_deg)`, and `floor(ln F / objective_resolution)` for `F > 0` (a relative
/// resolution is an absolute one in `ln F`). Two values in one bucket tie; a zero resolution
/// compares the values themselves.
pub fn run_order(a: &RunRecord, b: &RunRecord, settings: &ReportSettings) -> std::cmp::Ordering {
    let objective_bucket = |f: f64| {
        if f > 0.0 && f.is_finite() {
            bucket(f.ln(), settings.objective_resolution)
        } else {
            // F = 0 before every positive F; an infinite or NaN F after them.
            if f == 0.0 {
                f64::NEG_INFINITY
            } else {
                f64::INFINITY
            }
        }
    };
    let error = settings.error_resolution_deg;
    bucket(score(a), error)
        .total_cmp(&bucket(score(b), error))
        .then(objective_bucket(a.objective).total_cmp(&objective_bucket(b.objective)))
        .then(a.solver.cmp(&b.solver))
        .then(a.replicate.cmp(&b.replicate))
        .then(a.run.cmp(&b.run))
}

/// The resolution-wide bucket of `x` that sorting compares in place of `x` ([`run_order`]):
/// `floor(x / step)`, or `x` itself for a zero step or a non-finite `x`.
pub fn bucket(x: f64, step: f64) -> f64 {
    if step > 0.0 && x.is_finite() {
        (x / step).floor()
    } else {
        x
    }
}

/// A run succeeds at an error target when it is ok ([`is_ok`]) and `max_err_deg <= target`.
pub fn succeeds(run: &RunRecord, target: f64) -> bool {
    is_ok(run) && run.max_err_deg <= target
}

/// True when the run's solver failed: an external solver raised (`stop` is `error`, followed by
/// its message). Its result is only the best design evaluated before the failure, so the report
/// counts it as a failed run apart from the statuses, whatever its design's status.
pub fn failed(run: &RunRecord) -> bool {
    run.stop
        .starts_with(crate::solve::StopReason::Failed.as_str())
}

/// True when a run counts as ok everywhere in the report: its design's status is `ok` and its
/// solver did not fail ([`failed`]). Every run is exactly one of ok, failed, or (not failed)
/// `flipped`, `unassembled` or `below_floor`, so the counts add up to the runs.
pub fn is_ok(run: &RunRecord) -> bool {
    run.status == Status::Ok && !failed(run)
}

/// Writes the report of a results folder into it: see [`write_report`].
pub fn report(dir: &Path) -> Result<Vec<PathBuf>, String> {
    write_report(&Results::load(dir)?, dir)
}

/// Reads `dirs` as one experiment ([`Results::load_many`]), with the resolutions overridden where
/// given, and writes its report into `out`.
pub fn report_many(
    dirs: &[PathBuf],
    out: &Path,
    settings: Option<ReportSettings>,
) -> Result<Vec<PathBuf>, String> {
    report_many_with(dirs, out, settings, &figures::Choice::default())
}

/// [`report_many`] with Figs. 5–7 for the run `choice` names (`report --config --solver
/// --replicate`).
pub fn report_many_with(
    dirs: &[PathBuf],
    out: &Path,
    settings: Option<ReportSettings>,
    choice: &figures::Choice,
) -> Result<Vec<PathBuf>, String> {
    let mut results = Results::load_many(dirs, out)?;
    if let Some(s) = settings {
        results.settings = s;
    }
    fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    write_report_with(&results, out, choice)
}

/// Writes `summary.md`, `summary.tex`, `stats.csv`, `comparisons.csv` (with tolerance columns
/// also `tolerance.csv` and `tolerance-comparisons.csv`) and the SVG figures under `figures/`
/// into `dir`. Returns the files written, in a fixed order.
pub fn write_report(results: &Results, dir: &Path) -> Result<Vec<PathBuf>, String> {
    write_report_with(results, dir, &figures::Choice::default())
}

/// [`write_report`] with Figs. 5–7 for the run `choice` names. The figures are drawn first, so a
/// choice that names nothing in the folder writes nothing.
pub fn write_report_with(
    results: &Results,
    dir: &Path,
    choice: &figures::Choice,
) -> Result<Vec<PathBuf>, String> {
    let results = results.clone();
    let figures = figures::all(&results, choice)?;
    let mut written = Vec::new();
    let write = |path: PathBuf, text: &str, written: &mut Vec<PathBuf>| -> Result<(), String> {
        fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
        written.push(path);
        Ok(())
    };
    let summary = analysis::Summary::of(&results);
    let names: Vec<String> = figures.iter().map(|(name, _)| name.clone()).collect();
    write(
        dir.join("summary.md"),
        &tables::markdown(&summary, &names),
        &mut written,
    )?;
    write(
        dir.join("summary.tex"),
        &tables::latex(&summary),
        &mut written,
    )?;
    write(
        dir.join("stats.csv"),
        &machine::stats_csv(&summary)?,
        &mut written,
    )?;
    write(
        dir.join("comparisons.csv"),
        &machine::comparisons_csv(&summary)?,
        &mut written,
    )?;
    if let Some(text) = machine::built_csv(&summary)? {
        write(dir.join("tolerance.csv"), &text, &mut written)?;
    }
    if let Some(text) = machine::worst_case_comparisons_csv(&summary)? {
        write(dir.join("tolerance-comparisons.csv"), &text, &mut written)?;
    }
    let figures_dir = dir.join("figures");
    fs::create_dir_all(&figures_dir).map_err(|e| format!("{}: {e}", figures_dir.display()))?;
    for (name, svg) in figures {
        write(figures_dir.join(name), &svg, &mut written)?;
    }
    written.extend(sweep::write(&results)?);
    Ok(written)
}
