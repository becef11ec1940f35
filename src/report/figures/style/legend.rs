//! Legends and notes drawn by hand (the module docs of [`super`]): a box of one row per line, a
//! line sample in its look and its label, sized for [`super::TEXT_WIDTH_EM`] em per character
//! (width `pad + sample + gap + widest label + pad`, height `pad + rows x row + pad / 2`), in a
//! corner of a plot or below it in as many columns as the page's width holds; and framed notes
//! in the centre or a corner of a plot.

use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::palette::{LINE, Look, marker_at};
use super::{
    Area, Chart, LABEL, TICK, WIDTH, fail, finish, font, mesh, page, panel, printed_size, px,
    text_width, tick, upx,
};

/// A legend box's padding, line-sample length, gap before the label, row height and inset from
/// its area's edge (printed px).
const LEGEND_PAD: f64 = 8.0;
const LEGEND_SAMPLE: f64 = 38.0;
const LEGEND_GAP: f64 = 8.0;
const LEGEND_ROW: f64 = TICK * 1.45;
const LEGEND_INSET: f64 = 10.0;

/// A corner of the plotting area for a legend or note.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Corner {
    /// Top left.
    UpperLeft,
    /// Top right.
    UpperRight,
    /// Bottom left.
    LowerLeft,
    /// Bottom right.
    LowerRight,
}

/// Draws a legend box in a corner of the chart's plotting area: one row per entry, a line sample
/// with dash and marker, then the label. The box is sized from [`text_width`], so the text stays
/// inside it.
pub fn legend<X, Y>(
    chart: &Chart<'_, '_, X, Y>,
    entries: &[(String, Look)],
    corner: Corner,
) -> Result<(), String>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    legend_in(&chart.plotting_area().strip_coord_spec(), entries, corner)
}

/// A figure of one panel with its legend below it (convergence, the COCO views, the sweeps, the
/// tolerance view): the [`page`] with its `(title, subtitle)`, `height` printed px for the panel
/// and, below, a strip for `legend` in as many columns as fit ([`below_legend`]; none when empty)
/// that makes the figure taller, the [`panel`] on the `(x, y)` axes described by `descriptions`
/// with [`tick`] labels ([`mesh`]); `draw` then fills the chart and the strip ([`legend_below`]).
/// Returns the finished SVG ([`finish`]).
pub fn legend_figure<X, Y>(
    height: u32,
    (title, subtitle): (&str, &str),
    legend: &[&str],
    (x, y): (X, Y),
    (x_desc, y_desc): (&str, &str),
    draw: impl FnOnce(
        &mut Chart<'_, '_, X::CoordDescType, Y::CoordDescType>,
        &Area<'_>,
    ) -> Result<(), String>,
) -> Result<String, String>
where
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let mut svg = String::new();
    let strip = below_height(legend, PAGE_WIDTH);
    let total = height + strip.ceil() as u32;
    {
        let root = page(&mut svg, total, title, subtitle)?;
        let (plot, key) = below_legend(&root, legend);
        let mut chart = panel(&plot).build_cartesian_2d(x, y).map_err(fail)?;
        mesh(&mut chart, x_desc, y_desc, &tick, &tick)?;
        draw(&mut chart, &key)?;
        root.present().map_err(fail)?;
    }
    Ok(finish(svg, total))
}

/// The printed width inside [`page`]'s margins.
const PAGE_WIDTH: f64 = WIDTH as f64 - 20.0;

/// Where a legend below the plot starts: under the plot, past the y labels of [`panel`].
const BELOW_LEFT: f64 = 84.0;

/// The columns of a legend below a plot of printed width `width`: `(columns, column width,
/// rows)`; every column as wide as the widest entry.
fn below_grid(labels: &[&str], width: f64) -> (usize, f64, usize) {
    let widest = labels
        .iter()
        .map(|label| text_width(label, TICK))
        .fold(0.0, f64::max);
    let column = LEGEND_SAMPLE + LEGEND_GAP + widest + 2.0 * LEGEND_PAD;
    let room = width - BELOW_LEFT - LEGEND_INSET - 2.0 * LEGEND_PAD;
    let columns = ((room / column).floor() as usize).clamp(1, labels.len().max(1));
    (columns, column, labels.len().div_ceil(columns))
}

/// The printed height of the strip [`below_legend`] leaves for `labels` (0 without labels).
fn below_height(labels: &[&str], width: f64) -> f64 {
    if labels.is_empty() {
        return 0.0;
    }
    let (_, _, rows) = below_grid(labels, width);
    LEGEND_INSET + LEGEND_PAD + LEGEND_ROW * rows as f64 + LEGEND_PAD * 0.5 + 4.0
}

/// Splits `area` into the plot (top) and a strip below it just tall enough for the legend of
/// `labels` in columns ([`legend_below`]). No labels, no strip.
pub fn below_legend<'b>(area: &Area<'b>, labels: &[&str]) -> (Area<'b>, Area<'b>) {
    let (_, height) = area.dim_in_pixel();
    let strip = px(below_height(labels, printed_size(area).0));
    area.split_vertically((height as i32 - strip).max(0))
}

/// Draws a legend in the strip of [`below_legend`]: entries row by row in as many columns as fit,
/// from under the plot's left edge, in one framed box.
pub fn legend_below(area: &Area<'_>, entries: &[(String, Look)]) -> Result<(), String> {
    if entries.is_empty() {
        return Ok(());
    }
    let labels: Vec<&str> = entries.iter().map(|(label, _)| label.as_str()).collect();
    let (aw, _) = printed_size(area);
    let (columns, column, rows) = below_grid(&labels, aw);
    let (pad, row) = (LEGEND_PAD, LEGEND_ROW);
    let (x, y) = (BELOW_LEFT, LEGEND_INSET);
    let (w, h) = (column * columns as f64, pad + row * rows as f64 + pad * 0.5);
    framed_box(area, (x, y, w, h), WHITE.filled())?;
    for (k, (label, look)) in entries.iter().enumerate() {
        let (r, c) = (k / columns, k % columns);
        let x0 = x + pad + column * c as f64;
        let yc = y + pad + row * (r as f64 + 0.5);
        entry(area, (x0, yc), label, look)?;
    }
    Ok(())
}

/// One legend entry with its line sample starting at `x0`, centred on `yc` (printed px): the
/// sample in the look's dash with its marker, then the label.
fn entry(area: &Area<'_>, (x0, yc): (f64, f64), label: &str, look: &Look) -> Result<(), String> {
    let x1 = x0 + LEGEND_SAMPLE;
    let style = look.colour.stroke_width(upx(LINE));
    let line = vec![(px(x0), px(yc)), (px(x1), px(yc))];
    match look.dash {
        None => area.draw(&PathElement::new(line, style)),
        Some((dash, gap)) => area.draw(&plotters::element::DashedPathElement::new(
            line,
            upx(dash),
            upx(gap),
            style,
        )),
    }
    .map_err(fail)?;
    marker_at(area, (px(0.5 * (x0 + x1)), px(yc)), look)?;
    let text = font(TICK)
        .into_text_style(area)
        .pos(Pos::new(HPos::Left, VPos::Center));
    area.draw(&Text::new(
        label.to_string(),
        (px(x1 + LEGEND_GAP), px(yc)),
        text,
    ))
    .map_err(fail)
}

/// The printed size `(width, height)` of a legend box of `labels` ([`legend_in`]).
fn legend_size(labels: &[&str]) -> (f64, f64) {
    let widest = labels
        .iter()
        .map(|label| text_width(label, TICK))
        .fold(0.0, f64::max);
    (
        LEGEND_PAD + LEGEND_SAMPLE + LEGEND_GAP + widest + LEGEND_PAD,
        LEGEND_PAD + LEGEND_ROW * labels.len() as f64 + LEGEND_PAD * 0.5,
    )
}

/// [`legend`] on any area (its corner, inset by 10 px).
pub fn legend_in(
    area: &Area<'_>,
    entries: &[(String, Look)],
    corner: Corner,
) -> Result<(), String> {
    if entries.is_empty() {
        return Ok(());
    }
    let (pad, row) = (LEGEND_PAD, LEGEND_ROW);
    let labels: Vec<&str> = entries.iter().map(|(label, _)| label.as_str()).collect();
    let (w, h) = legend_size(&labels);
    let (aw, ah) = printed_size(area);
    let inset = LEGEND_INSET;
    let x = match corner {
        Corner::UpperLeft | Corner::LowerLeft => inset,
        Corner::UpperRight | Corner::LowerRight => aw - inset - w,
    };
    let y = match corner {
        Corner::UpperLeft | Corner::UpperRight => inset,
        Corner::LowerLeft | Corner::LowerRight => ah - inset - h,
    };
    let (x, y) = (x.max(0.0), y.max(0.0));
    framed_box(area, (x, y, w, h), WHITE.mix(0.92).filled())?;
    for (k, (label, look)) in entries.iter().enumerate() {
        let yc = y + pad + row * (k as f64 + 0.5);
        entry(area, (x + pad, yc), label, look)?;
    }
    Ok(())
}

/// The box of a legend or note: from `(x, y)` to `(x + w, y + h)` (printed px) of `area`, filled
/// with `fill` and framed in grey.
fn framed_box(
    area: &Area<'_>,
    (x, y, w, h): (f64, f64, f64, f64),
    fill: ShapeStyle,
) -> Result<(), String> {
    let corners = [(px(x), px(y)), (px(x + w), px(y + h))];
    area.draw(&Rectangle::new(corners, fill)).map_err(fail)?;
    area.draw(&Rectangle::new(
        corners,
        BLACK.mix(0.5).stroke_width(upx(1.0)),
    ))
    .map_err(fail)
}

/// Writes `lines` centred in the chart's plotting area on a white box: the note that replaces the
/// curves of a chart with nothing to draw.
pub fn note_centre<X, Y>(chart: &Chart<'_, '_, X, Y>, lines: &[String]) -> Result<(), String>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let area = chart.plotting_area().strip_coord_spec();
    let (aw, ah) = printed_size(&area);
    let row = LABEL * 1.5;
    let widest = lines
        .iter()
        .map(|l| text_width(l, LABEL))
        .fold(0.0, f64::max);
    let (w, h) = (widest + 24.0, row * lines.len() as f64 + 16.0);
    let (x, y) = (0.5 * (aw - w), 0.5 * (ah - h));
    framed_box(&area, (x, y, w, h), WHITE.filled())?;
    let text = font(LABEL)
        .into_text_style(&area)
        .pos(Pos::new(HPos::Center, VPos::Center));
    for (k, line) in lines.iter().enumerate() {
        area.draw(&Text::new(
            line.clone(),
            (px(0.5 * aw), px(y + 8.0 + row * (k as f64 + 0.5))),
            text.clone(),
        ))
        .map_err(fail)?;
    }
    Ok(())
}

/// Writes a one-line note in a corner of the chart's plotting area (e.g. "clipped at ...").
pub fn note_corner<X, Y>(
    chart: &Chart<'_, '_, X, Y>,
    note: &str,
    corner: Corner,
) -> Result<(), String>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let area = chart.plotting_area().strip_coord_spec();
    let (aw, ah) = printed_size(&area);
    let (x, h) = match corner {
        Corner::UpperLeft | Corner::LowerLeft => (8.0, HPos::Left),
        Corner::UpperRight | Corner::LowerRight => (aw - 8.0, HPos::Right),
    };
    let (y, v) = match corner {
        Corner::UpperLeft | Corner::UpperRight => (8.0, VPos::Top),
        Corner::LowerLeft | Corner::LowerRight => (ah - 8.0, VPos::Bottom),
    };
    let grey = BLACK.mix(0.75);
    let text = font(TICK)
        .into_text_style(&area)
        .color(&grey)
        .pos(Pos::new(h, v));
    area.draw(&Text::new(note.to_string(), (px(x), px(y)), text))
        .map_err(fail)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_legend_below_takes_columns_and_grows_the_figure_not_the_plot() {
        let labels = [
            "ga",
            "nelder_mead",
            "pso",
            "sqp",
            "de",
            "cmaes",
            "random_search",
            "ga+sqp",
            "de+sqp",
            "sqp-minimax",
            "ga+sqp+minimax",
            "ga+sqp+robust",
        ];
        let (columns, _, rows) = below_grid(&labels, PAGE_WIDTH);
        assert!(columns >= 3 && rows <= 4, "{columns} x {rows}");
        // At most four rows of 23.2 px and the box: under a fifth of the 600 px panel, added
        // below it.
        assert!(below_height(&labels, PAGE_WIDTH) < 600.0 / 5.0);
        assert_eq!(below_height(&[], PAGE_WIDTH), 0.0);
    }
}
