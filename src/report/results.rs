//! The results folders as the report reads them: one folder or several read as one experiment
//! (the same problem: vehicle, objective, bounds, budget, sweep; [`problem_difference`] names
//! the first field that differs), their runs grouped by configuration and sweep point ([`Key`]) and by solver, in
//! the manifest's order, each run with its trace and anytime rows; and the objective and metrics
//! of a run's design re-evaluated from its CSV variables.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

use super::run_order;
use crate::experiment::manifest::{self, Manifest, ReportSettings};
use crate::experiment::records::{self, AnytimeRecord, RunRecord, TraceRecord};
use crate::model::tolerance::Tolerance;
use crate::model::{Configuration, Mechanism, Metrics, Objective, metrics};
/// What a row of the report is about: a configuration and, for a sweep, the swept values (dotted
/// field, value as written); empty without a sweep.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub struct Key {
    /// The configuration.
    pub configuration: Configuration,
    /// Swept fields and their values.
    pub sweep: Vec<(String, String)>,
}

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
    pub fn key(&self) -> Key {
        Key {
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
