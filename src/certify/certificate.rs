//! `steerbench certify`: the command, the certificate it writes (JSON) and `--check`, which
//! re-proves a certificate (docs/certify.md).
//!
//! A certificate holds the manifest's text and content hash
//! ([`crate::experiment::provenance::content_sha256`]), and per problem (sweep point and
//! configuration) the incumbent with the enclosure of its value, the global lower bound, the
//! gap, the counts and time, and the bisection tree as a pre-order string (its leaves are rebuilt
//! bit for bit from the root box by [`super::leaves_of`]). `--check` rebuilds each problem from
//! the embedded manifest, re-evaluates every leaf's bound with the same enclosures (a `.` leaf's
//! bound must be at least the claimed lower bound, an `x` leaf must be proved infeasible again)
//! and the incumbent's enclosure (at most the claimed upper bound), and exits 2 on any that fails.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use serde::{Deserialize, Serialize};

use super::minimax::{FLOOR_TOLERANCE, MINIMAX_GAP_DEG, Minimax, Samples};
use super::{Bound, LEAST_SQUARES_GAP, LeastSquares, Setup, leaves_of, search};
use crate::experiment::manifest::{self, Manifest};
use crate::experiment::provenance::{build_info, content_sha256};
use crate::experiment::runner::problem_of;
use crate::model::{Alignment, Configuration, Mechanism};

/// The certificate format's name.
pub const FORMAT: &str = "steerbench-certificate-1";

/// `steerbench certify`'s arguments.
#[derive(clap::Args, Debug, Clone)]
pub struct CertifyArgs {
    /// The manifest whose problem (every sweep point and configuration) is certified.
    #[arg(required_unless_present = "check")]
    pub manifest: Option<PathBuf>,
    /// Re-prove a certificate instead (exit 2 when a leaf or the incumbent fails).
    #[arg(long, value_name = "FILE")]
    pub check: Option<PathBuf>,
    /// `least_squares` (F, eq. 12) or `minimax` (max |eps| over the continuum, eq. 31).
    #[arg(long, default_value = "least_squares")]
    pub objective: String,
    /// Only the sweep points of this mechanism.
    #[arg(long)]
    pub mechanism: Option<String>,
    /// Only the sweep points with this transmission floor (degrees; 0: none).
    #[arg(long)]
    pub floor: Option<f64>,
    /// Only this configuration (`-1,-1,-1`).
    #[arg(long, allow_hyphen_values = true)]
    pub config: Option<String>,
    /// Time limit per configuration (seconds); a problem not closed by then is written with its
    /// gap and `certified = false`.
    #[arg(long, default_value_t = 600.0)]
    pub time_limit: f64,
    /// The certificate file (default `results/certificates/<manifest>-<objective>.json`).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// One problem's certificate.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ProblemCertificate {
    /// Index into the manifest's sweep points.
    pub sweep_point: usize,
    /// The sweep point's values.
    pub sweep_values: Vec<f64>,
    /// The mechanism.
    pub mechanism: String,
    /// The configuration's signs.
    pub configuration: Vec<i8>,
    /// The free variables' names.
    pub variables: Vec<String>,
    /// Their lower bounds.
    pub lower: Vec<f64>,
    /// Their upper bounds.
    pub upper: Vec<f64>,
    /// The incumbent's free variables (none when no feasible point was proved).
    pub incumbent: Option<Vec<f64>>,
    /// The enclosure `[lo, hi]` of its value (F, or M in degrees).
    pub incumbent_value: Option<[f64; 2]>,
    /// Its value by the `f64` model (F, or the 401-point `max |eps|`).
    pub incumbent_f64: Option<f64>,
    /// The certified upper bound `U` (the enclosure's upper end).
    pub upper_bound: f64,
    /// The certified global lower bound `L`.
    pub lower_bound: f64,
    /// `U - L`.
    pub gap: f64,
    /// The target: relative (least squares) or absolute in degrees (minimax).
    pub target: f64,
    /// Whether the gap met the target.
    pub certified: bool,
    /// Boxes bounded.
    pub boxes: u64,
    /// Leaves of the tree.
    pub leaves: u64,
    /// Wall time (seconds).
    pub seconds: f64,
    /// The minimax lower bound's sample angles.
    pub samples: Option<Samples>,
    /// The tolerance of the incumbent's floor terms (minimax with a floor).
    pub floor_tolerance: Option<f64>,
    /// The tree in pre-order.
    pub tree: String,
}

/// A certificate file.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CertificateFile {
    /// [`FORMAT`].
    pub format: String,
    /// The manifest's path as given.
    pub manifest: String,
    /// Its content hash.
    pub manifest_sha256: String,
    /// Its text.
    pub manifest_source: String,
    /// `least_squares` or `minimax`.
    pub objective: String,
    /// steerbench's version and commit.
    pub steerbench: String,
    /// One per sweep point and configuration.
    pub problems: Vec<ProblemCertificate>,
}

/// `steerbench certify` (module docs): exit 0, or 2 with a message on stderr.
pub fn main(args: &CertifyArgs) -> ExitCode {
    let outcome = match &args.check {
        Some(file) => check(file),
        None => certify(args),
    };
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("steerbench certify: {message}");
            ExitCode::from(2)
        }
    }
}

fn minimax_of(objective: &str) -> Result<bool, String> {
    match objective {
        "least_squares" => Ok(false),
        "minimax" => Ok(true),
        other => Err(format!(
            "--objective {other:?}: expected least_squares or minimax"
        )),
    }
}

/// The problems of a manifest: `(sweep point, configuration, setup)`, filtered.
fn problems(
    manifest: &Manifest,
    args: Option<&CertifyArgs>,
    minimax: bool,
) -> Result<Vec<(usize, Configuration, Setup)>, String> {
    let mut out = Vec::new();
    for (index, point) in manifest.sweep.points().iter().enumerate() {
        let mechanism = manifest.mechanism_at(point);
        let (_, settings) = manifest.problem_at(point);
        if let Some(args) = args {
            if let Some(name) = &args.mechanism {
                if Mechanism::from_name(name).is_none() {
                    return Err(Mechanism::unknown_message(name));
                }
                if mechanism.name() != name {
                    continue;
                }
            }
            if let Some(floor) = args.floor
                && settings.min_transmission_deg.unwrap_or(0.0) != floor
            {
                continue;
            }
        }
        if minimax && settings.alignment == Alignment::Toe {
            return Err(
                "minimax under alignment = \"toe\" is not supported (least squares is)".into(),
            );
        }
        let configurations = match args.and_then(|a| a.config.as_ref()) {
            Some(text) => vec![Configuration::parse(mechanism, text)?],
            None => manifest.configurations.to_vec(mechanism),
        };
        for configuration in configurations {
            let setup = Setup::new(problem_of(manifest, index, configuration))?;
            out.push((index, configuration, setup));
        }
    }
    if out.is_empty() {
        return Err("no problem of the manifest matches --mechanism, --floor and --config".into());
    }
    Ok(out)
}

fn certify(args: &CertifyArgs) -> Result<(), String> {
    let path = args.manifest.as_ref().ok_or("a manifest is needed")?;
    let minimax = minimax_of(&args.objective)?;
    let manifest = manifest::load(path).map_err(|e| e.to_string())?;
    let hash = content_sha256(&manifest.source).ok_or("the manifest is not TOML")?;
    let (version, commit, _) = build_info();
    let mut file = CertificateFile {
        format: FORMAT.into(),
        manifest: path.display().to_string(),
        manifest_sha256: hash,
        manifest_source: manifest.source.clone(),
        objective: args.objective.clone(),
        steerbench: format!("{version} ({commit})"),
        problems: Vec::new(),
    };
    let out = args.out.clone().unwrap_or_else(|| {
        PathBuf::from(format!(
            "results/certificates/{}-{}.json",
            manifest.name, args.objective
        ))
    });
    for (index, configuration, setup) in problems(&manifest, Some(args), minimax)? {
        let certificate = certify_one(
            &manifest,
            index,
            configuration,
            &setup,
            minimax,
            args.time_limit,
        );
        println!(
            "{} {} {}: U {:.10e} L {:.10e} gap {:.3e} {} boxes {} {:.1} s",
            setup.model.mechanism(),
            configuration,
            file.objective,
            certificate.upper_bound,
            certificate.lower_bound,
            certificate.gap,
            if certificate.certified {
                "certified"
            } else {
                "NOT certified"
            },
            certificate.boxes,
            certificate.seconds
        );
        file.problems.push(certificate);
        write(&out, &file)?;
    }
    println!("wrote {}", out.display());
    Ok(())
}

fn write(path: &Path, file: &CertificateFile) -> Result<(), String> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let text = serde_json::to_string_pretty(file).map_err(|e| e.to_string())?;
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
}

fn certify_one(
    manifest: &Manifest,
    index: usize,
    configuration: Configuration,
    setup: &Setup,
    minimax: bool,
    seconds: f64,
) -> ProblemCertificate {
    let start = std::time::Instant::now();
    let (outcome, samples, target) = if minimax {
        let mut bounder = Minimax::new(setup);
        let incumbent = bounder.multistart(2, 2018);
        let left = (seconds - start.elapsed().as_secs_f64()).max(0.0);
        let outcome = search(setup, &mut bounder, incumbent, left);
        (outcome, Some(bounder.samples.clone()), MINIMAX_GAP_DEG)
    } else {
        let incumbent = LeastSquares::multistart(setup, 16, 2018);
        let mut bounder = LeastSquares::new(setup);
        let left = (seconds - start.elapsed().as_secs_f64()).max(0.0);
        (
            search(setup, &mut bounder, incumbent, left),
            None,
            LEAST_SQUARES_GAP,
        )
    };
    let upper = outcome
        .incumbent
        .as_ref()
        .map_or(f64::INFINITY, |i| i.value.hi);
    let gap = upper - outcome.lower_bound;
    let certified = outcome.finished
        && if minimax {
            gap <= target
        } else {
            gap <= target * upper
        };
    let point = &manifest.sweep.points()[index];
    let floor = setup
        .objective
        .settings()
        .min_transmission_deg
        .filter(|f| *f > 0.0);
    ProblemCertificate {
        sweep_point: index,
        sweep_values: point.clone(),
        mechanism: setup.model.mechanism().name().into(),
        configuration: configuration.used_signs().to_vec(),
        variables: setup
            .problem
            .free()
            .iter()
            .map(|&i| crate::model::VARIABLE_NAMES[i].to_string())
            .collect(),
        lower: setup.problem.lower().to_vec(),
        upper: setup.problem.upper().to_vec(),
        incumbent: outcome
            .incumbent
            .as_ref()
            .map(|i| setup.problem.free_part(&i.design)),
        incumbent_value: outcome.incumbent.as_ref().map(|i| [i.value.lo, i.value.hi]),
        incumbent_f64: outcome.incumbent.as_ref().map(|i| i.f64_value),
        upper_bound: upper,
        lower_bound: outcome.lower_bound,
        gap,
        target,
        certified,
        boxes: outcome.boxes,
        leaves: outcome.leaves,
        seconds: start.elapsed().as_secs_f64(),
        samples,
        floor_tolerance: (minimax && floor.is_some()).then_some(FLOOR_TOLERANCE),
        tree: outcome.tree,
    }
}

/// `--check FILE` (module docs).
pub fn check(path: &Path) -> Result<(), String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let file: CertificateFile =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    if file.format != FORMAT {
        return Err(format!(
            "{}: format {:?}, expected {FORMAT}",
            path.display(),
            file.format
        ));
    }
    let hash = content_sha256(&file.manifest_source).ok_or("the embedded manifest is not TOML")?;
    if hash != file.manifest_sha256 {
        return Err("the embedded manifest does not match its hash".into());
    }
    let manifest = manifest::parse(Path::new(&file.manifest), &file.manifest_source)
        .map_err(|e| e.to_string())?;
    let minimax = minimax_of(&file.objective)?;
    let all = problems(&manifest, None, minimax)?;
    for p in &file.problems {
        let name = format!("{} {:?}", p.mechanism, p.configuration);
        let (_, _, setup) = all
            .iter()
            .find(|(i, c, _)| *i == p.sweep_point && c.used_signs() == p.configuration.as_slice())
            .ok_or_else(|| format!("{name}: no such problem in the manifest"))?;
        if setup.problem.lower() != p.lower.as_slice()
            || setup.problem.upper() != p.upper.as_slice()
        {
            return Err(format!("{name}: the bounds differ from the manifest's"));
        }
        let samples = p.samples.clone().unwrap_or_default();
        let leaves = leaves_of(&p.tree, &setup.root).map_err(|e| format!("{name}: {e}"))?;
        for (k, (x, mark)) in leaves.iter().enumerate() {
            let bound = if minimax {
                Minimax::lower(setup, &samples, x)
            } else {
                Bound::Lower(LeastSquares::lower(setup, x))
            };
            let ok = match (mark, bound) {
                (_, Bound::Infeasible) => true,
                ('.', Bound::Lower(l)) => l >= p.lower_bound,
                _ => false,
            };
            if !ok {
                return Err(format!(
                    "{name}: leaf {k} ({mark}) fails: {bound:?} against the claimed lower bound {:e}",
                    p.lower_bound
                ));
            }
        }
        if let Some(z) = &p.incumbent {
            let design = setup.problem.design(z);
            let value = if minimax {
                Minimax::incumbent_at(setup, &design)
                    .ok_or_else(|| format!("{name}: the incumbent's feasibility fails"))?
                    .0
                    .value
            } else {
                LeastSquares::incumbent_at(setup, &design).value
            };
            if value.hi > p.upper_bound {
                return Err(format!(
                    "{name}: the incumbent's enclosure {value} exceeds the claimed upper bound {:e}",
                    p.upper_bound
                ));
            }
        }
        if p.certified {
            let gap = p.upper_bound - p.lower_bound;
            let target = if minimax {
                p.target
            } else {
                p.target * p.upper_bound
            };
            if gap > target {
                return Err(format!("{name}: gap {gap:e} over the target"));
            }
        }
        println!(
            "{name}: {} leaves re-proved; {:.10e} <= min <= {:.10e}{}",
            leaves.len(),
            p.lower_bound,
            p.upper_bound,
            if p.certified {
                ", certified"
            } else {
                ", gap open"
            }
        );
    }
    Ok(())
}
