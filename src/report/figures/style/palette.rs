//! How the lines of a figure are told apart (the module docs of [`super`]): [`look`] `i` takes
//! colour `i mod 12` of the colour-blind-safe [`PALETTE`], dash `i mod 7` and marker `i mod 10`,
//! so up to twelve lines differ in colour and up to `lcm(7, 10) = 70` in (dash, marker), which a
//! greyscale print keeps; and the drawing of a curve in its look: the line, its dashes, and
//! [`MARKERS_PER_CURVE`] markers spread along it.

use plotters::prelude::*;

use super::{Area, Chart, fail, px, upx};

/// Marker shapes, one per line look.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Marker {
    /// Filled circle.
    Circle,
    /// Filled upward triangle.
    Triangle,
    /// Filled square.
    Square,
    /// Diagonal cross.
    Cross,
    /// Open circle.
    Ring,
    /// Open square.
    Box,
    /// Filled diamond.
    Diamond,
    /// Upright cross.
    Plus,
    /// Open upward triangle.
    OpenTriangle,
    /// Open diamond.
    OpenDiamond,
    /// No marker: a line alone (a reference line without data points).
    Nothing,
}

/// How one line is drawn: colour, dash pattern (dash and gap in printed px; `None` is solid) and
/// marker.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Look {
    /// Line and marker colour.
    pub colour: RGBColor,
    /// Dash and gap lengths (printed px), or solid.
    pub dash: Option<(f64, f64)>,
    /// Marker shape.
    pub marker: Marker,
}

/// Twelve colours for lines on white, in the order used for solvers, distinct for colour-blind
/// readers: Paul Tol's "muted" qualitative scheme (all nine: indigo, cyan, teal, green, olive,
/// sand, rose, wine, purple) with black and two of his "vibrant" scheme (blue, orange), which it
/// is designed to be combined with. Source: Paul Tol, "Colour Schemes", SRON technical note
/// SRON/EPS/TN/09-002, issue 3.2 (2021), figs. 3 and 4, <https://personal.sron.nl/~pault/>.
/// The darker colours come first; the light cyan and sand, which need their markers and dashes
/// most, come last.
pub const PALETTE: [RGBColor; 12] = [
    RGBColor(0x00, 0x77, 0xBB), // vibrant blue
    RGBColor(0xEE, 0x77, 0x33), // vibrant orange
    RGBColor(0x11, 0x77, 0x33), // muted green
    RGBColor(0x88, 0x22, 0x55), // muted wine
    RGBColor(0x00, 0x00, 0x00), // black
    RGBColor(0x44, 0xAA, 0x99), // muted teal
    RGBColor(0xAA, 0x44, 0x99), // muted purple
    RGBColor(0x99, 0x99, 0x33), // muted olive
    RGBColor(0x33, 0x22, 0x88), // muted indigo
    RGBColor(0xCC, 0x66, 0x77), // muted rose
    RGBColor(0x88, 0xCC, 0xEE), // muted cyan
    RGBColor(0xDD, 0xCC, 0x77), // muted sand
];

const DASHES: [Option<(f64, f64)>; 7] = [
    None,
    Some((10.0, 5.0)),
    Some((3.0, 4.0)),
    Some((18.0, 6.0)),
    Some((6.0, 3.0)),
    Some((14.0, 4.0)),
    Some((2.0, 6.0)),
];

const MARKERS: [Marker; 10] = [
    Marker::Circle,
    Marker::Triangle,
    Marker::Square,
    Marker::Cross,
    Marker::Ring,
    Marker::Diamond,
    Marker::Box,
    Marker::Plus,
    Marker::OpenTriangle,
    Marker::OpenDiamond,
];

/// The look of the `i`-th line of a figure (solvers by the report's order, so that a solver keeps
/// its look in every figure): colour `i mod 12`, dash `i mod 7` and marker `i mod 10`. The first
/// twelve lines differ in colour, the first ten in marker too, any two of the first 70 in (dash,
/// marker) (7 and 10 are coprime), and neighbours in all three; no two of the first 420 lines look
/// alike.
pub fn look(i: usize) -> Look {
    Look {
        colour: PALETTE[i % PALETTE.len()],
        dash: DASHES[i % DASHES.len()],
        marker: MARKERS[i % MARKERS.len()],
    }
}

/// A solid black look for reference curves (Ackermann).
pub fn reference_look() -> Look {
    Look {
        colour: BLACK,
        dash: Some((5.0, 4.0)),
        marker: Marker::Box,
    }
}

/// Line width of data curves (printed px).
pub const LINE: f64 = 2.2;

/// Markers drawn along a curve.
pub const MARKERS_PER_CURVE: usize = 7;

/// Draws a curve in `look`: the line, then [`MARKERS_PER_CURVE`] markers evenly spaced along the
/// points, shifted by `phase` in [0, 1) of a spacing so that coinciding curves show each marker.
pub fn curve<X, Y>(
    chart: &mut Chart<'_, '_, X, Y>,
    points: &[(f64, f64)],
    look: &Look,
    phase: f64,
) -> Result<(), String>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    line(chart, points, look)?;
    let n = points.len();
    if n == 0 {
        return Ok(());
    }
    let count = MARKERS_PER_CURVE.min(n);
    let at: Vec<(f64, f64)> = (0..count)
        .map(|k| {
            let i = ((k as f64 + phase.clamp(0.0, 0.999)) * n as f64 / count as f64) as usize;
            points[i.min(n - 1)]
        })
        .collect();
    markers(chart, &at, look)
}

/// Draws a line through `points` in `look`'s colour and dash, without markers (a reference line).
pub fn line<X, Y>(
    chart: &mut Chart<'_, '_, X, Y>,
    points: &[(f64, f64)],
    look: &Look,
) -> Result<(), String>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let style = look.colour.stroke_width(upx(LINE));
    match look.dash {
        None => chart
            .draw_series(LineSeries::new(points.iter().copied(), style))
            .map(|_| ())
            .map_err(fail),
        Some((dash, gap)) => chart
            .draw_series(DashedLineSeries::new(
                points.iter().copied(),
                upx(dash),
                upx(gap),
                style,
            ))
            .map(|_| ())
            .map_err(fail),
    }
}

/// Draws `look`'s marker at each point.
pub fn markers<X, Y>(
    chart: &mut Chart<'_, '_, X, Y>,
    at: &[(f64, f64)],
    look: &Look,
) -> Result<(), String>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let area = chart.plotting_area();
    let (x_range, y_range) = (area.get_x_range(), area.get_y_range());
    let inside = |p: &&(f64, f64)| {
        p.0 >= x_range.start && p.0 <= x_range.end && p.1 >= y_range.start && p.1 <= y_range.end
    };
    let pixels: Vec<(i32, i32)> = at
        .iter()
        .filter(inside)
        .map(|p| area.map_coordinate(p))
        .collect();
    let base = area.strip_coord_spec();
    let (x0, y0) = area.get_base_pixel();
    for (x, y) in pixels {
        marker_at(&base, (x - x0, y - y0), look)?;
    }
    Ok(())
}

/// Draws `look`'s marker centred at the drawing-unit point `p` of `area`.
pub fn marker_at(area: &Area<'_>, p: (i32, i32), look: &Look) -> Result<(), String> {
    let c = look.colour;
    let r = px(4.5);
    let stroke = c.stroke_width(upx(1.8));
    let fill = c.filled();
    let white = WHITE.filled();
    let (x, y) = p;
    // The corners of the square markers, filled or open.
    let square = [
        (x - r * 4 / 5, y - r * 4 / 5),
        (x + r * 4 / 5, y + r * 4 / 5),
    ];
    match look.marker {
        Marker::Nothing => Ok(()),
        Marker::Circle => area.draw(&Circle::new(p, r, fill)),
        Marker::Ring => area
            .draw(&Circle::new(p, r, white))
            .and_then(|()| area.draw(&Circle::new(p, r, stroke))),
        Marker::Triangle => area.draw(&Polygon::new(
            vec![
                (x, y - r * 6 / 5),
                (x + r * 11 / 10, y + r * 7 / 10),
                (x - r * 11 / 10, y + r * 7 / 10),
            ],
            fill,
        )),
        Marker::Square => area.draw(&Rectangle::new(square, fill)),
        Marker::Box => area
            .draw(&Rectangle::new(square, white))
            .and_then(|()| area.draw(&Rectangle::new(square, stroke))),
        Marker::Diamond => area.draw(&Polygon::new(
            vec![(x, y - r), (x + r, y), (x, y + r), (x - r, y)],
            fill,
        )),
        Marker::OpenDiamond | Marker::OpenTriangle => {
            let corners = if look.marker == Marker::OpenDiamond {
                vec![(x, y - r), (x + r, y), (x, y + r), (x - r, y)]
            } else {
                vec![
                    (x, y - r * 6 / 5),
                    (x + r * 11 / 10, y + r * 7 / 10),
                    (x - r * 11 / 10, y + r * 7 / 10),
                ]
            };
            let mut outline = corners.clone();
            outline.push(corners[0]);
            area.draw(&Polygon::new(corners, white))
                .and_then(|()| area.draw(&PathElement::new(outline, stroke)))
        }
        Marker::Plus => area
            .draw(&PathElement::new(
                vec![(x - r, y), (x + r, y)],
                c.stroke_width(upx(2.2)),
            ))
            .and_then(|()| {
                area.draw(&PathElement::new(
                    vec![(x, y - r), (x, y + r)],
                    c.stroke_width(upx(2.2)),
                ))
            }),
        Marker::Cross => area
            .draw(&PathElement::new(
                vec![(x - r, y - r), (x + r, y + r)],
                c.stroke_width(upx(2.2)),
            ))
            .and_then(|()| {
                area.draw(&PathElement::new(
                    vec![(x - r, y + r), (x + r, y - r)],
                    c.stroke_width(upx(2.2)),
                ))
            }),
    }
    .map_err(fail)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn looks_differ_in_colour_dash_and_marker() {
        // A dozen solvers: every two differ in colour, and in (dash, marker) for a greyscale
        // print; the first ten in marker alone; neighbours in all three.
        for i in 0..70 {
            for j in 0..i {
                let (a, b) = (look(i), look(j));
                assert!(
                    (a.dash, a.marker) != (b.dash, b.marker),
                    "lines {i} and {j}"
                );
                if i < PALETTE.len() {
                    assert!(a.colour != b.colour, "lines {i} and {j}");
                }
                if i < 10 {
                    assert!(a.marker != b.marker, "lines {i} and {j}");
                }
            }
            if i > 0 {
                let (a, b) = (look(i), look(i - 1));
                assert!(a.colour != b.colour && a.dash != b.dash && a.marker != b.marker);
            }
        }
        let mut colours: Vec<(u8, u8, u8)> = PALETTE.iter().map(|c| (c.0, c.1, c.2)).collect();
        colours.sort_unstable();
        colours.dedup();
        assert_eq!(colours.len(), 12);
    }
}
