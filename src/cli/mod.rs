//! The `steerbench` command line: parse the arguments, call the library, map errors to exit
//! codes (0 success, 1 failure while running, 2 bad input). The binary is [`main`]; a program
//! that registers mechanisms of its own ([`crate::model::mechanisms::register`]) and then calls
//! [`main`] is the whole `steerbench` command for them too (`examples/centre_lever.rs`).
//!
//! Everything meant for standard output is assembled into one string and written by [`emit`], so
//! a reader that closes the pipe early (`| head`) ends the output quietly instead of a panic.
//!
//! This file holds the entry points, the failures and the bodies of the subcommands; their
//! arguments are [`args`], `evaluate` is [`evaluate`](mod@evaluate).

mod args;
mod evaluate;

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Parser;

use self::args::{Cli, Command, ExportFormat, ResolutionFlags};
use self::evaluate::evaluate;
use crate::experiment::manifest;
use crate::experiment::plan::Shard;
use crate::experiment::records::RunRecord;
use crate::experiment::runner::{self, RunError, RunOptions};
use crate::model::{Alignment, Mechanism, Status, Vehicle};

/// A failure and its exit status.
struct Failure {
    status: u8,
    message: String,
}

impl Failure {
    /// Bad input: exit status 2.
    fn input(message: impl Into<String>) -> Failure {
        Failure {
            status: 2,
            message: message.into(),
        }
    }

    /// A failure while running (reading or writing): exit status 1.
    fn io(message: impl Into<String>) -> Failure {
        Failure {
            status: 1,
            message: message.into(),
        }
    }
}

/// Writes `text` to standard output. A closed pipe (the reader has all it wanted) is not a
/// failure; any other write error is (exit status 1).
fn emit(text: &str) -> Result<(), Failure> {
    let mut stdout = std::io::stdout().lock();
    match stdout
        .write_all(text.as_bytes())
        .and_then(|()| stdout.flush())
    {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(Failure::io(format!("writing to standard output: {e}")))
        }
        _ => Ok(()),
    }
}

/// The `steerbench` command on the process's arguments.
pub fn main() -> ExitCode {
    main_from(std::env::args_os())
}

/// The `steerbench` command on the given arguments (the first is the program's name).
pub fn main_from<I, T>(args: I) -> ExitCode
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    let cli = Cli::parse_from(args);
    let outcome = match cli.command {
        Some(Command::Evaluate {
            design,
            config,
            mechanism,
            manifest,
            tolerance,
            alignment,
            seed,
        }) => evaluate(
            &design,
            config.as_deref(),
            mechanism.as_deref(),
            manifest,
            tolerance.as_deref().map(|t| (t, seed)),
            alignment.as_deref(),
        ),
        Some(Command::Run {
            manifest,
            out,
            threads,
            shard,
            resume,
            force,
            allow_mixed_versions,
            stop_after,
        }) => run(
            &manifest,
            out,
            threads,
            shard.as_deref(),
            Folder {
                resume,
                force,
                allow_mixed_versions,
            },
            stop_after,
        ),
        Some(Command::Merge {
            out,
            force,
            allow_mixed_versions,
            shards,
        }) => merge(&out, &shards, force, allow_mixed_versions),
        Some(Command::Report {
            dirs,
            out,
            resolution,
            config,
            solver,
            replicate,
        }) => figure_choice(config.as_deref(), solver, replicate)
            .and_then(|choice| report(&dirs, out, &resolution, &choice)),
        Some(Command::Certify(args)) => return crate::certify::certificate::main(&args),
        Some(Command::Mechanisms) => emit(&mechanisms_text()),
        Some(Command::Design {
            wheelbase,
            track,
            kingpin_offset,
            mechanism,
            floor,
            alignment,
            max_inner,
            tolerance,
            seeds,
            budget,
            out,
            threads,
            force,
        }) => design(
            (&wheelbase, (&track, kingpin_offset.as_deref()), max_inner),
            mechanism.as_deref(),
            (floor, &alignment, &tolerance),
            (seeds, budget),
            &out,
            threads,
            force,
        ),
        Some(Command::Export {
            dir,
            format: ExportFormat::Iohprofiler,
            out,
        }) => export(&dir, &out),
        Some(Command::Compare {
            dirs,
            solvers,
            resolution,
        }) => compare(&dirs, &solvers, &resolution),
        // The main job: the paper's experiment, continued where an earlier invocation stopped.
        None => run(
            Path::new(PAPER_MANIFEST),
            None,
            None,
            None,
            Folder {
                resume: true,
                force: false,
                allow_mixed_versions: false,
            },
            None,
        ),
    };
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(failure) => {
            eprintln!("steerbench: {}", failure.message);
            ExitCode::from(failure.status)
        }
    }
}

/// `steerbench design`: the request's manifest (experiment::design), its runs into `out/runs`,
/// their report, and the design sheet (report::design_sheet) read from the CSV.
fn design(
    (wheelbase, (track, kingpin_offset), max_inner): (&str, (&str, Option<&str>), f64),
    mechanisms: Option<&str>,
    (floor, alignment, tolerance): (f64, &str, &str),
    (seeds, budget): (u64, u64),
    out: &Path,
    threads: Option<usize>,
    force: bool,
) -> Result<(), Failure> {
    use crate::experiment::design::{DesignRequest, manifest_text, parse_length};
    let (wheelbase, _) =
        parse_length(wheelbase).map_err(|e| Failure::input(format!("--wheelbase: {e}")))?;
    let (track, unit) = parse_length(track).map_err(|e| Failure::input(format!("--track: {e}")))?;
    let kingpin_offset = match kingpin_offset {
        None => 0.0,
        Some(text) => {
            let (offset, _) =
                parse_length(text).map_err(|e| Failure::input(format!("--kingpin-offset: {e}")))?;
            if 2.0 * offset >= track {
                return Err(Failure::input(format!(
                    "--kingpin-offset: {text} leaves no room between the kingpins of a {:.4} cm \
                     track (the kingpins stand track - 2 offset apart)",
                    track
                )));
            }
            offset
        }
    };
    let mechanisms = match mechanisms {
        None => Mechanism::all(),
        Some(list) => list
            .split(',')
            .map(|name| {
                Mechanism::from_name(name.trim()).ok_or_else(|| {
                    Failure::input(format!("--mechanism: {}", Mechanism::unknown_message(name)))
                })
            })
            .collect::<Result<Vec<_>, _>>()?,
    };
    if !(0.0..90.0).contains(&floor) {
        return Err(Failure::input(format!(
            "--floor: {floor} must lie in [0, 90) degrees"
        )));
    }
    let tolerance = match tolerance {
        "none" => None,
        text => {
            let values: Vec<f64> = text
                .split(',')
                .map(|v| v.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .ok()
                .filter(|v: &Vec<f64>| v.len() == 2 && v.iter().all(|x| x.is_finite() && *x >= 0.0))
                .ok_or_else(|| {
                    Failure::input(format!(
                        "--tolerance: {text:?} is not LENGTH,ANGLE (two non-negative numbers, cm \
                         and degrees) or none"
                    ))
                })?;
            Some((values[0], values[1]))
        }
    };
    if seeds == 0 || budget == 0 {
        return Err(Failure::input("--seeds and --budget: at least 1"));
    }
    let request = DesignRequest {
        vehicle: Vehicle {
            track: track - 2.0 * kingpin_offset,
            wheelbase,
            max_inner_deg: max_inner,
            ..Vehicle::default()
        },
        kingpin_offset_cm: kingpin_offset,
        mechanisms,
        floor_deg: (floor > 0.0).then_some(floor),
        alignment: Alignment::parse(alignment).expect("clap checks the spelling"),
        tolerance,
        seeds,
        budget,
    };
    let text = manifest_text(&request);
    let manifest_path = out.join("manifest.toml");
    // The manifest is checked (bad input, exit 2) before anything is written.
    let manifest =
        manifest::parse(&manifest_path, &text).map_err(|e| Failure::input(e.to_string()))?;
    let sheet = out.join("design.md");
    let runs = out.join("runs");
    if out.exists() && !force && (sheet.exists() || runs.exists() || manifest_path.exists()) {
        return Err(Failure::input(format!(
            "{}: holds an earlier design; --force replaces it, or choose another --out (nothing \
             was changed)",
            out.display()
        )));
    }
    std::fs::create_dir_all(out).map_err(|e| Failure::io(format!("{}: {e}", out.display())))?;
    crate::experiment::atomic::write(&manifest_path, text.as_bytes())
        .map_err(|e| Failure::io(format!("{}: {e}", manifest_path.display())))?;
    let options = RunOptions {
        manifest_path: manifest_path.display().to_string(),
        out: runs.clone(),
        threads: worker_threads(threads)?,
        shard: Shard::WHOLE,
        resume: false,
        force,
        allow_mixed_versions: false,
        progress: true,
        stop_after: None,
        python: None,
        replicates: None,
    };
    let summary = runner::execute(&manifest, &options)?;
    let results = crate::report::Results::load(&runs).map_err(Failure::input)?;
    let files = crate::report::write_report(&results, &runs).map_err(Failure::io)?;
    let figures: Vec<String> = files
        .iter()
        .filter(|f| {
            let name = f.file_name().and_then(|n| n.to_str()).unwrap_or("");
            name.ends_with(".svg")
                && (name.starts_with("mechanisms-") || name == "linkage.svg" || name == "error.svg")
        })
        .filter_map(|f| f.strip_prefix(out).ok().map(|p| p.display().to_string()))
        .collect();
    let path = crate::report::design_sheet::write(&results, out, (unit.name, unit.cm), &figures)
        .map_err(|e| Failure::io(format!("{}: {e}", sheet.display())))?;
    let mut text = summary_text(&manifest, &summary);
    let _ = writeln!(text, "design sheet: {}", path.display());
    emit(&text)
}

/// `steerbench mechanisms`: one paragraph per registered mechanism.
fn mechanisms_text() -> String {
    let mut text = String::new();
    for m in Mechanism::all() {
        let (lower, upper) = m.default_bounds_x();
        let variables: Vec<String> = m
            .variable_names()
            .iter()
            .zip(lower.iter().zip(upper))
            .map(|(name, (lo, hi))| format!("{name} in [{lo}, {hi}]"))
            .collect();
        let _ = writeln!(text, "{}: {}", m.name(), m.spec().description);
        let _ = writeln!(
            text,
            "  variables (default bounds for the paper's 76 cm track; lengths scale with the \
             track): {}",
            variables.join(", ")
        );
        let _ = writeln!(
            text,
            "  signs: {} ({} configurations); built dimensions: {}",
            m.sign_count(),
            1usize << m.sign_count(),
            m.built_dimensions().join(", ")
        );
    }
    text
}

/// The manifest `cargo run --release` runs.
const PAPER_MANIFEST: &str = "experiments/paper.toml";

impl From<RunError> for Failure {
    fn from(e: RunError) -> Failure {
        match e {
            RunError::Input(message) => Failure::input(message),
            RunError::Io(message) => Failure::io(message),
        }
    }
}

/// What `run` may do with an existing results folder.
struct Folder {
    resume: bool,
    force: bool,
    allow_mixed_versions: bool,
}

/// The worker threads: `--threads` if given (at least 1; more than the cores available is allowed
/// with a warning, since they only time-slice the same cores: a manifest written for a bigger
/// machine still runs), else one per core.
fn worker_threads(threads: Option<usize>) -> Result<usize, Failure> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    match threads {
        None => Ok(cores),
        Some(0) => Err(Failure::input("--threads: 0 must be at least 1")),
        Some(n) => {
            if n > cores {
                eprintln!(
                    "steerbench: warning: --threads {n} is more than the {cores} cores available; \
                     the threads will share them (results do not depend on threads)"
                );
            }
            Ok(n)
        }
    }
}

fn run(
    manifest_path: &Path,
    out: Option<PathBuf>,
    threads: Option<usize>,
    shard: Option<&str>,
    folder: Folder,
    stop_after: Option<usize>,
) -> Result<(), Failure> {
    let threads = worker_threads(threads)?;
    let shard: Shard = match shard {
        None => Shard::WHOLE,
        Some(s) => s
            .parse()
            .map_err(|e| Failure::input(format!("--shard: {e}")))?,
    };
    let manifest = manifest::load(manifest_path).map_err(|e| Failure::input(e.to_string()))?;
    let out = out.unwrap_or_else(|| {
        let folder = if shard == Shard::WHOLE {
            manifest.name.clone()
        } else {
            format!("{}-shard-{}-of-{}", manifest.name, shard.index, shard.count)
        };
        PathBuf::from("results").join(folder)
    });
    let options = RunOptions {
        manifest_path: manifest_path.display().to_string(),
        out,
        threads,
        shard,
        resume: folder.resume && !folder.force,
        force: folder.force,
        allow_mixed_versions: folder.allow_mixed_versions,
        progress: true,
        stop_after,
        python: None,
        replicates: None,
    };
    let summary = runner::execute(&manifest, &options)?;
    if summary.records.is_empty() && summary.executed > 0 {
        return emit(&format!(
            "stopped after {} runs as asked; continue with --resume\n",
            summary.executed
        ));
    }
    let mut text = summary_text(&manifest, &summary);
    let _ = writeln!(
        text,
        "tables and figures: steerbench report {}",
        summary.out.display()
    );
    emit(&text)
}

/// Where the results are and the best max error per solver.
fn summary_text(manifest: &manifest::Manifest, summary: &runner::Summary) -> String {
    let mut text = String::new();
    let seconds = summary.wall.as_secs_f64();
    let _ = if summary.executed == 0 {
        writeln!(
            text,
            "results: {} ({} runs, all done before: nothing was run; `steerbench report {}` \
             regenerates the tables, `--force` reruns)",
            summary.out.display(),
            summary.records.len(),
            summary.out.display()
        )
    } else {
        writeln!(
            text,
            "results: {} ({} runs, {} executed now in {:.1} s, {:.3e} evaluations/s)",
            summary.out.display(),
            summary.records.len(),
            summary.executed,
            seconds,
            summary.evaluations as f64 / seconds.max(1e-9)
        )
    };
    let turns = manifest.objective.turns;
    text.push_str(&format!(
        "best max structural error per solver (status ok, over all configurations, {}):\n",
        match turns {
            crate::model::Turns::Left => "left turns",
            crate::model::Turns::Both => "the worse of both turns",
        }
    ));
    // Records resumed from a folder written before max_err_deg covered both turns, read as today's.
    let records: Vec<RunRecord> = summary
        .records
        .iter()
        .cloned()
        .map(|mut r| {
            r.upgrade_turns(turns);
            r
        })
        .collect();
    for spec in manifest.standalone_solvers().map(|i| &manifest.solvers[i]) {
        let best = records
            .iter()
            .filter(|r| r.solver == spec.name && r.status == Status::Ok)
            .min_by(|a, b| a.max_err_deg.total_cmp(&b.max_err_deg));
        let _ = match best {
            Some(r) => writeln!(
                text,
                "  {:<16} {:>9.4} deg  ({}) replicate {}",
                spec.name,
                r.max_err_deg,
                r.configuration()
                    .map_or_else(String::new, |c| c.to_string()),
                r.replicate
            ),
            None => writeln!(text, "  {:<16}   no run with status ok", spec.name),
        };
    }
    text
}

/// The run Figs. 5–7 show, from `report --config --solver --replicate`.
fn figure_choice(
    config: Option<&str>,
    solver: Option<String>,
    replicate: Option<u64>,
) -> Result<crate::report::figures::Choice, Failure> {
    // The signs of any mechanism's configuration: one, two or three.
    let configuration = config
        .map(|c| {
            c.split(',')
                .map(|s| match s.trim() {
                    "-1" => Ok(-1),
                    "1" | "+1" => Ok(1),
                    other => Err(format!("configuration entry {other:?} is not -1 or +1")),
                })
                .collect::<Result<Vec<i8>, String>>()
                .and_then(|signs| {
                    if (1..=3).contains(&signs.len()) {
                        Ok(signs)
                    } else {
                        Err(format!("expected one to three signs, got {}", signs.len()))
                    }
                })
        })
        .transpose()
        .map_err(|e| Failure::input(format!("--config: {e}")))?;
    Ok(crate::report::figures::Choice {
        configuration,
        solver,
        replicate,
    })
}

fn report(
    dirs: &[PathBuf],
    out: Option<PathBuf>,
    flags: &ResolutionFlags,
    choice: &crate::report::figures::Choice,
) -> Result<(), Failure> {
    let out = match (out, dirs) {
        (Some(out), _) => out,
        (None, [dir]) => dir.clone(),
        (None, _) => {
            return Err(Failure::input(
                "report: several folders need --out DIR for the combined report",
            ));
        }
    };
    // The folders and the figure choice are checked first, so that what is wrong with them is bad
    // input (exit 2) and what fails afterwards, writing the report, a failure while running
    // (exit 1).
    let mut results = crate::report::Results::load_many(dirs, &out).map_err(Failure::input)?;
    if let Some(settings) = flags.settings(&dirs[0])? {
        results.settings = settings;
    }
    choice.resolve(&results).map_err(Failure::input)?;
    std::fs::create_dir_all(&out).map_err(|e| Failure::io(format!("{}: {e}", out.display())))?;
    let files = crate::report::write_report_with(&results, &out, choice).map_err(Failure::io)?;
    let mut text = format!("wrote {} files under {}\n", files.len(), out.display());
    for file in files {
        let _ = writeln!(text, "  {}", file.display());
    }
    emit(&text)
}

fn export(dir: &Path, out: &Path) -> Result<(), Failure> {
    let exported = crate::report::iohprofiler::export(dir, out).map_err(Failure::input)?;
    emit(&format!(
        "exported {} runs into {} files under {} (improvements from {})\n",
        exported.runs,
        exported.files.len(),
        out.display(),
        if exported.anytime {
            "trace.csv and anytime.csv"
        } else {
            "trace.csv alone: no anytime.csv, so improvements are thinned to one per log bin"
        }
    ))
}

fn compare(dirs: &[PathBuf], solvers: &[String], flags: &ResolutionFlags) -> Result<(), Failure> {
    let pair = match solvers {
        [] => None,
        [a, b] => Some((a.clone(), b.clone())),
        _ => {
            return Err(Failure::input(format!(
                "--solvers: expected two solver labels A,B, got {}",
                solvers.len()
            )));
        }
    };
    let settings = flags.settings(&dirs[0])?;
    let text = crate::report::compare::compare(dirs, pair, settings).map_err(Failure::input)?;
    emit(&text)
}

fn merge(
    out: &Path,
    shards: &[PathBuf],
    force: bool,
    allow_mixed_versions: bool,
) -> Result<(), Failure> {
    let runs = crate::experiment::merge::merge(out, shards, force, allow_mixed_versions)?;
    emit(&format!(
        "merged {runs} runs from {} shards into {}\n",
        shards.len(),
        out.display()
    ))
}
