//! Validation of a space–time panel (`figure.observable = "space_time"`): the `[space_time]`
//! window, and series that can be drawn in it (Monte Carlo, a ring at least as long as the
//! window, no claims).

use super::raw::RawConfig;
use super::span::{ConfigError, ConfigText};
use super::{ObservableName, Series};
use nasch_core::MAX_SPACE_TIME_CELLS;
use serde::Serialize;

/// Most diagrams one panel may draw side by side.
pub const MAX_DIAGRAMS: usize = 6;

/// The window every series of a space–time panel is drawn in: sites `first_site ..
/// first_site + sites` of the ring, `steps` steps after the warm-up.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Window {
    /// The window's first site.
    pub first_site: u64,
    /// Sites in the window.
    pub sites: u64,
    /// Steps recorded after the warm-up.
    pub steps: u64,
}

/// A space-time panel's series: at most [`MAX_DIAGRAMS`], each a Monte Carlo ring that holds
/// the window (`sites` locates the message).
fn check_series(
    src: &ConfigText,
    sites: &toml::Spanned<u64>,
    w: Window,
    series: &[Series],
) -> Result<(), ConfigError> {
    if series.len() > MAX_DIAGRAMS {
        return Err(src.error(
            None,
            "series",
            format!(
                "a space-time panel draws at most {MAX_DIAGRAMS} diagrams side by side, got {}",
                series.len()
            ),
        ));
    }
    for (i, s) in series.iter().enumerate() {
        let Some(m) = s.mc() else {
            return Err(src.error(
                None,
                format!("series[{i}].source"),
                "a space-time diagram is drawn from a Monte Carlo run; remove the source",
            ));
        };
        if w.first_site + w.sites > m.length {
            return Err(src.at(
                sites,
                "space_time.sites",
                format!(
                    "the window (sites {} to {}) is larger than series[{i}]'s ring of \
                     L = {} sites",
                    w.first_site,
                    w.first_site + w.sites - 1,
                    m.length
                ),
            ));
        }
    }
    Ok(())
}

/// `[space_time]`, checked against the observable and the series.
pub(super) fn window(
    src: &ConfigText,
    raw: &RawConfig,
    series: &[Series],
) -> Result<Option<Window>, ConfigError> {
    let is_space_time = raw.figure.observable == ObservableName::SpaceTime;
    let Some(t) = &raw.space_time else {
        if is_space_time {
            return Err(src.error(
                None,
                "space_time",
                "a space-time panel needs a [space_time] table with `sites` and `steps` \
                 (the window drawn)",
            ));
        }
        return Ok(None);
    };
    if !is_space_time {
        return Err(src.at(
            t,
            "space_time",
            "only a panel with figure.observable = \"space_time\" has a [space_time] window",
        ));
    }
    let r = t.get_ref();
    let w = Window {
        first_site: r.first_site.as_ref().map_or(0, |v| *v.get_ref()),
        sites: *r.sites.get_ref(),
        steps: *r.steps.get_ref(),
    };
    if w.sites == 0 {
        return Err(src.at(&r.sites, "space_time.sites", "must be at least 1"));
    }
    if w.steps == 0 {
        return Err(src.at(&r.steps, "space_time.steps", "must be at least 1"));
    }
    let cells = w.sites as u128 * w.steps as u128;
    if cells > MAX_SPACE_TIME_CELLS as u128 {
        return Err(src.at(
            &r.sites,
            "space_time.sites",
            format!(
                "a window of {} sites × {} steps takes {cells} bytes per diagram; at most \
                 {MAX_SPACE_TIME_CELLS} (one byte per cell)",
                w.sites, w.steps
            ),
        ));
    }
    check_series(src, &r.sites, w, series)?;
    if !raw.expect.is_empty() {
        return Err(src.error(
            None,
            "expect",
            "a space-time panel has no claims; check them on a distribution panel",
        ));
    }
    Ok(Some(w))
}
