//! The reporting layer: a results folder (SPEC §6) in, tables and figures out.
//!
//! The report reads only the folder — `manifest.toml` (the manifest as run), `runs.csv` and
//! `trace.csv` — and never a run in memory, so `steerbench report DIR` can regenerate it at any
//! time. The best designs are re-evaluated from their CSV variables with the manifest's vehicle and
//! objective settings. The output is byte-identical between calls: groups are ordered by the
//! manifest (then by name), numbers are printed with fixed significant digits, and the bootstrap
//! is seeded.

pub mod figures;
pub mod iohprofiler;
pub mod stats;
pub mod tables;

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

use crate::experiment::manifest::{self, Manifest};
use crate::experiment::records::{self, RunRecord, TraceRecord};
use crate::model::{Configuration, Metrics, Objective, Status, metrics};

/// The error targets (degrees of max structural error) at which success rates and ERT are
/// reported, besides the best error found in the folder: the paper's 0.9 degrees, then 0.5 and 0.1.
pub const ERROR_TARGETS_DEG: [f64; 3] = [0.9, 0.5, 0.1];

/// Degrees added to the `max_err_deg` of a `flipped` or `unassembled` run in the rank tests and
/// `A12`. A structural error never exceeds 180 degrees, so every failed run ranks as worse than
/// every `ok` run, and failed runs still order among themselves by their error.
pub const FAILED_RUN_PENALTY_DEG: f64 = 1000.0;

/// Significance level of the verdicts of [`compare`] (on Holm-adjusted p-values).
pub const ALPHA: f64 = 0.05;

/// A results folder, read.
#[derive(Debug, Clone)]
pub struct Results {
    /// The folder.
    pub dir: PathBuf,
    /// `manifest.toml`, the manifest as run.
    pub manifest: Manifest,
    /// `runs.csv`.
    pub runs: Vec<RunRecord>,
    /// `trace.csv`.
    pub trace: Vec<TraceRecord>,
}

/// The runs of one solver on one configuration, in replicate order, with their hitting times.
#[derive(Debug, Clone)]
pub struct Group {
    /// Solver label.
    pub solver: String,
    /// The runs, sorted by replicate.
    pub runs: Vec<RunRecord>,
    /// For each run, its trace rows sorted by evaluations.
    pub traces: Vec<Vec<TraceRecord>>,
}

/// All groups of one configuration, solvers in manifest order.
#[derive(Debug, Clone)]
pub struct ConfigurationResults {
    /// The configuration.
    pub configuration: Configuration,
    /// One group per solver with runs here.
    pub groups: Vec<Group>,
}

impl Results {
    /// Reads `manifest.toml`, `runs.csv` and `trace.csv` of `dir`.
    pub fn load(dir: &Path) -> Result<Results, String> {
        let manifest = manifest::load(&dir.join("manifest.toml")).map_err(|e| e.to_string())?;
        let runs: Vec<RunRecord> = records::read(&dir.join("runs.csv"))?;
        let trace_path = dir.join("trace.csv");
        let trace: Vec<TraceRecord> = if trace_path.exists() {
            records::read(&trace_path)?
        } else {
            Vec::new()
        };
        for run in &runs {
            configuration_of(run.t1, run.t2, run.t3).ok_or_else(|| {
                format!(
                    "{}: run {} has configuration ({}, {}, {}), not signs",
                    dir.join("runs.csv").display(),
                    run.run,
                    run.t1,
                    run.t2,
                    run.t3
                )
            })?;
        }
        Ok(Results {
            dir: dir.to_path_buf(),
            manifest,
            runs,
            trace,
        })
    }

    /// Solver labels in manifest order, then any others found in `runs.csv` by name.
    pub fn solvers(&self) -> Vec<String> {
        let mut names: Vec<String> = Vec::new();
        for table in &self.manifest.solver_tables {
            if self.runs.iter().any(|r| r.solver == table.name) && !names.contains(&table.name) {
                names.push(table.name.clone());
            }
        }
        let mut extra: Vec<String> = self
            .runs
            .iter()
            .map(|r| r.solver.clone())
            .filter(|s| !names.contains(s))
            .collect();
        extra.sort();
        extra.dedup();
        names.extend(extra);
        names
    }

    /// Configurations with runs, in manifest order, then any others in the order of eq. 11.
    pub fn configurations(&self) -> Vec<Configuration> {
        let present = |c: &Configuration| {
            self.runs
                .iter()
                .any(|r| configuration_of(r.t1, r.t2, r.t3) == Some(*c))
        };
        let mut list: Vec<Configuration> = self
            .manifest
            .configurations
            .to_vec()
            .into_iter()
            .filter(present)
            .collect();
        for c in Configuration::all() {
            if present(&c) && !list.contains(&c) {
                list.push(c);
            }
        }
        list
    }

    /// The runs grouped by configuration and solver, each run with its trace.
    pub fn grouped(&self) -> Vec<ConfigurationResults> {
        let mut traces: BTreeMap<(String, [i8; 3], u64), Vec<TraceRecord>> = BTreeMap::new();
        for row in &self.trace {
            traces
                .entry((row.solver.clone(), [row.t1, row.t2, row.t3], row.replicate))
                .or_default()
                .push(row.clone());
        }
        for rows in traces.values_mut() {
            rows.sort_by_key(|r| r.evaluations);
        }
        let solvers = self.solvers();
        self.configurations()
            .into_iter()
            .map(|configuration| {
                let groups = solvers
                    .iter()
                    .filter_map(|solver| {
                        let mut runs: Vec<RunRecord> = self
                            .runs
                            .iter()
                            .filter(|r| {
                                &r.solver == solver
                                    && configuration_of(r.t1, r.t2, r.t3) == Some(configuration)
                            })
                            .cloned()
                            .collect();
                        if runs.is_empty() {
                            return None;
                        }
                        runs.sort_by_key(|r| (r.replicate, r.seed, r.run));
                        let traces = runs
                            .iter()
                            .map(|r| {
                                traces
                                    .get(&(r.solver.clone(), [r.t1, r.t2, r.t3], r.replicate))
                                    .cloned()
                                    .unwrap_or_default()
                            })
                            .collect();
                        Some(Group {
                            solver: solver.clone(),
                            runs,
                            traces,
                        })
                    })
                    .collect();
                ConfigurationResults {
                    configuration,
                    groups,
                }
            })
            .collect()
    }

    /// The smallest `max_err_deg` of an `ok` run in the folder, if any: the fourth error target.
    pub fn best_error_deg(&self) -> Option<f64> {
        self.runs
            .iter()
            .filter(|r| r.status == Status::Ok && r.max_err_deg.is_finite())
            .map(|r| r.max_err_deg)
            .min_by(f64::total_cmp)
    }

    /// The error targets: [`ERROR_TARGETS_DEG`] and the best error found, with their labels.
    pub fn targets(&self) -> Vec<(String, f64)> {
        let mut targets: Vec<(String, f64)> = ERROR_TARGETS_DEG
            .iter()
            .map(|&t| (format!("{t}°"), t))
            .collect();
        if let Some(best) = self.best_error_deg() {
            targets.push((format!("best {}°", tables::sig(best, 3)), best));
        }
        targets
    }

    /// The best run of a configuration (by [`run_order`]), if it has runs.
    pub fn best_run(&self, configuration: Configuration) -> Option<&RunRecord> {
        self.runs
            .iter()
            .filter(|r| configuration_of(r.t1, r.t2, r.t3) == Some(configuration))
            .min_by(|a, b| run_order(a, b))
    }

    /// The configuration holding the best run of the folder, with that run.
    pub fn best_overall(&self) -> Option<(Configuration, &RunRecord)> {
        let run = self.runs.iter().min_by(|a, b| run_order(a, b))?;
        Some((configuration_of(run.t1, run.t2, run.t3)?, run))
    }

    /// The objective of a configuration under the manifest's vehicle and settings.
    pub fn objective(&self, configuration: Configuration) -> Objective {
        Objective::new(
            self.manifest.vehicle,
            &self.manifest.objective,
            configuration,
        )
    }

    /// Re-evaluates a run's design: all metrics of SPEC §3 on the manifest's sweep.
    pub fn metrics(&self, run: &RunRecord) -> Option<Metrics> {
        let configuration = configuration_of(run.t1, run.t2, run.t3)?;
        let objective = self.objective(configuration);
        Some(metrics::evaluate(
            &objective,
            &design_of(run),
            self.manifest.objective.sweep_points,
        ))
    }
}

/// The configuration of a CSV row's signs.
pub fn configuration_of(t1: i8, t2: i8, t3: i8) -> Option<Configuration> {
    Configuration::new([t1.into(), t2.into(), t3.into()])
}

/// The design variables of a run.
pub fn design_of(run: &RunRecord) -> crate::model::Design {
    [run.a, run.b, run.c, run.d, run.e, run.beta]
}

/// A configuration as a file-name part: `(-1,-1,-1)` is `m1m1m1`, `(1,-1,-1)` is `p1m1m1`.
pub fn configuration_slug(configuration: Configuration) -> String {
    configuration
        .signs()
        .iter()
        .map(|&s| if s < 0 { "m1" } else { "p1" })
        .collect()
}

/// The score the rank tests and `A12` compare (lower is better): `max_err_deg` for an `ok` run,
/// `FAILED_RUN_PENALTY_DEG + max_err_deg` for a `flipped` or `unassembled` one (a non-finite error
/// counts as 180 degrees).
pub fn score(run: &RunRecord) -> f64 {
    let error = if run.max_err_deg.is_finite() {
        run.max_err_deg
    } else {
        180.0
    };
    if run.status == Status::Ok {
        error
    } else {
        FAILED_RUN_PENALTY_DEG + error
    }
}

/// Order of runs from best to worst: by [`score`], then objective, then solver, replicate and plan
/// position, so that the best run is unique whatever the ties.
pub fn run_order(a: &RunRecord, b: &RunRecord) -> std::cmp::Ordering {
    score(a)
        .total_cmp(&score(b))
        .then(a.objective.total_cmp(&b.objective))
        .then(a.solver.cmp(&b.solver))
        .then(a.replicate.cmp(&b.replicate))
        .then(a.run.cmp(&b.run))
}

/// A run succeeds at an error target when its status is `ok` and `max_err_deg <= target`.
pub fn succeeds(run: &RunRecord, target: f64) -> bool {
    run.status == Status::Ok && run.max_err_deg <= target
}

/// The attempt of a run at an error target, for ERT and the ECDF. A successful run (see
/// [`succeeds`]) hit the target at the evaluations of its first trace row with
/// `max_err_deg <= target` (the trace is thinned log-spaced, so the hitting time is resolved to the
/// trace's rows: it is at most one row's bin late; the trace has no status column, so intermediate
/// designs are judged by their error alone); without such a row, at its total evaluations. An
/// unsuccessful run spent all its evaluations.
pub fn attempt(run: &RunRecord, trace: &[TraceRecord], target: f64) -> stats::Attempt {
    let hit = succeeds(run, target).then(|| {
        trace
            .iter()
            .find(|t| t.max_err_deg <= target)
            .map_or(run.evaluations, |t| t.evaluations.min(run.evaluations))
    });
    stats::Attempt {
        hit,
        evaluations: run.evaluations,
    }
}

/// Writes the report of a results folder: `summary.md`, `summary.tex` and the SVG figures under
/// `figures/`, Figs. 5–7 for the default [`figures::Choice`]. Returns the files written, in a fixed
/// order.
pub fn report(dir: &Path) -> Result<Vec<PathBuf>, String> {
    report_with(dir, &figures::Choice::default())
}

/// [`report`] with Figs. 5–7 for the run `choice` names. A choice that names nothing in the folder
/// is an error, and then nothing is written.
pub fn report_with(dir: &Path, choice: &figures::Choice) -> Result<Vec<PathBuf>, String> {
    let results = Results::load(dir)?;
    let figures = figures::all(&results, choice)?;
    let mut written = Vec::new();
    let write = |path: PathBuf, text: &str, written: &mut Vec<PathBuf>| -> Result<(), String> {
        fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
        written.push(path);
        Ok(())
    };
    let summary = tables::Summary::of(&results);
    write(dir.join("summary.md"), &summary.markdown(), &mut written)?;
    write(dir.join("summary.tex"), &summary.latex(), &mut written)?;
    let figures_dir = dir.join("figures");
    fs::create_dir_all(&figures_dir).map_err(|e| format!("{}: {e}", figures_dir.display()))?;
    for (name, svg) in figures {
        write(figures_dir.join(name), &svg, &mut written)?;
    }
    Ok(written)
}

/// Compares two solvers of a results folder configuration by configuration: medians of the max
/// error, Wilcoxon and Mann–Whitney p-values (each Holm-corrected across configurations), `A12`
/// and a verdict. Returns the text to print.
pub fn compare(dir: &Path, a: &str, b: &str) -> Result<String, String> {
    let results = Results::load(dir)?;
    tables::compare(&results, a, b)
}
