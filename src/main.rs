//! The `steerbench` binary: parse the command line, call the library, map errors to exit codes
//! (0 success, 1 failure while running, 2 bad input).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use steerbench::experiment::manifest;
use steerbench::model::design::parse_design;
use steerbench::model::{Configuration, Objective, ObjectiveSettings, Vehicle, metrics};

#[derive(Parser)]
#[command(
    name = "steerbench",
    version,
    about = "Six-bar steering linkage synthesis benchmark"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Evaluate one design: the objective and the metrics of SPEC §3 as a CSV header and row.
    Evaluate {
        /// The design a,b,c,d,e,beta (cm, cm, cm, cm, cm, degrees).
        #[arg(long, allow_hyphen_values = true)]
        design: String,
        /// The assembly configuration t1,t2,t3, each -1 or +1.
        #[arg(long, allow_hyphen_values = true, default_value = "-1,-1,-1")]
        config: String,
        /// Take the vehicle and objective settings from this manifest.
        #[arg(long)]
        manifest: Option<PathBuf>,
    },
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
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let outcome = match cli.command {
        Some(Command::Evaluate {
            design,
            config,
            manifest,
        }) => evaluate(&design, &config, manifest),
        None => Err(Failure::input(
            "no command yet: try `steerbench evaluate --help`",
        )),
    };
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(failure) => {
            eprintln!("steerbench: {}", failure.message);
            ExitCode::from(failure.status)
        }
    }
}

fn evaluate(design: &str, config: &str, manifest: Option<PathBuf>) -> Result<(), Failure> {
    let x = parse_design(design).map_err(|e| Failure::input(format!("--design: {e}")))?;
    let configuration: Configuration = config
        .parse()
        .map_err(|e| Failure::input(format!("--config: {e}")))?;
    let (vehicle, settings) = match manifest {
        Some(path) => {
            let m = manifest::load(&path).map_err(|e| Failure::input(e.to_string()))?;
            (m.vehicle, m.objective)
        }
        None => (Vehicle::default(), ObjectiveSettings::default()),
    };
    let objective = Objective::new(vehicle, &settings, configuration);
    let metrics = metrics::evaluate(&objective, &x, settings.sweep_points);
    let mut writer = csv::Writer::from_writer(std::io::stdout().lock());
    writer
        .serialize(metrics)
        .and_then(|()| writer.flush().map_err(csv::Error::from))
        .map_err(|e| Failure {
            status: 1,
            message: format!("writing to standard output: {e}"),
        })
}
