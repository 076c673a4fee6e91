//! Drawing a sweep panel: the fundamental diagram (flux against density per `(vmax, p)`, with
//! error bars, the exact `vmax = 1` line, each curve's fitted maximum and its theory lines), or the coexistence map
//! (the grid cells whose gap distribution has two significant peaks, one colour per `vmax`, with
//! `c_m(p)` over them).

use crate::encoding::PALETTE;
use crate::{
    draw_plain_line, draw_theory, draw_theory_line, err, legend_line, legend_position,
    marker_strokes, Figure,
};
use nasch_panels::config::{Marker, ModelKind, Regime, SweepPlot, TheoryName};
use nasch_panels::runner::PanelResult;
use nasch_panels::sweep::{Curve, NoMaximum, SweepResult, TheoryLine};
use nasch_panels::Error;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

/// Height of a fundamental diagram's zoomed chart, below the whole range's.
const ZOOM_HEIGHT: u32 = 440;

/// Width of one map of a phase diagram of three maps or more.
const MAP_WIDTH: u32 = 420;

/// Renders a sweep panel to PNG bytes and an SVG document.
pub fn render(r: &PanelResult, sw: &SweepResult) -> Result<(Vec<u8>, String), Error> {
    let figure = SweepFigure { r, sw };
    let plot = r.panel.kind.sweep().map(|s| s.plot);
    match r.panel.kind.sweep().and_then(|s| s.zoom) {
        Some(_) => crate::render_sized(&figure, (crate::SIZE.0, crate::SIZE.1 + ZOOM_HEIGHT)),
        // Three maps or more side by side get room for the values in their cells.
        None if plot == Some(SweepPlot::PhaseDiagram) && sw.curves.len() > 2 => {
            let width = crate::SIZE.0.max(MAP_WIDTH * sw.curves.len() as u32);
            crate::render_sized(&figure, (width, crate::SIZE.1))
        }
        None => crate::render_figure(&figure),
    }
}

struct SweepFigure<'a> {
    r: &'a PanelResult,
    sw: &'a SweepResult,
}

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

impl Figure for SweepFigure<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), Error> {
        root.fill(&WHITE).map_err(err("background"))?;
        let plot = self.r.panel.kind.sweep().map(|s| s.plot);
        match plot {
            Some(SweepPlot::Coexistence) => self.coexistence(root),
            Some(SweepPlot::PhaseDiagram) => self.phase_diagram(root),
            Some(SweepPlot::LaneChangeRate) => self.lane_chart(root, false),
            Some(SweepPlot::LaneUsage) => self.lane_chart(root, true),
            Some(SweepPlot::SlowFraction) => self.slow_fraction_chart(root),
            _ => self.fundamental_diagram(root),
        }
    }
}

/// Axes with a caption over `x` and `y`, their descriptions, no mesh.
fn captioned_chart<'a, DB: DrawingBackend>(
    root: &'a DrawingArea<DB, plotters::coord::Shift>,
    caption: &str,
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
    (x_desc, y_desc): (&str, &str),
) -> Result<Chart<'a, DB>, Error> {
    let mut chart = ChartBuilder::on(root)
        .caption(caption, ("sans-serif", 22))
        .margin(14)
        .x_label_area_size(48)
        .y_label_area_size(70)
        .build_cartesian_2d(x, y)
        .map_err(err("axes"))?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .draw()
        .map_err(err("mesh"))?;
    Ok(chart)
}

/// Whether density `c` is in a chart up to `c_max` (the grid's own largest, to its rounding).
fn within(c: f64, c_max: f64) -> bool {
    c <= c_max * (1.0 + 1e-12)
}

/// Largest density of the grid, for the x axis.
fn c_top(sw: &SweepResult) -> f64 {
    sw.points.iter().map(|p| p.density).fold(0.0, f64::max)
}

/// A slow-fraction line's key: the road's lane tag, the density's bits, the slow vehicles'
/// `vmax` and `p` bits.
type SlowKey = (String, u64, u32, Option<u64>);

/// The grid points with slow vehicles as lines of equal road, density and slow vehicles'
/// `vmax` and `p`, in the order they come.
fn slow_lines(sw: &SweepResult) -> Vec<(SlowKey, Vec<usize>)> {
    let mut lines: Vec<(SlowKey, Vec<usize>)> = Vec::new();
    for (i, pt) in sw.points.iter().enumerate() {
        let Some(s) = pt.slow else { continue };
        let k = (
            pt.lanes.tag(),
            pt.density.to_bits(),
            s.vmax,
            s.p.map(f64::to_bits),
        );
        match lines.iter_mut().find(|(l, _)| *l == k) {
            Some((_, pts)) => pts.push(i),
            None => lines.push((k, vec![i])),
        }
    }
    lines
}

/// The smallest positive difference between sorted values (the grid step), or `default`.
fn step(mut xs: Vec<f64>, default: f64) -> f64 {
    xs.sort_by(f64::total_cmp);
    let d = xs
        .windows(2)
        .map(|w| w[1] - w[0])
        .filter(|&d| d > 1e-12)
        .fold(f64::INFINITY, f64::min);
    if d.is_finite() {
        d
    } else {
        default
    }
}

impl SweepFigure<'_> {
    /// An open road's current over `(α, β)`: one map per curve (model, `vmax`, `p`), each cell
    /// coloured by its current relative to the map's largest (viridis) with the value written
    /// in it, and for NaSch `vmax = 1` the exact phase boundaries: `α = β < α_c` (low / high
    /// density, first order) and `α = α_c`, `β = α_c` above it (maximal current).
    fn phase_diagram<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), Error> {
        let (sw, r) = (self.sw, self.r);
        let n = sw.curves.len().max(1);
        let root = root
            .titled(&r.panel.title, ("sans-serif", 22))
            .map_err(err("title"))?;
        for (curve, area) in sw.curves.iter().zip(root.split_evenly((1, n)).iter()) {
            self.phase_map(curve, area)?;
        }
        Ok(())
    }

    /// One curve's map of the current over `(α, β)` on `area`.
    fn phase_map<DB: DrawingBackend>(
        &self,
        curve: &Curve,
        area: &DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), Error> {
        let (sw, r) = (self.sw, self.r);
        let cells: Vec<(f64, f64, f64)> = curve
            .points
            .iter()
            .filter_map(|&i| {
                let pt = &sw.points[i];
                let (a, b) = r.series[pt.series].series.source.open()?;
                Some((a, b, pt.flux.mean))
            })
            .collect();
        let da = step(cells.iter().map(|c| c.0).collect(), 0.1);
        let db = step(cells.iter().map(|c| c.1).collect(), 0.1);
        let top = cells.iter().map(|c| c.2).fold(0.0, f64::max).max(1e-12);
        let lo = |xs: &mut dyn Iterator<Item = f64>| xs.fold(f64::INFINITY, f64::min);
        let hi = |xs: &mut dyn Iterator<Item = f64>| xs.fold(f64::NEG_INFINITY, f64::max);
        let (a0, a1) = (
            lo(&mut cells.iter().map(|c| c.0)),
            hi(&mut cells.iter().map(|c| c.0)),
        );
        let (b0, b1) = (
            lo(&mut cells.iter().map(|c| c.1)),
            hi(&mut cells.iter().map(|c| c.1)),
        );
        let mut caption = format!("vmax = {}", curve.vmax);
        if let Some(p) = curve.p {
            caption += &format!(", p = {p}");
        }
        if let Some(p0) = curve.p0 {
            caption += &format!(", p0 = {p0}");
        }
        // Maps of roads of several lanes are named by their lanes (the title names the model).
        if sw.curves.iter().any(|c| !c.lanes.is_one()) {
            caption = match curve.lanes.is_one() {
                true => "1 lane".to_string(),
                false => curve.lanes.tag(),
            };
        }
        caption += &format!(" (largest J = {top:.4})");
        let mut chart = ChartBuilder::on(area)
            .caption(caption, ("sans-serif", 17))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(56)
            .build_cartesian_2d(
                (a0 - da / 2.0)..(a1 + da / 2.0),
                (b0 - db / 2.0)..(b1 + db / 2.0),
            )
            .map_err(err("axes"))?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("entry probability α")
            .y_desc("exit probability β")
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .draw()
            .map_err(err("mesh"))?;
        draw_cells(&mut chart, &cells, (da, db), top)?;
        // The exact boundaries are the homogeneous road's: a road with zones has none drawn.
        let homogeneous = self.r.panel.zones.is_empty() || curve.homogeneous;
        if let (ModelKind::Nasch, 1, Some(p), true) = (curve.kind, curve.vmax, curve.p, homogeneous)
        {
            let corners = (
                (a0 - da / 2.0, b0 - db / 2.0),
                (a1 + da / 2.0, b1 + db / 2.0),
            );
            draw_exact_boundaries(&mut chart, p, corners)?;
        }
        Ok(())
    }

    fn chart<'a, DB: DrawingBackend>(
        &self,
        root: &'a DrawingArea<DB, plotters::coord::Shift>,
        x: std::ops::Range<f64>,
        y: std::ops::Range<f64>,
        descs: (&str, &str),
    ) -> Result<Chart<'a, DB>, Error> {
        captioned_chart(root, &self.r.panel.title, x, y, descs)
    }

    fn legend<'a, DB: DrawingBackend + 'a>(&self, chart: &mut Chart<'a, DB>) -> Result<(), Error> {
        chart
            .configure_series_labels()
            .position(legend_position(self.r.panel.legend))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(err("legend"))
    }

    fn fundamental_diagram<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), Error> {
        let sw = self.sw;
        let zoom = self.r.panel.kind.sweep().and_then(|s| s.zoom);
        let Some(z) = zoom else {
            return self.flux_chart(root, &self.r.panel.title, c_top(sw), true);
        };
        // The low densities, where the maxima of a slow road crowd, get a chart of their own
        // below the whole range.
        let (whole, low) = root.split_vertically(crate::SIZE.1);
        self.flux_chart(&whole, &self.r.panel.title, c_top(sw), true)?;
        self.flux_chart(&low, &format!("the same for c ≤ {z}"), z, false)
    }

    /// Flux against density up to `c_max`: every curve with its error bars, marker and fitted
    /// maximum, its theory lines, the exact `vmax = 1` flux and the slow-to-start jammed branch.
    fn flux_chart<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, plotters::coord::Shift>,
        caption: &str,
        c_max: f64,
        legend: bool,
    ) -> Result<(), Error> {
        let sw = self.sw;
        let shown = |c: f64| within(c, c_max);
        let top = sw
            .points
            .iter()
            .filter(|p| shown(p.density))
            .map(|p| p.flux.mean + p.flux.stderr)
            .chain(sw.lines.iter().flat_map(|l| {
                l.points
                    .iter()
                    .filter(|pt| shown(pt.density))
                    .map(|pt| pt.flux)
            }))
            .fold(0.0, f64::max)
            .max(1e-6);
        let mut chart = captioned_chart(
            root,
            caption,
            0.0..c_max * 1.02,
            0.0..top * 1.12,
            (
                "density c (vehicles per site)",
                "flux J (vehicles per site per step)",
            ),
        )?;
        let mut exact_drawn: Vec<f64> = Vec::new();
        let mut jam_drawn: Vec<f64> = Vec::new();
        // The exact flux is the homogeneous road's: a road with zones has none to draw.
        let homogeneous = self.r.panel.zones.is_empty();
        let styles = SourceStyles::of(sw, homogeneous);
        for (k, curve) in sw.curves.iter().enumerate() {
            let color = PALETTE[k % PALETTE.len()];
            if let (ModelKind::Nasch, 1, Some(p), true) =
                (curve.kind, curve.vmax, curve.p, homogeneous)
            {
                if !exact_drawn.contains(&p) {
                    exact_drawn.push(p);
                    draw_exact(&mut chart, p, c_max, color, styles.exact())?;
                }
            }
            if let Some(p0) = curve.p0.filter(|p0| !jam_drawn.contains(p0)) {
                jam_drawn.push(p0);
                draw_jam_branch(&mut chart, p0, c_max)?;
            }
            let marker = Marker::CYCLE[k % Marker::CYCLE.len()];
            draw_flux_curve(&mut chart, sw, curve, (color, marker), c_max)?;
            // The curve's theory lines in its colour, each source in its own line style.
            let lines = sw
                .lines
                .iter()
                .filter(|l| l.kind == curve.kind && l.vmax == curve.vmax && l.p == curve.p);
            for line in lines {
                let pts: Vec<(f64, f64)> = line
                    .points
                    .iter()
                    .filter(|pt| shown(pt.density))
                    .map(|pt| (pt.density, pt.flux))
                    .collect();
                draw_theory_line(&mut chart, &pts, color, styles.of_line(line))?;
            }
        }
        if !legend {
            return Ok(());
        }
        for (label, style) in styles.legend(sw, !exact_drawn.is_empty()) {
            legend_line(&mut chart, &label, BLACK, style)?;
        }
        self.legend(&mut chart)
    }

    /// What roads of several lanes measured against density: with `usage` each lane's share
    /// of the vehicles (one colour per road, one marker per lane, the even share dotted), else
    /// the lane changes per vehicle per step (one colour and marker per road). Roads of one
    /// lane are left out.
    fn lane_chart<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, plotters::coord::Shift>,
        usage: bool,
    ) -> Result<(), Error> {
        let sw = self.sw;
        let curves: Vec<&Curve> = sw.curves.iter().filter(|c| !c.lanes.is_one()).collect();
        // Each drawn line: its points, colour, marker and legend label.
        type Line = (Vec<(f64, nasch_core::Estimate)>, RGBColor, Marker, String);
        let mut lines: Vec<Line> = Vec::new();
        for (k, curve) in curves.iter().enumerate() {
            let color = PALETTE[k % PALETTE.len()];
            let name = curve.legend_label(&sw.curves);
            let summaries: Vec<(f64, &nasch_panels::result::LaneSummary)> = curve
                .points
                .iter()
                .filter_map(|&i| Some((sw.points[i].density, sw.points[i].lane_summary.as_ref()?)))
                .collect();
            if !usage {
                let marker = Marker::CYCLE[k % Marker::CYCLE.len()];
                let pts = summaries.iter().map(|&(c, l)| (c, l.change_rate)).collect();
                lines.push((pts, color, marker, name));
                continue;
            }
            for lane in 0..curve.lanes.count as usize {
                let pts = summaries
                    .iter()
                    .filter_map(|&(c, l)| Some((c, *l.share.get(lane)?)))
                    .collect();
                // Its own symbol for every line: curves apart by more than their colour.
                let at = k * curve.lanes.count as usize + lane;
                let marker = Marker::CYCLE[at % Marker::CYCLE.len()];
                let side = match (lane, curve.lanes.count as usize) {
                    (0, _) => " (right)",
                    (l, n) if l + 1 == n => " (left)",
                    _ => "",
                };
                lines.push((
                    pts,
                    color,
                    marker,
                    format!("{name}: lane {}{side}", lane + 1),
                ));
            }
        }
        let top = lines
            .iter()
            .flat_map(|l| l.0.iter().map(|(_, e)| e.mean + e.stderr))
            .fold(0.0, f64::max)
            .max(1e-6);
        let y_desc = match usage {
            true => "share of the vehicles in the lane",
            false => "lane changes per vehicle per step",
        };
        let mut chart = captioned_chart(
            root,
            &self.r.panel.title,
            0.0..c_top(sw) * 1.02,
            0.0..top * 1.15,
            ("density c (vehicles per site, per lane)", y_desc),
        )?;
        if usage {
            // The even share of each road, where the lanes would be used alike.
            let mut shares: Vec<u32> = curves.iter().map(|c| c.lanes.count).collect();
            shares.dedup();
            for k in shares {
                let y = 1.0 / k as f64;
                draw_plain_line(&mut chart, &[(0.0, y), (c_top(sw), y)], BLACK, 2)?;
            }
        }
        for (pts, color, marker, label) in &lines {
            draw_estimates(&mut chart, pts, (*color, *marker), label)?;
        }
        self.legend(&mut chart)
    }

    /// Flux against the fraction of slow vehicles: one line per road (lanes) and density, and
    /// for each density the slow vehicles' free flow `c (vmax_s − p_s)` dashed, the flux one
    /// lane is held to when every vehicle drives behind a slow one.
    fn slow_fraction_chart<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), Error> {
        let sw = self.sw;
        let lines = slow_lines(sw);
        let top = sw
            .points
            .iter()
            .map(|p| p.flux.mean + p.flux.stderr)
            .fold(0.0, f64::max)
            .max(1e-6);
        let mut chart = captioned_chart(
            root,
            &self.r.panel.title,
            0.0..1.02,
            0.0..top * 1.15,
            (
                "fraction of slow vehicles",
                "flux J (vehicles per site per step, per lane)",
            ),
        )?;
        let mut densities: Vec<u64> = lines.iter().map(|(k, _)| k.1).collect();
        densities.sort_unstable();
        densities.dedup();
        let color_of =
            |c: u64| PALETTE[densities.iter().position(|&d| d == c).unwrap_or(0) % PALETTE.len()];
        // Colour names the density, the symbol the road.
        let mut roads: Vec<&str> = Vec::new();
        for (k, _) in &lines {
            if !roads.contains(&k.0.as_str()) {
                roads.push(&k.0);
            }
        }
        for (k, idx) in &lines {
            let road = roads.iter().position(|&r| r == k.0).unwrap_or(0);
            let marker = Marker::CYCLE[road % Marker::CYCLE.len()];
            let mut pts: Vec<(f64, nasch_core::Estimate)> = idx
                .iter()
                .filter_map(|&i| Some((sw.points[i].slow?.fraction, sw.points[i].flux)))
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let road = match k.0.as_str() {
                "" => "1 lane".to_string(),
                t => t.to_string(),
            };
            let label = format!("{road}, c = {}", f64::from_bits(k.1));
            draw_estimates(&mut chart, &pts, (color_of(k.1), marker), &label)?;
        }
        // Each density's free flow of the slow vehicles, once.
        let mut drawn: Vec<(u64, u32, u64)> = Vec::new();
        for (k, idx) in &lines {
            let pt = &sw.points[idx[0]];
            let Some(slow) = pt.slow else { continue };
            let ps = slow.p.or(pt.p).unwrap_or(0.0);
            if drawn.contains(&(k.1, slow.vmax, ps.to_bits())) {
                continue;
            }
            drawn.push((k.1, slow.vmax, ps.to_bits()));
            let y = f64::from_bits(k.1) * (slow.vmax as f64 - ps);
            draw_plain_line(&mut chart, &[(0.0, y), (1.0, y)], color_of(k.1), 1)?;
        }
        if let Some(&(_, vs, ps)) = drawn.first() {
            let ps = f64::from_bits(ps);
            chart
                .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                .map_err(err("legend"))?
                .label(format!(
                    "dashed: the slow vehicles' free flow c ({vs} − {ps})"
                ))
                .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], BLACK));
        }
        self.legend(&mut chart)
    }

    fn coexistence<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), Error> {
        let sw = self.sw;
        let ps: Vec<f64> = sw.points.iter().filter_map(|p| p.p).collect();
        let dp = step(ps.clone(), 0.1);
        let (p_lo, p_hi) = (
            ps.iter().cloned().fold(f64::INFINITY, f64::min),
            ps.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
        );
        if !p_lo.is_finite() {
            return Err(Error::Plot(
                "a coexistence map needs NaSch grid points (with a braking probability p)".into(),
            ));
        }
        let mut chart = self.chart(
            root,
            0.0..c_top(sw) * 1.02,
            (p_lo - dp * 0.6)..(p_hi + dp * 0.6),
            ("density c (vehicles per site)", "braking probability p"),
        )?;
        let mut vmaxes: Vec<u32> = sw.curves.iter().map(|c| c.vmax).collect();
        vmaxes.dedup();
        vmaxes.sort_unstable();
        vmaxes.dedup();
        // One legend entry per theory, however many vmax and p-rows it frames.
        let mut framed: Vec<String> = Vec::new();
        for (k, &vmax) in vmaxes.iter().enumerate() {
            let color = PALETTE[k % PALETTE.len()];
            let curves: Vec<&Curve> = sw.curves.iter().filter(|c| c.vmax == vmax).collect();
            // Each p-row of cells is split into one band per vmax, so that regions of different
            // vmax side by side stay visible where they overlap.
            let band = dp / vmaxes.len() as f64;
            let bottom = -dp / 2.0 + band * k as f64;
            let cells = |regime| regime_cells(sw, &curves, Some(regime), bottom, band);
            let fill = color.mix(0.45).filled();
            chart
                .draw_series(
                    cells(Regime::JammedAndFree)
                        .into_iter()
                        .map(|c| Rectangle::new(c, fill)),
                )
                .map_err(err("cells"))?
                .label(format!("vmax = {vmax}: {}", Regime::JammedAndFree.label()))
                .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 18, y + 6)], fill));
            // Two peaks with none at j = 0 (dense platoons, small p): outlined, so that the
            // jammed-and-free cells stay the filled ones.
            let off_zero = cells(Regime::TwoPeaksOffZero);
            if !off_zero.is_empty() {
                let outline = color.stroke_width(2);
                chart
                    .draw_series(off_zero.into_iter().map(|c| Rectangle::new(c, outline)))
                    .map_err(err("cells"))?
                    .label(format!(
                        "vmax = {vmax}: {}",
                        Regime::TwoPeaksOffZero.label()
                    ))
                    .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 18, y + 6)], outline));
            }
            let undecided = regime_cells(sw, &curves, None, bottom, band);
            draw_undecided(&mut chart, undecided, &mut framed)?;
            draw_theory_frames(&mut chart, sw, vmax, (bottom, band), &mut framed)?;
            draw_flux_maxima(&mut chart, &curves, vmax, color)?;
        }
        self.legend(&mut chart)
    }
}

/// Grid points whose range holds too little of their gap distribution to decide a regime: grey
/// cells, one legend entry for all vmax (`framed` lists the entries made).
fn draw_undecided<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    cells: Vec<[(f64, f64); 2]>,
    framed: &mut Vec<String>,
) -> Result<(), Error> {
    if cells.is_empty() {
        return Ok(());
    }
    let grey = RGBColor(150, 150, 150).mix(0.5).filled();
    let series = chart
        .draw_series(cells.into_iter().map(|c| Rectangle::new(c, grey)))
        .map_err(err("undecided cells"))?;
    let label = format!(
        "undecided: under {:.0} % of the gaps within x_max",
        100.0 * nasch_panels::sweep::MIN_MASS_IN_RANGE
    );
    if !framed.contains(&label) {
        series
            .label(label.clone())
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 18, y + 6)], grey));
        framed.push(label);
    }
    Ok(())
}

/// Where a theory's gap distribution has a jammed and a free peak: a black frame around each
/// run of such densities in the band `bottom … bottom + band` of vmax's p-rows, over the Monte
/// Carlo's cells; one legend entry per theory, for every vmax (the frame is the same, its band
/// says the vmax; `framed` lists the entries made).
fn draw_theory_frames<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    sw: &SweepResult,
    vmax: u32,
    (bottom, band): (f64, f64),
    framed: &mut Vec<String>,
) -> Result<(), Error> {
    for line in sw.lines.iter().filter(|l| l.vmax == vmax) {
        let runs = theory_runs(line, bottom, band);
        if runs.is_empty() {
            continue;
        }
        let frame = BLACK.stroke_width(1);
        let label = format!(
            "{}: {} (frame, in each vmax's band)",
            nasch_panels::config::theory_label(line.theory, line.n),
            Regime::JammedAndFree.label()
        );
        let series = chart
            .draw_series(runs.into_iter().map(|c| Rectangle::new(c, frame)))
            .map_err(err("theory cells"))?;
        if !framed.contains(&label) {
            series
                .label(label.clone())
                .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 18, y + 6)], frame));
            framed.push(label);
        }
    }
    Ok(())
}

/// vmax's flux maxima `c_m(p)`: a line through them, their error bars and points.
fn draw_flux_maxima<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    curves: &[&Curve],
    vmax: u32,
    color: RGBColor,
) -> Result<(), Error> {
    let cm: Vec<(f64, f64, f64)> = curves
        .iter()
        .filter_map(|c| {
            let m = c.maximum.as_ref().ok()?;
            Some((m.c_m.mean, c.p?, m.c_m.stderr))
        })
        .collect();
    let line = color.stroke_width(2);
    chart
        .draw_series(LineSeries::new(cm.iter().map(|&(c, p, _)| (c, p)), line))
        .map_err(err("c_m"))?
        .label(format!("vmax = {vmax}: flux maximum c_m(p)"))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], line));
    for &(c, p, e) in &cm {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(c - e, p), (c + e, p)],
                color.stroke_width(1),
            )))
            .map_err(err("c_m error bars"))?;
    }
    chart
        .draw_series(
            cm.iter()
                .map(|&(c, p, _)| Circle::new((c, p), 3, color.filled())),
        )
        .map_err(err("c_m points"))?;
    Ok(())
}

/// The map cells of the curves' grid points whose verdict is `verdict` (`None`: undecided):
/// each point's density step wide, in the band `bottom … bottom + band` of its p-row.
fn regime_cells(
    sw: &SweepResult,
    curves: &[&Curve],
    verdict: Option<Regime>,
    bottom: f64,
    band: f64,
) -> Vec<[(f64, f64); 2]> {
    curves
        .iter()
        .flat_map(|c| {
            let dc = step(
                c.points.iter().map(|&i| sw.points[i].density).collect(),
                0.01,
            );
            c.points
                .iter()
                .map(|&i| &sw.points[i])
                .filter(|pt| pt.verdict() == verdict)
                .filter_map(move |pt| {
                    let p = pt.p?;
                    Some([
                        (pt.density - dc / 2.0, p + bottom),
                        (pt.density + dc / 2.0, p + bottom + band),
                    ])
                })
                .collect::<Vec<_>>()
        })
        .collect()
}

/// The theory line's runs of consecutive densities (by its own step) where it has a jammed and
/// a free peak, each as one rectangle in the band `bottom … bottom + band` of its p-row.
fn theory_runs(line: &TheoryLine, bottom: f64, band: f64) -> Vec<[(f64, f64); 2]> {
    let Some(p) = line.p else {
        return Vec::new();
    };
    let dc = step(line.points.iter().map(|pt| pt.density).collect(), 0.01);
    let inside: Vec<f64> = line.regime_densities(Regime::JammedAndFree);
    let mut runs: Vec<(f64, f64)> = Vec::new();
    for c in inside {
        match runs.last_mut() {
            Some(run) if c - run.1 < 1.5 * dc => run.1 = c,
            _ => runs.push((c, c)),
        }
    }
    runs.into_iter()
        .map(|(a, b)| {
            [
                (a - dc / 2.0, p + bottom),
                (b + dc / 2.0, p + bottom + band),
            ]
        })
        .collect()
}

/// The line styles of a fundamental diagram's sources, as a distributions panel has them: the
/// colour names the curve (its vmax), the style the source, each once in the legend. The exact
/// `vmax = 1` flux comes first, then the theories in the order they first appear.
struct SourceStyles {
    exact: bool,
    theories: Vec<TheoryName>,
}

impl SourceStyles {
    fn of(sw: &SweepResult, homogeneous: bool) -> SourceStyles {
        let mut theories = Vec::new();
        for l in &sw.lines {
            if !theories.contains(&l.theory) {
                theories.push(l.theory);
            }
        }
        let exact = homogeneous
            && sw
                .curves
                .iter()
                .any(|c| (c.kind, c.vmax) == (ModelKind::Nasch, 1) && c.p.is_some());
        SourceStyles { exact, theories }
    }

    fn exact(&self) -> usize {
        0
    }

    fn of_line(&self, line: &TheoryLine) -> usize {
        let k = self.theories.iter().position(|&t| t == line.theory);
        usize::from(self.exact) + k.unwrap_or(0)
    }

    /// The legend's source entries: label and line style. An n-cluster source whose lines
    /// differ in `n` names each `n` with its vmax; `p` is named where the curves differ in it.
    fn legend(&self, sw: &SweepResult, exact_drawn: bool) -> Vec<(String, usize)> {
        let mut ps: Vec<Option<f64>> = sw.curves.iter().map(|c| c.p).collect();
        ps.dedup();
        let one_p = ps.len() <= 1;
        let mut out = Vec::new();
        if exact_drawn {
            out.push(("exact, vmax = 1 (infinite ring)".to_string(), self.exact()));
        }
        for (k, &t) in self.theories.iter().enumerate() {
            let lines: Vec<&TheoryLine> = sw.lines.iter().filter(|l| l.theory == t).collect();
            let mut label = nasch_panels::config::theory_label(t, lines[0].n);
            if lines.iter().any(|l| l.n != lines[0].n) {
                let each: Vec<String> = lines
                    .iter()
                    .map(|l| format!("{} at vmax = {}", l.n.unwrap_or(0), l.vmax))
                    .collect();
                label = format!("n-cluster (n = {})", each.join(", "));
            }
            if !one_p {
                let mut at: Vec<String> = lines
                    .iter()
                    .filter_map(|l| l.p.map(|p| p.to_string()))
                    .collect();
                at.dedup();
                label += &format!(", p = {}", at.join(", "));
            }
            out.push((label, usize::from(self.exact) + k));
        }
        out
    }
}

/// The exact `vmax = 1` flux of the infinite ring (Eqs. 49–50), in the vmax = 1 curve's colour
/// (the legend's source entry names it).
fn draw_exact<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    p: f64,
    c_max: f64,
    color: RGBColor,
    style: usize,
) -> Result<(), Error> {
    let Some(line) = nasch_panels::sweep::exact_vmax1_flux(p) else {
        return Ok(());
    };
    let pts: Vec<(f64, f64)> = line.into_iter().filter(|&(c, _)| c <= c_max).collect();
    draw_plain_line(chart, &pts, color, style)
}

/// The slow-to-start model's jammed branch `J = (1 − p0)(1 − c)`, a dashed black line.
fn draw_jam_branch<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    p0: f64,
    c_max: f64,
) -> Result<(), Error> {
    let line: Vec<(f64, f64)> = [0.0, c_max]
        .iter()
        .map(|&c| (c, nasch_panels::checks::claims::jam_branch_flux(p0, c)))
        .collect();
    let label = format!("jammed branch (1 − p0)(1 − c), p0 = {p0}");
    draw_theory(chart, &label, &line, BLACK, 1)
}

/// One curve's points with error bars and markers, and its fitted maximum as a filled circle
/// with error bars in both directions.
fn draw_flux_curve<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    sw: &SweepResult,
    curve: &Curve,
    (color, marker): (RGBColor, Marker),
    c_max: f64,
) -> Result<(), Error> {
    let pts: Vec<(f64, nasch_core::Estimate)> = curve
        .points
        .iter()
        .map(|&i| (sw.points[i].density, sw.points[i].flux))
        .filter(|&(c, _)| within(c, c_max))
        .collect();
    let name = curve.legend_label(&sw.curves);
    let label = match &curve.maximum {
        Ok(m) => format!(
            "{name}: c_m = {:.4} ± {:.4}, J_max = {:.4} ± {:.4}",
            m.c_m.mean, m.c_m.stderr, m.j_max.mean, m.j_max.stderr
        ),
        Err(NoMaximum::Zoned) => name,
        Err(_) if !curve.initial.is_random() => name,
        Err(_) => format!("{name}: no maximum in the grid"),
    };
    draw_estimates(chart, &pts, (color, marker), &label)?;
    if let Some(m) = curve
        .maximum
        .as_ref()
        .ok()
        .filter(|m| within(m.c_m.mean, c_max))
    {
        let (c, j) = (m.c_m, m.j_max);
        let bars = [
            vec![(c.mean - c.stderr, j.mean), (c.mean + c.stderr, j.mean)],
            vec![(c.mean, j.mean - j.stderr), (c.mean, j.mean + j.stderr)],
        ];
        chart
            .draw_series(
                bars.into_iter()
                    .map(|b| PathElement::new(b, color.stroke_width(2))),
            )
            .map_err(err("maximum"))?;
        chart
            .draw_series(std::iter::once(Circle::new(
                (c.mean, j.mean),
                5,
                color.filled(),
            )))
            .map_err(err("maximum"))?;
    }
    Ok(())
}

/// Points `(c, y ± σ)` joined by a line in `color`, with their error bars and `marker`, and a
/// legend entry `label`.
fn draw_estimates<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    pts: &[(f64, nasch_core::Estimate)],
    (color, marker): (RGBColor, Marker),
    label: &str,
) -> Result<(), Error> {
    let means: Vec<(f64, f64)> = pts.iter().map(|&(c, e)| (c, e.mean)).collect();
    chart
        .draw_series(LineSeries::new(
            means.iter().copied(),
            color.stroke_width(1),
        ))
        .map_err(err("lines"))?;
    for &(c, e) in pts.iter().filter(|(_, e)| e.stderr > 0.0) {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(c, e.mean - e.stderr), (c, e.mean + e.stderr)],
                color.stroke_width(1),
            )))
            .map_err(err("error bars"))?;
    }
    let strokes = marker_strokes(marker, 4);
    for stroke in strokes.iter().filter(|s| !s.is_empty()) {
        chart
            .draw_series(means.iter().map(|&p| {
                EmptyElement::at(p) + PathElement::new(stroke.clone(), color.stroke_width(1))
            }))
            .map_err(err("markers"))?;
    }
    chart
        .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
        .map_err(err("legend"))?
        .label(label)
        .legend(move |(x, y)| {
            EmptyElement::at((x + 10, y))
                + PathElement::new(vec![(-10, 0), (10, 0)], color.stroke_width(1))
                + PathElement::new(strokes[0].clone(), color.stroke_width(1))
                + PathElement::new(strokes[1].clone(), color.stroke_width(1))
        });
    Ok(())
}

/// Viridis (matplotlib's sequential map, readable in grey and by colour-blind readers) at
/// `h ∈ [0, 1]`, linear between eight stops.
fn viridis(h: f64) -> RGBColor {
    const STOPS: [(u8, u8, u8); 8] = [
        (68, 1, 84),
        (70, 50, 127),
        (54, 92, 141),
        (39, 127, 143),
        (31, 162, 136),
        (74, 194, 110),
        (160, 219, 57),
        (254, 232, 37),
    ];
    let x = h.clamp(0.0, 1.0) * (STOPS.len() - 1) as f64;
    let k = (x.floor() as usize).min(STOPS.len() - 2);
    let t = x - k as f64;
    let mix = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * t).round() as u8;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The cells of a phase map: each `(α, β, J)` filled by its current relative to `top`
/// (viridis), its value written in it.
fn draw_cells<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    cells: &[(f64, f64, f64)],
    (da, db): (f64, f64),
    top: f64,
) -> Result<(), Error> {
    for &(a, b, j) in cells {
        let h = (j / top).clamp(0.0, 1.0);
        let color = viridis(h);
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(a - da / 2.0, b - db / 2.0), (a + da / 2.0, b + db / 2.0)],
                color.filled(),
            )))
            .map_err(err("cells"))?;
        let ink = if h > 0.6 { BLACK } else { WHITE };
        let font = ("sans-serif", 11).into_font().color(&ink);
        let text = font.pos(plotters::style::text_anchor::Pos::new(
            plotters::style::text_anchor::HPos::Center,
            plotters::style::text_anchor::VPos::Center,
        ));
        chart
            .draw_series(std::iter::once(Text::new(format!("{j:.3}"), (a, b), text)))
            .map_err(err("cell values"))?;
    }
    Ok(())
}

/// The exact phase boundaries of NaSch `vmax = 1` with braking `p` on a map whose plotted area
/// spans `corners` (lower left, upper right).
fn draw_exact_boundaries<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    p: f64,
    corners: ((f64, f64), (f64, f64)),
) -> Result<(), Error> {
    let ac = nasch_theory::open_road::alpha_c(p);
    let ((x0, _), (x1, y1)) = corners;
    let style = RED.stroke_width(3);
    for path in [
        vec![(0.0, 0.0), (ac, ac)],
        vec![(ac, ac), (ac, y1)],
        vec![(ac, ac), (x1, ac)],
    ] {
        chart
            .draw_series(std::iter::once(PathElement::new(path, style)))
            .map_err(err("phase boundaries"))?;
    }
    chart
        .draw_series(std::iter::once(Text::new(
            format!("exact phase boundaries (α_c = 1 − √p = {ac:.3})"),
            (x0 + 0.01, y1 - 0.02),
            ("sans-serif", 13).into_font().color(&RED),
        )))
        .map_err(err("phase boundary label"))?;
    Ok(())
}
