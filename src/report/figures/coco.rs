//! COCO-style runtime ECDF per configuration (Hansen et al., "COCO: performance assessment",
//! 2021, §4): for each solver, the fraction of (run, target) pairs whose target was hit within a
//! number of evaluations, over [`TARGETS`] error targets log-spaced from [`EASIEST_TARGET_DEG`]
//! down to the best `ok` error of the configuration (so the hardest target is hit by some run).
//!
//! A run hits an error target when it ends `ok` with `max_err_deg <= target`, at the first trace
//! row whose incumbent's error is within the target ([`crate::report::attempt`]; the trace is
//! thinned, so a hit is resolved to the trace's log bins).

use plotters::prelude::*;

use super::style::{self, Corner};
use crate::model::{Configuration, Status};
use crate::report::{Group, Results, attempt, stats, tables::configuration_label};

/// Error targets per configuration.
pub const TARGETS: usize = 50;

/// The easiest target (degrees of max structural error).
pub const EASIEST_TARGET_DEG: f64 = 10.0;

/// Printed height.
const HEIGHT: u32 = 600;

/// The error targets of a configuration's groups: [`TARGETS`] log-spaced from
/// [`EASIEST_TARGET_DEG`] to the best `ok` error (empty without an `ok` run).
pub fn error_targets(groups: &[Group]) -> Vec<f64> {
    let best = groups
        .iter()
        .flat_map(|g| &g.runs)
        .filter(|r| r.status == Status::Ok && r.max_err_deg.is_finite())
        .map(|r| r.max_err_deg)
        .fold(f64::INFINITY, f64::min);
    if !best.is_finite() {
        return Vec::new();
    }
    let hardest = best.min(EASIEST_TARGET_DEG);
    let mut targets = super::log_grid(hardest, EASIEST_TARGET_DEG, TARGETS);
    targets.reverse();
    targets
}

/// The runtime ECDF of one configuration.
pub fn ecdf(
    _results: &Results,
    configuration: Configuration,
    groups: &[Group],
    index: &dyn Fn(&str) -> usize,
) -> Result<String, String> {
    let targets = error_targets(groups);
    let x_max = groups
        .iter()
        .flat_map(|g| g.runs.iter().map(|r| r.evaluations))
        .max()
        .unwrap_or(1)
        .max(10) as f64;
    let title = format!("Runtime ECDF, t = {}", configuration_label(configuration));
    let subtitle = match (targets.first(), targets.last()) {
        (Some(easy), Some(hard)) => format!(
            "{} error targets log-spaced from {}° to {}° (the best ok run here)",
            targets.len(),
            style::tick(easy),
            super::super::tables::sig(*hard, 3)
        ),
        _ => String::new(),
    };
    let mut svg = String::new();
    {
        let root = style::page(&mut svg, HEIGHT, &title, &subtitle)?;
        let mut chart = ChartBuilder::on(&root)
            .margin_right(style::px(20.0))
            .margin_top(style::px(6.0))
            .x_label_area_size(style::px(58.0))
            .y_label_area_size(style::px(84.0))
            .build_cartesian_2d((1.0..x_max * 1.2).log_scale(), 0.0..1.02)
            .map_err(style::fail)?;
        style::mesh(
            &mut chart,
            "objective evaluations",
            "fraction of (run, target) pairs hit",
            &style::tick,
            &style::tick,
        )?;
        if targets.is_empty() {
            let runs: Vec<_> = groups.iter().flat_map(|g| &g.runs).collect();
            style::note_centre(&chart, &super::convergence::no_ok_note(&runs))?;
        } else {
            let mut entries = Vec::new();
            for (k, g) in groups.iter().enumerate() {
                let mut hits: Vec<Option<u64>> = Vec::new();
                for (run, trace) in g.runs.iter().zip(&g.traces) {
                    for target in &targets {
                        hits.push(attempt(run, trace, *target).hit);
                    }
                }
                let total = hits.len().max(1) as f64;
                let mut times: Vec<f64> = hits.iter().flatten().map(|&h| h.max(1) as f64).collect();
                times.sort_by(f64::total_cmp);
                let mut points = vec![(1.0, 0.0)];
                for (k, t) in times.iter().enumerate() {
                    points.push((*t, k as f64 / total));
                    points.push((*t, (k + 1) as f64 / total));
                }
                let end = points.last().expect("never empty").1;
                points.push((x_max, end));
                debug_assert!((stats::ecdf_at(&hits, x_max) - end).abs() < 1e-12);
                let look = style::look(index(&g.solver));
                style::curve(&mut chart, &points, &look, k as f64 / groups.len() as f64)?;
                entries.push((g.solver.clone(), look));
            }
            style::legend(&chart, &entries, Corner::UpperLeft)?;
        }
        root.present().map_err(style::fail)?;
    }
    Ok(style::finish(svg, HEIGHT))
}
