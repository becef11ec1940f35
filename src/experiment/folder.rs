//! A results folder as the runner keeps it (docs/results-folder.md): what an invocation asks
//! ([`RunOptions`]) and how it fails ([`RunError`]); the checks before anything is written (an
//! existing folder is claimed only with `--force`, resumed only by the same manifest, shard,
//! solvers and code version); the manifest copy and `provenance.toml`; the per-run files under
//! `.runs/` (each written atomically, a run's `.run.csv` last: the mark of a complete run) and
//! the final `runs.csv`, `trace.csv` and `anytime.csv` written from them in plan order.

use std::collections::BTreeSet;
use std::fs;
use std::ops::Range;
use std::path::{Path, PathBuf};

use super::atomic;
use super::manifest::Manifest;
use super::plan::{Run, Shard};
use super::provenance::{
    Provenance, PythonProvenance, build_info, content_sha256, mixed_versions, now_utc, sha256_hex,
};
use super::records::{self, AnytimeRecord, RunRecord, TraceRecord};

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
pub(super) enum Spelling {
    Cli,
    Python,
}

impl Spelling {
    pub(super) fn of(options: &RunOptions) -> Spelling {
        if options.python.is_some() {
            Spelling::Python
        } else {
            Spelling::Cli
        }
    }

    /// What to do with a folder that holds results already.
    pub(super) fn existing_folder(self) -> &'static str {
        match self {
            Spelling::Cli => "use --resume to continue them or --force to replace them",
            Spelling::Python => "use resume=True to continue them or force=True to replace them",
        }
    }

    /// What to do about a folder of another code version.
    pub(super) fn mixed_versions(self) -> &'static str {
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
    pub(super) fn shard_asked(self, shard: &str) -> String {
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

/// The files a results folder holds; `--force` removes exactly these.
const OWN_FILES: [&str; 5] = [
    "runs.csv",
    "trace.csv",
    "anytime.csv",
    "provenance.toml",
    "manifest.toml",
];
pub(super) const PARTIAL_DIR: &str = ".runs";
/// `.runs/` renamed before it is removed, so that a kill during the removal leaves either the
/// whole `.runs/` or debris under this name (removed by the next invocation), never a `.runs/`
/// with some files gone.
pub(super) const REMOVED_DIR: &str = ".runs.removed";

/// Where [`repair`](super::repair::repair) builds the `.runs/` of a finished folder it repairs, renamed to `.runs/` once
/// whole, so that a kill leaves either the finished folder as it was (and debris under this name,
/// removed by the next repair) or a `.runs/` of complete runs.
pub(super) const REPAIR_DIR: &str = ".runs.repair";

/// Checks the folder against the options and writes the manifest copy and provenance; refuses
/// (with nothing written) to touch a folder that holds other results.
pub(super) fn prepare_folder(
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
pub(super) fn check_same_version_with(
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
pub(super) fn ours_version() -> (&'static str, &'static str, &'static str, String) {
    let (crate_version, git_commit, rustc) = build_info();
    let version = format!("{crate_version} ({git_commit})");
    (crate_version, git_commit, rustc, version)
}

/// Refuses to resume a folder of the manifest's own solvers with Python solvers, or the other way
/// round, or with other Python solvers: the run indices would name other runs.
pub(super) fn check_same_solvers(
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
pub(super) fn manifest_identity(manifest: &Manifest) -> String {
    content_sha256(&manifest.source).unwrap_or_else(|| sha256_hex(&manifest.source))
}

/// Refuses to resume a folder of another manifest (by content: [`content_sha256`]) or another
/// shard.
pub(super) fn check_same_experiment(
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
pub(super) fn is_done(partial: &Path, run: &Run) -> bool {
    let records: Result<Vec<RunRecord>, String> = records::read(&run_file(partial, run.index));
    let traces: Result<Vec<TraceRecord>, String> = records::read(&trace_file(partial, run.index));
    let anytime: Result<Vec<AnytimeRecord>, String> =
        records::read(&anytime_file(partial, run.index));
    matches!((records, traces, anytime), (Ok(r), Ok(_), Ok(_)) if r.len() == 1 && r[0].run == run.index)
}

/// Writes a finished run's files, its `.run.csv` last (the mark of a complete run); the rows of
/// `runs.csv` and `trace.csv` are followed by the run's sweep values (docs/manifest.md#sweep), while `anytime.csv`
/// joins `runs.csv` on `run` and carries none.
pub(super) fn write_run(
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
pub(super) fn finalize(
    out: &Path,
    manifest: &Manifest,
    runs: &[Run],
) -> Result<Vec<RunRecord>, RunError> {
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

/// Refuses to resume an interrupted folder with fewer replicates than it holds runs of: the
/// final tables would leave those runs out.
pub(super) fn check_partial_within(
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
