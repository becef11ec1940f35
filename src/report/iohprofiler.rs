//! `steerbench export DIR --format iohprofiler --out OUT`: a results folder in IOHprofiler's JSON
//! format (version 0.3.3 and later, as IOHexperimenter's `Analyzer` logger writes it and
//! IOHanalyzer and iohinspector read it; docs/objective.md).
//!
//! Mapping: one algorithm per solver (a folder `OUT/<solver>/`), one function per configuration
//! (`function_id = 1 + 4 [t1 > 0] + 2 [t2 > 0] + [t3 > 0]`, the configuration code of the seed
//! rule, `function_name = steering_<slug>` such as `steering_m1m1m1`, or `steering_four_bar_m1` for
//! another mechanism than the six-bar; in a swept folder each sweep
//! point `k` (0-based, in plan order) is a function of its own, `function_id + 8 k`, its name
//! followed by the swept values as in `steering_m1m1m1-objective-min_transmission_deg-35`), one
//! instance (1), dimension
//! the number of free design variables, one run per replicate. Per solver and configuration:
//!
//! - `OUT/<solver>/IOHprofiler_f{id}_{name}.json`: `suite`, `function_id`, `function_name`,
//!   `maximization = false`, `algorithm {name, info}`, `attributes = ["evaluations", "raw_y"]`
//!   and one scenario whose `runs[]` give each run's `instance`, total `evals` and `best`
//!   (`evals` at which the result was found, its `F` as `y`, its free variables as `x`);
//! - `OUT/<solver>/data_f{id}_{name}/IOHprofiler_f{id}_DIM{n}.dat`: per run, a header line
//!   `evaluations raw_y`, then the run's best-so-far `F` (eq. 12) at evaluations where it improved,
//!   ending with a row at the run's total evaluations holding the run's result `F` (`runs.csv`).
//!
//! Which improvements: every one the folder records exactly. `trace.csv` keeps only the last
//! improvement per log bin of evaluations; `anytime.csv` adds the first evaluation at which the
//! best-so-far `F` reached each target of its grid (eight per decade), with the `F` found there.
//! Both are exact points of the same step function, so their union is: the best-so-far `F` is
//! known within a factor `10^(1/8)` at every evaluation (a folder without `anytime.csv` exports
//! `trace.csv` alone, and the export says so). IOHprofiler readers start a new run at the row whose
//! evaluation count is 1; a run whose first recorded improvement comes later (`sqp` pays its first
//! `F` with its first Jacobian, `n_vars` evaluations, docs/solvers.md) gets a first row `1 Inf` (no `F` is
//! known yet). A minimax solver's result may have a larger `F` than its best-so-far (docs/objective.md#minimax-over-the-dense-sweep):
//! its last row is its result, as in `runs.csv`, and IOHprofiler's best-so-far views keep the
//! smaller `F` seen before.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::{Results, configuration_slug};
use crate::experiment::records::{AnytimeRecord, RunRecord};
use crate::model::{Alignment, Configuration};

/// The format version written (the JSON layout of IOHexperimenter 0.3.3).
pub const VERSION: &str = "0.3.3";

/// The suite name written.
pub const SUITE: &str = "steerbench";

/// What an export wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct Exported {
    /// The files written, in a fixed order.
    pub files: Vec<PathBuf>,
    /// Runs exported.
    pub runs: usize,
    /// Whether `anytime.csv` was used besides `trace.csv`.
    pub anytime: bool,
}

#[derive(Serialize)]
struct Algorithm {
    name: String,
    info: String,
}

#[derive(Serialize)]
struct Best {
    evals: u64,
    x: Vec<f64>,
    y: f64,
}

#[derive(Serialize)]
struct RunEntry {
    instance: u32,
    evals: u64,
    best: Best,
}

#[derive(Serialize)]
struct Scenario {
    dimension: usize,
    path: String,
    runs: Vec<RunEntry>,
}

#[derive(Serialize)]
struct Info {
    version: &'static str,
    suite: &'static str,
    function_id: u32,
    function_name: String,
    maximization: bool,
    algorithm: Algorithm,
    attributes: [&'static str; 2],
    scenarios: Vec<Scenario>,
}

/// The IOHprofiler function id of a configuration: 1 + its code in the seed rule
/// (`4 [t1 > 0] + 2 [t2 > 0] + [t3 > 0]` for the six-bar, [`Configuration::code`]).
pub fn function_id(configuration: Configuration) -> u32 {
    1 + configuration.code() as u32
}

/// The IOHprofiler function name of a configuration, e.g. `steering_m1m1m1` (six-bar) or
/// `steering_four_bar_m1`: the name carries the mechanism.
pub fn function_name(configuration: Configuration) -> String {
    format!("steering_{}", configuration_slug(configuration))
}

/// A number as the `.dat` file holds it: shortest round-trip form, `Inf` for infinity.
fn number(v: f64) -> String {
    if v == f64::INFINITY {
        "Inf".into()
    } else {
        format!("{v:e}")
    }
}

/// The rows `(evaluations, raw_y)` of one run: its exact improvements from `trace.csv` (all but
/// its final row, which is the result) and `anytime.csv`, strictly decreasing in `F`; a leading
/// `(1, Inf)` when the first comes later; the result at the run's total.
pub fn run_rows(run: &RunRecord, trace: &[(u64, f64)], anytime: &[(u64, f64)]) -> Vec<(u64, f64)> {
    let mut points: Vec<(u64, f64)> = trace
        .iter()
        .chain(anytime)
        .copied()
        .filter(|(e, f)| *e >= 1 && *e <= run.evaluations && f.is_finite())
        .collect();
    points.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut rows: Vec<(u64, f64)> = Vec::new();
    for (e, f) in points {
        if rows.last().is_none_or(|&(_, best)| f < best) {
            rows.push((e, f));
        }
    }
    if rows.first().is_none_or(|&(e, _)| e > 1) {
        rows.insert(0, (1, f64::INFINITY));
    }
    match rows.last_mut() {
        Some(last) if last.0 == run.evaluations => last.1 = run.objective,
        _ => rows.push((run.evaluations, run.objective)),
    }
    rows
}

/// Writes the export of `dir` into `out`, which must not exist or be empty (nothing is
/// overwritten). Returns what was written.
pub fn export(dir: &Path, out: &Path) -> Result<Exported, String> {
    let results = Results::load(dir)?;
    if out.exists()
        && fs::read_dir(out)
            .map_err(|e| format!("--out {}: {e}", out.display()))?
            .next()
            .is_some()
    {
        return Err(format!(
            "--out {}: exists and is not empty; nothing was written",
            out.display()
        ));
    }
    let anytime_rows: &[AnytimeRecord] = &results.anytime;
    let mut hits: BTreeMap<usize, Vec<(u64, f64)>> = BTreeMap::new();
    for row in anytime_rows.iter().filter(|r| r.kind == "target") {
        hits.entry(row.run)
            .or_default()
            .push((row.evaluations, row.objective));
    }
    let mut traces: BTreeMap<usize, Vec<(u64, f64)>> = BTreeMap::new();
    for row in &results.trace {
        traces
            .entry(row.run)
            .or_default()
            .push((row.evaluations, row.objective));
    }
    let mut files: Vec<(PathBuf, String)> = Vec::new();
    let mut count = 0;
    let points = results.manifest.sweep.points();
    for c in results.grouped() {
        let point: Vec<f64> = c.groups[0]
            .runs
            .first()
            .map_or_else(Vec::new, |r| results.point_of(r).to_vec());
        let k = points.iter().position(|p| *p == point).unwrap_or(0) as u32;
        let id = function_id(c.configuration) + 8 * k;
        // The free variables of the configuration's mechanism, in the order of its `x`.
        let mechanism = c.configuration.mechanism();
        let fixed = results.manifest.fixed_of(mechanism);
        let free: Vec<usize> = mechanism
            .variables()
            .iter()
            .copied()
            .filter(|i| !fixed.contains_key(i))
            .collect();
        let dimension = free.len();
        let name = format!("steering_{}", super::analysis::key_slug(&c.key()));
        for group in &c.groups {
            let folder = out.join(&group.solver);
            let dat_path = format!("data_f{id}_{name}/IOHprofiler_f{id}_DIM{dimension}.dat");
            let mut dat = String::new();
            let mut runs = Vec::new();
            for run in &group.runs {
                debug_assert_eq!(run.configuration(), Some(c.configuration));
                let mut trace = traces.get(&run.run).cloned().unwrap_or_default();
                // The trace's final row is the result, not necessarily an improvement.
                trace.pop();
                let rows = run_rows(run, &trace, hits.get(&run.run).map_or(&[], |v| v));
                dat.push_str("evaluations raw_y\n");
                for (e, f) in &rows {
                    writeln!(dat, "{e} {}", number(*f)).expect("writing to a String");
                }
                // The result was found at the last improvement with its `F`, else at the end.
                let found = rows
                    .iter()
                    .find(|(_, f)| *f == run.objective)
                    .map_or(run.evaluations, |(e, _)| *e);
                let x = run.design();
                runs.push(RunEntry {
                    instance: 1,
                    evals: run.evaluations,
                    best: Best {
                        evals: found,
                        x: free.iter().map(|&i| x[i]).collect(),
                        y: run.objective,
                    },
                });
                count += 1;
            }
            let info = Info {
                version: VERSION,
                suite: SUITE,
                function_id: id,
                function_name: name.clone(),
                maximization: false,
                algorithm: Algorithm {
                    name: group.solver.clone(),
                    info: format!(
                        "steerbench {} ({}), budget {} evaluations{}",
                        group.runs[0].kind,
                        results.manifest.name,
                        results.manifest.budget,
                        // An aligned problem is another function of the same variables.
                        match results.manifest.objective.alignment {
                            Alignment::Toe => ", alignment toe",
                            Alignment::None => "",
                        }
                    ),
                },
                attributes: ["evaluations", "raw_y"],
                scenarios: vec![Scenario {
                    dimension,
                    path: dat_path.clone(),
                    runs,
                }],
            };
            let json = serde_json::to_string_pretty(&info).map_err(|e| e.to_string())?;
            files.push((
                folder.join(format!("IOHprofiler_f{id}_{name}.json")),
                json + "\n",
            ));
            files.push((folder.join(&dat_path), dat));
        }
    }
    let mut written = Vec::new();
    for (path, text) in files {
        if let Some(parent) = path.parent() {
            fs::create_dir_all(parent).map_err(|e| format!("{}: {e}", parent.display()))?;
        }
        fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
        written.push(path);
    }
    Ok(Exported {
        files: written,
        runs: count,
        anytime: !anytime_rows.is_empty(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::records;

    fn run(evaluations: u64, objective: f64) -> RunRecord {
        let mut r: RunRecord = csv::Reader::from_reader(
            format!(
                "{}\nga,-1,-1,-1,0,1,{evaluations},1.0,{objective},0.1,0.1,,0.1,50,true,\
                 10,40,12,12,0,280,ok,0,ga,budget,0,0,0,40,false,50,0,least_squares,,,six_bar,,\n",
                // The columns before the tolerance ones (empty without a box, and optional).
                <RunRecord as records::Table>::HEADER
                    .split(",tol_")
                    .next()
                    .expect("a header")
            )
            .as_bytes(),
        )
        .deserialize()
        .next()
        .unwrap()
        .unwrap();
        r.evaluations = evaluations;
        r
    }

    #[test]
    fn rows_merge_both_sources_and_end_with_the_result() {
        let r = run(100, 0.01);
        // trace: last improvement per bin; anytime: first hits of targets.
        let trace = [(1, 5.0), (9, 0.5), (70, 0.02)];
        let anytime = [(1, 5.0), (4, 0.9), (9, 0.5), (40, 0.05), (70, 0.02)];
        let rows = run_rows(&r, &trace, &anytime);
        assert_eq!(
            rows,
            vec![
                (1, 5.0),
                (4, 0.9),
                (9, 0.5),
                (40, 0.05),
                (70, 0.02),
                (100, 0.01)
            ]
        );
    }

    #[test]
    fn a_late_first_value_gets_an_infinite_first_row_and_a_larger_result_is_kept() {
        let r = run(50, 0.3);
        let rows = run_rows(&r, &[(7, 0.2)], &[]);
        assert_eq!(rows, vec![(1, f64::INFINITY), (7, 0.2), (50, 0.3)]);
        assert_eq!(number(f64::INFINITY), "Inf");
        assert_eq!(number(0.00021097505385911548), "2.1097505385911548e-4");
        assert_eq!(
            number(0.00021097505385911548).parse::<f64>().unwrap(),
            0.00021097505385911548
        );
    }

    #[test]
    fn function_ids_follow_the_seed_rule_code() {
        let id = |s: &str| function_id(s.parse().unwrap());
        assert_eq!(id("-1,-1,-1"), 1);
        assert_eq!(id("-1,-1,1"), 2);
        assert_eq!(id("1,-1,-1"), 5);
        assert_eq!(id("1,1,1"), 8);
        assert_eq!(function_name("1,-1,1".parse().unwrap()), "steering_p1m1p1");
    }
}
