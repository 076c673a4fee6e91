//! What a distributions panel's colours and line styles mean: one colour per density, shared by
//! every source at that density, and the source told by the mark (Monte Carlo: symbols with
//! error bars; each theory its own line style), so that the legend names each density once and
//! each source once instead of every series. Where one density is drawn (a facet, a panel of
//! one density) the colour names the source too ([`source_colour`]).

use nasch_panels::config::{theory_label, ModelColumns, ModelKind, Series, SeriesSource};
use plotters::style::RGBColor;

/// The Okabe–Ito palette (distinguishable with the common colour-vision deficiencies), without
/// its yellow, which is too pale on white, and a mid grey in its place; black last.
pub(crate) const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(120, 120, 120),
    RGBColor(0, 0, 0),
];

/// A theory's colour where one density is drawn (a facet, or a panel of one density) and the
/// Monte Carlo is black: the palette without its black (beyond seven sources the line style
/// tells them apart).
pub(crate) fn source_colour(style: usize) -> RGBColor {
    PALETTE[style % (PALETTE.len() - 1)]
}

/// Line styles of the theories, in the order a panel's sources appear (see
/// [`crate::draw_theory_line`]).
pub(crate) const LINE_STYLES: usize = 8;

/// Where a series stands, for its colour: its density, and an open road's entry and exit (two
/// roads of one exact bulk density are different curves), by their bits.
type Point = (u64, Option<(u64, u64)>);

fn point(s: &Series) -> Point {
    let open = s.source.open().map(|(a, b)| (a.to_bits(), b.to_bits()));
    (s.density_requested.to_bits(), open)
}

/// How one series is drawn: its colour and, for a theory, its line style.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Ink {
    /// Index into [`PALETTE`] (cycling): the series' density.
    pub colour: usize,
    /// A theory's line style (`None`: Monte Carlo symbols).
    pub style: Option<usize>,
}

/// A legend entry of one density.
#[derive(Clone, Debug)]
pub(crate) struct DensityEntry {
    pub label: String,
    /// Index into [`PALETTE`].
    pub colour: usize,
    /// The Monte Carlo series that lends its marker to the entry (the density's first), if any.
    pub marker: Option<usize>,
}

/// How a source is shown in the legend.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Mark {
    /// The Monte Carlo: the marker of series `series`.
    Marker { series: usize },
    /// A theory: line style `style`.
    Line { style: usize },
}

/// A panel's encoding: per series its colour and (for theory) line style, and the legend.
pub(crate) struct Encoding {
    /// Per series, in order.
    pub series: Vec<Ink>,
    /// Legend entries for the densities.
    pub densities: Vec<DensityEntry>,
    /// Legend entries for the sources: label and mark, the Monte Carlo first.
    pub sources: Vec<(String, Mark)>,
}

/// The value of `f` most of `columns` share (the last of equals), the default for none.
fn most_common<T: PartialEq + Default>(
    columns: &[ModelColumns],
    f: impl Fn(&ModelColumns) -> T,
) -> T {
    let mut counts: Vec<(T, usize)> = Vec::new();
    for c in columns {
        let k = f(c);
        match counts.iter_mut().find(|(x, _)| *x == k) {
            Some((_, n)) => *n += 1,
            None => counts.push((k, 1)),
        }
    }
    counts
        .into_iter()
        .max_by_key(|&(_, n)| n)
        .map(|(k, _)| k)
        .unwrap_or_default()
}

impl Encoding {
    /// The encoding of a panel's series, in order.
    pub(crate) fn of(all: &[&Series]) -> Encoding {
        let columns: Vec<ModelColumns> = all.iter().map(|s| s.model_columns()).collect();
        // The panel's own model: the most common vmax and p; only what differs is written.
        let vmax = most_common(&columns, |c| c.vmax);
        let p = most_common(&columns, |c| c.p);
        let mut densities: Vec<DensityEntry> = Vec::new();
        // A density with several Monte Carlo series (rings of other lengths, other labels)
        // gives each its own colour and its own label; its theories share one colour apart.
        let mc_at = |at: Point| all.iter().filter(|s| s.is_mc() && point(s) == at).count();
        let mut density_keys: Vec<(Point, Option<usize>)> = Vec::new();
        let mut sources: Vec<(String, Mark)> = Vec::new();
        let mut source_keys: Vec<String> = Vec::new();
        let mut styles = 0;
        let mut series = Vec::new();
        for (i, s) in all.iter().enumerate() {
            let own = s.is_mc() && mc_at(point(s)) > 1;
            let key = (point(s), own.then_some(i));
            let colour = match density_keys.iter().position(|&k| k == key) {
                Some(k) => k,
                None => {
                    density_keys.push(key);
                    densities.push(DensityEntry {
                        label: String::new(),
                        colour: density_keys.len() - 1,
                        marker: None,
                    });
                    density_keys.len() - 1
                }
            };
            if s.is_mc() && densities[colour].marker.is_none() {
                densities[colour].marker = Some(i);
            }
            let ModelColumns { kind, vmax: v, .. } = columns[i];
            let mut source = match &s.source {
                SeriesSource::MonteCarlo(_) => match kind {
                    ModelKind::Asep => "ASEP Monte Carlo".to_string(),
                    _ => "Monte Carlo".to_string(),
                },
                SeriesSource::Theory(t) => theory_label(t.theory, t.n),
            };
            // A theory for another model than the panel's (Fig. 6's vmax = 1 law) says which.
            if !s.is_mc() && v != vmax {
                source += &format!(", vmax = {v}");
            }
            let mark = match source_keys.iter().position(|k| *k == source) {
                Some(k) => sources[k].1,
                None => {
                    let mark = if s.is_mc() {
                        Mark::Marker { series: i }
                    } else {
                        styles += 1;
                        Mark::Line {
                            style: (styles - 1) % LINE_STYLES,
                        }
                    };
                    source_keys.push(source.clone());
                    sources.push((source, mark));
                    mark
                }
            };
            let style = match mark {
                Mark::Line { style } => Some(style),
                Mark::Marker { .. } => None,
            };
            series.push(Ink { colour, style });
        }
        label_densities(all, &columns, &density_keys, &mut densities, (vmax, p));
        // Monte Carlo first among the sources.
        sources.sort_by_key(|(_, m)| matches!(m, Mark::Line { .. }));
        Encoding {
            series,
            densities,
            sources,
        }
    }
}

/// Each density's label: its Monte Carlo series' own label where it has a colour of its own or
/// is an open road, else `c = …` with the vmax or p that differ from the panel's.
fn label_densities(
    all: &[&Series],
    columns: &[ModelColumns],
    density_keys: &[(Point, Option<usize>)],
    densities: &mut [DensityEntry],
    (vmax, p): (u32, Option<f64>),
) {
    // A density's label, with the vmax or p its Monte Carlo series has where that is not
    // the panel's (the time-headway panel's c = 0.3 at p = 0.25).
    for (k, entry) in densities.iter_mut().enumerate() {
        if let (_, Some(own)) = density_keys[k] {
            entry.label = all[own].label.clone();
            continue;
        }
        let i = all
            .iter()
            .position(|s| (point(s), None) == density_keys[k])
            .unwrap_or(0);
        let at = entry.marker.unwrap_or(i);
        if all[at].source.open().is_some() {
            // An open road is named by its entry and exit, not by a density.
            entry.label = all[at].label.clone();
            continue;
        }
        let ModelColumns { vmax: v, p: q, .. } = columns[at];
        let mut label = format!("c = {}", all[at].density_requested);
        if v != vmax {
            label += &format!(", vmax = {v}");
        }
        if let Some(q) = q {
            if Some(q) != p {
                label += &format!(", p = {q}");
            }
        }
        entry.label = label;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nasch_panels::config::Panel;

    /// Every distributions panel in `configs/` has a legend of at most 12 entries (densities
    /// plus sources), however many series it draws.
    #[test]
    fn every_panel_legend_has_at_most_12_entries() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
        let mut checked = 0;
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_none_or(|e| e != "toml") {
                continue;
            }
            let panel = Panel::load(&path).unwrap();
            if !matches!(panel.kind, nasch_panels::config::PanelKind::Distributions) {
                continue;
            }
            let series: Vec<&Series> = panel.series.iter().collect();
            let enc = Encoding::of(&series);
            let entries = enc.densities.len() + enc.sources.len();
            assert!(
                entries <= 12,
                "{}: {entries} legend entries",
                path.display()
            );
            checked += 1;
        }
        assert!(checked >= 15, "{checked} panels");
    }

    /// Sources at one density share its colour; a source keeps its line style across densities.
    #[test]
    fn colour_follows_density_and_style_follows_source() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
        let panel = Panel::load(&dir.join("fig2a.toml")).unwrap();
        let series: Vec<&Series> = panel.series.iter().collect();
        let enc = Encoding::of(&series);
        assert_eq!(enc.densities.len(), 5);
        assert_eq!(enc.sources.len(), 3);
        assert_eq!(enc.sources[0].0, "Monte Carlo");
        for (i, a) in series.iter().enumerate() {
            for (j, b) in series.iter().enumerate() {
                let same_c = a.density_requested == b.density_requested;
                assert_eq!(
                    enc.series[i].colour == enc.series[j].colour,
                    same_c,
                    "{} / {}",
                    a.label,
                    b.label
                );
                if a.source_name() == b.source_name() {
                    assert_eq!(enc.series[i].style, enc.series[j].style);
                }
            }
        }
        assert_eq!(enc.densities[0].label, "c = 0.2");
    }

    /// Monte Carlo series at one density that differ otherwise (rings of 10^3 … 10^5 sites)
    /// keep their own colours and labels; the theory at that density has a colour of its own.
    #[test]
    fn several_runs_at_one_density_stay_apart() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/long");
        let panel = Panel::load(&dir.join("fig6-rings.toml")).unwrap();
        let series: Vec<&Series> = panel.series.iter().collect();
        let enc = Encoding::of(&series);
        let labels: Vec<&str> = enc.densities.iter().map(|d| d.label.as_str()).collect();
        assert_eq!(enc.densities.len(), 8, "{labels:?}");
        assert!(labels.contains(&"c = 0.05, L = 10^3"), "{labels:?}");
        assert!(labels.contains(&"c = 0.05"), "{labels:?}");
        let colours: Vec<usize> = enc.series.iter().map(|s| s.colour).collect();
        let mut distinct = colours.clone();
        distinct.sort_unstable();
        distinct.dedup();
        assert_eq!(distinct.len(), 8, "{colours:?}");
    }
}
