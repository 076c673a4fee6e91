//! `[[window]]`: stretches of a ring observed on their own, and the series that show them.
//!
//! ```toml
//! [[window]]
//! name = "upstream"   # series name it: window = "upstream"
//! first_site = 1001   # sites are numbered 1..=L
//! sites = 500
//! detector = 1250     # time headways of the vehicles leaving this site (default: the middle)
//! ```
//!
//! A series with `window = "upstream"` shows the window's gap, jam-distance, speed or
//! time-headway distribution (the time headways at its detector site), and its JSON the
//! window's density, mean speed and jammed fraction. Windows are for Monte Carlo rings and
//! open roads on panels of distributions (an open road's `[observe]` window stays its bulk
//! window, which its series show when they name none); `homogeneous = true` on a series runs
//! its road without the panel's zones, for comparison at the same sites.

use super::raw::{RawSeries, RawWindow};
use super::span::{ConfigError, ConfigText};
use super::{McRun, ObservableName, PanelKind, SeriesSource};
use serde::Serialize;
use toml::Spanned;

/// One `[[window]]` table, validated.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WindowSpec {
    /// What series call it.
    pub name: String,
    /// First site, `1..=L`.
    pub first_site: u64,
    /// Sites in the window.
    pub sites: u64,
    /// The site whose leaving vehicles give the window's time headways.
    pub detector: u64,
}

impl WindowSpec {
    /// The engine's window.
    pub fn engine(&self) -> nasch_core::Window {
        nasch_core::Window {
            first_site: self.first_site,
            sites: self.sites,
        }
    }

    /// The last site of the window.
    pub fn last_site(&self) -> u64 {
        self.first_site + self.sites - 1
    }
}

/// The `[[window]]` tables, checked against the panel's series, and each series' window.
pub(super) fn all(
    src: &ConfigText,
    raw: &[Spanned<RawWindow>],
    raw_series: &[Spanned<RawSeries>],
    series: &mut [super::Series],
    kind: &PanelKind,
    observable: ObservableName,
) -> Result<Vec<WindowSpec>, ConfigError> {
    let mut windows: Vec<WindowSpec> = Vec::new();
    for (i, w) in raw.iter().enumerate() {
        let spec = one(src, i, w)?;
        if let Some(j) = windows.iter().position(|v| v.name == spec.name) {
            return Err(src.at(
                &w.get_ref().name,
                format!("window[{i}].name"),
                format!(
                    "window[{j}] is called \"{}\" already: give each window its own name",
                    spec.name
                ),
            ));
        }
        windows.push(spec);
    }
    if let (Some(first), false) = (raw.first(), matches!(kind, PanelKind::Distributions)) {
        return Err(src.at(
            first,
            "window[0]",
            "windows are for panels of distributions (not sweeps or space-time diagrams): \
             remove the [[window]] tables",
        ));
    }
    for (j, (s, r)) in series.iter_mut().zip(raw_series).enumerate() {
        let at = Series::at(src, &windows, raw, j, r, observable);
        match &mut s.source {
            SeriesSource::MonteCarlo(mc) => mc.window = at.on_road(mc)?,
            SeriesSource::Theory(_) => at.none_on_theory()?,
        }
    }
    Ok(windows)
}

/// Series `j`'s window (`r` its table), checked against its run.
struct Series<'a> {
    src: &'a ConfigText<'a>,
    windows: &'a [WindowSpec],
    raw: &'a [Spanned<RawWindow>],
    j: usize,
    r: &'a Spanned<RawSeries>,
    observable: ObservableName,
}

impl<'a> Series<'a> {
    fn at(
        src: &'a ConfigText<'a>,
        windows: &'a [WindowSpec],
        raw: &'a [Spanned<RawWindow>],
        j: usize,
        r: &'a Spanned<RawSeries>,
        observable: ObservableName,
    ) -> Series<'a> {
        Series {
            src,
            windows,
            raw,
            j,
            r,
            observable,
        }
    }

    /// A theory curve names no window.
    fn none_on_theory(&self) -> Result<(), ConfigError> {
        match &self.r.get_ref().window {
            Some(w) => Err(self.src.at(
                w,
                format!("series[{}].window", self.j),
                "a window is observed in a Monte Carlo run; this series is a theory curve: \
                 remove the key",
            )),
            None => Ok(()),
        }
    }

    /// Every window lies on the road of `mc`; the index of the one the series names.
    fn on_road(&self, mc: &McRun) -> Result<Option<usize>, ConfigError> {
        let (src, j) = (self.src, self.j);
        let road = if mc.open.is_some() { "road" } else { "ring" };
        for (i, (w, at)) in self.windows.iter().zip(self.raw).enumerate() {
            if w.last_site() > mc.length {
                return Err(src.at(
                    at,
                    format!("window[{i}]"),
                    format!(
                        "sites {}..={} run off series[{j}]'s {road} of {} sites (sites are \
                         numbered 1..={})",
                        w.first_site,
                        w.last_site(),
                        mc.length,
                        mc.length
                    ),
                ));
            }
        }
        let Some(name) = &self.r.get_ref().window else {
            return Ok(None);
        };
        let field = format!("series[{j}].window");
        if !matches!(
            self.observable,
            ObservableName::Gap
                | ObservableName::JamDistance
                | ObservableName::Speed
                | ObservableName::TimeHeadway
        ) {
            return Err(src.at(
                name,
                field,
                format!(
                    "a window has gap, jam-distance, speed and time-headway distributions; this \
                     panel shows {}: remove the key",
                    self.observable.as_str()
                ),
            ));
        }
        match self.windows.iter().position(|w| w.name == *name.get_ref()) {
            Some(i) => Ok(Some(i)),
            None => {
                let names: Vec<String> = self
                    .windows
                    .iter()
                    .map(|w| format!("\"{}\"", w.name))
                    .collect();
                Err(src.at(
                    name,
                    field,
                    format!(
                        "no [[window]] is called \"{}\"; the panel's windows are: {}",
                        name.get_ref(),
                        if names.is_empty() {
                            "none (add a [[window]] table)".to_string()
                        } else {
                            names.join(", ")
                        }
                    ),
                ))
            }
        }
    }
}

/// One table's own values.
fn one(src: &ConfigText, i: usize, w: &Spanned<RawWindow>) -> Result<WindowSpec, ConfigError> {
    let r = w.get_ref();
    let (first_site, sites) = (*r.first_site.get_ref(), *r.sites.get_ref());
    if r.name.get_ref().trim().is_empty() {
        return Err(src.at(
            &r.name,
            format!("window[{i}].name"),
            "a window needs a name that series can give as window = \"…\"",
        ));
    }
    if first_site == 0 {
        return Err(src.at(
            &r.first_site,
            format!("window[{i}].first_site"),
            "sites are numbered from 1: first_site must be at least 1, got 0",
        ));
    }
    if sites == 0 {
        return Err(src.at(
            &r.sites,
            format!("window[{i}].sites"),
            "a window has at least 1 site, got 0",
        ));
    }
    let last = first_site.saturating_add(sites - 1);
    let detector = match &r.detector {
        Some(d) if !(first_site..=last).contains(d.get_ref()) => {
            return Err(src.at(
                d,
                format!("window[{i}].detector"),
                format!(
                    "the detector is a site of the window, {first_site}..={last}, got {}",
                    d.get_ref()
                ),
            ))
        }
        Some(d) => *d.get_ref(),
        None => first_site + (sites - 1) / 2,
    };
    Ok(WindowSpec {
        name: r.name.get_ref().clone(),
        first_site,
        sites,
        detector,
    })
}
