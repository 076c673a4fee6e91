//! Two kinds of vehicles ([`nasch_core::SlowVehicles`]): `slow_fraction`, `slow_vmax` and
//! `slow_p` in `[model]` (the panel's default), in a `[[series]]` or in a `[[sweep]]` table
//! (where `slow_fraction` is an axis), and a series' `vehicles`, the kind whose histograms and
//! scalars it shows.
//!
//! ```toml
//! [model]
//! slow_fraction = 0.1   # [0, 1]: round(slow_fraction · N) of the vehicles are slow
//! slow_vmax = 2         # their vmax, 1..= the road's (default: the road's)
//! slow_p = 0.1          # their p, [0, 1] (default: the road's)
//! ```
//!
//! A series with slow vehicles shows all vehicles unless `vehicles = "slow"` (or `"fast"`,
//! the road's own) picks one kind: its gaps, speeds, distances between jams (from its stopped
//! vehicles to the next stopped vehicle ahead, of either kind), time headways (those its
//! vehicles end at a detector, the time since the vehicle before, of either kind, crossed),
//! flux (that kind's share of `Σ v / (K L)`), mean speed and jammed fraction. The rules are
//! pinned in [`nasch_core::kinds`]. Monte Carlo only, on a ring, one lane or several, NaSch or
//! the slow-to-start model, without zones, windows, profiles or space-time diagrams (yet).

use super::lanes::{pick, refuse_beside, Refusals, Road};
use super::names::KindName;
use super::span::ConfigError;
use serde::Serialize;
use toml::Spanned;

/// A series' slow vehicles.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SlowSpec {
    /// Fraction of the vehicles that are slow.
    pub fraction: f64,
    /// Their `vmax`.
    pub vmax: u32,
    /// Their braking probability (`None`: the road's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub p: Option<f64>,
}

impl SlowSpec {
    /// The engine's slow vehicles.
    pub fn engine(&self) -> nasch_core::SlowVehicles {
        nasch_core::SlowVehicles {
            fraction: self.fraction,
            vmax: self.vmax,
            p: self.p,
        }
    }

    /// How a label names them (`slow fraction 0.1 (vmax 2, p 0.1)`).
    pub fn tag(&self) -> String {
        let p = self.p.map_or(String::new(), |p| format!(", p {p}"));
        format!("slow fraction {} (vmax {}{p})", self.fraction, self.vmax)
    }
}

/// Slow vehicles: no theory, the ASEP, open roads, zones, windows, profiles or space-time
/// diagrams.
const SLOW: Refusals = Refusals {
    engine: "slow vehicles are simulated for NaSch and the slow-to-start model only: no \
             theory has two kinds of vehicles, and the ASEP has one",
    open: Some("an open road has one kind of vehicle: slow vehicles run on a ring"),
    zones: "zones are for one kind of vehicle: remove the [[zone]] tables or slow_fraction",
    windows: "windows are for one kind of vehicle: remove the [[window]] tables or \
              slow_fraction",
    profiles: "profiles are of one kind of vehicle (so far): remove slow_fraction",
    space_time: Some(
        "space-time diagrams are of one kind of vehicle (so far): remove slow_fraction",
    ),
};

/// A series' slow vehicles and the kind it shows, each key from the series or `[model]`,
/// checked against the road's `vmax` (`None`: one kind).
pub(super) fn of_series(
    road: &Road,
    vmax: u32,
) -> Result<(Option<SlowSpec>, Option<KindName>), ConfigError> {
    let (src, r) = (road.src, road.series.get_ref());
    // A theory curve beside slow vehicles set in [model] is the one-kind theory.
    let own = r.slow_fraction.is_some() || r.slow_vmax.is_some() || r.slow_p.is_some();
    let model = road.raw.model.as_ref().filter(|_| !road.theory || own);
    let fraction = pick(
        r.slow_fraction.as_ref(),
        model.and_then(|m| m.slow_fraction.as_ref()),
    );
    let slow_vmax = pick(
        r.slow_vmax.as_ref(),
        model.and_then(|m| m.slow_vmax.as_ref()),
    );
    let slow_p = pick(r.slow_p.as_ref(), model.and_then(|m| m.slow_p.as_ref()));
    let Some((own, f)) = fraction else {
        refuse_strays(road, slow_vmax, slow_p)?;
        return Ok((None, None));
    };
    refuse_beside(road, f.span(), &road.field(own, "slow_fraction"), &SLOW)?;
    let fraction = *f.get_ref();
    if !(0.0..=1.0).contains(&fraction) {
        return Err(src.at(
            f,
            road.field(own, "slow_fraction"),
            format!(
                "the fraction of slow vehicles slow_fraction must be in [0, 1], got {fraction}"
            ),
        ));
    }
    let spec = SlowSpec {
        fraction,
        vmax: checked_vmax(road, slow_vmax, vmax)?,
        p: checked_p(road, slow_p)?,
    };
    Ok((Some(spec), r.vehicles.as_ref().map(|v| *v.get_ref())))
}

/// `slow_vmax`, `slow_p` or `vehicles` without `slow_fraction`: an error naming the key.
fn refuse_strays(
    road: &Road,
    slow_vmax: Option<(bool, &Spanned<u64>)>,
    slow_p: Option<(bool, &Spanned<f64>)>,
) -> Result<(), ConfigError> {
    let stray = slow_vmax.map(|(o, v)| (o, v.span(), "slow_vmax"));
    let stray = stray.or(slow_p.map(|(o, v)| (o, v.span(), "slow_p")));
    if let Some((own, at, key)) = stray {
        return Err(road.src.error(
            Some(at.start),
            road.field(own, key),
            format!("{key} describes the slow vehicles: set slow_fraction too"),
        ));
    }
    if let Some(v) = &road.series.get_ref().vehicles {
        return Err(road.src.at(
            v,
            road.field(true, "vehicles"),
            "vehicles picks one kind of vehicle on a road with slow ones: set slow_fraction \
             too",
        ));
    }
    Ok(())
}

/// The slow vehicles' `vmax`: `1..=` the road's `vmax` (default: the road's).
fn checked_vmax(
    road: &Road,
    slow_vmax: Option<(bool, &Spanned<u64>)>,
    vmax: u32,
) -> Result<u32, ConfigError> {
    match slow_vmax {
        Some((own, v)) if *v.get_ref() == 0 || *v.get_ref() > vmax as u64 => Err(road.src.at(
            v,
            road.field(own, "slow_vmax"),
            format!(
                "the slow vehicles' slow_vmax must be between 1 and the road's vmax = {vmax}, \
                 got {}",
                v.get_ref()
            ),
        )),
        Some((_, v)) => Ok(*v.get_ref() as u32),
        None => Ok(vmax),
    }
}

/// The slow vehicles' braking probability: `[0, 1]` (default: the road's).
fn checked_p(
    road: &Road,
    slow_p: Option<(bool, &Spanned<f64>)>,
) -> Result<Option<f64>, ConfigError> {
    match slow_p {
        Some((own, v)) if !(0.0..=1.0).contains(v.get_ref()) => Err(road.src.at(
            v,
            road.field(own, "slow_p"),
            format!(
                "the slow vehicles' braking probability slow_p must be in [0, 1], got {}",
                v.get_ref()
            ),
        )),
        Some((_, v)) => Ok(Some(*v.get_ref())),
        None => Ok(None),
    }
}
