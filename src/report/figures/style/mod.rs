//! The look shared by every figure: canvas, fonts, axes and ticks here; line looks in
//! [`palette`], legends and notes in [`legend`] (both re-exported).
//!
//! plotters' backends take whole-pixel coordinates (`BackendCoord = (i32, i32)`), which turns
//! smooth curves into staircases. Every figure is therefore drawn on a canvas [`SCALE`] times the
//! size of the printed figure and [`finish`] declares the printed size on the `<svg>` element while
//! the `viewBox` keeps the drawing units, so coordinates resolve to 1/[`SCALE`] px. All sizes in
//! this module and its callers are given in printed pixels and converted by [`px`] and [`font`].
//!
//! Lines are told apart by colour (twelve colour-blind-safe colours, [`PALETTE`]), dash pattern and
//! marker shape, so a greyscale print keeps them apart: up to twelve lines of a figure differ in
//! colour, up to 70 in the pair (dash, marker) ([`look`]). The legend is drawn here rather than by
//! plotters, whose SVG text-width estimate (0.7 em per byte) is both too narrow for wide glyphs and
//! counts a Greek letter twice; the box is sized for [`TEXT_WIDTH_EM`] em per character. A
//! figure's legend goes below its plot, in as many columns as fit ([`legend_figure`]), so that a
//! dozen solvers take neither the plot's width nor its curves.

use plotters::coord::Shift;
use plotters::coord::combinators::{LogCoord, WithKeyPoints};
use plotters::coord::ranged1d::ValueFormatter;
use plotters::prelude::*;

mod legend;
mod palette;

pub use legend::{
    Corner, below_legend, legend, legend_below, legend_figure, legend_in, note_centre, note_corner,
};
pub use palette::{
    LINE, Look, MARKERS_PER_CURVE, Marker, PALETTE, curve, line, look, marker_at, markers,
    reference_look,
};

/// Drawing units per printed pixel.
pub const SCALE: f64 = 8.0;

/// Printed width of every figure (px): a single journal column at about 250 pt.
pub const WIDTH: u32 = 860;

/// Font family (SVG text, no font files needed).
pub const FONT: &str = "sans-serif";

/// Font sizes in printed pixels: no text smaller than [`TICK`] (about 8 pt at column width).
pub const TITLE: f64 = 21.0;
/// Subtitles, panel titles and axis descriptions.
pub const LABEL: f64 = 18.0;
/// Tick labels, legend entries and notes.
pub const TICK: f64 = 16.0;

/// Width of a character in em, an upper estimate for sans-serif text (digits are 0.55 em).
pub const TEXT_WIDTH_EM: f64 = 0.6;

/// plotters' SVG backend writes `font-size = size / 1.24` (plotters-svg 0.3, `draw_text`).
const PLOTTERS_FONT_FACTOR: f64 = 1.24;

/// The drawing area of one figure.
pub type Area<'b> = DrawingArea<SVGBackend<'b>, Shift>;

/// A labelled line of `(x, y)` points drawn with the look numbered `usize` ([`look`]).
pub type Series<P> = (String, usize, Vec<P>);

/// A chart with `f64` axes of any scale.
pub type Chart<'a, 'b, X, Y> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<X, Y>>;

/// A printed length in drawing units.
pub fn px(v: f64) -> i32 {
    (v * SCALE).round() as i32
}

/// The printed size `(width, height)` of an area, in printed pixels.
pub fn printed_size(area: &Area<'_>) -> (f64, f64) {
    let (w, h) = area.dim_in_pixel();
    (w as f64 / SCALE, h as f64 / SCALE)
}

/// A printed length in drawing units, unsigned (sizes and stroke widths).
pub fn upx(v: f64) -> u32 {
    px(v).max(0) as u32
}

/// A font of at least `size` printed pixels (plotters drops the fraction of a font size, so it is
/// rounded up here).
pub fn font(size: f64) -> (&'static str, f64) {
    (FONT, (size * SCALE * PLOTTERS_FONT_FACTOR).ceil())
}

/// The estimated printed width of `text` at `size` px.
pub fn text_width(text: &str, size: f64) -> f64 {
    TEXT_WIDTH_EM * size * text.chars().count() as f64
}

/// Maps plotters' errors to the report's.
pub fn fail<E: std::fmt::Display>(error: E) -> String {
    format!("figure: {error}")
}

/// A figure being drawn into `svg` at `height` printed pixels: white, with a title and a
/// subtitle line; returns the area below them.
pub fn page<'b>(
    svg: &'b mut String,
    height: u32,
    title: &str,
    subtitle: &str,
) -> Result<Area<'b>, String> {
    let size = (upx(WIDTH as f64), upx(height as f64));
    let root = SVGBackend::with_string(svg, size).into_drawing_area();
    root.fill(&WHITE).map_err(fail)?;
    let root = root.margin(px(8.0), px(4.0), px(8.0), px(12.0));
    let root = root.titled(title, font(TITLE)).map_err(fail)?;
    if subtitle.is_empty() {
        return Ok(root);
    }
    root.titled(subtitle, font(TICK)).map_err(fail)
}

/// Declares the printed size on the `<svg>` element (the `viewBox` keeps the drawing units).
pub fn finish(svg: String, height: u32) -> String {
    let drawn = format!(
        "width=\"{}\" height=\"{}\"",
        upx(WIDTH as f64),
        upx(height as f64)
    );
    let printed = format!("width=\"{WIDTH}\" height=\"{height}\"");
    svg.replacen(&drawn, &printed, 1)
}

/// Axis styling common to every chart: tick labels at [`TICK`], descriptions at [`LABEL`], a
/// light grid, visible axes and tick marks.
pub fn mesh<X, Y>(
    chart: &mut Chart<'_, '_, X, Y>,
    x_desc: &str,
    y_desc: &str,
    x_format: &dyn Fn(&f64) -> String,
    y_format: &dyn Fn(&f64) -> String,
) -> Result<(), String>
where
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_label_formatter(x_format)
        .y_label_formatter(y_format)
        .label_style(font(TICK))
        .axis_desc_style(font(LABEL))
        .axis_style(BLACK.stroke_width(upx(1.2)))
        .bold_line_style(BLACK.mix(0.12).stroke_width(upx(1.0)))
        .light_line_style(BLACK.mix(0.05).stroke_width(upx(0.8)))
        .set_all_tick_mark_size(px(5.0))
        .x_labels(8)
        .y_labels(7)
        .draw()
        .map_err(fail)
}

/// A number for a tick label: plain when between 0.01 and 1e5, else `1e-3` form.
pub fn tick(v: &f64) -> String {
    let v = *v;
    let a = v.abs();
    // Below 1e-9 is rounding noise of a linear axis through zero (log axes here start higher).
    if a < 1e-9 {
        "0".into()
    } else if (1e-2..1e5).contains(&a) {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        let s = format!("{v:.0e}");
        s.replace("e0", "")
    }
}

/// The frame every log-axis panel of the report shares (convergence, ECDF, ERT, fixed budget):
/// margins and label areas sized for [`TICK`] and [`LABEL`] text.
pub fn panel<'a, 'b>(area: &'a Area<'b>) -> ChartBuilder<'a, 'b, SVGBackend<'b>> {
    let mut builder = ChartBuilder::on(area);
    builder
        .margin_right(px(12.0))
        .margin_top(px(6.0))
        .x_label_area_size(px(58.0))
        .y_label_area_size(px(84.0));
    builder
}

/// A logarithmic axis on `lo..hi` labelled at [`log_ticks`] (plotters labels only the powers of
/// ten, often one or none on a short axis).
pub fn log_axis(lo: f64, hi: f64) -> WithKeyPoints<LogCoord<f64>> {
    (lo..hi).log_scale().with_key_points(log_ticks(lo, hi))
}

/// The labelled values of a logarithmic axis on `lo..hi` (`0 < lo < hi`): 1, 2 and 5 times each
/// power of ten when it spans less than two decades, the powers of ten otherwise; every integer
/// multiple when those give fewer than two labels, and the ends to two digits when even those do.
pub fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let steps: &[f64] = if hi / lo < 100.0 {
        &[1.0, 2.0, 5.0]
    } else {
        &[1.0]
    };
    let ticks = ticks_at(lo, hi, steps);
    if ticks.len() >= 2 {
        return ticks;
    }
    let ticks = ticks_at(lo, hi, &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
    if ticks.len() >= 2 {
        return ticks;
    }
    // A range inside one step of the above (such as 0.108 to 0.195): its ends to two digits.
    let exponent = lo.log10().floor() as i32 - 1;
    let step = 10f64.powi(exponent);
    // The ends themselves when they are such decimals (1.9 / 0.1 is 18.999...).
    let (first, last) = (
        (lo / step - 1e-9).ceil() as i64,
        (hi / step + 1e-9).floor() as i64,
    );
    let at = |m: i64| -> f64 { format!("{m}e{exponent}").parse().expect("a decimal") };
    let mut ends = vec![at(first)];
    if last > first {
        ends.push(at(last));
    }
    ends
}

/// `step * 10^k` for every `k` and step that falls in `lo..=hi`.
fn ticks_at(lo: f64, hi: f64, steps: &[f64]) -> Vec<f64> {
    let mut ticks = Vec::new();
    let mut exponent = lo.log10().floor() as i32;
    while 10f64.powi(exponent) <= hi {
        for step in steps {
            // `step * 10^k` rounded to the decimal it names (0.2, not 0.20000000000000004).
            let t: f64 = format!("{step}e{exponent}").parse().expect("a decimal");
            if t >= lo && t <= hi {
                ticks.push(t);
            }
        }
        exponent += 1;
    }
    ticks
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_ticks_label_short_axes_at_one_two_five_and_long_ones_at_decades() {
        assert_eq!(log_ticks(0.09, 3.48), [0.1, 0.2, 0.5, 1.0, 2.0]);
        assert_eq!(log_ticks(0.3, 0.45), [0.3, 0.4]);
        assert_eq!(log_ticks(0.1077, 0.195), [0.11, 0.19]);
        assert_eq!(log_ticks(1.1, 1.9), [1.1, 1.9]);
        assert_eq!(log_ticks(1.5e-5, 2.0e-3), [1e-4, 1e-3]);
        assert_eq!(
            log_ticks(1e-4, 1e2),
            [1e-4, 1e-3, 1e-2, 0.1, 1.0, 10.0, 100.0]
        );
    }

    #[test]
    fn printed_size_replaces_the_drawing_size_once() {
        let mut svg = String::new();
        {
            let root = page(&mut svg, 400, "t", "").unwrap();
            root.present().unwrap();
        }
        let svg = finish(svg, 400);
        assert!(svg.starts_with("<svg width=\"860\" height=\"400\" viewBox=\"0 0 6880 3200\""));
        // Fonts: 21 px printed is 168 drawing units (208.32 rounded up to 209, over 1.24).
        assert!(svg.contains("font-size=\"168.5"), "{}", &svg[..400]);
    }

    #[test]
    fn ticks_read_plainly() {
        assert_eq!(tick(&0.05), "0.05");
        assert_eq!(tick(&1000.0), "1000");
        assert_eq!(tick(&1e-4), "1e-4");
        assert_eq!(tick(&1e6), "1e6");
        assert_eq!(tick(&0.0), "0");
    }
}
