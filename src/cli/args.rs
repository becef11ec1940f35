//! The command line's grammar: the subcommands with their arguments and flags, as `clap`
//! parses them and `steerbench --help` prints them; the bodies that run them are [`super`].

use std::path::{Path, PathBuf};

use clap::{Parser, Subcommand};

use super::Failure;
use crate::experiment::manifest::{self, ReportSettings};

#[derive(Parser)]
#[command(
    name = "steerbench",
    version,
    about = "Steering linkage synthesis benchmark in natural coordinates (`steerbench mechanisms` lists the mechanisms)"
)]
pub(super) struct Cli {
    #[command(subcommand)]
    pub(super) command: Option<Command>,
}

#[derive(Subcommand)]
pub(super) enum Command {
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
        /// Track, with its unit; the design sheet uses this unit. Kingpin to kingpin (the model's
        /// `w`), or with --kingpin-offset the wheels' track, centre to centre.
        #[arg(long)]
        track: String,
        /// The distance from each kingpin axis to its wheel's centre plane, with its unit: then
        /// --track is the wheel track and the kingpins stand `track - 2 offset` apart.
        #[arg(long)]
        kingpin_offset: Option<String>,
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
        /// The tolerance box every design is analysed over as built, `LENGTH,ANGLE` (cm and
        /// degrees: each built length and pivot coordinate within LENGTH, each arm angle within
        /// ANGLE, docs/tolerance.md), or `none`.
        #[arg(long, default_value = "0.05,0.1")]
        tolerance: String,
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
pub(super) struct ResolutionFlags {
    /// Structural errors within this many degrees tie (default: manifest, else 1e-6).
    #[arg(long)]
    pub(super) error_resolution_deg: Option<f64>,
    /// Objective values within this relative difference tie (default: manifest, else 1e-9).
    #[arg(long)]
    pub(super) objective_resolution: Option<f64>,
}

impl ResolutionFlags {
    /// The settings of `dirs[0]`'s manifest with the flags applied, or `None` without flags.
    pub(super) fn settings(&self, first: &Path) -> Result<Option<ReportSettings>, Failure> {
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
pub(super) enum ExportFormat {
    /// IOHprofiler's JSON format (IOHanalyzer, iohinspector).
    Iohprofiler,
}
