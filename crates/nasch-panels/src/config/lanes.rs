//! Roads of several lanes ([`nasch_core::Lanes`]): `lanes`, `p_change`, `lane_rule`,
//! `lane_ahead` and `look_back` in `[model]` (the panel's default), in a `[[series]]` or in a
//! `[sweep]` table (its grid points'), and a series' `lane`, the lane whose histograms it shows.
//!
//! ```toml
//! [model]
//! lanes = 2
//! p_change = 1.0          # [0, 1]
//! lane_rule = "symmetric" # or "keep_right"
//! lane_ahead = "gap_ge_l" # or "gap_gt_l" (Rickert et al.)
//! look_back = 5           # empty sites needed behind; default vmax
//! pass_on_right = false   # no passing on the right (default true)
//! ```
//!
//! Density and flux read per lane: `N = round(c · K · L)` vehicles on `K` lanes of `L` sites,
//! `J = Σ v / (K L)`. Lanes are numbered `1..=K` from the right in a config (lane 1 is the
//! engine's lane 0). Several lanes are for NaSch and the slow-to-start model on a ring or an
//! open road (each lane with its own entry and exit; the current `J` reads per lane), Monte
//! Carlo only (no theory has lanes), without zones, windows or profiles (yet); each lane's time
//! headways are measured at detectors at the road's sites `k L / n` (on an open road, at its
//! window's). A
//! space-time series shows one lane (`lane`); series that differ only in their lane show the
//! lanes of one run (`runner::space_time_runs`).

use super::names::{AheadName, LaneRuleName, ObservableName};
use super::raw::{RawConfig, RawModel, RawSeries};
use super::span::{ConfigError, ConfigText};
use serde::Serialize;
use toml::Spanned;

/// A series' lanes and lane-change rule.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LaneSpec {
    /// Lanes `K`.
    pub count: u32,
    /// Probability that a vehicle with a target changes.
    pub p_change: f64,
    /// Symmetric or keep-right.
    pub rule: LaneRuleName,
    /// `gap ≥ l` or `gap > l` ahead in the target lane.
    pub ahead: AheadName,
    /// Empty sites needed behind the target site (`None`: `vmax`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub look_back: Option<u32>,
    /// Whether a vehicle may pass the vehicles of the lane to its left.
    pub pass_on_right: bool,
}

impl LaneSpec {
    /// One lane, no changes: the road of every panel before lanes.
    pub const ONE: LaneSpec = LaneSpec {
        count: 1,
        p_change: 0.0,
        rule: LaneRuleName::Symmetric,
        ahead: AheadName::GapGeL,
        look_back: None,
        pass_on_right: true,
    };

    /// Whether it is the single-lane road.
    pub fn is_one(&self) -> bool {
        self.count == 1
    }

    /// The engine's lanes.
    pub fn engine(&self) -> nasch_core::Lanes {
        nasch_core::Lanes {
            count: self.count,
            change: nasch_core::LaneChange {
                p_change: self.p_change,
                rule: self.rule.engine(),
                ahead: self.ahead.engine(),
                look_back: self.look_back,
                pass_on_right: self.pass_on_right,
            },
        }
    }

    /// How a label names the lanes (`2 lanes, keep right, p_change = 0.5`; empty for one).
    pub fn tag(&self) -> String {
        if self.is_one() {
            return String::new();
        }
        let mut s = format!("{} lanes", self.count);
        if self.p_change == 0.0 {
            return s + ", no changes";
        }
        if self.rule == LaneRuleName::KeepRight {
            s += ", keep right";
        }
        if self.p_change != 1.0 {
            s += &format!(", p_change = {}", self.p_change);
        }
        if !self.pass_on_right {
            s += ", no passing on the right";
        }
        s
    }
}

/// The lane keys of a series (or a sweep's grid point) and of `[model]`.
struct Keys<'a> {
    lanes: Option<&'a Spanned<u64>>,
    p_change: Option<&'a Spanned<f64>>,
    rule: Option<&'a Spanned<LaneRuleName>>,
    ahead: Option<&'a Spanned<AheadName>>,
    look_back: Option<&'a Spanned<u64>>,
    pass_on_right: Option<&'a Spanned<bool>>,
}

impl<'a> Keys<'a> {
    fn of_series(r: &'a RawSeries) -> Keys<'a> {
        Keys {
            lanes: r.lanes.as_ref(),
            p_change: r.p_change.as_ref(),
            rule: r.lane_rule.as_ref(),
            ahead: r.lane_ahead.as_ref(),
            look_back: r.look_back.as_ref(),
            pass_on_right: r.pass_on_right.as_ref(),
        }
    }

    fn of_model(m: Option<&'a RawModel>) -> Keys<'a> {
        Keys {
            lanes: m.and_then(|m| m.lanes.as_ref()),
            p_change: m.and_then(|m| m.p_change.as_ref()),
            rule: m.and_then(|m| m.lane_rule.as_ref()),
            ahead: m.and_then(|m| m.lane_ahead.as_ref()),
            look_back: m.and_then(|m| m.look_back.as_ref()),
            pass_on_right: m.and_then(|m| m.pass_on_right.as_ref()),
        }
    }

    /// The first lane-change key given, with its name (for "set lanes" messages).
    fn change_key(&self) -> Option<(std::ops::Range<usize>, &'static str)> {
        [
            (self.p_change.map(|v| v.span()), "p_change"),
            (self.rule.map(|v| v.span()), "lane_rule"),
            (self.ahead.map(|v| v.span()), "lane_ahead"),
            (self.look_back.map(|v| v.span()), "look_back"),
            (self.pass_on_right.map(|v| v.span()), "pass_on_right"),
        ]
        .into_iter()
        .find_map(|(s, k)| Some((s?, k)))
    }
}

/// What a series is, as far as its lanes care.
pub(super) struct Road<'a> {
    pub src: &'a ConfigText<'a>,
    pub raw: &'a RawConfig,
    /// The series' name for messages (`series[2]`, `sweep[0]`).
    pub name: &'a str,
    pub series: &'a Spanned<RawSeries>,
    /// A theory curve (not a Monte Carlo series).
    pub theory: bool,
    /// NaSch or the slow-to-start model (not the ASEP).
    pub parallel: bool,
    pub open: bool,
    /// Its ring length.
    pub length: u64,
}

/// The series' own value of a key, else `[model]`'s: `(own, value)`.
pub(super) fn pick<'a, T>(
    mine: Option<&'a Spanned<T>>,
    model: Option<&'a Spanned<T>>,
) -> Option<(bool, &'a Spanned<T>)> {
    mine.map(|v| (true, v)).or(model.map(|v| (false, v)))
}

impl Road<'_> {
    /// The key's field name for messages: the series' or `[model]`'s.
    pub(super) fn field(&self, own: bool, key: &str) -> String {
        match own {
            true => format!("{}.{key}", self.name),
            false => format!("model.{key}"),
        }
    }

    fn count(&self, lanes: Option<(bool, &Spanned<u64>)>) -> Result<u32, ConfigError> {
        let Some((own, v)) = lanes else {
            return Ok(1);
        };
        let k = *v.get_ref();
        if k == 0 || k > nasch_core::MAX_LANES as u64 {
            return Err(self.src.at(
                v,
                self.field(own, "lanes"),
                format!(
                    "lanes must be between 1 and {}, got {k}",
                    nasch_core::MAX_LANES
                ),
            ));
        }
        Ok(k as u32)
    }

    fn p_change(&self, v: Option<(bool, &Spanned<f64>)>) -> Result<f64, ConfigError> {
        let Some((own, v)) = v else {
            return Ok(1.0);
        };
        let p = *v.get_ref();
        if !(0.0..=1.0).contains(&p) {
            return Err(self.src.at(
                v,
                self.field(own, "p_change"),
                format!("the lane-change probability p_change must be in [0, 1], got {p}"),
            ));
        }
        Ok(p)
    }

    fn look_back(&self, v: Option<(bool, &Spanned<u64>)>) -> Result<Option<u32>, ConfigError> {
        let Some((own, v)) = v else {
            return Ok(None);
        };
        let b = *v.get_ref();
        if b >= self.length {
            return Err(self.src.at(
                v,
                self.field(own, "look_back"),
                format!(
                    "look_back = {b} empty sites behind can never be found on a lane of L = {} \
                     sites: at most L − 1",
                    self.length
                ),
            ));
        }
        Ok(Some(b as u32))
    }

    /// `lane`, 1-based in the config, 0-based here.
    fn lane(&self, count: u32) -> Result<Option<u32>, ConfigError> {
        let Some(v) = &self.series.get_ref().lane else {
            return Ok(None);
        };
        if (1..=count as u64).contains(v.get_ref()) {
            return Ok(Some(*v.get_ref() as u32 - 1));
        }
        Err(self.src.at(
            v,
            self.field(true, "lane"),
            format!(
                "lane {} is not on this road of {count} lanes: lanes are 1..={count}, 1 the \
                 right-hand one",
                v.get_ref()
            ),
        ))
    }
}

/// A series' lanes and the lane it shows (`0`-based), each from the series or `[model]`,
/// checked.
pub(super) fn of_series(road: &Road) -> Result<(LaneSpec, Option<u32>), ConfigError> {
    let (src, r) = (road.src, road.series.get_ref());
    let mine = Keys::of_series(r);
    // A theory curve beside lanes set in [model] is the one-lane theory of the same model.
    let theory = road.theory && mine.lanes.is_none() && mine.change_key().is_none();
    let model = match theory {
        true => Keys::of_model(None),
        false => Keys::of_model(road.raw.model.as_ref()),
    };
    let lanes = pick(mine.lanes, model.lanes);
    let count = road.count(lanes)?;
    if count == 1 {
        let given =
            (mine.change_key().map(|k| (true, k))).or(model.change_key().map(|k| (false, k)));
        if let Some((own, (at, key))) = given {
            return Err(src.error(
                Some(at.start),
                road.field(own, key),
                format!("{key} is a lane-change parameter: set lanes (2 or more) too"),
            ));
        }
        if let Some(v) = &r.lane {
            return Err(src.at(
                v,
                road.field(true, "lane"),
                "lane picks one lane of a road of several: set lanes (2 or more) too",
            ));
        }
        return Ok((LaneSpec::ONE, None));
    }
    let (own, at) = lanes.map_or((true, road.series.span()), |(own, v)| (own, v.span()));
    refuse_beside(road, at, &road.field(own, "lanes"), &LANES)?;
    let spec = LaneSpec {
        count,
        p_change: road.p_change(pick(mine.p_change, model.p_change))?,
        rule: pick(mine.rule, model.rule).map_or(LaneRuleName::Symmetric, |v| *v.1.get_ref()),
        ahead: pick(mine.ahead, model.ahead).map_or(AheadName::GapGeL, |v| *v.1.get_ref()),
        look_back: road.look_back(pick(mine.look_back, model.look_back))?,
        pass_on_right: pick(mine.pass_on_right, model.pass_on_right).is_none_or(|v| *v.1.get_ref()),
    };
    let lane = road.lane(count)?;
    if road.raw.figure.observable == ObservableName::SpaceTime && lane.is_none() {
        return Err(src.error(
            Some(road.series.span().start),
            format!("{}.lane", road.name),
            format!(
                "a space-time diagram shows one lane: set lane = 1..={count} (series that \
                 differ only in lane show the lanes of one run)"
            ),
        ));
    }
    Ok((spec, lane))
}

/// What a road of several lanes, or one with slow vehicles, cannot go with (yet), and what a
/// config is told when it asks for it.
pub(super) struct Refusals {
    /// With a theory or the ASEP.
    pub engine: &'static str,
    /// With an open road (`None`: it goes).
    pub open: Option<&'static str>,
    pub zones: &'static str,
    pub windows: &'static str,
    pub profiles: &'static str,
    /// With a space-time diagram (`None`: it goes).
    pub space_time: Option<&'static str>,
}

/// Several lanes: no theory, the ASEP, zones, windows or profiles.
const LANES: Refusals = Refusals {
    engine: "several lanes are simulated for NaSch and the slow-to-start model only: no \
             theory has lanes, and the ASEP has none",
    open: None,
    zones: "zones are on one lane only: remove the [[zone]] tables or set lanes = 1",
    windows: "windows are on one lane only: remove the [[window]] tables or set lanes = 1",
    profiles: "profiles are of one lane only (so far): set lanes = 1",
    space_time: None,
};

/// Refuses what `refusals` lists for `road`, the key at `at` (`field`) the one that asked.
pub(super) fn refuse_beside(
    road: &Road,
    at: std::ops::Range<usize>,
    field: &str,
    refusals: &Refusals,
) -> Result<(), ConfigError> {
    let raw = road.raw;
    let observable = raw.figure.observable;
    let homogeneous = road
        .series
        .get_ref()
        .homogeneous
        .as_ref()
        .is_some_and(|h| *h.get_ref());
    let why = if road.theory || !road.parallel {
        Some(refusals.engine)
    } else if road.open && refusals.open.is_some() {
        refusals.open
    } else if !raw.zone.is_empty() && !homogeneous {
        Some(refusals.zones)
    } else if !raw.window.is_empty() {
        Some(refusals.windows)
    } else if observable.is_profile() {
        Some(refusals.profiles)
    } else if observable == ObservableName::SpaceTime {
        refusals.space_time
    } else {
        None
    };
    match why {
        Some(why) => Err(road.src.error(Some(at.start), field, why)),
        None => Ok(()),
    }
}
