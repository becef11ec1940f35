//! The design sheet of `steerbench design` (`design.md`), read from a results folder's CSV like
//! the rest of the report: per mechanism the best `ok` design over every configuration and seed
//! (least max structural error over both turns, `max_err_deg`, the worse of `max_err_left_deg`
//! and `max_err_right_deg`), its dimensions in the designer's unit, its errors, transmission angle,
//! tolerance columns where analysed and bounds it sits on, and a recommendation with the numbers
//! behind it.

use std::fmt::Write as _;
use std::path::Path;

use super::figures::{self, Chosen};
use super::{Results, is_ok};
use crate::experiment::records::RunRecord;
use crate::model::{Mechanism, VARIABLE_NAMES};

/// `design.md` for the folder `results` (the run folder) under `out`, lengths in `unit` (`cm`
/// per unit `cm_per_unit`); `figures` the report's figure files, relative to `out`.
pub fn write(
    results: &Results,
    out: &Path,
    (unit, cm_per_unit): (&str, f64),
    figures: &[String],
) -> std::io::Result<std::path::PathBuf> {
    let m = &results.manifest;
    let mut best: Vec<(Mechanism, &RunRecord, usize, usize)> = Vec::new();
    for mechanism in m.mechanisms() {
        let runs: Vec<&RunRecord> = results
            .runs
            .iter()
            .filter(|r| r.mechanism == mechanism)
            .collect();
        let ok: Vec<&RunRecord> = runs.iter().copied().filter(|r| is_ok(r)).collect();
        if let Some(run) = ok
            .iter()
            .copied()
            .min_by(|a, b| a.max_err_deg.total_cmp(&b.max_err_deg))
        {
            best.push((mechanism, run, ok.len(), runs.len()));
        }
    }
    best.sort_by(|a, b| a.1.max_err_deg.total_cmp(&b.1.max_err_deg));
    let length = |cm: f64| format!("{:.4} {unit}", cm / cm_per_unit);
    let mut text = String::new();
    let v = &m.vehicle;
    let _ = writeln!(text, "# Steering linkage design\n");
    let _ = writeln!(
        text,
        "Vehicle: wheelbase {}, track {}, largest inner angle {} deg. Objective: both turns, \
         alignment `{}`{}. {} seeds per configuration, {} evaluations each, every configuration \
         of each mechanism (`manifest.toml` beside this file; `steerbench run manifest.toml` \
         reproduces every design, bit for bit).\n",
        length(v.wheelbase),
        length(v.track),
        v.max_inner_deg,
        m.objective.alignment.as_str(),
        m.objective
            .min_transmission_deg
            .map_or(String::new(), |f| format!(
                ", transmission angle at least {f} deg"
            )),
        m.replicates,
        m.budget
    );
    let _ = writeln!(text, "## Recommendation\n");
    match best.first() {
        None => {
            let _ = writeln!(
                text,
                "No mechanism has an `ok` design: every run is flipped, unassembled, unaligned or \
                 below the floor (see `runs/summary.md`). Relax the floor, or give wider \
                 `[bounds]` in `manifest.toml` and run it.\n"
            );
        }
        Some((mechanism, run, _, _)) => {
            let _ = write!(
                text,
                "**{}**: the least structural error, {:.4} deg over both turns (left {:.4}, right \
                 {:.4}), least transmission angle {:.1} deg",
                mechanism,
                run.max_err_deg,
                run.left_err_deg(),
                run.max_err_right_deg,
                run.min_transmission_deg.min(run.min_transmission_right_deg)
            );
            let others: Vec<String> = best[1..]
                .iter()
                .map(|(m, r, _, _)| format!("{m} {:.4} deg", r.max_err_deg))
                .collect();
            if others.is_empty() {
                let _ = writeln!(text, ".\n");
            } else {
                let _ = writeln!(text, "; then {}.\n", others.join(", "));
            }
        }
    }
    for (mechanism, run, ok, runs) in &best {
        let _ = writeln!(text, "## {mechanism}\n");
        let _ = writeln!(
            text,
            "Best of {ok} ok runs of {runs}: configuration ({}), replicate {} (seed {}), \
             solver `{}`.\n",
            run.configuration().map_or("?".into(), |c| c.to_string()),
            run.replicate,
            run.seed,
            run.solver
        );
        let _ = writeln!(text, "| dimension | value |\n| --- | --: |");
        let x = run.design();
        for &i in mechanism.variables() {
            let name = VARIABLE_NAMES[i];
            let value = if name == "beta" {
                format!("{:.4} deg", x[i])
            } else {
                length(x[i])
            };
            let _ = writeln!(text, "| `{name}` | {value} |");
        }
        if let Some(rod) = run.aligned_tie_rod {
            let _ = writeln!(text, "| adjustable tie rod, as aligned | {} |", length(rod));
        }
        let _ = writeln!(
            text,
            "\n| measure | left turns | right turns |\n| --- | --: | --: |\n\
             | max structural error (deg) | {:.4} | {:.4} |\n\
             | RMS structural error (deg) | {:.4} | {:.4} |\n\
             | least transmission angle (deg) | {:.1} | {:.1} |\n",
            run.left_err_deg(),
            run.max_err_right_deg,
            run.rms_err_deg,
            run.rms_err_right_deg,
            run.min_transmission_deg,
            run.min_transmission_right_deg
        );
        if let Some(table) = tolerance_table(results, run) {
            text.push_str(&table);
        }
        if !run.on_bounds.is_empty() {
            let _ = writeln!(
                text,
                "Warning: `{}` on a bound of the search box; the box may cut the design short: \
                 widen `[bounds]` in `manifest.toml` and run it.\n",
                run.on_bounds.replace(';', "`, `")
            );
        }
        for (file, what) in mechanism_figures(results, out, *mechanism, run)? {
            let _ = writeln!(text, "![{what}]({file})\n");
        }
    }
    if !figures.is_empty() {
        let _ = writeln!(text, "## Figures\n");
        for figure in figures {
            let _ = writeln!(text, "![{figure}]({figure})\n");
        }
    }
    let path = out.join("design.md");
    crate::experiment::atomic::write(&path, text.as_bytes())?;
    Ok(path)
}

/// How the design holds when built (docs/tolerance.md), from its run's `tol_` columns: the
/// structural error as designed and aligned, the worst case found over the box, the first-order
/// bound, the Monte Carlo median and 95th percentile and the share of built linkages that stay
/// `ok`, and the dimensions it is most sensitive to; `None` when the run was not analysed.
fn tolerance_table(results: &Results, run: &RunRecord) -> Option<String> {
    let worst = run.tol_worst_err_deg?;
    let box_words = results.manifest.tolerance.map_or(String::new(), |t| {
        format!(" (each built length within {} cm, each arm angle within {} deg, the adjustable tie rod re-set)", t.length, t.angle)
    });
    let cell = |v: Option<f64>| v.map_or("–".to_string(), |v| format!("{v:.4}"));
    let mut text = format!(
        "Built within the tolerance box{box_words}:\n\n\
         | as built | max structural error (deg) |\n| --- | --: |\n\
         | nominal, aligned | {} |\n| worst case found | {worst:.4} |\n\
         | first-order bound | {} |\n| median (Monte Carlo) | {} |\n\
         | 95th percentile | {} |\n",
        cell(run.tol_nominal_err_deg),
        cell(run.tol_bound_err_deg),
        cell(run.tol_p50_err_deg),
        cell(run.tol_p95_err_deg),
    );
    if let Some(ok) = run.tol_ok_fraction {
        text.push_str(&format!(
            "| built linkages that stay ok | {:.1} % |\n",
            100.0 * ok
        ));
    }
    let mut sensitivities = sensitivities(run);
    sensitivities.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
    if !sensitivities.is_empty() {
        let top: Vec<String> = sensitivities
            .iter()
            .take(3)
            .map(|(name, v)| {
                let unit = if name.starts_with("beta") {
                    "deg"
                } else {
                    "cm"
                };
                format!("`{name}` {v:.3} deg/{unit}")
            })
            .collect();
        text.push_str(&format!("\nMost sensitive to: {}.\n", top.join(", ")));
    }
    text.push('\n');
    Some(text)
}

/// A run's `sensitivity_<dimension>` columns that hold a value, by dimension name.
fn sensitivities(run: &RunRecord) -> Vec<(&'static str, f64)> {
    [
        ("a_L", run.sensitivity_a_L),
        ("a_R", run.sensitivity_a_R),
        ("b", run.sensitivity_b),
        ("b_L", run.sensitivity_b_L),
        ("b_R", run.sensitivity_b_R),
        ("c_L", run.sensitivity_c_L),
        ("c_R", run.sensitivity_c_R),
        ("d", run.sensitivity_d),
        ("B_x", run.sensitivity_B_x),
        ("B_y", run.sensitivity_B_y),
        ("r", run.sensitivity_r),
        ("h", run.sensitivity_h),
        ("beta_L", run.sensitivity_beta_L),
        ("beta_R", run.sensitivity_beta_R),
    ]
    .into_iter()
    .filter_map(|(name, v)| v.map(|v| (name, v)))
    .collect()
}

/// The drawing (full lock right, straight ahead, full lock left) and the structural error and
/// wheel-angle curves of both turns of a mechanism's best design, written to `out` as
/// `{mechanism}-linkage.svg`, `-error.svg` and `-delta.svg`: their file names and captions.
fn mechanism_figures(
    results: &Results,
    out: &Path,
    mechanism: Mechanism,
    run: &RunRecord,
) -> std::io::Result<Vec<(String, &'static str)>> {
    let Some(configuration) = run.configuration() else {
        return Ok(Vec::new());
    };
    let sweep = results
        .manifest
        .sweep
        .names()
        .into_iter()
        .zip(results.point_of(run))
        .map(|(name, value)| (name, value.to_string()))
        .collect();
    let chosen = Chosen {
        configuration,
        run,
        sweep,
        why: format!("the best {mechanism} design"),
    };
    let [error, delta, linkage] =
        figures::chosen_figures(results, &chosen).map_err(std::io::Error::other)?;
    let mut files = Vec::new();
    for (svg, suffix, what) in [
        (
            linkage,
            "linkage",
            "the linkage at full lock right, straight ahead and full lock left",
        ),
        (error, "error", "structural error over both turns"),
        (
            delta,
            "delta",
            "outer wheel angle against Ackermann's, both turns",
        ),
    ] {
        let file = format!("{mechanism}-{suffix}.svg");
        crate::experiment::atomic::write(&out.join(&file), svg.as_bytes())?;
        files.push((file, what));
    }
    Ok(files)
}
