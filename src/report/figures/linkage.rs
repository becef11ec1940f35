//! The paper's Fig. 5: the chosen linkage drawn in three poses, with the wheels' headings, on
//! equal axes, as its mechanism's [`Drawing`](crate::model::mechanism::Drawing) says: for the
//! six-bar (docs/model.md) the steering arms `A1C1` and `A2C2`, the tie rods `C1D1` and `D2C2`,
//! the bellcrank `B D1 D2` filled. The linkage is the one its objective builds (under
//! `alignment = "toe"` with its adjustable tie rod re-set, docs/model.md#alignment). With left
//! turns alone the poses are the paper's, left-wheel angles 0, `delta_i,max / 2` and
//! `delta_i,max`; with both turns they are full lock to the right (the right wheel at its
//! largest inner angle of the sweep), straight ahead and full lock to the left.

use plotters::prelude::*;

use super::style::{self, Corner, Look};
use super::{Chosen, design_label, extent, linear_range};
use crate::model::kinematics::Node;
use crate::model::{Objective, Sweep, Turns};

/// Printed height of Fig. 5.
const HEIGHT: u32 = 640;

/// Printed height of the legend strip under the drawing.
const LEGEND_STRIP: f64 = 96.0;

/// One pose of the linkage.
struct Drawn {
    label: String,
    look: Look,
    /// The filled ternary link's corners.
    fill: Vec<(f64, f64)>,
    /// The polyline along the links.
    path: Vec<(f64, f64)>,
    /// The moving joints.
    markers: Vec<(f64, f64)>,
    left_wheel: [(f64, f64); 2],
    right_wheel: [(f64, f64); 2],
}

/// Fig. 5 of the chosen run, whose `sweep` under `objective` gives the right turn's full lock.
pub fn figure(chosen: &Chosen<'_>, objective: &Objective, sweep: &Sweep) -> Result<String, String> {
    let vehicle = *objective.vehicle();
    let linkage = objective.linkage(&chosen.run.design());
    let drawing = linkage.mechanism.drawing();
    let a1 = (0.0, 0.0);
    let a2 = (vehicle.right_kingpin().x, vehicle.right_kingpin().y);
    let wheel = 0.3 * vehicle.track;
    let max_inner = vehicle.max_inner_deg;
    let wheel_at = |centre: (f64, f64), angle_deg: f64| {
        let (s, c) = angle_deg.to_radians().sin_cos();
        let h = 0.5 * wheel;
        [
            (centre.0 + h * s, centre.1 - h * c),
            (centre.0 - h * s, centre.1 + h * c),
        ]
    };
    let sig = |v: f64| super::super::format::sig(v, 3);
    // Left-wheel angles of the poses drawn (module docs).
    let angles: Vec<f64> = match objective.settings().turns {
        Turns::Left => vec![0.0, 0.5 * max_inner, max_inner],
        Turns::Both => {
            let right_lock = sweep.right.last().map_or(-max_inner, |p| p.left_deg);
            vec![right_lock, 0.0, max_inner]
        }
    };
    let poses: Vec<Drawn> = angles
        .iter()
        .enumerate()
        .map(|(k, &inner)| {
            let (s, c) = f64::to_radians(inner).sin_cos();
            let pose = linkage.pose(s, c);
            let outer = linkage.outer_deg(&pose);
            let at = |nodes: &[Node]| -> Vec<(f64, f64)> {
                nodes
                    .iter()
                    .map(|&n| {
                        let v = pose.node(&linkage, n);
                        (v.x, v.y)
                    })
                    .collect()
            };
            Drawn {
                label: format!("δi = {}°, δo = {}°", sig(inner), sig(outer)),
                look: style::look(k),
                fill: at(drawing.fill),
                path: at(drawing.path),
                markers: at(drawing.markers),
                left_wheel: wheel_at(a1, inner),
                right_wheel: wheel_at(a2, outer),
            }
        })
        .collect();
    let fixed: Vec<(&str, (f64, f64))> = drawing
        .fixed
        .iter()
        .map(|&(name, node)| {
            let v = linkage.pose(0.0, 1.0).node(&linkage, node);
            (name, (v.x, v.y))
        })
        .collect();
    let mut xs: Vec<f64> = fixed.iter().map(|(_, p)| p.0).collect();
    let mut ys: Vec<f64> = fixed.iter().map(|(_, p)| p.1).collect();
    for d in &poses {
        for p in d.markers.iter().chain(&d.left_wheel).chain(&d.right_wheel) {
            if p.0.is_finite() && p.1.is_finite() {
                xs.push(p.0);
                ys.push(p.1);
            }
        }
    }
    let ((x_lo, x_hi), (y_lo, y_hi)) = (extent(xs), extent(ys));
    let (x_lo, x_hi) = linear_range(x_lo, x_hi);
    let (y_lo, y_hi) = linear_range(y_lo, y_hi);
    let title = match objective.settings().turns {
        Turns::Left => "Fig. 5: the linkage at three steering angles",
        Turns::Both => "Fig. 5: the linkage at full lock right, straight ahead and full lock left",
    };
    let subtitle = design_label(chosen);
    // Equal aspect ratio: measure the plotting area once, then widen the shorter data range.
    let (pw, ph) = {
        let mut scratch = String::new();
        let root = style::page(&mut scratch, HEIGHT, title, &subtitle)?;
        let (drawing, _) = split(&root);
        let chart = chart(&drawing, (x_lo, x_hi), (y_lo, y_hi))?;
        chart.plotting_area().dim_in_pixel()
    };
    let scale = ((x_hi - x_lo) / pw as f64).max((y_hi - y_lo) / ph as f64);
    let (xc, yc) = (0.5 * (x_lo + x_hi), 0.5 * (y_lo + y_hi));
    let xr = (xc - 0.5 * scale * pw as f64, xc + 0.5 * scale * pw as f64);
    let yr = (yc - 0.5 * scale * ph as f64, yc + 0.5 * scale * ph as f64);
    let mut svg = String::new();
    {
        let root = style::page(&mut svg, HEIGHT, title, &subtitle)?;
        let (drawing, strip) = split(&root);
        let mut chart = chart(&drawing, xr, yr)?;
        style::mesh(
            &mut chart,
            "x (cm), left kingpin A1 at the origin",
            "y (cm), forward",
            &style::tick,
            &style::tick,
        )?;
        let grey = RGBColor(120, 120, 120);
        chart
            .draw_series(LineSeries::new(
                [a1, a2],
                grey.stroke_width(style::upx(1.2)),
            ))
            .map_err(style::fail)?;
        let mut entries = Vec::new();
        for d in &poses {
            let c = d.look.colour;
            if !d.fill.is_empty() {
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        d.fill.clone(),
                        c.mix(0.12).filled(),
                    )))
                    .map_err(style::fail)?;
            }
            for w in [d.left_wheel, d.right_wheel] {
                chart
                    .draw_series(LineSeries::new(w, c.mix(0.6).stroke_width(style::upx(6.0))))
                    .map_err(style::fail)?;
            }
            let bars = d.path.clone();
            let stroke = c.stroke_width(style::upx(style::LINE));
            match d.look.dash {
                None => chart
                    .draw_series(LineSeries::new(bars, stroke))
                    .map(|_| ())
                    .map_err(style::fail)?,
                Some((dash, gap)) => chart
                    .draw_series(DashedLineSeries::new(
                        bars,
                        style::upx(dash),
                        style::upx(gap),
                        stroke,
                    ))
                    .map(|_| ())
                    .map_err(style::fail)?,
            }
            style::markers(&mut chart, &d.markers, &d.look)?;
            entries.push((d.label.clone(), d.look));
        }
        chart
            .draw_series(fixed.iter().map(|&(_, p)| {
                EmptyElement::at(p)
                    + Rectangle::new(
                        [
                            (-style::px(5.0), -style::px(5.0)),
                            (style::px(5.0), style::px(5.0)),
                        ],
                        BLACK.filled(),
                    )
            }))
            .map_err(style::fail)?;
        chart
            .draw_series(fixed.iter().map(|&(name, p)| {
                EmptyElement::at(p)
                    + Text::new(
                        name,
                        (style::px(8.0), style::px(6.0)),
                        style::font(style::TICK).into_font(),
                    )
            }))
            .map_err(style::fail)?;
        style::legend_in(&strip, &entries, Corner::UpperLeft)?;
        root.present().map_err(style::fail)?;
    }
    Ok(style::finish(svg, HEIGHT))
}

/// The drawing and the legend strip under it.
fn split<'b>(root: &style::Area<'b>) -> (style::Area<'b>, style::Area<'b>) {
    let (_, h) = root.dim_in_pixel();
    root.split_vertically(h as i32 - style::px(LEGEND_STRIP))
}

/// The chart of [`figure`] (the same layout both passes).
fn chart<'a, 'b>(
    area: &'a style::Area<'b>,
    xr: (f64, f64),
    yr: (f64, f64),
) -> Result<
    style::Chart<
        'a,
        'b,
        plotters::coord::types::RangedCoordf64,
        plotters::coord::types::RangedCoordf64,
    >,
    String,
> {
    ChartBuilder::on(area)
        .margin_right(style::px(16.0))
        .margin_top(style::px(8.0))
        .x_label_area_size(style::px(58.0))
        .y_label_area_size(style::px(72.0))
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
        .map_err(style::fail)
}
