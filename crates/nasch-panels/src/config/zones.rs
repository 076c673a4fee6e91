//! `[[zone]]`: stretches of the road with a braking probability and/or a largest speed of their
//! own ([`nasch_core::Zone`]), the same for every Monte Carlo series of the panel.
//!
//! ```toml
//! [[zone]]
//! first_site = 4001   # sites are numbered 1..=L
//! sites = 1000
//! p = 0.75            # and/or vmax = 2
//! ```
//!
//! A zone must lie on every series' ring, have `p` in `[0, 1]` and `vmax` from 1 to the
//! series' own, overlap no other zone and change something (`p` or `vmax`). Zones are for
//! NaSch and the slow-to-start model, on rings and open roads; the theories are of a road alike
//! everywhere, so a panel with zones has Monte Carlo series only.

use super::raw::{RawSeries, RawZone};
use super::span::{ConfigError, ConfigText};
use super::{ObservableName, PanelKind, Series, SeriesSource};
use serde::Serialize;
use toml::Spanned;

/// One `[[zone]]` table, validated.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ZoneSpec {
    /// First site, `1..=L`.
    pub first_site: u64,
    /// Sites in the zone.
    pub sites: u64,
    /// Its braking probability (`None`: the road's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub p: Option<f64>,
    /// Its largest speed (`None`: the road's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vmax: Option<u32>,
}

/// What one series changes of the panel's first `[[zone]]` (`series.zone_p`, `.zone_sites`,
/// `.zone_vmax`; a sweep's axes of the same names): a zone's `p`, length or speed limit swept.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct ZoneChange {
    /// Its braking probability.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub p: Option<f64>,
    /// Its sites (from its `first_site`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sites: Option<u64>,
    /// Its largest speed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vmax: Option<u32>,
}

impl ZoneChange {
    /// Whether it changes nothing.
    pub fn is_none(&self) -> bool {
        *self == ZoneChange::default()
    }

    /// The change as a label names it (`zone p = 0.6, zone of 100 sites`; empty for none).
    pub fn tag(&self) -> String {
        let mut parts = Vec::new();
        if let Some(p) = self.p {
            parts.push(format!("zone p = {p}"));
        }
        if let Some(v) = self.vmax {
            parts.push(format!("zone vmax = {v}"));
        }
        if let Some(n) = self.sites {
            parts.push(format!("zone of {n} sites"));
        }
        parts.join(", ")
    }
}

impl ZoneSpec {
    /// The engine's zone.
    pub fn engine(&self) -> nasch_core::Zone {
        nasch_core::Zone {
            first_site: self.first_site,
            sites: self.sites,
            p: self.p,
            vmax: self.vmax,
        }
    }

    /// The last site of the zone.
    pub fn last_site(&self) -> u64 {
        self.first_site + self.sites - 1
    }
}

/// The `[[zone]]` tables, checked against the panel's series.
pub(super) fn all(
    src: &ConfigText,
    raw: &[Spanned<RawZone>],
    series: &[Series],
    kind: &PanelKind,
) -> Result<Vec<ZoneSpec>, ConfigError> {
    let mut zones: Vec<(ZoneSpec, &Spanned<RawZone>)> = Vec::new();
    for (i, z) in raw.iter().enumerate() {
        zones.push((one(src, i, z)?, z));
    }
    if zones.is_empty() {
        return Ok(Vec::new());
    }
    apart(src, &zones)?;
    // A homogeneous series runs without the zones.
    for (j, s) in series.iter().enumerate() {
        if !s.mc().is_some_and(|m| m.homogeneous) {
            on_series(src, &zones, j, s, kind)?;
        }
    }
    Ok(zones.into_iter().map(|(z, _)| z).collect())
}

/// No two zones share a site.
fn apart(src: &ConfigText, zones: &[(ZoneSpec, &Spanned<RawZone>)]) -> Result<(), ConfigError> {
    let mut order: Vec<usize> = (0..zones.len()).collect();
    order.sort_by_key(|&i| zones[i].0.first_site);
    for w in order.windows(2) {
        let (a, b) = (zones[w[0]].0, zones[w[1]].0);
        if b.first_site <= a.last_site() {
            return Err(src.at(
                zones[w[1]].1,
                format!("zone[{}]", w[1]),
                format!(
                    "overlaps zone[{}] (sites {}..={}): this zone has sites {}..={}; a site \
                     belongs to one zone at most",
                    w[0],
                    a.first_site,
                    a.last_site(),
                    b.first_site,
                    b.last_site()
                ),
            ));
        }
    }
    Ok(())
}

/// Every zone fits series `j` (`s`): a NaSch or slow-to-start road, long enough, fast enough.
fn on_series(
    src: &ConfigText,
    zones: &[(ZoneSpec, &Spanned<RawZone>)],
    j: usize,
    s: &Series,
    kind: &PanelKind,
) -> Result<(), ConfigError> {
    let first = zones[0].1;
    let name = if let PanelKind::Sweep(_) = kind {
        format!("the sweep's point {}", s.label)
    } else {
        format!("series[{j}]")
    };
    let mc = match &s.source {
        SeriesSource::MonteCarlo(m) => m,
        // The exact small roads are solved with the zones (`on_theories`).
        SeriesSource::Theory(_) if matches!(kind, PanelKind::Distributions) => return Ok(()),
        SeriesSource::Theory(t) => {
            return Err(src.at(
                first,
                "zone[0]",
                format!(
                    "{name} is a theory curve ({}), and the theories are of a road alike \
                     everywhere: a panel with zones has Monte Carlo series only",
                    t.theory.as_str()
                ),
            ));
        }
    };
    if mc.model.kind() == super::ModelKind::Asep {
        return Err(src.at(
            first,
            "zone[0]",
            format!("{name} runs the ASEP; zones are for NaSch and the slow-to-start model"),
        ));
    }
    let road = if mc.open.is_some() { "road" } else { "ring" };
    // The zones this run drives on (its change to the first).
    let specs: Vec<ZoneSpec> = zones.iter().map(|z| z.0).collect();
    let zones: Vec<(ZoneSpec, &Spanned<RawZone>)> = mc
        .zones(&specs)
        .into_iter()
        .zip(zones.iter().map(|z| z.1))
        .collect();
    if !mc.zone.is_none() {
        apart(src, &zones).map_err(|e| ConfigError {
            message: format!(
                "with {name}'s zone change ({}): {}",
                mc.zone.tag(),
                e.message
            ),
            ..e
        })?;
    }
    for (i, (z, at)) in zones.iter().enumerate() {
        if z.last_site() > mc.length {
            return Err(src.at(
                at,
                format!("zone[{i}]"),
                format!(
                    "sites {}..={} run off {name}'s {road} of {} sites (sites are numbered \
                     1..={})",
                    z.first_site,
                    z.last_site(),
                    mc.length,
                    mc.length
                ),
            ));
        }
        if let Some(v) = z.vmax.filter(|&v| v > mc.model.vmax()) {
            let vmax = mc.model.vmax();
            return Err(src.at(
                at,
                format!("zone[{i}].vmax"),
                format!(
                    "vmax {v} is above {name}'s vmax {vmax}: a zone's vmax is a speed \
                     limit, 1 to {vmax}"
                ),
            ));
        }
    }
    Ok(())
}

/// The theory curves of a panel of `[[series]]` on the road with `zones`: the exact small
/// roads (`exact_ring`, `exact_open`) are solved with them; any other theory, being of a road
/// alike everywhere, only on a series with `homogeneous = true`.
pub(super) fn on_theories(
    src: &ConfigText,
    zones: &[ZoneSpec],
    raw: &[Spanned<RawZone>],
    series: &mut [Series],
    raw_series: &[Spanned<RawSeries>],
    (observable, road): (ObservableName, u64),
) -> Result<(), ConfigError> {
    let Some(first) = raw.first().filter(|_| !zones.is_empty()) else {
        return Ok(());
    };
    for (j, (s, r)) in series.iter_mut().zip(raw_series).enumerate() {
        let r = r.get_ref();
        let SeriesSource::Theory(t) = &s.source else {
            continue;
        };
        if r.homogeneous.as_ref().is_some_and(|h| *h.get_ref()) {
            continue;
        }
        let length = t
            .length
            .unwrap_or(r.length.as_ref().map_or(road, |v| *v.get_ref()));
        let zoned = t.with_zones(observable, zones, length).map_err(|why| {
            src.at(
                first,
                "zone[0]",
                format!(
                    "series[{j}] is a theory curve ({}) on the road with these zones: {why} \
                     (give the series homogeneous = true for the road without them)",
                    t.theory.as_str()
                ),
            )
        })?;
        s.source = SeriesSource::Theory(zoned);
    }
    Ok(())
}

/// One table's own values.
fn one(src: &ConfigText, i: usize, z: &Spanned<RawZone>) -> Result<ZoneSpec, ConfigError> {
    let r = z.get_ref();
    let (first_site, sites) = (*r.first_site.get_ref(), *r.sites.get_ref());
    if first_site == 0 {
        return Err(src.at(
            &r.first_site,
            format!("zone[{i}].first_site"),
            "sites are numbered from 1: first_site must be at least 1, got 0",
        ));
    }
    if sites == 0 {
        return Err(src.at(
            &r.sites,
            format!("zone[{i}].sites"),
            "a zone has at least 1 site, got 0",
        ));
    }
    let p = match &r.p {
        Some(p) if !(0.0..=1.0).contains(p.get_ref()) => {
            return Err(src.at(
                p,
                format!("zone[{i}].p"),
                format!(
                    "braking probability p must be in [0, 1], got {}",
                    p.get_ref()
                ),
            ))
        }
        p => p.as_ref().map(|p| *p.get_ref()),
    };
    let vmax = match &r.vmax {
        Some(v) if *v.get_ref() == 0 => {
            return Err(src.at(
                v,
                format!("zone[{i}].vmax"),
                "a zone's vmax is a speed limit, at least 1, got 0",
            ))
        }
        v => v
            .as_ref()
            .map(|v| (*v.get_ref()).min(u32::MAX as u64) as u32),
    };
    if p.is_none() && vmax.is_none() {
        return Err(src.at(
            z,
            format!("zone[{i}]"),
            "a zone needs its own p or vmax (or both); without either it changes nothing",
        ));
    }
    Ok(ZoneSpec {
        first_site,
        sites,
        p,
        vmax,
    })
}
