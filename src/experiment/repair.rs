//! The repair of a finished results folder whose tables are damaged (docs/results-folder.md):
//! a line cut or corrupted, runs missing (a partial copy). [`survey`] reads `runs.csv`,
//! `trace.csv` and `anytime.csv` against the folder's part of the plan and sorts the runs into
//! complete ones and ones to run again; [`repair`] moves the lines that do not read to
//! `<table>.damaged.csv` (adding, never removing) and puts the complete runs back into `.runs/`,
//! so that the resume that follows runs only the others and writes the tables anew.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

use super::atomic;
use super::folder::{PARTIAL_DIR, REPAIR_DIR, RunError, RunOptions, io, write_run};
use super::manifest::Manifest;
use super::plan::Run;
use super::records::{self, AnytimeRecord, RunRecord, TraceRecord};

/// A run put back from a finished folder's tables: its record, trace and anytime rows.
pub(super) type Kept = (Run, RunRecord, Vec<TraceRecord>, Vec<AnytimeRecord>);

/// A table's damaged lines: its path, header and the lines (number, text, why).
type Damaged = (PathBuf, String, Vec<(u64, String, String)>);

/// What [`survey`] found in a finished folder's tables.
#[derive(Debug, Clone)]
pub(super) struct Survey {
    /// The complete runs, in plan order.
    pub(super) kept: Vec<Kept>,
    /// The runs of the part whose rows are damaged or missing, in plan order, with why.
    rerun: Vec<(usize, String)>,
    /// Per table with damaged lines: its path, header and the lines (number, text, why).
    damaged: Vec<Damaged>,
}

impl Survey {
    pub(super) fn is_clean(&self) -> bool {
        self.rerun.is_empty() && self.damaged.is_empty()
    }
}

/// Reads a finished folder's `runs.csv`, `trace.csv` and `anytime.csv` line by line against the
/// folder's part of the plan (`runs`; `shard_runs` the whole shard, of which `runs` may hold some
/// replicates only). A run is complete when its `runs.csv` row reads and matches the plan (index,
/// replicate, seed, sweep values, once), its trace rows end at its evaluations, its anytime rows
/// end with its final budget row, and no damaged line of those tables lies between its rows and
/// its neighbours' (a damaged line's run cannot be told, so the runs on both sides of it are
/// rerun). Rows of a run of the shard outside the replicates asked are refused: the folder holds
/// more than was asked.
pub(super) fn survey(
    out: &Path,
    manifest: &Manifest,
    runs: &[Run],
    shard_runs: &[Run],
    options: &RunOptions,
) -> Result<Survey, RunError> {
    // The tables read whole first (as fast as `report` reads them); line by line, to find what
    // is damaged, only when that finds anything wrong.
    match survey_tables(out, manifest, runs, shard_runs, options, true)? {
        Some(survey) if survey.is_clean() => Ok(survey),
        _ => Ok(
            survey_tables(out, manifest, runs, shard_runs, options, false)?
                .expect("a survey line by line always reads"),
        ),
    }
}

/// A table read whole (`fast`: `None` when it does not read) or line by line.
fn lines_of<T: for<'de> serde::Deserialize<'de>>(
    path: &Path,
    names: &[String],
    fast: bool,
) -> Result<Option<records::Lines<T>>, RunError> {
    if !fast {
        return records::read_lines(path, names)
            .map(Some)
            .map_err(RunError::Io);
    }
    Ok(records::read_with::<T>(path, names)
        .ok()
        .map(|rows| records::Lines {
            header: String::new(),
            rows: rows
                .into_iter()
                .map(|(row, values)| (0, String::new(), row, values))
                .collect(),
            damaged: Vec::new(),
        }))
}

/// [`survey`] with the tables read whole (`fast`; `None` when one does not read) or line by
/// line.
fn survey_tables(
    out: &Path,
    manifest: &Manifest,
    runs: &[Run],
    shard_runs: &[Run],
    options: &RunOptions,
    fast: bool,
) -> Result<Option<Survey>, RunError> {
    let names = manifest.sweep.names();
    let points = manifest.sweep.points();
    let part: BTreeMap<usize, &Run> = runs.iter().map(|r| (r.index, r)).collect();
    let shard: BTreeMap<usize, &Run> = shard_runs.iter().map(|r| (r.index, r)).collect();
    let outside = |index: usize, replicate: u64, seed: u64| -> Result<(), RunError> {
        match (part.get(&index), shard.get(&index), &options.replicates) {
            (None, Some(r), Some(asked)) if r.replicate == replicate && r.seed == seed => {
                Err(RunError::Input(format!(
                    "{}: holds runs of replicate {replicate}, outside the replicates {}..{} asked \
                     for; ask for every replicate the folder holds, or use another folder; \
                     nothing was changed",
                    out.display(),
                    asked.start,
                    asked.end
                )))
            }
            _ => Ok(()),
        }
    };
    let mut damaged = Vec::new();
    // runs.csv: one valid row per run.
    let runs_csv = out.join("runs.csv");
    let Some(lines) = lines_of::<RunRecord>(&runs_csv, &names, fast)? else {
        return Ok(None);
    };
    let mut bad = lines.damaged.clone();
    let mut records: BTreeMap<usize, RunRecord> = BTreeMap::new();
    for (line, text, record, values) in lines.rows {
        outside(record.run, record.replicate, record.seed)?;
        let why = match part.get(&record.run) {
            None => Some("not a run of this folder's plan".to_string()),
            Some(r)
                if r.replicate != record.replicate
                    || r.seed != record.seed
                    || values != points[r.sweep_point] =>
            {
                Some(format!("does not match run {} of the plan", record.run))
            }
            Some(_) if records.contains_key(&record.run) => {
                Some(format!("run {} a second time", record.run))
            }
            Some(_) => None,
        };
        match why {
            Some(why) => bad.push((line, text, why)),
            None => {
                records.insert(record.run, record);
            }
        }
    }
    let mut suspicious: BTreeSet<usize> = BTreeSet::new();
    if !bad.is_empty() {
        bad.sort_by_key(|b| b.0);
        damaged.push((runs_csv, lines.header, bad));
    }
    // trace.csv and anytime.csv: each run's rows, and the runs next to a damaged line.
    let neighbours = |good: &[(u64, usize)], bad: &[(u64, String, String)]| -> Vec<usize> {
        let mut hit = Vec::new();
        for (line, _, _) in bad {
            let before = good.iter().rev().find(|(l, _)| l < line).map_or(0, |g| g.1);
            let after = good
                .iter()
                .find(|(l, _)| l > line)
                .map_or(usize::MAX, |g| g.1);
            let (low, high) = (before.min(after), before.max(after));
            hit.extend(part.range(low..=high).map(|(&i, _)| i));
        }
        hit
    };
    let mut note = |path: PathBuf, checked: Checked| {
        let Checked {
            header,
            good,
            mut bad,
        } = checked;
        suspicious.extend(neighbours(&good, &bad));
        if !bad.is_empty() {
            bad.sort_by_key(|b| b.0);
            damaged.push((path, header, bad));
        }
    };
    let trace_csv = out.join("trace.csv");
    let mut traces: Option<BTreeMap<usize, Vec<TraceRecord>>> = None;
    if trace_csv.exists() {
        let same = |r: &Run, values: &[f64]| values == points[r.sweep_point];
        let Some((rows, checked)) =
            rows_by_run(&trace_csv, &names, fast, &part, &shard, &outside, same)?
        else {
            return Ok(None);
        };
        note(trace_csv, checked);
        traces = Some(rows);
    }
    let anytime_csv = out.join("anytime.csv");
    let mut anytimes: Option<BTreeMap<usize, Vec<AnytimeRecord>>> = None;
    if anytime_csv.exists() {
        // anytime.csv joins runs.csv on `run` and carries no sweep values.
        let same = |_: &Run, _: &[f64]| true;
        let Some((rows, checked)) =
            rows_by_run(&anytime_csv, &[], fast, &part, &shard, &outside, same)?
        else {
            return Ok(None);
        };
        note(anytime_csv, checked);
        anytimes = Some(rows);
    }
    let mut kept = Vec::new();
    let mut rerun = Vec::new();
    for run in runs {
        let Some(record) = records.remove(&run.index) else {
            rerun.push((
                run.index,
                "its runs.csv row is damaged or missing".to_string(),
            ));
            continue;
        };
        let trace = traces
            .as_mut()
            .map(|t| t.remove(&run.index).unwrap_or_default());
        let anytime = anytimes
            .as_mut()
            .map(|a| a.remove(&run.index).unwrap_or_default());
        let trace_whole = trace.as_ref().is_none_or(|t| {
            t.last()
                .is_some_and(|last| last.evaluations == record.evaluations)
        });
        let anytime_whole = anytime.as_ref().is_none_or(|a| {
            a.last().is_some_and(|last| {
                last.kind == "budget" && last.budget == Some(record.evaluations)
            })
        });
        let why = if suspicious.contains(&run.index) {
            Some("beside a damaged line of trace.csv or anytime.csv")
        } else if !trace_whole {
            Some("its trace.csv rows are incomplete")
        } else if !anytime_whole {
            Some("its anytime.csv rows are incomplete")
        } else {
            None
        };
        match why {
            Some(why) => rerun.push((run.index, why.to_string())),
            None => kept.push((
                *run,
                record,
                trace.unwrap_or_default(),
                anytime.unwrap_or_default(),
            )),
        }
    }
    Ok(Some(Survey {
        kept,
        rerun,
        damaged,
    }))
}

/// A row of `trace.csv` or `anytime.csv`: of which run and replicate it is.
trait RunRow: for<'de> serde::Deserialize<'de> {
    fn run(&self) -> usize;
    fn replicate(&self) -> u64;
}

impl RunRow for TraceRecord {
    fn run(&self) -> usize {
        self.run
    }
    fn replicate(&self) -> u64 {
        self.replicate
    }
}

impl RunRow for AnytimeRecord {
    fn run(&self) -> usize {
        self.run
    }
    fn replicate(&self) -> u64 {
        self.replicate
    }
}

/// A table's rows by run, each run's in file order.
type ByRun<T> = BTreeMap<usize, Vec<T>>;

/// What [`rows_by_run`] found of a table's lines: its header, the lines that read as rows of
/// the folder's part (line number, run) and the damaged lines (number, text, why).
struct Checked {
    header: String,
    good: Vec<(u64, usize)>,
    bad: Vec<(u64, String, String)>,
}

/// Reads `trace.csv` or `anytime.csv` (its rows followed by the sweep values `names`; none for
/// `anytime.csv`) for [`survey_tables`], whole (`fast`: `None` when it does not read) or line by
/// line, into the rows of each run of the folder's part in file order and what it found of the
/// lines ([`Checked`]). A row is of a run of the part when the part has its run with its replicate and `same`
/// holds of that run and the row's sweep values; every other row is a damaged line. `outside`
/// refuses a row of a run of the shard outside the replicates asked (its seed the plan's).
fn rows_by_run<T: RunRow>(
    path: &Path,
    names: &[String],
    fast: bool,
    part: &BTreeMap<usize, &Run>,
    shard: &BTreeMap<usize, &Run>,
    outside: &dyn Fn(usize, u64, u64) -> Result<(), RunError>,
    same: impl Fn(&Run, &[f64]) -> bool,
) -> Result<Option<(ByRun<T>, Checked)>, RunError> {
    let Some(lines) = lines_of::<T>(path, names, fast)? else {
        return Ok(None);
    };
    let mut bad = lines.damaged.clone();
    let mut good = Vec::new();
    let mut rows: ByRun<T> = BTreeMap::new();
    for (line, text, row, values) in lines.rows {
        outside(
            row.run(),
            row.replicate(),
            shard.get(&row.run()).map_or(0, |r| r.seed),
        )?;
        match part.get(&row.run()) {
            Some(r) if r.replicate == row.replicate() && same(r, &values) => {
                good.push((line, row.run()));
                rows.entry(row.run()).or_default().push(row);
            }
            _ => bad.push((line, text, "not a row of a run of this plan".to_string())),
        }
    }
    let checked = Checked {
        header: lines.header,
        good,
        bad,
    };
    Ok(Some((rows, checked)))
}

/// Repairs a finished folder from its [`survey`]: appends each table's damaged lines to
/// `<table>.damaged.csv` (after the table's header; lines already there are not added twice:
/// nothing is ever removed), then puts the complete runs back as `.runs/` files, so that the
/// resume that follows runs only the others and writes the tables anew. Says what it did on
/// stderr.
pub(super) fn repair(out: &Path, manifest: &Manifest, survey: Survey) -> Result<(), RunError> {
    for (path, header, lines) in &survey.damaged {
        let aside = records::damaged_file(path);
        let mut text = match fs::read_to_string(&aside) {
            Ok(text) => text,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => String::new(),
            Err(e) => return Err(io(&aside)(e)),
        };
        if text.is_empty() && !header.is_empty() {
            text = format!("{header}\n");
        }
        let present: BTreeSet<String> = text.lines().map(str::to_string).collect();
        for (_, line, _) in lines {
            if !present.contains(line) {
                text.push_str(line);
                text.push('\n');
            }
        }
        atomic::write(&aside, text.as_bytes()).map_err(io(&aside))?;
        let numbers: Vec<String> = lines.iter().map(|l| l.0.to_string()).collect();
        eprintln!(
            "steerbench: {}: line(s) {} damaged ({}); moved to {}",
            path.display(),
            numbers.join(", "),
            lines[0].2,
            aside.display()
        );
    }
    let building = out.join(REPAIR_DIR);
    if building.exists() {
        fs::remove_dir_all(&building).map_err(io(&building))?;
    }
    fs::create_dir_all(&building).map_err(io(&building))?;
    for (run, record, trace, anytime) in &survey.kept {
        write_run(&building, manifest, run, record, trace, anytime)?;
    }
    let partial = out.join(PARTIAL_DIR);
    fs::rename(&building, &partial).map_err(io(&building))?;
    atomic::sync_folder(out).map_err(io(out))?;
    let reruns: Vec<String> = survey
        .rerun
        .iter()
        .map(|(i, why)| format!("{i} ({why})"))
        .collect();
    eprintln!(
        "steerbench: {}: {} complete runs kept; running again: {}",
        out.display(),
        survey.kept.len(),
        reruns.join(", ")
    );
    Ok(())
}
