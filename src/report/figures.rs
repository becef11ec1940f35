//! SVG figures (plotters' SVG backend, which writes text as `<text>` and needs no font files):
//! convergence and runtime ECDF per configuration, and the paper's Figs. 5–7 for the best design.
//!
//! Every figure is built in memory and returned as a string, so the caller writes it and the
//! bytes depend only on the results folder.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::stats;
use super::tables::configuration_label;
use super::{Group, Results, attempt, configuration_slug, design_of};
use crate::experiment::records::RunRecord;
use crate::model::{Configuration, Linkage, Sweep, metrics};

/// Okabe–Ito colours (colour-blind safe), one per solver in manifest order.
const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
    RGBColor(240, 228, 66),
];

/// Points of the common log grid of evaluations on which convergence curves are interpolated.
const GRID_POINTS: usize = 64;

/// Figure size in pixels.
const SIZE: (u32, u32) = (860, 560);

const FONT: &str = "sans-serif";

fn colour(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

fn fail<E: std::fmt::Display>(error: E) -> String {
    format!("figure: {error}")
}

/// Every figure of the report as `(file name, SVG text)`, in a fixed order: convergence and ECDF
/// per configuration, then `error.svg`, `delta.svg` and `linkage.svg` for the best design.
pub fn all(results: &Results) -> Result<Vec<(String, String)>, String> {
    let mut out = Vec::new();
    let solvers = results.solvers();
    let index = |name: &str| solvers.iter().position(|s| s == name).unwrap_or(0);
    for c in results.grouped() {
        let slug = configuration_slug(c.configuration);
        out.push((
            format!("convergence-{slug}.svg"),
            convergence(c.configuration, &c.groups, &index)?,
        ));
        out.push((
            format!("ecdf-{slug}.svg"),
            ecdf(results, c.configuration, &c.groups, &index)?,
        ));
    }
    if let Some((configuration, run)) = results.best_overall() {
        // Figs. 6 and 7 read the same sweep of the same design: sweep it once.
        let sweep = metrics::sweep(
            &results.objective(configuration),
            &design_of(run),
            results.manifest.objective.sweep_points,
        );
        out.push((
            "error.svg".into(),
            error_figure(results, configuration, run, &sweep)?,
        ));
        out.push((
            "delta.svg".into(),
            delta_figure(results, configuration, run, &sweep)?,
        ));
        out.push((
            "linkage.svg".into(),
            linkage_figure(results, configuration, run)?,
        ));
    }
    Ok(out)
}

/// A log range that holds `lo..hi` (positive), widened when empty or degenerate.
fn log_range(lo: f64, hi: f64, floor: f64) -> (f64, f64) {
    let lo = if lo.is_finite() && lo > 0.0 {
        lo.max(floor)
    } else {
        floor
    };
    let hi = if hi.is_finite() && hi > lo { hi } else { lo };
    if hi / lo < 1.5 {
        (lo / 2.0, hi * 2.0)
    } else {
        (lo, hi)
    }
}

/// A linear range that holds `lo..hi`, padded by 5 %, widened when degenerate.
fn linear_range(lo: f64, hi: f64) -> (f64, f64) {
    let (lo, hi) = if lo.is_finite() && hi.is_finite() && lo <= hi {
        (lo, hi)
    } else {
        (0.0, 1.0)
    };
    let span = hi - lo;
    if span < 1e-12 {
        let pad = lo.abs().max(1.0) * 0.1;
        return (lo - pad, hi + pad);
    }
    (lo - 0.05 * span, hi + 0.05 * span)
}

/// `n` log-spaced points from `lo` to `hi` inclusive (just `lo` when `hi <= lo`).
fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if hi <= lo || n < 2 {
        return vec![lo];
    }
    let (a, b) = (lo.ln(), hi.ln());
    (0..n)
        .map(|k| (a + (b - a) * k as f64 / (n - 1) as f64).exp())
        .collect()
}

/// The best-so-far objective of a run as a step function: `(evaluations, best)` at each trace
/// row (a run without trace rows is one step at its end).
fn steps(run: &RunRecord, trace: &[crate::experiment::records::TraceRecord]) -> Vec<(f64, f64)> {
    let mut best = f64::INFINITY;
    let mut out: Vec<(f64, f64)> = trace
        .iter()
        .map(|t| {
            best = best.min(t.objective);
            ((t.evaluations.max(1)) as f64, best)
        })
        .collect();
    if out.is_empty() {
        out.push((run.evaluations.max(1) as f64, run.objective));
    }
    out
}

/// The value of a step function at `e`: the last step at or before `e` (the first step before it).
fn step_value(steps: &[(f64, f64)], e: f64) -> f64 {
    steps
        .iter()
        .take_while(|(x, _)| *x <= e)
        .last()
        .unwrap_or(&steps[0])
        .1
}

/// Median and IQR band of the best-so-far objective against evaluations, log-log, one line per
/// solver. Each run's best so far is a step function of its trace rows, read on a common log grid
/// from the latest first row of the solver's runs (so every run is defined) to its largest budget;
/// a run that stopped early keeps its final best.
fn convergence(
    configuration: Configuration,
    groups: &[Group],
    index: &dyn Fn(&str) -> usize,
) -> Result<String, String> {
    struct Curve {
        solver: String,
        colour: RGBColor,
        points: Vec<(f64, f64, f64, f64)>,
    }
    const FLOOR: f64 = 1e-300;
    let curves: Vec<Curve> = groups
        .iter()
        .map(|g| {
            let runs: Vec<Vec<(f64, f64)>> = g
                .runs
                .iter()
                .zip(&g.traces)
                .map(|(r, t)| steps(r, t))
                .collect();
            let start = runs.iter().map(|s| s[0].0).fold(1.0, f64::max);
            let end = g
                .runs
                .iter()
                .map(|r| r.evaluations as f64)
                .fold(start, f64::max);
            let points = log_grid(start, end, GRID_POINTS)
                .into_iter()
                .map(|e| {
                    let values: Vec<f64> =
                        runs.iter().map(|s| step_value(s, e).max(FLOOR)).collect();
                    let s = stats::Summary::of(&values);
                    (e, s.q1, s.median, s.q3)
                })
                .collect();
            Curve {
                solver: g.solver.clone(),
                colour: colour(index(&g.solver)),
                points,
            }
        })
        .collect();
    let all = curves.iter().flat_map(|c| c.points.iter());
    let (x_lo, x_hi) = all.clone().fold((f64::INFINITY, 0.0f64), |(lo, hi), p| {
        (lo.min(p.0), hi.max(p.0))
    });
    let (y_lo, y_hi) = all.fold((f64::INFINITY, 0.0f64), |(lo, hi), p| {
        (lo.min(p.1), hi.max(p.3))
    });
    let (x_lo, x_hi) = log_range(x_lo.min(1.0), x_hi, 1.0);
    let (y_lo, y_hi) = log_range(y_lo / 1.5, y_hi * 1.5, FLOOR);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(fail)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!(
                    "Convergence, t = {}: median and IQR of the best-so-far objective",
                    configuration_label(configuration)
                ),
                (FONT, 20),
            )
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(80)
            .build_cartesian_2d((x_lo..x_hi).log_scale(), (y_lo..y_hi).log_scale())
            .map_err(fail)?;
        chart
            .configure_mesh()
            .x_desc("objective evaluations")
            .y_desc("best-so-far objective F")
            .y_label_formatter(&|v| format!("{v:.0e}"))
            .x_label_formatter(&|v| format!("{v:.0e}"))
            .label_style((FONT, 14))
            .draw()
            .map_err(fail)?;
        for curve in &curves {
            let c = curve.colour;
            let mut band: Vec<(f64, f64)> = curve.points.iter().map(|p| (p.0, p.3)).collect();
            band.extend(curve.points.iter().rev().map(|p| (p.0, p.1)));
            chart
                .draw_series(std::iter::once(Polygon::new(band, c.mix(0.18).filled())))
                .map_err(fail)?;
            chart
                .draw_series(LineSeries::new(
                    curve.points.iter().map(|p| (p.0, p.2)),
                    c.stroke_width(2),
                ))
                .map_err(fail)?
                .label(curve.solver.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
            if curve.points.len() == 1 {
                chart
                    .draw_series(
                        curve
                            .points
                            .iter()
                            .map(|p| Circle::new((p.0, p.2), 4, c.filled())),
                    )
                    .map_err(fail)?;
            }
        }
        legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        root.present().map_err(fail)?;
    }
    Ok(svg)
}

/// Draws the legend box.
fn legend<'a, 'b: 'a, X, Y>(
    chart: &mut ChartContext<'a, SVGBackend<'b>, Cartesian2d<X, Y>>,
    position: SeriesLabelPosition,
) -> Result<(), String>
where
    X: Ranged,
    Y: Ranged,
{
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.5))
        .label_font((FONT, 14))
        .draw()
        .map_err(fail)
}

/// COCO-style runtime ECDF: for each solver, the fraction of (run, error target) pairs whose
/// target was reached within a number of evaluations, log x. Targets: those of the report.
fn ecdf(
    results: &Results,
    configuration: Configuration,
    groups: &[Group],
    index: &dyn Fn(&str) -> usize,
) -> Result<String, String> {
    let targets = results.targets();
    let x_max = groups
        .iter()
        .flat_map(|g| g.runs.iter().map(|r| r.evaluations))
        .max()
        .unwrap_or(1)
        .max(10) as f64;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(fail)?;
        let labels: Vec<String> = targets.iter().map(|(l, _)| l.clone()).collect();
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!(
                    "Runtime ECDF, t = {}: targets {}",
                    configuration_label(configuration),
                    labels.join(", ")
                ),
                (FONT, 20),
            )
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(70)
            .build_cartesian_2d((1.0..x_max * 1.2).log_scale(), 0.0..1.02)
            .map_err(fail)?;
        chart
            .configure_mesh()
            .x_desc("objective evaluations")
            .y_desc("fraction of (run, target) pairs reached")
            .x_label_formatter(&|v| format!("{v:.0e}"))
            .label_style((FONT, 14))
            .draw()
            .map_err(fail)?;
        for g in groups {
            let mut hits: Vec<Option<u64>> = Vec::new();
            for (run, trace) in g.runs.iter().zip(&g.traces) {
                for (_, target) in &targets {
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
            let c = colour(index(&g.solver));
            debug_assert!((stats::ecdf_at(&hits, x_max) - end).abs() < 1e-12);
            chart
                .draw_series(LineSeries::new(points, c.stroke_width(2)))
                .map_err(fail)?
                .label(g.solver.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
        }
        legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
        root.present().map_err(fail)?;
    }
    Ok(svg)
}

/// Title suffix naming the design.
fn design_label(configuration: Configuration, run: &RunRecord) -> String {
    format!(
        "{}, replicate {}, t = {}",
        run.solver,
        run.replicate,
        configuration_label(configuration)
    )
}

/// A labelled, coloured curve of `(x, y)` points.
type Curve = (String, RGBColor, Vec<(f64, f64)>);

/// A line plot of several curves against the inner wheel angle.
fn angle_plot(
    title: &str,
    y_desc: &str,
    max_inner: f64,
    curves: &[Curve],
    zero_line: bool,
) -> Result<String, String> {
    let ys = curves.iter().flat_map(|c| c.2.iter().map(|p| p.1));
    let (lo, hi) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), y| {
        (lo.min(y), hi.max(y))
    });
    let (lo, hi) = if zero_line {
        (lo.min(0.0), hi.max(0.0))
    } else {
        (lo, hi)
    };
    let (y_lo, y_hi) = linear_range(lo, hi);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(fail)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, (FONT, 18))
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..max_inner.max(1e-9), y_lo..y_hi)
            .map_err(fail)?;
        chart
            .configure_mesh()
            .x_desc("inner wheel angle δi (deg)")
            .y_desc(y_desc)
            .label_style((FONT, 14))
            .draw()
            .map_err(fail)?;
        if zero_line {
            chart
                .draw_series(LineSeries::new(
                    [(0.0, 0.0), (max_inner, 0.0)],
                    BLACK.mix(0.4).stroke_width(1),
                ))
                .map_err(fail)?;
        }
        for (label, c, points) in curves {
            let c = *c;
            chart
                .draw_series(LineSeries::new(points.iter().copied(), c.stroke_width(2)))
                .map_err(fail)?
                .label(label.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
        }
        legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
        root.present().map_err(fail)?;
    }
    Ok(svg)
}

/// The paper's Fig. 7: structural error `eps = delta_oA - delta_o` (eq. 31) against the inner wheel
/// angle, left and right turns, for the best design of the best configuration.
fn error_figure(
    results: &Results,
    configuration: Configuration,
    run: &RunRecord,
    sweep: &Sweep,
) -> Result<String, String> {
    let curve = |points: &[crate::model::SweepPoint]| -> Vec<(f64, f64)> {
        points.iter().map(|p| (p.inner_deg, p.error_deg)).collect()
    };
    let right_label = if sweep.right_locks {
        "right turn (locks before full lock)"
    } else {
        "right turn"
    };
    angle_plot(
        &format!(
            "Structural error ε = δoA − δo (eq. 31): {}",
            design_label(configuration, run)
        ),
        "structural error ε (deg)",
        results.manifest.vehicle.max_inner_deg,
        &[
            ("left turn".into(), colour(0), curve(&sweep.left)),
            (right_label.into(), colour(1), curve(&sweep.right)),
        ],
        true,
    )
}

/// The paper's Fig. 6: `Delta delta = delta_i - delta_o` (eq. 28) of the design and
/// `Delta delta_A = delta_i - delta_oA` (eq. 29) of Ackermann, against the inner wheel angle.
fn delta_figure(
    results: &Results,
    configuration: Configuration,
    run: &RunRecord,
    sweep: &Sweep,
) -> Result<String, String> {
    let left_delta = sweep.left.iter().map(|p| (p.inner_deg, p.delta_deg()));
    let ackermann = sweep
        .left
        .iter()
        .map(|p| (p.inner_deg, p.delta_ackermann_deg()));
    let right_delta = sweep.right.iter().map(|p| (p.inner_deg, p.delta_deg()));
    angle_plot(
        &format!(
            "Δδ of the linkage vs Ackermann ΔδA (eqs. 28–29): {}",
            design_label(configuration, run)
        ),
        "Δδ = δi − δo (deg)",
        results.manifest.vehicle.max_inner_deg,
        &[
            (
                "ΔδA = δi − δoA (Ackermann)".into(),
                BLACK,
                ackermann.collect(),
            ),
            (
                "Δδ = δi − δo, left turn".into(),
                RGBColor(128, 128, 128),
                left_delta.collect(),
            ),
            ("Δδ, right turn".into(), colour(1), right_delta.collect()),
        ],
        true,
    )
}

/// The paper's Fig. 5: the linkage drawn at three left-wheel angles (0, half and full
/// `delta_i,max`), with the wheels' headings, on equal axes.
fn linkage_figure(
    results: &Results,
    configuration: Configuration,
    run: &RunRecord,
) -> Result<String, String> {
    let vehicle = results.manifest.vehicle;
    let x = design_of(run);
    let linkage = Linkage::new(&vehicle, &x, configuration);
    let a1 = (0.0, 0.0);
    let a2 = (vehicle.right_kingpin().x, vehicle.right_kingpin().y);
    let b = (linkage.pivot.x, linkage.pivot.y);
    let wheel = 0.3 * vehicle.track;
    let max_inner = vehicle.max_inner_deg;
    struct Drawn {
        label: String,
        colour: RGBColor,
        c1: (f64, f64),
        d1: (f64, f64),
        d2: (f64, f64),
        c2: (f64, f64),
        left_wheel: [(f64, f64); 2],
        right_wheel: [(f64, f64); 2],
    }
    let wheel_at = |centre: (f64, f64), angle_deg: f64| {
        let (s, c) = angle_deg.to_radians().sin_cos();
        let h = 0.5 * wheel;
        [
            (centre.0 + h * s, centre.1 - h * c),
            (centre.0 - h * s, centre.1 + h * c),
        ]
    };
    let poses: Vec<Drawn> = [0.0, 0.5 * max_inner, max_inner]
        .iter()
        .enumerate()
        .map(|(k, &inner)| {
            let (s, c) = f64::to_radians(inner).sin_cos();
            let pose = linkage.pose(s, c);
            let outer = linkage.outer_deg(&pose);
            let p = |v: nalgebra::Vector2<f64>| (v.x, v.y);
            Drawn {
                label: format!(
                    "δi = {} deg, δo = {} deg",
                    super::tables::sig(inner, 3),
                    super::tables::sig(outer, 3)
                ),
                colour: colour(k),
                c1: p(pose.c1),
                d1: p(pose.d1),
                d2: p(pose.d2),
                c2: p(pose.c2),
                left_wheel: wheel_at(a1, inner),
                right_wheel: wheel_at(a2, outer),
            }
        })
        .collect();
    let mut xs = vec![a1.0, a2.0, b.0];
    let mut ys = vec![a1.1, a2.1, b.1];
    for d in &poses {
        for p in [d.c1, d.d1, d.d2, d.c2]
            .iter()
            .chain(&d.left_wheel)
            .chain(&d.right_wheel)
        {
            if p.0.is_finite() && p.1.is_finite() {
                xs.push(p.0);
                ys.push(p.1);
            }
        }
    }
    let bounds = |v: &[f64]| {
        v.iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
                (lo.min(x), hi.max(x))
            })
    };
    let (x_lo, x_hi) = linear_range(bounds(&xs).0, bounds(&xs).1);
    let (y_lo, y_hi) = linear_range(bounds(&ys).0, bounds(&ys).1);
    let title = format!(
        "Linkage at three steering angles: {}",
        design_label(configuration, run)
    );
    // Equal aspect ratio: measure the plotting area once, then widen the shorter data range.
    let build = |svg: &mut String, xr: (f64, f64), yr: (f64, f64)| -> Result<(u32, u32), String> {
        let root = SVGBackend::with_string(svg, SIZE).into_drawing_area();
        let chart = linkage_chart(&root, &title, xr, yr)?;
        Ok(chart.plotting_area().dim_in_pixel())
    };
    let (pw, ph) = build(&mut String::new(), (x_lo, x_hi), (y_lo, y_hi))?;
    let scale = ((x_hi - x_lo) / pw as f64).max((y_hi - y_lo) / ph as f64);
    let (xc, yc) = (0.5 * (x_lo + x_hi), 0.5 * (y_lo + y_hi));
    let xr = (xc - 0.5 * scale * pw as f64, xc + 0.5 * scale * pw as f64);
    let yr = (yc - 0.5 * scale * ph as f64, yc + 0.5 * scale * ph as f64);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(fail)?;
        let mut chart = linkage_chart(&root, &title, xr, yr)?;
        chart
            .configure_mesh()
            .x_desc("x (cm), left kingpin A1 at the origin")
            .y_desc("y (cm), forward")
            .label_style((FONT, 14))
            .draw()
            .map_err(fail)?;
        let grey = RGBColor(120, 120, 120);
        chart
            .draw_series(LineSeries::new([a1, a2], grey.stroke_width(1)))
            .map_err(fail)?;
        for d in &poses {
            let c = d.colour;
            chart
                .draw_series(std::iter::once(Polygon::new(
                    vec![b, d.d1, d.d2],
                    c.mix(0.15).filled(),
                )))
                .map_err(fail)?;
            chart
                .draw_series(LineSeries::new(
                    [a1, d.c1, d.d1, b, d.d2, d.c2, a2],
                    c.stroke_width(2),
                ))
                .map_err(fail)?
                .label(d.label.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
            chart
                .draw_series(LineSeries::new([d.d1, d.d2], c.stroke_width(2)))
                .map_err(fail)?;
            for w in [d.left_wheel, d.right_wheel] {
                chart
                    .draw_series(LineSeries::new(w, c.mix(0.7).stroke_width(5)))
                    .map_err(fail)?;
            }
            chart
                .draw_series(
                    [d.c1, d.d1, d.d2, d.c2]
                        .into_iter()
                        .map(|p| Circle::new(p, 3, c.filled())),
                )
                .map_err(fail)?;
        }
        chart
            .draw_series(
                [a1, a2, b].into_iter().map(|p| {
                    EmptyElement::at(p) + Rectangle::new([(-5, -5), (5, 5)], BLACK.filled())
                }),
            )
            .map_err(fail)?;
        chart
            .draw_series(
                [("A1", a1), ("A2", a2), ("B", b)]
                    .into_iter()
                    .map(|(name, p)| {
                        EmptyElement::at(p) + Text::new(name, (8, 6), (FONT, 14).into_font())
                    }),
            )
            .map_err(fail)?;
        legend(&mut chart, SeriesLabelPosition::LowerRight)?;
        root.present().map_err(fail)?;
    }
    Ok(svg)
}

/// The chart of [`linkage_figure`] (the same layout both passes).
fn linkage_chart<'a, 'b>(
    root: &'a DrawingArea<SVGBackend<'b>, Shift>,
    title: &str,
    xr: (f64, f64),
    yr: (f64, f64),
) -> Result<
    ChartContext<
        'a,
        SVGBackend<'b>,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    String,
> {
    ChartBuilder::on(root)
        .caption(title, (FONT, 18))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(60)
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
        .map_err(fail)
}
