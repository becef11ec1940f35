//! The reporting layer: one or more results folders (docs/results-folder.md) in, tables, machine-readable
//! statistics and figures out.
//!
//! The report reads only the folders — `manifest.toml` (the manifest as run), `runs.csv`,
//! `trace.csv` and `anytime.csv` — and never a run in memory, so `steerbench report DIR` can
//! regenerate it at any time. Several folders are read as one experiment when they share the
//! problem (vehicle, objective, bounds, budget; [`problem_difference`]); a solver label found in
//! more than one of them is suffixed `@folder`.
//!
//! Module map: [`analysis`] computes every number, [`tables`] renders them as Markdown and LaTeX,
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
pub mod stats;
pub mod sweep;
pub mod tables;

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

use crate::experiment::manifest::{self, Manifest, ReportSettings};
use crate::experiment::records::{self, AnytimeRecord, RunRecord, TraceRecord};
use crate::model::tolerance::Tolerance;
use crate::model::{Configuration, Mechanism, Metrics, Objective, Status, metrics};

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

/// A results folder (or several sharing one problem), read.
#[derive(Debug, Clone)]
pub struct Results {
    /// The folder (for several, the output folder).
    pub dir: PathBuf,
    /// The folders read, in order, each as the report's header describes it.
    pub sources: Vec<Source>,
    /// `manifest.toml` of the first folder (the problem is the same in all).
    pub manifest: Manifest,
    /// `runs.csv` of every folder; with several folders `run` is renumbered to stay unique.
    pub runs: Vec<RunRecord>,
    /// `trace.csv`.
    pub trace: Vec<TraceRecord>,
    /// `anytime.csv`.
    pub anytime: Vec<AnytimeRecord>,
    /// Solver labels in order: each folder's manifest order, folder by folder.
    pub solver_order: Vec<String>,
    /// How scores are told apart (the first manifest's `[report]`, unless overridden).
    pub settings: ReportSettings,
    /// The sweep values of each run of a swept folder (by `run`, in the order of
    /// [`Sweep::names`](crate::experiment::manifest::Sweep::names)); empty without a sweep.
    pub points: BTreeMap<usize, Vec<f64>>,
}

/// One folder read into a [`Results`], as the report's header describes it: combined folders may
/// differ in replicates, configurations, solvers and master seed (not in the problem).
#[derive(Debug, Clone, PartialEq)]
pub struct Source {
    /// The folder.
    pub dir: PathBuf,
    /// Its manifest's replicates per solver and configuration.
    pub replicates: u64,
    /// Its manifest's master seed.
    pub seed: u64,
    /// The configurations it has runs of (`configurations_present`).
    pub configurations: Vec<Configuration>,
    /// How many solvers it has runs of.
    pub solvers: usize,
    /// Its number of runs.
    pub runs: usize,
    /// Its manifest's `[tolerance]` box, the one its `tol_` columns were computed over.
    pub tolerance: Option<Tolerance>,
    /// Written before `max_err_deg` covered both turns of its `turns = "both"` objective: its
    /// runs' errors are upgraded on reading, its trace and anytime errors are left turns' alone.
    pub left_traces: bool,
}

/// The configurations that `runs` hold, in the manifest's order, then any others in the order of
/// eq. 11.
fn configurations_present(manifest: &Manifest, runs: &[RunRecord]) -> Vec<Configuration> {
    let present = |c: &Configuration| runs.iter().any(|r| r.configuration() == Some(*c));
    let mechanisms = manifest.mechanisms();
    let mut list: Vec<Configuration> = mechanisms
        .iter()
        .flat_map(|&m| manifest.configurations.to_vec(m))
        .filter(present)
        .collect();
    for c in mechanisms.into_iter().flat_map(Configuration::all_of) {
        if present(&c) && !list.contains(&c) {
            list.push(c);
        }
    }
    list
}

/// The runs of one solver on one configuration, in replicate order, with their anytime data.
#[derive(Debug, Clone)]
pub struct Group {
    /// Solver label.
    pub solver: String,
    /// The runs, sorted by replicate.
    pub runs: Vec<RunRecord>,
    /// For each run, its trace rows sorted by evaluations.
    pub traces: Vec<Vec<TraceRecord>>,
    /// For each run, its `anytime.csv` rows in file order.
    pub anytime: Vec<Vec<AnytimeRecord>>,
}

/// All groups of one configuration, solvers in manifest order.
#[derive(Debug, Clone)]
pub struct ConfigurationResults {
    /// The configuration.
    pub configuration: Configuration,
    /// The sweep point (dotted field, value as written); empty without a sweep. Runs of different
    /// sweep points solve different problems, so they are never pooled.
    pub sweep: Vec<(String, String)>,
    /// One group per solver with runs here.
    pub groups: Vec<Group>,
}

impl ConfigurationResults {
    /// What the report's rows about these runs are keyed by: the configuration and sweep point.
    pub fn key(&self) -> analysis::Key {
        analysis::Key {
            configuration: self.configuration,
            sweep: self.sweep.clone(),
        }
    }
}

/// One folder read, before folders are combined.
struct Folder {
    manifest: Manifest,
    runs: Vec<RunRecord>,
    /// Each run's sweep values, in the order of `runs` (empty points without a sweep).
    points: Vec<Vec<f64>>,
    trace: Vec<TraceRecord>,
    anytime: Vec<AnytimeRecord>,
    /// Written before `max_err_deg` covered both turns of a `turns = "both"` objective: its runs
    /// are upgraded ([`RunRecord::upgrade_turns`]), its trace and anytime errors are left turns'.
    left_traces: bool,
}

impl Folder {
    fn load(dir: &Path) -> Result<Folder, String> {
        if !dir.is_dir() {
            return Err(format!("{}: no such folder", dir.display()));
        }
        if !dir.join("manifest.toml").exists() {
            return Err(format!(
                "{}: not a steerbench results folder (no manifest.toml); give the folder that \
                 `steerbench run` or `merge` wrote",
                dir.display()
            ));
        }
        if !dir.join("runs.csv").exists() {
            let done = fs::read_dir(dir.join(".runs")).map_or(0, |entries| {
                entries
                    .filter_map(Result::ok)
                    .filter(|e| e.file_name().to_string_lossy().ends_with(".run.csv"))
                    .count()
            });
            let (manifest, of, shard) = crate::experiment::provenance::Provenance::read(dir)
                .map_or(
                    ("MANIFEST".to_string(), String::new(), String::new()),
                    |p| {
                        let shard = if p.shard == "1/1" {
                            String::new()
                        } else {
                            format!(" --shard {}", p.shard)
                        };
                        (p.manifest, format!(" of {}", p.runs), shard)
                    },
                );
            return Err(format!(
                "{}: an interrupted run ({done}{of} runs done, no runs.csv yet); finish it with \
                 `steerbench run {manifest} --out {}{shard} --resume`",
                dir.display(),
                dir.display()
            ));
        }
        let manifest = manifest::load(&dir.join("manifest.toml")).map_err(|e| e.to_string())?;
        let (mut runs, points): (Vec<RunRecord>, Vec<Vec<f64>>) =
            records::read_with(&dir.join("runs.csv"), &manifest.sweep.names())?
                .into_iter()
                .unzip();
        let turns = manifest.objective.turns;
        let left_traces = runs
            .iter_mut()
            .fold(false, |old, run| run.upgrade_turns(turns) | old);
        let trace_path = dir.join("trace.csv");
        let trace: Vec<TraceRecord> = if trace_path.exists() {
            records::read(&trace_path)?
        } else {
            Vec::new()
        };
        let anytime_path = dir.join("anytime.csv");
        if !anytime_path.exists() {
            return Err(format!(
                "{}: missing; the folder comes from an older steerbench (before exact anytime \
                 data) and must be rerun",
                anytime_path.display()
            ));
        }
        let anytime: Vec<AnytimeRecord> = records::read(&anytime_path)?;
        for run in &runs {
            run.configuration().ok_or_else(|| {
                let sign = |t: Option<i8>| t.map_or_else(String::new, |t| t.to_string());
                format!(
                    "{}: run {} has configuration ({}, {}, {}), not signs of the {}",
                    dir.join("runs.csv").display(),
                    run.run,
                    run.t1,
                    sign(run.t2),
                    sign(run.t3),
                    run.mechanism
                )
            })?;
        }
        Ok(Folder {
            manifest,
            runs,
            points,
            trace,
            anytime,
            left_traces,
        })
    }

    /// Solver labels in manifest order, then any others found in `runs.csv` by name.
    fn solvers(&self) -> Vec<String> {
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
}

/// The first problem field (docs/manifest.md#sweep: vehicle, objective, bounds, budget, sweep) in which two manifests
/// differ, with both values; `None` when they share the problem.
pub fn problem_difference(a: &Manifest, b: &Manifest) -> Option<(String, String, String)> {
    let (va, vb) = (&a.vehicle, &b.vehicle);
    let (oa, ob) = (&a.objective, &b.objective);
    let fields: [(&str, String, String); 15] = [
        (
            "mechanism",
            a.mechanism.to_string(),
            b.mechanism.to_string(),
        ),
        ("budget", a.budget.to_string(), b.budget.to_string()),
        ("vehicle.track", va.track.to_string(), vb.track.to_string()),
        (
            "vehicle.wheelbase",
            va.wheelbase.to_string(),
            vb.wheelbase.to_string(),
        ),
        (
            "vehicle.pivot",
            format!("{:?}", va.pivot),
            format!("{:?}", vb.pivot),
        ),
        (
            "vehicle.pivot_y",
            va.pivot_y.to_string(),
            vb.pivot_y.to_string(),
        ),
        (
            "vehicle.max_inner_deg",
            va.max_inner_deg.to_string(),
            vb.max_inner_deg.to_string(),
        ),
        (
            "objective.precision_points",
            oa.precision_points.to_string(),
            ob.precision_points.to_string(),
        ),
        (
            "objective.penalty",
            oa.penalty.to_string(),
            ob.penalty.to_string(),
        ),
        (
            "objective.turns",
            format!("{:?}", oa.turns),
            format!("{:?}", ob.turns),
        ),
        (
            "objective.sweep_points",
            oa.sweep_points.to_string(),
            ob.sweep_points.to_string(),
        ),
        // An aligned design is another linkage than the one designed (docs/model.md#alignment).
        (
            "objective.alignment",
            oa.alignment.as_str().to_string(),
            ob.alignment.as_str().to_string(),
        ),
        (
            "objective.fixed",
            format!("{:?}", a.fixed),
            format!("{:?}", b.fixed),
        ),
        (
            "bounds",
            format!("{:?}", a.bounds),
            format!("{:?}", b.bounds),
        ),
        // A sweep is part of the problem: its points are the problems the runs solved.
        (
            "sweep",
            format!("{:?}", a.sweep.fields),
            format!("{:?}", b.sweep.fields),
        ),
    ];
    if let Some((field, x, y)) = fields.into_iter().find(|(_, x, y)| x != y) {
        return Some((field.to_string(), x, y));
    }
    // Two tolerance boxes: worst cases over different boxes are different numbers (a folder
    // without the table has no tolerance columns to mix, so it combines with either).
    if let (Some(ta), Some(tb)) = (&a.tolerance, &b.tolerance)
        && ta != tb
    {
        return Some(("tolerance".into(), format!("{ta:?}"), format!("{tb:?}")));
    }
    // Any other objective or vehicle setting (the whole structs, for fields added later).
    if a.objective != b.objective {
        return Some(("objective".into(), format!("{oa:?}"), format!("{ob:?}")));
    }
    if a.vehicle != b.vehicle {
        return Some(("vehicle".into(), format!("{va:?}"), format!("{vb:?}")));
    }
    None
}

impl Results {
    /// Reads one results folder.
    pub fn load(dir: &Path) -> Result<Results, String> {
        Results::load_many(&[dir.to_path_buf()], dir)
    }

    /// Reads several results folders as one experiment written to `out`: they must share the
    /// problem ([`problem_difference`]); a solver label that appears in more than one folder is
    /// suffixed `@<folder name>` (or `@<position>` when the names collide too).
    pub fn load_many(dirs: &[PathBuf], out: &Path) -> Result<Results, String> {
        let folders: Vec<Folder> = dirs
            .iter()
            .map(|d| Folder::load(d))
            .collect::<Result<_, _>>()?;
        let Some(first) = folders.first() else {
            return Err("no results folder given".into());
        };
        for (dir, folder) in dirs.iter().zip(&folders).skip(1) {
            if let Some((field, x, y)) = problem_difference(&first.manifest, &folder.manifest) {
                return Err(format!(
                    "{}: field `{field}` is {y} but {x} in {}: folders must share the problem \
                     (vehicle, objective, bounds, budget)",
                    dir.join("manifest.toml").display(),
                    dirs[0].join("manifest.toml").display()
                ));
            }
        }
        let labels: Vec<Vec<String>> = folders.iter().map(Folder::solvers).collect();
        let names: Vec<String> = dirs
            .iter()
            .map(|d| {
                d.file_name()
                    .map_or_else(|| d.display().to_string(), |n| n.to_string_lossy().into())
            })
            .collect();
        let sources = dirs
            .iter()
            .zip(&folders)
            .zip(&labels)
            .map(|((dir, folder), labels)| Source {
                dir: dir.clone(),
                replicates: folder.manifest.replicates,
                seed: folder.manifest.seed,
                configurations: configurations_present(&folder.manifest, &folder.runs),
                solvers: labels.len(),
                runs: folder.runs.len(),
                tolerance: folder.manifest.tolerance,
                left_traces: folder.left_traces,
            })
            .collect();
        let mut results = Results {
            dir: out.to_path_buf(),
            sources,
            manifest: first.manifest.clone(),
            runs: Vec::new(),
            trace: Vec::new(),
            anytime: Vec::new(),
            solver_order: Vec::new(),
            settings: first.manifest.report,
            points: BTreeMap::new(),
        };
        let mut offset = 0;
        for (i, folder) in folders.into_iter().enumerate() {
            let rename = |label: &str| -> String {
                let shared = labels
                    .iter()
                    .enumerate()
                    .any(|(j, l)| j != i && l.iter().any(|x| x == label));
                if !shared {
                    label.to_string()
                } else if names.iter().filter(|n| **n == names[i]).count() == 1 {
                    format!("{label}@{}", names[i])
                } else {
                    format!("{label}@{}", i + 1)
                }
            };
            let next = folder.runs.iter().map(|r| r.run + 1).max().unwrap_or(0);
            results
                .solver_order
                .extend(labels[i].iter().map(|l| rename(l)));
            if !results.manifest.sweep.fields.is_empty() {
                for (r, point) in folder.runs.iter().zip(folder.points) {
                    results.points.insert(r.run + offset, point);
                }
            }
            results.runs.extend(folder.runs.into_iter().map(|mut r| {
                r.solver = rename(&r.solver);
                r.run += offset;
                r
            }));
            results.trace.extend(folder.trace.into_iter().map(|mut r| {
                r.solver = rename(&r.solver);
                r.run += offset;
                r
            }));
            results
                .anytime
                .extend(folder.anytime.into_iter().map(|mut r| {
                    r.solver = rename(&r.solver);
                    r.run += offset;
                    r
                }));
            offset += next;
        }
        Ok(results)
    }

    /// Solver labels in order (see [`Results::solver_order`]).
    pub fn solvers(&self) -> Vec<String> {
        self.solver_order.clone()
    }

    /// Configurations with runs, in manifest order, then any others in the order of eq. 11.
    pub fn configurations(&self) -> Vec<Configuration> {
        configurations_present(&self.manifest, &self.runs)
    }

    /// The runs grouped by configuration and solver, each run with its trace and anytime rows.
    pub fn grouped(&self) -> Vec<ConfigurationResults> {
        let mut traces: BTreeMap<usize, Vec<TraceRecord>> = BTreeMap::new();
        for row in &self.trace {
            traces.entry(row.run).or_default().push(row.clone());
        }
        for rows in traces.values_mut() {
            rows.sort_by_key(|r| r.evaluations);
        }
        let mut anytime: BTreeMap<usize, Vec<AnytimeRecord>> = BTreeMap::new();
        for row in &self.anytime {
            anytime.entry(row.run).or_default().push(row.clone());
        }
        let solvers = self.solvers();
        let names = self.manifest.sweep.names();
        let points = self.manifest.sweep.points();
        self.configurations()
            .into_iter()
            .flat_map(|configuration| points.iter().map(move |point| (configuration, point)))
            .filter_map(|(configuration, point)| {
                let groups: Vec<Group> = solvers
                    .iter()
                    .filter_map(|solver| {
                        let mut runs: Vec<RunRecord> = self
                            .runs
                            .iter()
                            .filter(|r| {
                                &r.solver == solver
                                    && r.configuration() == Some(configuration)
                                    && self.point_of(r) == point.as_slice()
                            })
                            .cloned()
                            .collect();
                        if runs.is_empty() {
                            return None;
                        }
                        runs.sort_by_key(|r| (r.replicate, r.seed, r.run));
                        let traces = runs
                            .iter()
                            .map(|r| traces.get(&r.run).cloned().unwrap_or_default())
                            .collect();
                        let anytime = runs
                            .iter()
                            .map(|r| anytime.get(&r.run).cloned().unwrap_or_default())
                            .collect();
                        Some(Group {
                            solver: solver.clone(),
                            runs,
                            traces,
                            anytime,
                        })
                    })
                    .collect();
                (!groups.is_empty()).then(|| ConfigurationResults {
                    configuration,
                    sweep: names
                        .iter()
                        .zip(point)
                        .map(|(name, &value)| (name.clone(), manifest::swept_text(name, value)))
                        .collect(),
                    groups,
                })
            })
            .collect()
    }

    /// A run's sweep values (empty without a sweep).
    pub fn point_of(&self, run: &RunRecord) -> &[f64] {
        self.points.get(&run.run).map_or(&[], Vec::as_slice)
    }

    /// The configuration holding the best run of the folder, with that run.
    pub fn best_overall(&self) -> Option<(Configuration, &RunRecord)> {
        let run = self
            .runs
            .iter()
            .min_by(|a, b| run_order(a, b, &self.settings))?;
        Some((run.configuration()?, run))
    }

    /// The objective a run solved: its configuration under the manifest's vehicle and settings,
    /// with the run's sweep values put in ([`Manifest::problem_at`]).
    pub fn objective_of(&self, run: &RunRecord) -> Option<Objective> {
        let configuration = run.configuration()?;
        let (vehicle, settings) = self.manifest.problem_at(self.point_of(run));
        Some(Objective::new(vehicle, &settings, configuration))
    }

    /// Re-evaluates a run's design: all metrics of docs/metrics.md on its own problem's sweep.
    pub fn metrics(&self, run: &RunRecord) -> Option<Metrics> {
        let objective = self.objective_of(run)?;
        let points = objective.settings().sweep_points;
        Some(metrics::evaluate(&objective, &run.design(), points))
    }
}

/// The configuration of a CSV row's signs, for a mechanism.
pub fn configuration_of(
    mechanism: Mechanism,
    t1: i8,
    t2: Option<i8>,
    t3: Option<i8>,
) -> Option<Configuration> {
    Configuration::from_columns(mechanism, [Some(t1), t2, t3])
}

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
