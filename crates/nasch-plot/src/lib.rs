//! Drawing a panel with plotters, as PNG and SVG: one colour per density shared by every source
//! there (`encoding`), Monte Carlo as the paper's symbols (+, □, ◇, ×, △) with error bars joined
//! by thin lines, each theory in its own line style; the legend names each density once and each
//! source once.
//!
//! Text is rendered with the embedded DejaVu Sans (see `fonts/DejaVuSans-LICENSE.txt`), so a
//! machine without system fonts draws the same picture. Every drawing `Result` is checked; the
//! bitmap is drawn in memory and encoded here, so nothing is written before drawing succeeded.

#![deny(missing_docs)]

use nasch_panels::config::{Layout, LegendPosition, Marker, ObservableName, YScale};
use nasch_panels::result::SeriesResult;
use nasch_panels::runner::{PanelResult, Shown};
use nasch_panels::Error;
use plotters::coord::combinators::LogCoord;
use plotters::coord::ranged1d::{Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::sync::Once;

/// Picture size in pixels.
pub const SIZE: (u32, u32) = (900, 640);

/// Picture size of a faceted panel.
pub const FACETS_SIZE: (u32, u32) = (1200, 900);

static FONT: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

pub(crate) fn register_font() -> Result<(), Error> {
    let mut result = Ok(());
    REGISTER.call_once(|| {
        result =
            plotters::style::register_font("sans-serif", FontStyle::Normal, FONT).map_err(|_| {
                Error::Plot("the embedded DejaVu Sans font could not be loaded".to_string())
            });
    });
    result
}

/// The marker's strokes, in pixels around the point (two strokes, the second possibly empty).
pub(crate) fn marker_strokes(m: Marker, s: i32) -> [Vec<(i32, i32)>; 2] {
    match m {
        Marker::Plus => [vec![(-s, 0), (s, 0)], vec![(0, -s), (0, s)]],
        Marker::Cross => [vec![(-s, -s), (s, s)], vec![(-s, s), (s, -s)]],
        Marker::Square => [vec![(-s, -s), (s, -s), (s, s), (-s, s), (-s, -s)], vec![]],
        Marker::Diamond => [vec![(0, -s), (s, 0), (0, s), (-s, 0), (0, -s)], vec![]],
        Marker::Triangle => [
            vec![(0, -s), (s, s * 4 / 5), (-s, s * 4 / 5), (0, -s)],
            vec![],
        ],
    }
}

pub(crate) mod encoding;
pub mod space_time;
pub mod svgcheck;
pub mod sweep;

/// Something drawn on a drawing area of any backend (the bitmap and the SVG are drawn by the same
/// code).
pub(crate) trait Figure {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), Error>;
}

/// A panel of distributions.
struct Distributions<'a>(&'a PanelResult);

impl Figure for Distributions<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), Error> {
        draw(root, self.0)
    }
}

/// Renders a panel of distributions to PNG bytes and an SVG document.
pub fn render(r: &PanelResult) -> Result<(Vec<u8>, String), Error> {
    let size = match r.panel.layout {
        Layout::Single => SIZE,
        Layout::Facets => FACETS_SIZE,
    };
    render_sized(&Distributions(r), size)
}

/// Renders any panel, by its kind: a sweep, a space-time panel or distributions.
pub fn render_panel(r: &PanelResult) -> Result<(Vec<u8>, String), Error> {
    match &r.shown {
        Shown::Sweep(sw) => sweep::render(r, sw),
        Shown::SpaceTime(_) => space_time::render(r),
        Shown::Distributions => render(r),
    }
}

/// Renders `f` to PNG bytes and an SVG document of [`SIZE`].
pub(crate) fn render_figure(f: &impl Figure) -> Result<(Vec<u8>, String), Error> {
    render_sized(f, SIZE)
}

/// Renders `f` to PNG bytes and an SVG document of `size` pixels.
pub(crate) fn render_sized(f: &impl Figure, size: (u32, u32)) -> Result<(Vec<u8>, String), Error> {
    register_font()?;
    let (w, h) = size;
    let mut rgb = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        f.draw(&root)?;
        root.present()
            .map_err(|e| Error::Plot(format!("drawing the PNG: {e}")))?;
    }
    let img = image::RgbImage::from_raw(w, h, rgb)
        .ok_or_else(|| Error::Plot("bitmap buffer has the wrong size".into()))?;
    let mut png = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .map_err(|e| Error::Plot(format!("encoding the PNG: {e}")))?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        f.draw(&root)?;
        root.present()
            .map_err(|e| Error::Plot(format!("drawing the SVG: {e}")))?;
    }
    Ok((png, svg))
}

fn y_top(r: &PanelResult) -> f64 {
    r.series
        .iter()
        .flat_map(|s| s.points.iter().map(|e| e.mean + e.stderr))
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max)
        .max(1e-12)
}

/// Turns a drawing error into an [`Error::Plot`] saying what was being drawn.
pub(crate) fn err<E: std::error::Error + Send + Sync>(
    what: &'static str,
) -> impl Fn(DrawingAreaErrorKind<E>) -> Error {
    move |e| Error::Plot(format!("{what}: {e}"))
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    r: &PanelResult,
) -> Result<(), Error> {
    root.fill(&WHITE).map_err(err("background"))?;
    let enc = encoding::Encoding::of(&r.series.iter().map(|s| &s.series).collect::<Vec<_>>());
    if r.panel.layout == Layout::Single {
        return draw_area(root, r, &enc, None, &r.panel.title);
    }
    // Facets: the title over a grid of one chart per density, on shared axes; the first facet
    // carries the legend of the sources, each facet's caption names its density.
    let (head, body) = root.split_vertically(40);
    head.draw(&Text::new(
        r.panel.title.as_str(),
        (
            (FACETS_SIZE.0 as i32 - 10 * r.panel.title.chars().count() as i32) / 2,
            10,
        ),
        ("sans-serif", 22).into_font(),
    ))
    .map_err(err("title"))?;
    let n = enc.densities.len().max(1);
    let cols = if n <= 4 { n.min(2) } else { 3 };
    let rows = n.div_ceil(cols);
    for (k, area) in body.split_evenly((rows, cols)).iter().enumerate().take(n) {
        let caption = enc.densities[k].label.clone();
        draw_area(area, r, &enc, Some(k), &caption)?;
    }
    Ok(())
}

/// One chart on `area`: every series, or (`facet`) those of one density, on the panel's axes.
fn draw_area<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    r: &PanelResult,
    enc: &encoding::Encoding,
    facet: Option<usize>,
    caption: &str,
) -> Result<(), Error> {
    let x_range: RangedCoordf64 = (-0.5..r.panel.x_max as f64 + 0.5).into();
    let top = y_top(r);
    match r.panel.y_scale {
        YScale::Linear => {
            let y: RangedCoordf64 = (0.0..top * 1.08).into();
            draw_chart(area, r, enc, facet, caption, x_range, y)
        }
        YScale::Log => {
            let lo = r.panel.y_min;
            let y: LogCoord<f64> = (lo..(top * 2.0).max(lo * 10.0)).log_scale().into();
            draw_chart(area, r, enc, facet, caption, x_range, y)
        }
    }
}

/// A log axis' tick value as a power of ten, `10⁻³` or `2·10⁻³`.
fn power_of_ten(y: f64) -> String {
    if y <= 0.0 || !y.is_finite() {
        return format!("{y}");
    }
    let e = y.log10().floor();
    let mantissa = y / 10f64.powf(e);
    let sup: String = format!("{}", e as i64)
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            d => ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'][d as usize - '0' as usize],
        })
        .collect();
    if (mantissa - 1.0).abs() < 1e-9 {
        format!("10{sup}")
    } else {
        format!("{}·10{sup}", (mantissa * 10.0).round() / 10.0)
    }
}

/// A polyline in pixels, relative to a legend entry.
type Stroke = Vec<(i32, i32)>;

type Chart<'a, DB, Y> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, Y>>;

fn draw_chart<DB: DrawingBackend, Y>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    r: &PanelResult,
    enc: &encoding::Encoding,
    facet: Option<usize>,
    caption: &str,
    x_range: RangedCoordf64,
    y_range: Y,
) -> Result<(), Error>
where
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let open = r.panel.series.iter().any(|s| s.source.open().is_some());
    let (x_label, y_label) = axis_labels(r.panel.observable, open);
    let mut chart = ChartBuilder::on(root)
        .caption(
            caption,
            ("sans-serif", if facet.is_some() { 18 } else { 22 }),
        )
        .margin(14)
        .x_label_area_size(48)
        .y_label_area_size(70)
        .build_cartesian_2d(x_range, y_range)
        .map_err(err("axes"))?;
    let log = r.panel.y_scale == YScale::Log;
    let y_format = |y: &f64| power_of_ten(*y);
    let mut mesh = chart.configure_mesh();
    mesh.disable_mesh()
        .x_desc(x_label)
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_desc(y_label)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17));
    if log {
        mesh.y_label_formatter(&y_format);
    }
    mesh.draw().map_err(err("mesh"))?;
    let floor = if log {
        r.panel.y_min
    } else {
        f64::NEG_INFINITY
    };
    // One colour per density, shared by its sources; the legend names densities and sources
    // (a facet's caption names its density, and only the first facet lists the sources).
    // Where one density is drawn (a facet, or a panel of one density) the colour is free to
    // name the source as well, which line styles alone do poorly beyond three or four.
    let by_source = facet.is_some() || enc.densities.len() == 1;
    draw_curves(&mut chart, r, enc, facet, by_source, floor)?;
    if !legend_entries(&mut chart, r, enc, facet, by_source)? {
        return Ok(());
    }
    chart
        .configure_series_labels()
        .position(legend_position(r.panel.legend))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .draw()
        .map_err(err("legend"))?;
    Ok(())
}

/// The x and y axis titles of a panel of `observable` (on an `open` road, or rings).
fn axis_labels(observable: ObservableName, open: bool) -> (&'static str, &'static str) {
    match observable {
        ObservableName::Gap => ("gap j (empty sites in front of a vehicle)", "P(j)"),
        ObservableName::JamDistance => ("distance k between successive jams (sites)", "P(k)"),
        ObservableName::Speed => ("speed v (sites moved in the last step)", "P(v)"),
        ObservableName::SpaceTime => ("site", "time step"),
        ObservableName::DensityProfile if open => ("site x (1 = entry)", "occupation ρ(x)"),
        ObservableName::DensityProfile => ("site x of the ring", "occupation ρ(x)"),
        ObservableName::SpeedProfile if open => ("site x (1 = entry)", "mean speed v(x)"),
        ObservableName::SpeedProfile => ("site x of the ring", "mean speed v(x)"),
        ObservableName::TimeHeadway => (
            "time headway t (steps between two vehicles crossing a detector)",
            "P(t)",
        ),
    }
}

/// Every series of the chart (a facet's only), coloured by density, or by source where
/// `by_source`; points at or below `floor` (a log axis' bottom) left out.
fn draw_curves<'a, DB: DrawingBackend + 'a, Y>(
    chart: &mut Chart<'a, DB, Y>,
    r: &PanelResult,
    enc: &encoding::Encoding,
    facet: Option<usize>,
    by_source: bool,
    floor: f64,
) -> Result<(), Error>
where
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let log = r.panel.y_scale == YScale::Log;
    for (s, &encoding::Ink { colour, style }) in r.series.iter().zip(&enc.series) {
        if facet.is_some_and(|k| k != colour) {
            continue;
        }
        let color = match (by_source, style) {
            (false, _) => encoding::PALETTE[colour % encoding::PALETTE.len()],
            (true, None) => BLACK,
            (true, Some(style)) => encoding::source_colour(style),
        };
        let pts: Vec<(f64, f64)> = points(s, r.panel.first_x())
            .filter(|&(_, y)| y > floor && !(log && y <= 0.0))
            .collect();
        match style {
            None => draw_mc(
                chart,
                (s, r.panel.first_x()),
                &pts,
                color,
                log.then_some(floor),
            )?,
            Some(style) => draw_theory_line(chart, &pts, color, style)?,
        }
    }
    Ok(())
}

/// The legend's entries: each density once (not in a facet, whose caption names it), then
/// each source once (in the first facet only). Whether there is any.
fn legend_entries<'a, DB: DrawingBackend + 'a, Y>(
    chart: &mut Chart<'a, DB, Y>,
    r: &PanelResult,
    enc: &encoding::Encoding,
    facet: Option<usize>,
    by_source: bool,
) -> Result<bool, Error>
where
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let densities = if facet.is_none() {
        &enc.densities[..]
    } else {
        &[]
    };
    for encoding::DensityEntry {
        label,
        colour,
        marker,
    } in densities
    {
        let color = if by_source {
            BLACK
        } else {
            encoding::PALETTE[colour % encoding::PALETTE.len()]
        };
        // The density's colour, with its Monte Carlo symbol where it has one.
        let [a, b] = marker.map_or([vec![], vec![]], |i| {
            marker_strokes(r.series[i].series.marker, 5)
        });
        chart
            .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
            .map_err(err("legend"))?
            .label(label)
            .legend(move |(x, y)| {
                EmptyElement::at((x + 10, y))
                    + PathElement::new(vec![(-10, 0), (10, 0)], color.stroke_width(3))
                    + PathElement::new(a.clone(), color.stroke_width(2))
                    + PathElement::new(b.clone(), color.stroke_width(2))
            });
    }
    let sources = if facet.is_none_or(|k| k == 0) {
        &enc.sources[..]
    } else {
        &[]
    };
    for (label, style) in sources {
        let entry = chart
            .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
            .map_err(err("legend"))?
            .label(label);
        match *style {
            encoding::Mark::Marker { series: i } => {
                let [a, b] = marker_strokes(r.series[i].series.marker, 5);
                let ink = BLACK;
                entry.legend(move |(x, y)| {
                    EmptyElement::at((x + 10, y))
                        + PathElement::new(vec![(0, -7), (0, 7)], ink.stroke_width(1))
                        + PathElement::new(a.clone(), ink.stroke_width(2))
                        + PathElement::new(b.clone(), ink.stroke_width(2))
                });
            }
            encoding::Mark::Line { style } => {
                let [a, b, c] = theory_strokes(style);
                let ink = if by_source {
                    encoding::source_colour(style)
                } else {
                    BLACK
                };
                entry.legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + PathElement::new(a.clone(), ink.stroke_width(2))
                        + PathElement::new(b.clone(), ink.stroke_width(2))
                        + PathElement::new(c.clone(), ink.stroke_width(2))
                });
            }
        }
    }
    Ok(!(densities.is_empty() && sources.is_empty()))
}

/// Monte Carlo: points joined by thin lines, error bars, markers. `log_floor` is the lower end
/// of a log axis.
fn draw_mc<'a, DB: DrawingBackend + 'a, Y>(
    chart: &mut Chart<'a, DB, Y>,
    (s, first_x): (&SeriesResult, u64),
    pts: &[(f64, f64)],
    color: RGBColor,
    log_floor: Option<f64>,
) -> Result<(), Error>
where
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    chart
        .draw_series(LineSeries::new(pts.iter().copied(), color.stroke_width(1)))
        .map_err(err("lines"))?;
    let floor = log_floor.unwrap_or(f64::NEG_INFINITY);
    for (x, e) in points(s, first_x).map(|p| p.0).zip(&s.points) {
        if e.stderr > 0.0 && e.mean > floor {
            let lo = (e.mean - e.stderr).max(log_floor.unwrap_or(0.0));
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(x, lo), (x, e.mean + e.stderr)],
                    color.stroke_width(1),
                )))
                .map_err(err("error bars"))?;
        }
    }
    let strokes = marker_strokes(s.series.marker, 5);
    // A density profile has a point per site: a marker on every one would bury the theory's
    // line under them, so at most about `MARKERS` are drawn (every histogram has fewer points).
    let every = (pts.len() / MARKERS).max(1);
    for stroke in strokes.iter().filter(|st| !st.is_empty()) {
        chart
            .draw_series(pts.iter().step_by(every).map(|&p| {
                EmptyElement::at(p) + PathElement::new(stroke.clone(), color.stroke_width(2))
            }))
            .map_err(err("markers"))?;
    }
    Ok(())
}

/// Markers a Monte Carlo curve gets at most (about; its line joins every point).
const MARKERS: usize = 60;

/// A line in one of [`encoding::LINE_STYLES`] styles: solid, dashed, dash-dotted, dotted, long
/// dashes, short dashes, dash-dot-dotted, long dash and dot.
pub(crate) fn draw_plain_line<'a, DB: DrawingBackend + 'a, Y>(
    chart: &mut Chart<'a, DB, Y>,
    pts: &[(f64, f64)],
    color: RGBColor,
    style: usize,
) -> Result<(), Error>
where
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let stroke = color.stroke_width(2);
    let line = || pts.iter().copied();
    let dashed = |chart: &mut Chart<'a, DB, Y>, on: i32, off: i32| {
        chart
            .draw_series(DashedLineSeries::new(line(), on, off, stroke))
            .map(|_| ())
            .map_err(err("theory"))
    };
    let dots = |chart: &mut Chart<'a, DB, Y>, shift: i32, spacing: i32| {
        chart
            .draw_series(DottedLineSeries::new(line(), shift, spacing, move |c| {
                Circle::new(c, 1, stroke.filled())
            }))
            .map(|_| ())
            .map_err(err("theory"))
    };
    match style % encoding::LINE_STYLES {
        0 => {
            chart
                .draw_series(LineSeries::new(line(), stroke))
                .map_err(err("theory"))?;
        }
        1 => dashed(chart, 9, 6)?,
        2 => {
            dashed(chart, 12, 8)?;
            dots(chart, 16, 20)?;
        }
        3 => dots(chart, 0, 5)?,
        4 => dashed(chart, 20, 6)?,
        5 => dashed(chart, 4, 4)?,
        6 => {
            dashed(chart, 12, 12)?;
            dots(chart, 15, 24)?;
            dots(chart, 20, 24)?;
        }
        _ => {
            dashed(chart, 18, 10)?;
            dots(chart, 23, 28)?;
        }
    }
    Ok(())
}

/// A theory line in `style` with a dot at each point it was computed at.
pub(crate) fn draw_theory_line<'a, DB: DrawingBackend + 'a, Y>(
    chart: &mut Chart<'a, DB, Y>,
    pts: &[(f64, f64)],
    color: RGBColor,
    style: usize,
) -> Result<(), Error>
where
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    draw_plain_line(chart, pts, color, style)?;
    chart
        .draw_series(pts.iter().map(|&p| Circle::new(p, 2, color.filled())))
        .map_err(err("theory dots"))?;
    Ok(())
}

/// A theory line style's legend swatch: up to three strokes over 24 pixels.
fn theory_strokes(style: usize) -> [Stroke; 3] {
    let seg = |a: i32, b: i32| vec![(a, 0), (b, 0)];
    let dot = |a: i32| vec![(a, 0), (a + 1, 0)];
    match style % encoding::LINE_STYLES {
        0 => [seg(0, 24), vec![], vec![]],
        1 => [seg(0, 8), seg(13, 21), vec![]],
        2 => [seg(0, 10), dot(14), seg(18, 24)],
        3 => [dot(0), dot(6), dot(12)],
        4 => [seg(0, 17), seg(21, 24), vec![]],
        5 => [seg(0, 4), seg(8, 12), seg(16, 20)],
        6 => [seg(0, 10), dot(14), dot(19)],
        _ => [seg(0, 15), dot(19), vec![]],
    }
}

/// A theory line with its own legend entry (the slow-to-start model's jammed branch).
pub(crate) fn draw_theory<'a, DB: DrawingBackend + 'a, Y>(
    chart: &mut Chart<'a, DB, Y>,
    label: &str,
    pts: &[(f64, f64)],
    color: RGBColor,
    dash: usize,
) -> Result<(), Error>
where
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    draw_theory_line(chart, pts, color, dash)?;
    legend_line(chart, label, color, dash)
}

/// A legend entry of a line in `color` and `style`, with no line drawn.
pub(crate) fn legend_line<'a, DB: DrawingBackend + 'a, Y>(
    chart: &mut Chart<'a, DB, Y>,
    label: &str,
    color: RGBColor,
    style: usize,
) -> Result<(), Error>
where
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let [a, b, c] = theory_strokes(style);
    chart
        .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
        .map_err(err("legend"))?
        .label(label)
        .legend(move |(x, y)| {
            EmptyElement::at((x, y))
                + PathElement::new(a.clone(), color.stroke_width(2))
                + PathElement::new(b.clone(), color.stroke_width(2))
                + PathElement::new(c.clone(), color.stroke_width(2))
        });
    Ok(())
}

pub(crate) fn legend_position(p: LegendPosition) -> SeriesLabelPosition {
    match p {
        LegendPosition::UpperLeft => SeriesLabelPosition::UpperLeft,
        LegendPosition::UpperMiddle => SeriesLabelPosition::UpperMiddle,
        LegendPosition::UpperRight => SeriesLabelPosition::UpperRight,
        LegendPosition::MiddleLeft => SeriesLabelPosition::MiddleLeft,
        LegendPosition::MiddleRight => SeriesLabelPosition::MiddleRight,
        LegendPosition::LowerLeft => SeriesLabelPosition::LowerLeft,
        LegendPosition::LowerMiddle => SeriesLabelPosition::LowerMiddle,
        LegendPosition::LowerRight => SeriesLabelPosition::LowerRight,
    }
}

/// A series' points at their x values (a density profile's start at site `first_x = 1`).
fn points(s: &SeriesResult, first_x: u64) -> impl Iterator<Item = (f64, f64)> + '_ {
    s.points
        .iter()
        .enumerate()
        .map(move |(i, e)| ((i as u64 + first_x) as f64, e.mean))
}
