//! `steerbench evaluate`: one design of a mechanism on the manifest's (or the paper's) vehicle
//! and objective, every metric of its dense left and right sweeps (docs/metrics.md), and with
//! `--tolerance` how it holds when built over a tolerance box (docs/tolerance.md).

use std::path::PathBuf;

use super::{Failure, emit};
use crate::experiment::manifest;
use crate::model::design::parse_values;
use crate::model::tolerance;
use crate::model::{
    Alignment, Configuration, Mechanism, Objective, ObjectiveSettings, Vehicle, metrics,
};

pub(super) fn evaluate(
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
