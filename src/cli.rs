//! The `steerbench` command line: parse the arguments, call the library, map errors to exit
//! codes (0 success, 1 failure while running, 2 bad input). The binary is [`main`]; a program
//! that registers mechanisms of its own ([`crate::model::mechanisms::register`]) and then calls
//! [`main`] is the whole `steerbench` command for them too (`examples/centre_lever.rs`).
//!
//! Everything meant for standard output is assembled into one string and written by [`emit`], so
//! a reader that closes the pipe early (`| head`) ends the output quietly instead of a panic.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::experiment::manifest::{self, ReportSettings};
use crate::experiment::plan::Shard;
use crate::experiment::runner::{self, RunError, RunOptions};
use crate::model::design::parse_values;
use crate::model::tolerance;

use crate::model::{
    Alignment, Configuration, Mechanism, Objective, ObjectiveSettings, Status, Vehicle, metrics,
};

#[derive(Parser)]
#[command(
    name = "steerbench",
    version,
    about = "Steering linkage synthesis benchmark in natural coordinates (`steerbench mechanisms` lists the mechanisms)"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Certify the global optimum of a manifest's problem by interval branch and bound (docs/certify.md).
    Certify(crate::certify::certificate::CertifyArgs),
    /// List the registered mechanisms: name, variables with default bounds, signs, description.
    Mechanisms,
    /// Evaluate one design: the objective and the metrics of docs/metrics.md as a CSV header and row.
    Evaluate {
        /// The design in the mechanism's variables, comma-separated (cm, degrees for angles;
        /// `steerbench mechanisms` lists each mechanism's).
        #[arg(long, allow_hyphen_values = true)]
        design: String,
        /// The assembly configuration, one sign -1 or +1 per branch of the mechanism
        /// (`steerbench mechanisms` says how many) [default: every sign -1].
        #[arg(long, allow_hyphen_values = true)]
        config: Option<String>,
        /// The mechanism, by name (`steerbench mechanisms` lists them) [default: the manifest's,
        /// else the paper's six-bar].
        #[arg(long)]
        mechanism: Option<String>,
        /// Take the vehicle and objective settings (and the bounds warned about) from this
        /// manifest.
        #[arg(long)]
        manifest: Option<PathBuf>,
        /// Add the tolerance analysis of the built linkage (docs/model.md#built-dimensions):
        /// every length within LENGTH cm and every arm angle within ANGLE degrees, the toe
        /// re-set; seeded Monte Carlo of 1000 samples.
        #[arg(long, value_name = "LENGTH,ANGLE")]
        tolerance: Option<String>,
        /// Assemble the design as an alignment shop does: `toe` re-sets the adjustable tie rod so
        /// the wheels are parallel straight ahead (docs/model.md#alignment) [default: the
        /// manifest's, else none].
        #[arg(long, value_parser = ["none", "toe"])]
        alignment: Option<String>,
        /// The Monte Carlo seed of --tolerance.
        #[arg(long, default_value_t = 2018)]
        seed: u64,
    },
    /// Design a steering linkage for a vehicle, no manifest needed: every configuration of each
    /// mechanism on a few seeds with the best pipeline, then a design sheet (design.md), the
    /// report's figures and the manifest that reproduces it, in --out.
    Design {
        /// Wheelbase, with its unit: 260cm, 2.6m, 2600mm, 102in (plain numbers are cm).
        #[arg(long)]
        wheelbase: String,
        /// Track (kingpin to kingpin), with its unit; the design sheet uses this unit.
        #[arg(long)]
        track: String,
        /// The mechanisms to consider, comma-separated (`steerbench mechanisms`) [default: all].
        #[arg(long)]
        mechanism: Option<String>,
        /// The least transmission angle allowed (degrees; 0 for none).
        #[arg(long, default_value_t = 35.0)]
        floor: f64,
        /// How the linkage is assembled: toe (the adjustable tie rod re-set so the wheels are
        /// parallel straight ahead) or none (as designed).
        #[arg(long, default_value = "toe", value_parser = ["none", "toe"])]
        alignment: String,
        /// The largest inner (left) wheel angle (degrees).
        #[arg(long, default_value_t = 40.0)]
        max_inner: f64,
        /// Seeds per configuration.
        #[arg(long, default_value_t = 5)]
        seeds: u64,
        /// Evaluations per run.
        #[arg(long, default_value_t = 100_000)]
        budget: u64,
        /// The folder to write (must not hold anything but an earlier design, which --force
        /// replaces).
        #[arg(long, default_value = "design")]
        out: PathBuf,
        /// Worker threads [default: all cores].
        #[arg(long)]
        threads: Option<usize>,
        /// Replace an earlier design in --out.
        #[arg(long)]
        force: bool,
    },
    /// Run a manifest's experiment into a results folder (default results/<name>/).
    Run {
        /// The manifest (TOML, docs/manifest.md).
        manifest: PathBuf,
        /// The results folder.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads, at least 1 (more than the cores only share them) [default: one per core]; results do not
        /// depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Run only the K-th of N disjoint parts of the plan, e.g. 2/4.
        #[arg(long)]
        shard: Option<String>,
        /// Continue an interrupted results folder of the same manifest.
        #[arg(long, conflicts_with = "force")]
        resume: bool,
        /// Replace the results in an existing folder.
        #[arg(long)]
        force: bool,
        /// Resume a folder written by another steerbench version or commit (both are recorded).
        #[arg(long)]
        allow_mixed_versions: bool,
        /// Stop after this many runs as if interrupted (for testing --resume).
        #[arg(long, hide = true)]
        stop_after: Option<usize>,
    },
    /// Regenerate summary.md, summary.tex, stats.csv, comparisons.csv and figures/*.svg from
    /// the CSV of one results folder (into it) or of several sharing a problem (into --out).
    Report {
        /// Results folders.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Where to write (default: the folder itself; required for several).
        #[arg(long)]
        out: Option<PathBuf>,
        #[command(flatten)]
        resolution: ResolutionFlags,
        /// Figs. 5–7: the configuration t1,t2,t3 (default -1,-1,-1).
        #[arg(long, allow_hyphen_values = true)]
        config: Option<String>,
        /// Figs. 5–7: the solver (default: the best median there).
        #[arg(long)]
        solver: Option<String>,
        /// Figs. 5–7: the replicate (default: the solver's median run).
        #[arg(long)]
        replicate: Option<u64>,
    },
    /// Export a results folder for IOHanalyzer and iohinspector (docs/results-folder.md).
    Export {
        /// A results folder.
        dir: PathBuf,
        /// The format (only `iohprofiler`).
        #[arg(long, value_enum)]
        format: ExportFormat,
        /// The folder to write (must not exist or be empty).
        #[arg(long)]
        out: PathBuf,
    },
    /// Compare two solvers configuration by configuration: of one folder (--solvers A,B) or A of
    /// DIR_A against B of DIR_B.
    Compare {
        /// One results folder, or two (DIR_A DIR_B) sharing a problem.
        #[arg(required = true, num_args = 1..=2)]
        dirs: Vec<PathBuf>,
        /// The two solver labels, A,B (optional across folders holding one solver each).
        #[arg(long, value_delimiter = ',', num_args = 1)]
        solvers: Vec<String>,
        #[command(flatten)]
        resolution: ResolutionFlags,
    },
    /// Combine the shard folders of one manifest into what an unsharded run writes.
    Merge {
        /// The merged results folder.
        #[arg(long)]
        out: PathBuf,
        /// Replace the results in an existing folder.
        #[arg(long)]
        force: bool,
        /// Merge shards written by different steerbench versions or commits (all are recorded).
        #[arg(long)]
        allow_mixed_versions: bool,
        /// The shard folders.
        #[arg(required = true)]
        shards: Vec<PathBuf>,
    },
}

/// The resolutions at which scores tie, overriding the manifest's `[report]`.
#[derive(clap::Args)]
struct ResolutionFlags {
    /// Structural errors within this many degrees tie (default: manifest, else 1e-6).
    #[arg(long)]
    error_resolution_deg: Option<f64>,
    /// Objective values within this relative difference tie (default: manifest, else 1e-9).
    #[arg(long)]
    objective_resolution: Option<f64>,
}

impl ResolutionFlags {
    /// The settings of `dirs[0]`'s manifest with the flags applied, or `None` without flags.
    fn settings(&self, first: &Path) -> Result<Option<ReportSettings>, Failure> {
        if self.error_resolution_deg.is_none() && self.objective_resolution.is_none() {
            return Ok(None);
        }
        for (flag, value) in [
            ("--error-resolution-deg", self.error_resolution_deg),
            ("--objective-resolution", self.objective_resolution),
        ] {
            if let Some(v) = value
                && !(v.is_finite() && v >= 0.0)
            {
                return Err(Failure::input(format!(
                    "{flag}: {v} must be a finite non-negative number"
                )));
            }
        }
        let manifest = manifest::load(&first.join("manifest.toml"))
            .map_err(|e| Failure::input(e.to_string()))?;
        let mut settings = manifest.report;
        if let Some(v) = self.error_resolution_deg {
            settings.error_resolution_deg = v;
        }
        if let Some(v) = self.objective_resolution {
            settings.objective_resolution = v;
        }
        Ok(Some(settings))
    }
}

/// Export formats.
#[derive(Clone, Copy, clap::ValueEnum)]
enum ExportFormat {
    /// IOHprofiler's JSON format (IOHanalyzer, iohinspector).
    Iohprofiler,
}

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
            mechanism,
            floor,
            alignment,
            max_inner,
            seeds,
            budget,
            out,
            threads,
            force,
        }) => design(
            (&wheelbase, &track, max_inner),
            mechanism.as_deref(),
            (floor, &alignment),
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
    (wheelbase, track, max_inner): (&str, &str, f64),
    mechanisms: Option<&str>,
    (floor, alignment): (f64, &str),
    (seeds, budget): (u64, u64),
    out: &Path,
    threads: Option<usize>,
    force: bool,
) -> Result<(), Failure> {
    use crate::experiment::design::{DesignRequest, manifest_text, parse_length};
    let (wheelbase, _) =
        parse_length(wheelbase).map_err(|e| Failure::input(format!("--wheelbase: {e}")))?;
    let (track, unit) = parse_length(track).map_err(|e| Failure::input(format!("--track: {e}")))?;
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
    if seeds == 0 || budget == 0 {
        return Err(Failure::input("--seeds and --budget: at least 1"));
    }
    let request = DesignRequest {
        vehicle: Vehicle {
            track,
            wheelbase,
            max_inner_deg: max_inner,
            ..Vehicle::default()
        },
        mechanisms,
        floor_deg: (floor > 0.0).then_some(floor),
        alignment: Alignment::parse(alignment).expect("clap checks the spelling"),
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
    text.push_str("best max structural error per solver (status ok, over all configurations):\n");
    for spec in manifest.standalone_solvers().map(|i| &manifest.solvers[i]) {
        let best = summary
            .records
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

fn evaluate(
    design: &str,
    config: Option<&str>,
    mechanism: Option<&str>,
    manifest: Option<PathBuf>,
    tolerance: Option<(&str, u64)>,
    alignment: Option<&str>,
) -> Result<(), Failure> {
    let tolerance = tolerance
        .map(|(text, seed)| parse_tolerance(text).map(|t| (t, seed)))
        .transpose()
        .map_err(|e| Failure::input(format!("--tolerance: {e}")))?;
    let manifest = match manifest {
        Some(path) => Some(manifest::load(&path).map_err(|e| Failure::input(e.to_string()))?),
        None => None,
    };
    let mechanism = match mechanism {
        Some(name) => Mechanism::from_name(name).ok_or_else(|| {
            Failure::input(format!("--mechanism: {}", Mechanism::unknown_message(name)))
        })?,
        None => manifest.as_ref().map_or(Mechanism::PAPER, |m| m.mechanism),
    };
    if let Some(m) = &manifest
        && !m.mechanisms().contains(&mechanism)
    {
        return Err(Failure::input(format!(
            "--mechanism: {mechanism} is not a mechanism of the manifest ({})",
            m.mechanisms()
                .iter()
                .map(|m| m.name())
                .collect::<Vec<_>>()
                .join(", ")
        )));
    }
    let names = mechanism.variable_names();
    let values =
        parse_values(design, &names).map_err(|e| Failure::input(format!("--design: {e}")))?;
    let x = mechanism.design_of(&values);
    let configuration = match config {
        Some(config) => Configuration::parse(mechanism, config),
        None => Configuration::parse(mechanism, &vec!["-1"; mechanism.sign_count()].join(",")),
    }
    .map_err(|e| Failure::input(format!("--config: {e}")))?;
    let (vehicle, mut settings, bounds, mut fixed) = match &manifest {
        Some(m) => (
            m.vehicle,
            m.objective,
            m.bounds_of(mechanism),
            m.fixed_of(mechanism),
        ),
        None => (
            Vehicle::default(),
            ObjectiveSettings::default(),
            manifest::Bounds::of(mechanism, &Vehicle::default()),
            Default::default(),
        ),
    };
    if let Some(text) = alignment {
        let asked = Alignment::parse(text).expect("clap checks the spelling");
        if manifest.is_some() && asked != settings.alignment {
            return Err(Failure::input(format!(
                "--alignment {text}: the manifest says alignment = \"{}\"; give one of them",
                settings.alignment.as_str()
            )));
        }
        settings.alignment = asked;
    }
    if let Some(i) = manifest::solved_by_alignment(&settings, mechanism) {
        fixed.remove(&i);
        eprintln!(
            "note: --design: {} is solved by alignment (the adjustable tie rod); the value given \
             is not used",
            crate::model::VARIABLE_NAMES[i]
        );
    }
    let notes = manifest::check_design(&x, mechanism, &bounds, &fixed)
        .map_err(|e| Failure::input(format!("--design: {e}")))?;
    for note in notes {
        eprintln!("note: --design: {note} (evaluated all the same; optimization stays in bounds)");
    }
    // The manifest's [tolerance] gives the samples and the adjustment (its runs' analysis, so a
    // run's seed repeats its columns exactly); --tolerance the half-widths.
    let table = manifest.as_ref().and_then(|m| m.tolerance);
    let tolerance = tolerance.map(|(t, seed)| (t.with_settings_of(table), seed));
    let objective = Objective::new(vehicle, &settings, configuration);
    let metrics = metrics::evaluate(&objective, &x, settings.sweep_points);
    let mut writer = csv::Writer::from_writer(Vec::new());
    writer
        .serialize(metrics)
        .map_err(|e| Failure::io(format!("formatting the row: {e}")))?;
    let bytes = writer
        .into_inner()
        .map_err(|e| Failure::io(format!("formatting the row: {e}")))?;
    let mut text = String::from_utf8_lossy(&bytes).into_owned();
    if settings.alignment == Alignment::Toe {
        let (header, row) = text.trim_end().split_once('\n').unwrap_or_default();
        text = format!(
            "{header},aligned_tie_rod\n{row},{}\n",
            objective.aligned_rod_length(&x)
        );
    }
    if let Some((tolerance, seed)) = tolerance {
        let clock = std::time::Instant::now();
        let report = tolerance::analyse(&objective, &x, &tolerance, seed);
        let ms = clock.elapsed().as_secs_f64() * 1e3;
        let columns = report.columns(ms);
        let mut lines = text.lines().map(str::to_string).collect::<Vec<_>>();
        for (name, value) in columns {
            lines[0].push_str(&format!(",{name}"));
            lines[1].push_str(&format!(",{value}"));
        }
        text = format!("{}\n{}\n", lines[0], lines[1]);
    }
    emit(&text)
}

/// `LENGTH,ANGLE` of `--tolerance`: two finite non-negative numbers.
fn parse_tolerance(text: &str) -> Result<tolerance::Tolerance, String> {
    let values = parse_values(text, &["LENGTH", "ANGLE"])?;
    if values.iter().any(|&v| v < 0.0) {
        return Err(format!(
            "{text:?}: a tolerance is a non-negative half-width"
        ));
    }
    Ok(tolerance::Tolerance::new(values[0], values[1]))
}
