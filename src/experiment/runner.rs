//! The runner: executes a manifest's plan (or one shard of it) in parallel and writes the results
//! folder (docs/results-folder.md).
//!
//! Contract of the folder, which `--resume` and `merge` rely on:
//! - `manifest.toml` is the manifest as run; `provenance.toml` records its SHA-256 and how it ran.
//! - While running, each finished run is written at once to `.runs/NNNNNN.trace.csv`,
//!   `.runs/NNNNNN.anytime.csv` and then `.runs/NNNNNN.run.csv`, each atomically (temporary file,
//!   sync, rename): a run whose `.run.csv` exists is complete; anything else is redone on resume.
//! - At the end `runs.csv`, `trace.csv` and `anytime.csv` (exact hitting times and fixed-budget
//!   designs, [`super::anytime`]) are written atomically in plan order and `.runs/` is removed
//!   (renamed to `.runs.removed/` first, so a kill leaves it whole or not at all). Every file is
//!   replaced by [`atomic::write`] (synced, renamed, folder synced). Their contents depend only on
//!   the manifest (not on threads, shards or resumes); only
//!   `wall_ms` and `provenance.toml` record the circumstances.
//! - A finished folder whose tables are damaged (a line cut or corrupted, runs missing: a partial
//!   copy) is repaired by `--resume`: the lines that do not read are moved to
//!   `<table>.damaged.csv`, the complete runs are put back into `.runs/` from the tables, and only
//!   the runs whose rows were damaged or missing are run again ([`survey`], [`repair`]).

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::anytime;
use super::atomic;
use super::manifest::Manifest;
use super::plan::{Run, Shard, plan};
use super::provenance::{
    Provenance, PythonProvenance, build_info, content_sha256, mixed_versions, now_utc, sha256_hex,
};
use super::records::{self, AnytimeRecord, DesignColumns, RunRecord, TraceRecord};
use crate::model::{Alignment, Configuration, Objective, Status, metrics, tolerance};
use crate::solve::{self, Outcome, Problem, TracePoint};

/// Trace rows per decade of evaluations (COCO-style log thinning).
pub const TRACE_ROWS_PER_DECADE: f64 = 8.0;

/// How to run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOptions {
    /// The manifest file as given (recorded in provenance).
    pub manifest_path: String,
    /// The results folder.
    pub out: PathBuf,
    /// Worker threads (0: one per core).
    pub threads: usize,
    /// The part of the plan to run.
    pub shard: Shard,
    /// Continue an interrupted folder.
    pub resume: bool,
    /// Replace the steerbench files of an existing folder.
    pub force: bool,
    /// Resume a folder that another crate version or git commit wrote (recording both).
    pub allow_mixed_versions: bool,
    /// Show a progress bar on stderr (drawn only when stderr is a terminal).
    pub progress: bool,
    /// Stop after this many runs, leaving the folder as an interrupted run would (for testing
    /// resume).
    pub stop_after: Option<usize>,
    /// The Python solvers (and their environment) whose runs these are, for a run of the Python
    /// package's solvers; `None` for the manifest's own. It also decides how messages spell the
    /// options they suggest: `resume=True` for Python, `--resume` for the CLI.
    pub python: Option<PythonProvenance>,
    /// Only the runs of these replicates (the Python package's `replicates=`), with the plan's
    /// own indices and seeds; `None` for every replicate.
    pub replicates: Option<Range<u64>>,
}

/// How the messages of the runner spell what the user may do: the CLI's flags or the Python
/// package's keywords (each message is written once, with the caller's spelling put in).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Spelling {
    Cli,
    Python,
}

impl Spelling {
    fn of(options: &RunOptions) -> Spelling {
        if options.python.is_some() {
            Spelling::Python
        } else {
            Spelling::Cli
        }
    }

    /// What to do with a folder that holds results already.
    fn existing_folder(self) -> &'static str {
        match self {
            Spelling::Cli => "use --resume to continue them or --force to replace them",
            Spelling::Python => "use resume=True to continue them or force=True to replace them",
        }
    }

    /// What to do about a folder of another code version.
    fn mixed_versions(self) -> &'static str {
        match self {
            Spelling::Cli => {
                "pass --allow-mixed-versions to accept that (both are recorded in provenance.toml)"
            }
            Spelling::Python => {
                "write into another folder, or replace this one with force=True (steerbench.run \
                 does not mix versions)"
            }
        }
    }

    /// The part of the plan asked for, as the caller asked it.
    fn shard_asked(self, shard: &str) -> String {
        match self {
            Spelling::Cli => format!("--shard {shard} was asked"),
            Spelling::Python => "steerbench.run runs the whole plan".to_string(),
        }
    }
}

/// Why a run of the runner failed.
#[derive(Debug, Clone, PartialEq)]
pub enum RunError {
    /// The input is wrong (exit status 2): nothing was written.
    Input(String),
    /// Reading or writing failed (exit status 1).
    Io(String),
}

impl std::fmt::Display for RunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunError::Input(m) | RunError::Io(m) => f.write_str(m),
        }
    }
}

/// Maps an I/O error on `path` to a [`RunError::Io`] naming the path.
pub(crate) fn io(path: &Path) -> impl Fn(std::io::Error) -> RunError + '_ {
    move |e| RunError::Io(format!("{}: {e}", path.display()))
}

/// What a finished invocation did.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// The results folder.
    pub out: PathBuf,
    /// Every run of this folder's part of the plan, in plan order.
    pub records: Vec<RunRecord>,
    /// Runs executed by this invocation (the rest were already done).
    pub executed: usize,
    /// Evaluations used by the runs executed now.
    pub evaluations: u64,
    /// Wall time of this invocation.
    pub wall: Duration,
}

/// The files a results folder holds; `--force` removes exactly these.
const OWN_FILES: [&str; 5] = [
    "runs.csv",
    "trace.csv",
    "anytime.csv",
    "provenance.toml",
    "manifest.toml",
];
const PARTIAL_DIR: &str = ".runs";
/// `.runs/` renamed before it is removed, so that a kill during the removal leaves either the
/// whole `.runs/` or debris under this name (removed by the next invocation), never a `.runs/`
/// with some files gone.
const REMOVED_DIR: &str = ".runs.removed";

/// A folder made ready for the runs of its part of the plan ([`begin`]).
#[derive(Debug, Clone)]
pub struct Begun {
    /// The provenance written (to be finished by [`finish`]).
    pub provenance: Provenance,
    /// Every run of the folder's part of the plan, in plan order.
    pub runs: Vec<Run>,
    /// The runs not yet done, in plan order.
    pub pending: Vec<Run>,
    /// When it began.
    pub started: Instant,
}

/// What [`begin`] found.
#[derive(Debug, Clone)]
pub enum Start {
    /// The folder holds this experiment finished already: nothing is left to run.
    Finished(Summary),
    /// Runs to do.
    Begun(Box<Begun>),
}

/// Checks and prepares `options.out` for `manifest`'s part `options.shard` (writing the
/// manifest copy and provenance), and finds the runs not yet done: the part of [`execute`] before
/// any run, shared with the Python package's runner, whose runs are executed by Python workers.
pub fn begin(manifest: &Manifest, options: &RunOptions) -> Result<Start, RunError> {
    let started = Instant::now();
    let out = &options.out;
    // The folder's part of the plan: its shard, and of that the replicates asked for.
    let shard_runs: Vec<Run> = plan(manifest)
        .into_iter()
        .filter(|r| options.shard.contains(r))
        .collect();
    let runs: Vec<Run> = shard_runs
        .iter()
        .filter(|r| {
            options
                .replicates
                .as_ref()
                .is_none_or(|k| k.contains(&r.replicate))
        })
        .copied()
        .collect();
    let partial = out.join(PARTIAL_DIR);
    let debris = out.join(REMOVED_DIR);
    if debris.exists() && out.join("provenance.toml").exists() {
        fs::remove_dir_all(&debris).map_err(io(&debris))?;
    }
    if options.resume && !partial.exists() && out.join("runs.csv").exists() {
        // A finished folder: if it is of the same manifest and shard, nothing is left to run and
        // nothing is touched, except a `finished` left empty by a stop between the final tables
        // and the provenance's last write; unless its tables are damaged, when it is repaired
        // and the damaged runs are run again.
        let mut old = Provenance::read(out).map_err(RunError::Input)?;
        check_same_experiment(
            out,
            &old,
            &manifest_identity(manifest),
            &options.shard.to_string(),
            Spelling::of(options),
        )?;
        check_same_solvers(out, &old, options.python.as_ref())?;
        let survey = survey(out, manifest, &runs, &shard_runs, options)?;
        if survey.is_clean() {
            if old.finished.is_empty() {
                old.finished = now_utc();
                old.write(out).map_err(io(out))?;
            }
            return Ok(Start::Finished(Summary {
                out: out.clone(),
                records: survey.kept.into_iter().map(|k| k.1).collect(),
                executed: 0,
                evaluations: 0,
                wall: started.elapsed(),
            }));
        }
        let (_, _, _, ours) = ours_version();
        check_same_version_with(
            out,
            &old,
            &ours,
            "this binary",
            options.allow_mixed_versions,
            Spelling::of(options).mixed_versions(),
        )?;
        repair(out, manifest, survey)?;
    } else if options.resume && partial.exists() && options.replicates.is_some() {
        check_partial_within(out, &partial, &runs, &shard_runs)?;
    }
    let provenance = prepare_folder(manifest, options, runs.len())?;
    fs::create_dir_all(&partial).map_err(io(&partial))?;
    let pending: Vec<Run> = runs
        .iter()
        .filter(|r| !is_done(&partial, r))
        .copied()
        .collect();
    Ok(Start::Begun(Box::new(Begun {
        provenance,
        runs,
        pending,
        started,
    })))
}

/// Writes the final tables of a folder whose runs are all done and finishes its provenance: the
/// part of [`execute`] after the runs.
pub fn finish(
    manifest: &Manifest,
    options: &RunOptions,
    begun: Begun,
    threads: usize,
    executed: usize,
    evaluations: u64,
) -> Result<Summary, RunError> {
    let out = &options.out;
    let records = finalize(out, manifest, &begun.runs)?;
    let mut provenance = begun.provenance;
    provenance.threads = threads;
    provenance.finished = now_utc();
    provenance.write(out).map_err(io(out))?;
    Ok(Summary {
        out: out.clone(),
        records,
        executed,
        evaluations,
        wall: begun.started.elapsed(),
    })
}

/// Writes a finished run's files into the folder's `.runs/`: the trace and anytime rows, then its
/// `.run.csv`, each atomically (the runner's own per-run files).
pub fn record_run(
    out: &Path,
    manifest: &Manifest,
    run: &Run,
    record: &RunRecord,
    trace: &[TraceRecord],
    anytime: &[AnytimeRecord],
) -> Result<(), RunError> {
    write_run(
        &out.join(PARTIAL_DIR),
        manifest,
        run,
        record,
        trace,
        anytime,
    )
}

/// Runs `manifest` (its part `options.shard`) into `options.out`.
pub fn execute(manifest: &Manifest, options: &RunOptions) -> Result<Summary, RunError> {
    let begun = match begin(manifest, options)? {
        Start::Finished(summary) => return Ok(summary),
        Start::Begun(begun) => *begun,
    };
    let out = &options.out;
    let partial = out.join(PARTIAL_DIR);
    let runs = &begun.runs;
    let mut pending: Vec<&Run> = begun.pending.iter().collect();
    let interrupt = options.stop_after.filter(|&n| n < pending.len());
    if let Some(n) = interrupt {
        pending.truncate(n);
    }
    let bar = progress_bar(options.progress, runs.len(), runs.len() - pending.len());
    let best = Mutex::new(f64::INFINITY);
    let threads = if options.threads == 0 {
        rayon::current_num_threads()
    } else {
        options.threads
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| RunError::Io(format!("cannot start {threads} threads: {e}")))?;
    let evaluations: Vec<u64> = pool.install(|| {
        // One job per run (`with_max_len(1)`): rayon otherwise hands each thread a contiguous
        // chunk of runs it cannot split once started, and a chunk of slow `sqp` runs at the end
        // of the plan left one of two cores idle for a fifth of `symmetric`. Results do not depend
        // on the order.
        pending
            .par_iter()
            .with_max_len(1)
            .map(|run| {
                let (record, trace, anytime) = execute_run(manifest, run);
                write_run(&partial, manifest, run, &record, &trace, &anytime)?;
                if record.status == Status::Ok {
                    let mut best = best.lock().expect("no panics while held");
                    *best = best.min(record.max_err_deg);
                    bar.set_message(format!("best max error {:.4} deg", *best));
                }
                bar.inc(1);
                Ok(record.evaluations)
            })
            .collect::<Result<Vec<u64>, RunError>>()
    })?;
    bar.finish_and_clear();
    if interrupt.is_some() {
        return Ok(Summary {
            out: out.clone(),
            records: Vec::new(),
            executed: pending.len(),
            evaluations: evaluations.iter().sum(),
            wall: begun.started.elapsed(),
        });
    }
    let executed = pending.len();
    finish(
        manifest,
        options,
        begun,
        threads,
        executed,
        evaluations.iter().sum(),
    )
}

/// Checks the folder against the options and writes the manifest copy and provenance; refuses
/// (with nothing written) to touch a folder that holds other results.
fn prepare_folder(
    manifest: &Manifest,
    options: &RunOptions,
    runs: usize,
) -> Result<Provenance, RunError> {
    let out = &options.out;
    let sha = sha256_hex(&manifest.source);
    let shard = options.shard.to_string();
    let (crate_version, git_commit, rustc, _) = ours_version();
    let mut provenance = Provenance {
        manifest: options.manifest_path.clone(),
        manifest_sha256: sha,
        manifest_content_sha256: manifest_identity(manifest),
        name: manifest.name.clone(),
        shard: shard.clone(),
        crate_version: crate_version.to_string(),
        git_commit: git_commit.to_string(),
        rustc: rustc.to_string(),
        threads: options.threads,
        runs,
        started: now_utc(),
        finished: String::new(),
        invocations: 1,
        merged_from: Vec::new(),
        mixed_versions: Vec::new(),
        python: options.python.clone(),
    };
    if options.resume && !options.force && out.join("provenance.toml").exists() {
        let old = Provenance::read(out).map_err(RunError::Input)?;
        let spelling = Spelling::of(options);
        check_same_experiment(
            out,
            &old,
            &provenance.manifest_content_sha256,
            &shard,
            spelling,
        )?;
        check_same_solvers(out, &old, options.python.as_ref())?;
        check_same_version_with(
            out,
            &old,
            &provenance.version(),
            "this binary",
            options.allow_mixed_versions,
            spelling.mixed_versions(),
        )?;
        provenance.invocations = old.invocations + 1;
        provenance.mixed_versions = mixed_versions([&old, &provenance]);
        provenance.started = old.started;
    } else {
        claim_folder(out, options.force, Spelling::of(options).existing_folder())?;
    }
    fs::create_dir_all(out).map_err(io(out))?;
    let copy = out.join("manifest.toml");
    if !copy.exists() {
        atomic::write(&copy, manifest.source.as_bytes()).map_err(io(&copy))?;
    }
    provenance.write(out).map_err(io(out))?;
    Ok(provenance)
}

/// Makes `out` ready for new results. An absent or empty folder is fine; a results folder (one
/// with `provenance.toml`) only with `force`, which removes its steerbench files and `.runs/`;
/// anything else is refused with nothing changed (`hint` says what the user may do).
pub(crate) fn claim_folder(out: &Path, force: bool, hint: &str) -> Result<(), RunError> {
    let nonempty = out.exists() && fs::read_dir(out).map_err(io(out))?.next().is_some();
    if !nonempty {
        return Ok(());
    }
    if !out.join("provenance.toml").exists() {
        return Err(RunError::Input(format!(
            "{}: exists, is not empty and is not a steerbench results folder (no \
             provenance.toml); choose another folder (nothing was changed)",
            out.display()
        )));
    }
    if !force {
        return Err(RunError::Input(format!(
            "{}: already holds results; {hint} (nothing was changed)",
            out.display()
        )));
    }
    for name in OWN_FILES {
        let path = out.join(name);
        if path.exists() {
            fs::remove_file(&path).map_err(io(&path))?;
        }
    }
    for dir in [PARTIAL_DIR, REMOVED_DIR, REPAIR_DIR] {
        let dir = out.join(dir);
        if dir.exists() {
            fs::remove_dir_all(&dir).map_err(io(&dir))?;
        }
    }
    atomic::sync_folder(out).map_err(io(out))
}

/// Refuses to mix, in one folder, results of code other than `ours` (a `crate_version
/// (git_commit)`, named `ours_label` in the message) unless `allow`.
pub(crate) fn check_same_version(
    folder: &Path,
    theirs: &Provenance,
    ours: &str,
    ours_label: &str,
    allow: bool,
) -> Result<(), RunError> {
    check_same_version_with(
        folder,
        theirs,
        ours,
        ours_label,
        allow,
        Spelling::Cli.mixed_versions(),
    )
}

/// [`check_same_version`] with `hint` saying how to accept or avoid the mix.
fn check_same_version_with(
    folder: &Path,
    theirs: &Provenance,
    ours: &str,
    ours_label: &str,
    allow: bool,
    hint: &str,
) -> Result<(), RunError> {
    let written = theirs.versions();
    if allow || written.iter().all(|v| v == ours) {
        return Ok(());
    }
    Err(RunError::Input(format!(
        "{}: was written by steerbench {}, {ours_label} is {ours}; results of different code \
         would be mixed: {hint}; nothing was changed",
        folder.display(),
        written.join(" and ")
    )))
}

/// This binary's `crate_version`, `git_commit`, `rustc` and version label (`crate_version
/// (git_commit)`, as [`Provenance::version`] spells it).
fn ours_version() -> (&'static str, &'static str, &'static str, String) {
    let (crate_version, git_commit, rustc) = build_info();
    let version = format!("{crate_version} ({git_commit})");
    (crate_version, git_commit, rustc, version)
}

/// Refuses to resume a folder of the manifest's own solvers with Python solvers, or the other way
/// round, or with other Python solvers: the run indices would name other runs.
fn check_same_solvers(
    out: &Path,
    old: &Provenance,
    python: Option<&PythonProvenance>,
) -> Result<(), RunError> {
    let label = |p: Option<&PythonProvenance>| {
        p.map_or("the manifest's own solvers".to_string(), |p| {
            format!("the Python solvers {}", p.solvers.join(", "))
        })
    };
    let (theirs, ours) = (old.python.as_ref(), python);
    if theirs.map(|p| &p.solvers) != ours.map(|p| &p.solvers) {
        return Err(RunError::Input(format!(
            "{}: holds runs of {}, not of {}; nothing was changed",
            out.display(),
            label(theirs),
            label(ours)
        )));
    }
    Ok(())
}

/// The manifest's identity: the hash of its parsed content ([`content_sha256`]; the source
/// parsed when the manifest was read, so it is TOML).
fn manifest_identity(manifest: &Manifest) -> String {
    content_sha256(&manifest.source).unwrap_or_else(|| sha256_hex(&manifest.source))
}

/// Refuses to resume a folder of another manifest (by content: [`content_sha256`]) or another
/// shard.
fn check_same_experiment(
    out: &Path,
    old: &Provenance,
    identity: &str,
    shard: &str,
    spelling: Spelling,
) -> Result<(), RunError> {
    let theirs = old.content_identity(out);
    if theirs != identity {
        return Err(RunError::Input(format!(
            "{}: holds results of a manifest with other values (content sha256 {} here, {} in \
             the folder's manifest.toml; comments and layout do not count); nothing was changed",
            out.display(),
            &identity[..12.min(identity.len())],
            &theirs[..12.min(theirs.len())]
        )));
    }
    if old.shard != shard {
        return Err(RunError::Input(format!(
            "{}: holds shard {} but {}; nothing was changed",
            out.display(),
            old.shard,
            spelling.shard_asked(shard)
        )));
    }
    Ok(())
}

fn progress_bar(enabled: bool, total: usize, done: usize) -> ProgressBar {
    if !enabled {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(total as u64), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:30} {pos}/{len} runs, {elapsed} elapsed, ETA {eta} {msg}",
        )
        .expect("a valid template"),
    );
    bar.set_position(done as u64);
    bar
}

fn run_file(partial: &Path, index: usize) -> PathBuf {
    partial.join(format!("{index:06}.run.csv"))
}

fn trace_file(partial: &Path, index: usize) -> PathBuf {
    partial.join(format!("{index:06}.trace.csv"))
}

fn anytime_file(partial: &Path, index: usize) -> PathBuf {
    partial.join(format!("{index:06}.anytime.csv"))
}

/// A run is done when its run file holds exactly its record and its trace and anytime files read.
fn is_done(partial: &Path, run: &Run) -> bool {
    let records: Result<Vec<RunRecord>, String> = records::read(&run_file(partial, run.index));
    let traces: Result<Vec<TraceRecord>, String> = records::read(&trace_file(partial, run.index));
    let anytime: Result<Vec<AnytimeRecord>, String> =
        records::read(&anytime_file(partial, run.index));
    matches!((records, traces, anytime), (Ok(r), Ok(_), Ok(_)) if r.len() == 1 && r[0].run == run.index)
}

/// Writes a finished run's files, its `.run.csv` last (the mark of a complete run); the rows of
/// `runs.csv` and `trace.csv` are followed by the run's sweep values (docs/manifest.md#sweep), while `anytime.csv`
/// joins `runs.csv` on `run` and carries none.
fn write_run(
    partial: &Path,
    manifest: &Manifest,
    run: &Run,
    record: &RunRecord,
    trace: &[TraceRecord],
    anytime: &[AnytimeRecord],
) -> Result<(), RunError> {
    let names = manifest.sweep.names();
    let point = &manifest.sweep.points()[run.sweep_point];
    let trace_path = trace_file(partial, record.run);
    let trace_values = vec![point.clone(); trace.len()];
    records::write_atomic_with(&trace_path, trace, &names, &trace_values)
        .map_err(io(&trace_path))?;
    let anytime_path = anytime_file(partial, record.run);
    records::write_atomic(&anytime_path, anytime).map_err(io(&anytime_path))?;
    let run_path = run_file(partial, record.run);
    records::write_atomic_with(
        &run_path,
        std::slice::from_ref(record),
        &names,
        std::slice::from_ref(point),
    )
    .map_err(io(&run_path))
}

/// Writes `runs.csv`, `trace.csv` and `anytime.csv` in plan order from the per-run files, then
/// removes them.
fn finalize(out: &Path, manifest: &Manifest, runs: &[Run]) -> Result<Vec<RunRecord>, RunError> {
    let partial = out.join(PARTIAL_DIR);
    let runs_csv = out.join("runs.csv");
    let names = manifest.sweep.names();
    let mut all_runs = Vec::with_capacity(runs.len());
    let mut all_traces = Vec::new();
    let mut all_anytime = Vec::new();
    for run in runs {
        all_runs.extend(
            records::read_with::<RunRecord>(&run_file(&partial, run.index), &names)
                .map_err(RunError::Io)?,
        );
        all_traces.extend(
            records::read_with::<TraceRecord>(&trace_file(&partial, run.index), &names)
                .map_err(RunError::Io)?,
        );
        all_anytime.extend(
            records::read::<AnytimeRecord>(&anytime_file(&partial, run.index))
                .map_err(RunError::Io)?,
        );
    }
    let (all_traces, trace_values): (Vec<TraceRecord>, Vec<Vec<f64>>) =
        all_traces.into_iter().unzip();
    let (all_runs, run_values): (Vec<RunRecord>, Vec<Vec<f64>>) = all_runs.into_iter().unzip();
    let trace_csv = out.join("trace.csv");
    records::write_atomic_with(&trace_csv, &all_traces, &names, &trace_values)
        .map_err(io(&trace_csv))?;
    let anytime_csv = out.join("anytime.csv");
    records::write_atomic(&anytime_csv, &all_anytime).map_err(io(&anytime_csv))?;
    records::write_atomic_with(&runs_csv, &all_runs, &names, &run_values).map_err(io(&runs_csv))?;
    let removed = out.join(REMOVED_DIR);
    fs::rename(&partial, &removed).map_err(io(&partial))?;
    atomic::sync_folder(out).map_err(io(out))?;
    fs::remove_dir_all(&removed).map_err(io(&removed))?;
    Ok(all_runs)
}

/// Where [`repair`] builds the `.runs/` of a finished folder it repairs, renamed to `.runs/` once
/// whole, so that a kill leaves either the finished folder as it was (and debris under this name,
/// removed by the next repair) or a `.runs/` of complete runs.
const REPAIR_DIR: &str = ".runs.repair";

/// A run put back from a finished folder's tables: its record, trace and anytime rows.
type Kept = (Run, RunRecord, Vec<TraceRecord>, Vec<AnytimeRecord>);

/// A table's damaged lines: its path, header and the lines (number, text, why).
type Damaged = (PathBuf, String, Vec<(u64, String, String)>);

/// What [`survey`] found in a finished folder's tables.
#[derive(Debug, Clone)]
struct Survey {
    /// The complete runs, in plan order.
    kept: Vec<Kept>,
    /// The runs of the part whose rows are damaged or missing, in plan order, with why.
    rerun: Vec<(usize, String)>,
    /// Per table with damaged lines: its path, header and the lines (number, text, why).
    damaged: Vec<Damaged>,
}

impl Survey {
    fn is_clean(&self) -> bool {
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
fn survey(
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
    let trace_csv = out.join("trace.csv");
    let mut traces: Option<BTreeMap<usize, Vec<TraceRecord>>> = None;
    if trace_csv.exists() {
        let Some(lines) = lines_of::<TraceRecord>(&trace_csv, &names, fast)? else {
            return Ok(None);
        };
        let mut bad = lines.damaged.clone();
        let mut good = Vec::new();
        let mut rows: BTreeMap<usize, Vec<TraceRecord>> = BTreeMap::new();
        for (line, text, row, values) in lines.rows {
            outside(
                row.run,
                row.replicate,
                shard.get(&row.run).map_or(0, |r| r.seed),
            )?;
            match part.get(&row.run) {
                Some(r) if r.replicate == row.replicate && values == points[r.sweep_point] => {
                    good.push((line, row.run));
                    rows.entry(row.run).or_default().push(row);
                }
                _ => bad.push((line, text, "not a row of a run of this plan".to_string())),
            }
        }
        suspicious.extend(neighbours(&good, &bad));
        if !bad.is_empty() {
            bad.sort_by_key(|b| b.0);
            damaged.push((trace_csv, lines.header, bad));
        }
        traces = Some(rows);
    }
    let anytime_csv = out.join("anytime.csv");
    let mut anytimes: Option<BTreeMap<usize, Vec<AnytimeRecord>>> = None;
    if anytime_csv.exists() {
        let Some(lines) = lines_of::<AnytimeRecord>(&anytime_csv, &[], fast)? else {
            return Ok(None);
        };
        let mut bad = lines.damaged.clone();
        let mut good = Vec::new();
        let mut rows: BTreeMap<usize, Vec<AnytimeRecord>> = BTreeMap::new();
        for (line, text, row, _) in lines.rows {
            outside(
                row.run,
                row.replicate,
                shard.get(&row.run).map_or(0, |r| r.seed),
            )?;
            match part.get(&row.run) {
                Some(r) if r.replicate == row.replicate => {
                    good.push((line, row.run));
                    rows.entry(row.run).or_default().push(row);
                }
                _ => bad.push((line, text, "not a row of a run of this plan".to_string())),
            }
        }
        suspicious.extend(neighbours(&good, &bad));
        if !bad.is_empty() {
            bad.sort_by_key(|b| b.0);
            damaged.push((anytime_csv, lines.header, bad));
        }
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

/// Repairs a finished folder from its [`survey`]: appends each table's damaged lines to
/// `<table>.damaged.csv` (after the table's header; lines already there are not added twice:
/// nothing is ever removed), then puts the complete runs back as `.runs/` files, so that the
/// resume that follows runs only the others and writes the tables anew. Says what it did on
/// stderr.
fn repair(out: &Path, manifest: &Manifest, survey: Survey) -> Result<(), RunError> {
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

/// Refuses to resume an interrupted folder with fewer replicates than it holds runs of: the
/// final tables would leave those runs out.
fn check_partial_within(
    out: &Path,
    partial: &Path,
    runs: &[Run],
    shard_runs: &[Run],
) -> Result<(), RunError> {
    let part: BTreeSet<usize> = runs.iter().map(|r| r.index).collect();
    for entry in fs::read_dir(partial).map_err(io(partial))? {
        let name = entry.map_err(io(partial))?.file_name();
        let name = name.to_string_lossy();
        let Some(index) = name
            .strip_suffix(".run.csv")
            .and_then(|i| i.parse::<usize>().ok())
        else {
            continue;
        };
        let Some(run) = shard_runs.iter().find(|r| r.index == index) else {
            continue;
        };
        if part.contains(&index) || !is_done(partial, run) {
            continue;
        }
        return Err(RunError::Input(format!(
            "{}: holds a finished run of replicate {}, outside the replicates asked for; ask \
             for every replicate the folder holds, or use another folder; nothing was changed",
            out.display(),
            run.replicate
        )));
    }
    Ok(())
}

/// Executes one run: its problem, its solver, its seeded generator, then the metrics of the best
/// design, the thinned trace and the exact anytime rows. Depends only on the manifest and the run.
pub fn execute_run(
    manifest: &Manifest,
    run: &Run,
) -> (RunRecord, Vec<TraceRecord>, Vec<AnytimeRecord>) {
    let spec = &manifest.solvers[run.solver];
    let problem = run_problem(manifest, run);
    let solver = spec.build(&manifest.solvers);
    let mut rng = ChaCha8Rng::seed_from_u64(run.seed);
    let clock = Instant::now();
    let outcome = solve::run(solver.as_ref(), &problem, manifest.budget, &mut rng);
    let wall_ms = clock.elapsed().as_secs_f64() * 1e3;
    let solver = RunSolver {
        name: &spec.name,
        kind: spec.kind_name(),
        objective_kind: solver.objective_kind().as_str(),
    };
    run_rows(run, &solver, &problem, &outcome, wall_ms)
}

/// The problem a run solves ([`problem_of`] its sweep point and configuration).
pub fn run_problem(manifest: &Manifest, run: &Run) -> Problem {
    problem_of(manifest, run.sweep_point, run.configuration)
}

/// The problem of a configuration at a sweep point: the point's vehicle and objective, the
/// mechanism's bounds and fixed variables.
pub fn problem_of(
    manifest: &Manifest,
    sweep_point: usize,
    configuration: Configuration,
) -> Problem {
    let (vehicle, settings) = manifest.problem_at(&manifest.sweep.points()[sweep_point]);
    let mechanism = configuration.mechanism();
    let objective = Objective::new(vehicle, &settings, configuration);
    let bounds = manifest.bounds_of(mechanism);
    Problem::new(
        objective,
        &bounds.lower,
        &bounds.upper,
        &manifest.fixed_of(mechanism),
    )
    .with_tolerance(manifest.tolerance)
}

/// How a run's rows name its solver.
#[derive(Debug, Clone, Copy)]
pub struct RunSolver<'a> {
    /// The label (`solver` column).
    pub name: &'a str,
    /// The kind (`kind` column; `python` for the Python package's solvers).
    pub kind: &'a str,
    /// What it minimized (`objective_kind` column).
    pub objective_kind: &'a str,
}

/// A finished run's rows: the metrics of its result, the thinned trace and the exact anytime
/// rows. The one place a run becomes CSV, for built-in and external solvers alike.
pub fn run_rows(
    run: &Run,
    solver: &RunSolver<'_>,
    problem: &Problem,
    outcome: &Outcome,
    wall_ms: f64,
) -> (RunRecord, Vec<TraceRecord>, Vec<AnytimeRecord>) {
    let mechanism = run.configuration.mechanism();
    let sweep_points = problem.objective().settings().sweep_points;
    let objective = problem.objective();
    let m = metrics::evaluate(objective, &outcome.design, sweep_points);
    let (t1, t2, t3) = records::sign_columns(run.configuration);
    let DesignColumns {
        a,
        b,
        c,
        d,
        e,
        beta,
        r,
        h,
    } = DesignColumns::of(mechanism, &objective.recorded_design(&outcome.design));
    let mut record = RunRecord {
        solver: solver.name.to_string(),
        t1,
        t2,
        t3,
        replicate: run.replicate,
        seed: run.seed,
        evaluations: outcome.evaluations,
        wall_ms,
        objective: outcome.objective,
        max_err_deg: m.max_err_deg,
        rms_err_deg: m.rms_err_deg,
        max_err_left_deg: Some(m.max_err_left_deg),
        max_err_right_deg: m.max_err_right_deg,
        min_transmission_deg: m.min_transmission_deg,
        assembles: m.assembles,
        a,
        b,
        c,
        d,
        e,
        beta,
        status: m.status,
        run: run.index,
        kind: solver.kind.to_string(),
        stop: outcome.stop.as_str().to_string(),
        penalty: m.penalty,
        worst_inner_deg: m.worst_inner_deg,
        rms_err_right_deg: m.rms_err_right_deg,
        right_reach_deg: m.right_reach_deg,
        right_locks: m.right_locks,
        min_transmission_right_deg: m.min_transmission_right_deg,
        straight_outer_deg: m.straight_outer_deg,
        objective_kind: solver.objective_kind.to_string(),
        minimax_gap_deg: outcome.certificate.map(|c| c.gap_deg),
        minimax_active_extrema: outcome.certificate.map(|c| c.active_extrema),
        mechanism,
        r,
        h,
        aligned_tie_rod: (objective.alignment() == Alignment::Toe)
            .then(|| objective.aligned_rod_length(&outcome.design)),
        on_bounds: on_bounds(problem, &outcome.design),
        ..RunRecord::default() // the tolerance columns, filled below when the problem has a box
    };
    if let Some(tolerance) = problem.tolerance() {
        // After the budget and outside it (docs/tolerance.md); the Monte Carlo seeded by the
        // run's seed, so `evaluate --tolerance --seed <seed>` repeats it.
        let clock = Instant::now();
        let report = tolerance::analyse(problem.objective(), &outcome.design, tolerance, run.seed);
        record.set_tolerance(&report, clock.elapsed().as_secs_f64() * 1e3);
    }
    let trace = thin_trace(outcome)
        .into_iter()
        .map(|point| TraceRecord {
            solver: solver.name.to_string(),
            t1,
            t2,
            t3,
            replicate: run.replicate,
            evaluations: point.evaluations,
            objective: point.objective,
            max_err_deg: metrics::max_error_deg(problem.objective(), &point.design, sweep_points),
            run: run.index,
        })
        .collect();
    let anytime = anytime_records(&record, outcome, problem.objective(), sweep_points);
    (record, trace, anytime)
}

/// The free variables of `x` on a bound of the problem's box (within 1e-9 of its width), as
/// `runs.csv`'s `on_bounds` writes them.
fn on_bounds(problem: &Problem, x: &crate::model::Design) -> String {
    let free = problem.free();
    let (lower, upper) = (problem.lower(), problem.upper());
    let names: Vec<&str> = (0..free.len())
        .filter(|&k| {
            let (value, lo, hi) = (x[free[k]], lower[k], upper[k]);
            (value - lo).min(hi - value) <= 1e-9 * (hi - lo)
        })
        .map(|k| crate::model::VARIABLE_NAMES[free[k]])
        .collect();
    names.join(";")
}

/// The rows of `anytime.csv` of a run: its hitting times of the `F` grid, then its designs at the
/// fixed budgets and at its end ([`anytime`]).
fn anytime_records(
    record: &RunRecord,
    outcome: &Outcome,
    objective: &Objective,
    sweep_points: usize,
) -> Vec<AnytimeRecord> {
    let row = |kind: &str, evaluations: u64, objective: f64| AnytimeRecord {
        solver: record.solver.clone(),
        t1: record.t1,
        t2: record.t2,
        t3: record.t3,
        replicate: record.replicate,
        run: record.run,
        kind: kind.to_string(),
        target_objective: None,
        budget: None,
        evaluations,
        objective,
        max_err_deg: None,
        status: None,
    };
    let hits = anytime::hits(&outcome.trace)
        .into_iter()
        .map(|h| AnytimeRecord {
            target_objective: Some(h.target),
            ..row("target", h.evaluations, h.objective)
        });
    let budgets = anytime::at_budgets(outcome, objective, sweep_points)
        .into_iter()
        .map(|b| AnytimeRecord {
            budget: Some(b.budget),
            max_err_deg: Some(b.max_err_deg),
            status: Some(b.status),
            ..row("budget", b.evaluations, b.objective)
        });
    hits.chain(budgets).collect()
}

/// The improvements kept for `trace.csv`: in each log-spaced bin of evaluations
/// (`floor(TRACE_ROWS_PER_DECADE * log10(evaluations))`) the last improvement, so a few dozen
/// rows per run; then a final row at the run's total evaluations with the run's result (for a
/// minimax solver its preferred design, whose `F` may exceed the best `F` seen).
pub fn thin_trace(outcome: &Outcome) -> Vec<TracePoint> {
    let bin = |evaluations: u64| {
        (TRACE_ROWS_PER_DECADE * (evaluations.max(1) as f64).log10()).floor() as i64
    };
    let mut kept: Vec<TracePoint> = Vec::new();
    for point in &outcome.trace {
        match kept.last_mut() {
            Some(last) if bin(last.evaluations) == bin(point.evaluations) => *last = *point,
            _ => kept.push(*point),
        }
    }
    let result = outcome.result_point();
    match kept.last_mut() {
        Some(last) if last.evaluations == result.evaluations => *last = result,
        _ => kept.push(result),
    }
    kept
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::anytime::tests::point;
    use crate::model::N_VARS;
    use crate::solve::StopReason;

    #[test]
    fn trace_keeps_the_last_improvement_per_log_bin_and_ends_with_the_result() {
        // An improvement at every evaluation from 1 to 100000.
        let trace: Vec<TracePoint> = (1..=100_000).map(|e| point(e, 1.0 / e as f64)).collect();
        let outcome = Outcome {
            design: [1e-5; N_VARS],
            objective: 1e-5,
            evaluations: 100_000,
            stop: StopReason::Budget,
            trace,
            certificate: None,
        };
        let kept = thin_trace(&outcome);
        // Five decades at eight bins each (1e5 itself falls in the last bin of the fifth decade,
        // log10 rounding down there).
        assert_eq!(kept.len(), 40);
        let bin = |e: u64| (TRACE_ROWS_PER_DECADE * (e as f64).log10()).floor() as i64;
        assert!(kept.windows(2).all(|w| w[0].evaluations < w[1].evaluations));
        assert!(kept.windows(2).all(|w| w[0].objective > w[1].objective));
        // Each kept row is the last improvement of its bin.
        for row in &kept[..kept.len() - 1] {
            assert_ne!(bin(row.evaluations), bin(row.evaluations + 1), "{row:?}");
        }
        assert_eq!(*kept.last().unwrap(), point(100_000, 1e-5));
    }

    #[test]
    fn the_final_row_is_the_run_result_even_when_a_solver_preferred_another_point() {
        let outcome = Outcome {
            design: [7.0; N_VARS],
            objective: 0.5,
            evaluations: 50,
            stop: StopReason::Budget,
            trace: vec![point(1, 2.0), point(50, 0.25)],
            certificate: None,
        };
        let kept = thin_trace(&outcome);
        assert_eq!(kept.len(), 2);
        assert_eq!(kept[1].design, [7.0; N_VARS]);
        assert_eq!(kept[1].objective, 0.5);
        let later = Outcome {
            evaluations: 80,
            ..outcome
        };
        let kept = thin_trace(&later);
        assert_eq!(kept.len(), 3);
        assert_eq!((kept[2].evaluations, kept[2].objective), (80, 0.5));
    }
}
