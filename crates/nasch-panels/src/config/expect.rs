//! The `[[expect]]` schema, validated: each table becomes one [`Expectation`] per claim (and per
//! series, for claims about one series), with its series resolved and its theory checked to be
//! defined for them. What each claim means is documented in `crate::checks`, which evaluates
//! them.

use super::curve::TheoryCurve;
use super::names::{ObservableName, Regime};
use super::raw::{RawBound, RawExpect};
use super::sources::{Source, TheoryName};
use super::span::{ConfigError, ConfigText};
use super::ModelColumns;
use super::Panel;
use serde::Serialize;
use toml::Spanned;

/// Default significance, in standard errors, for peaks and orderings.
pub const PEAK_SIGMAS: f64 = 4.0;
/// Default agreement tolerance, in standard errors, for `agrees_with`.
pub const AGREE_SIGMAS: f64 = 5.0;

/// Bounds on a probability mass.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Bound {
    /// Where the probability is read.
    pub x: u64,
    /// Its lower bound.
    pub min: f64,
    /// Its upper bound.
    pub max: f64,
}

/// One claim.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Claim {
    /// `peaks = n`: this many significant peaks.
    Peaks(usize),
    /// `peak_at = x`: a significant peak at `x`.
    PeakAt(u64),
    /// `mode_at = x`: the largest `P` at `x`.
    ModeAt(u64),
    /// `mode_at_least = x`.
    ModeAtLeast(u64),
    /// `mode_at_most = x`.
    ModeAtMost(u64),
    /// `mass_below`: `P(X < x)` within bounds.
    MassBelow(Bound),
    /// `mass_at`: `P(x)` within bounds.
    MassAt(Bound),
    /// `agrees_with = theory`: within the errors of the Monte Carlo.
    AgreesWith(TheoryName),
    /// `increasing_at = x`: `P` grows with density at `x`.
    IncreasingAt(u64),
    /// `outer_peak_decreasing = true`.
    OuterPeakDecreasing,
    /// `differs_more_at_lower_density = theory`.
    DiffersMoreAtLowerDensity(TheoryName),
    /// `stationary = true`: no drift of the flux between the halves of the run.
    Stationary,
    /// `coexistence = true|false`.
    Coexistence(bool),
    /// `regime = "…"`.
    Regime(Regime),
    /// `coexistence_somewhere = true|false`, for a sweep.
    CoexistenceSomewhere(bool),
    /// `flux_agrees_with = theory`.
    FluxAgreesWith(TheoryName),
    /// The slow-to-start model's jammed branch, `J = (1 − p0)(1 − c)`.
    FluxOnJamBranch,
    /// `flux_plateau = true`: one flux at every selected density (a bottleneck's capacity).
    FluxPlateau,
    /// `flux_plateau_limit = true`: the fluxes of zones of several lengths `ℓ` fit
    /// `J(ℓ) = J∞ + a/ℓ`, `J∞` the zone's own maximal flux (NaSch `vmax = 1`).
    FluxPlateauLimit,
    /// `higher_in = ["a", "b"]`: on a profile panel, the mean of the profile over window `a`
    /// above its mean over window `b` (indices into [`super::Panel::windows`]).
    HigherIn(usize, usize),
    /// `equal_in = ["a", "b"]`: the two means equal within the errors.
    EqualIn(usize, usize),
    /// `lanes_alike = true`: on roads of several lanes, every lane holds `1/K` of the vehicles
    /// and carries lane 1's flux, within the errors.
    LanesAlike,
    /// `more_in_lane = k`: lane `k` (0-based here, 1-based in a config) holds more than an
    /// even share `1/K` of the vehicles.
    MoreInLane(usize),
    /// `change_rate_peak_above_flux_maximum = true`: over the selected grid points of one
    /// curve, the lane-change rate is largest at a density above the flux maximum `c_m`.
    ChangeRatePeakAboveFluxMaximum,
    /// `kinds_same_speed = true`: both kinds have the same mean speed (true on one lane, where
    /// no vehicle passes another).
    KindsSameSpeed,
    /// `flux_capped_by_slow = true`: the flux is at most the slow vehicles' free flow
    /// `c (vmax_s − p_s)` (true on one lane).
    FluxCappedBySlow,
    /// `flux_above_lanes = k`: each selected grid point's flux is above that of the point of
    /// the same model, density and slow vehicles on a road of `k` lanes.
    FluxAboveLanes(u32),
}

impl Claim {
    /// A claim about several series in increasing density.
    pub fn is_ordering(&self) -> bool {
        matches!(
            self,
            Claim::IncreasingAt(_)
                | Claim::OuterPeakDecreasing
                | Claim::DiffersMoreAtLowerDensity(_)
        )
    }

    /// A claim about the selected series taken together (orderings included): one expectation
    /// for all of them.
    pub fn is_together(&self) -> bool {
        self.is_ordering()
            || matches!(
                self,
                Claim::CoexistenceSomewhere(_)
                    | Claim::FluxAgreesWith(_)
                    | Claim::FluxOnJamBranch
                    | Claim::FluxPlateau
                    | Claim::FluxPlateauLimit
                    | Claim::LanesAlike
                    | Claim::MoreInLane(_)
                    | Claim::ChangeRatePeakAboveFluxMaximum
                    | Claim::KindsSameSpeed
                    | Claim::FluxCappedBySlow
                    | Claim::FluxAboveLanes(_)
            )
    }

    /// A claim that only Monte Carlo data can satisfy.
    fn mc_only(&self) -> bool {
        matches!(
            self,
            Claim::AgreesWith(_)
                | Claim::DiffersMoreAtLowerDensity(_)
                | Claim::Stationary
                | Claim::FluxAgreesWith(_)
                | Claim::FluxOnJamBranch
                | Claim::FluxPlateau
                | Claim::FluxPlateauLimit
                | Claim::HigherIn(..)
                | Claim::EqualIn(..)
                | Claim::LanesAlike
                | Claim::MoreInLane(_)
                | Claim::ChangeRatePeakAboveFluxMaximum
                | Claim::KindsSameSpeed
                | Claim::FluxCappedBySlow
                | Claim::FluxAboveLanes(_)
        )
    }

    /// The `x` the claim names, which must be plotted.
    fn x(&self) -> Option<u64> {
        match *self {
            Claim::PeakAt(x)
            | Claim::ModeAt(x)
            | Claim::ModeAtLeast(x)
            | Claim::ModeAtMost(x)
            | Claim::IncreasingAt(x) => Some(x),
            _ => None,
        }
    }
}

/// A claim about one series (or, for the orderings, a list of series), with where it came from.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Expectation {
    /// What is claimed.
    pub claim: Claim,
    /// Indices into the panel's series (in increasing density for orderings).
    pub series: Vec<usize>,
    /// How many standard errors the claim allows.
    pub sigmas: f64,
    /// 1-based line of the `[[expect]]` table.
    pub line: usize,
}

/// Every expectation of the config, in order.
pub(super) fn all(
    src: &ConfigText,
    raw: &[Spanned<RawExpect>],
    panel: &Panel,
) -> Result<Vec<Expectation>, ConfigError> {
    let mut out = Vec::new();
    for (i, e) in raw.iter().enumerate() {
        let t = Table {
            src,
            panel,
            i,
            start: e.span().start,
            r: e.get_ref(),
        };
        let selected = t.selection()?;
        let sigmas = t.sigmas()?;
        for (claim, key) in t.claims()? {
            out.extend(t.expectations(claim, key, selected.as_deref(), sigmas)?);
        }
    }
    Ok(out)
}

/// What a table without a claim is told.
const NO_CLAIM: &str = "no claim: give one of peaks, peak_at, mode_at, mode_at_least, \
     mode_at_most, mass_below, mass_at, agrees_with, flux_agrees_with, flux_on_jam_branch, \
     flux_plateau, flux_plateau_limit, higher_in, equal_in, stationary, increasing_at, \
     outer_peak_decreasing, differs_more_at_lower_density, coexistence, regime, \
     coexistence_somewhere, lanes_alike, more_in_lane, change_rate_peak_above_flux_maximum, \
     kinds_same_speed, flux_capped_by_slow, flux_above_lanes";

/// One `[[expect]]` table.
struct Table<'a> {
    src: &'a ConfigText<'a>,
    panel: &'a Panel,
    i: usize,
    start: usize,
    r: &'a RawExpect,
}

impl Table<'_> {
    fn field(&self, key: &str) -> String {
        format!("expect[{}].{key}", self.i)
    }

    fn error(&self, key: &str, message: impl Into<String>) -> ConfigError {
        self.src.error(Some(self.start), self.field(key), message)
    }

    fn sigmas(&self) -> Result<Option<f64>, ConfigError> {
        match self.r.sigmas {
            Some(k) if k.is_finite() && k > 0.0 => Ok(Some(k)),
            Some(k) => Err(self.error(
                "sigmas",
                format!("sigmas must be a positive number, got {k}"),
            )),
            None => Ok(None),
        }
    }

    /// Whether series `j` has the `vmax`, `p`, `initial`, `length` and change to the first zone
    /// (`zone_p`, `zone_vmax`) the table selects (every
    /// series if it names none). A sweep's claims are about its Monte Carlo grid points, not its
    /// theory lines.
    fn in_filter(&self, j: usize) -> bool {
        let s = &self.panel.series[j];
        let ModelColumns { vmax, p, .. } = s.model_columns();
        let (_, initial) = s.source.start_columns();
        let r = self.r;
        (!matches!(self.panel.kind, super::PanelKind::Sweep(_)) || s.is_mc())
            && r.vmax.as_ref().is_none_or(|v| *v.get_ref() == vmax as u64)
            && r.p.as_ref().is_none_or(|q| p == Some(*q.get_ref()))
            && r.initial.as_ref().is_none_or(|i| *i.get_ref() == initial)
            && r.length
                .as_ref()
                .is_none_or(|l| s.length() == Some(*l.get_ref()))
            && r.zone_p
                .as_ref()
                .is_none_or(|q| s.mc().is_some_and(|m| m.zone.p == Some(*q.get_ref())))
            && r.zone_vmax.as_ref().is_none_or(|v| {
                s.mc()
                    .is_some_and(|m| m.zone.vmax.map(u64::from) == Some(*v.get_ref()))
            })
            && r.lanes.as_ref().is_none_or(|k| {
                s.mc()
                    .is_some_and(|m| u64::from(m.lanes.count) == *k.get_ref())
            })
            && r.lane_rule.as_ref().is_none_or(|q| {
                s.mc()
                    .is_some_and(|m| !m.lanes.is_one() && m.lanes.rule == *q.get_ref())
            })
            && r.pass_on_right.as_ref().is_none_or(|b| {
                s.mc()
                    .is_some_and(|m| !m.lanes.is_one() && m.lanes.pass_on_right == *b.get_ref())
            })
            && r.slow_fraction.as_ref().is_none_or(|f| {
                s.mc()
                    .and_then(|m| m.slow)
                    .is_some_and(|slow| slow.fraction == *f.get_ref())
            })
            && (r.alpha.is_none() && r.beta.is_none()
                || s.source.open().is_some_and(|(a, b)| {
                    within(r.alpha.as_ref(), a) && within(r.beta.as_ref(), b)
                }))
    }

    /// The `alpha` and `beta` filters checked: each an interval with an end given.
    fn ranges(&self) -> Result<(), ConfigError> {
        for (key, range) in [("alpha", &self.r.alpha), ("beta", &self.r.beta)] {
            let Some(v) = range else { continue };
            let (lo, hi) = (v.get_ref().min, v.get_ref().max);
            let bad = match (lo, hi) {
                (None, None) => Some("give min, max or both".to_string()),
                (Some(a), Some(b)) if a > b => Some(format!("min = {a} is above max = {b}")),
                _ => None,
            };
            if let Some(why) = bad {
                return Err(self.src.at(
                    v,
                    self.field(key),
                    format!("{key} selects the open roads whose {key} lies in [min, max]: {why}"),
                ));
            }
        }
        Ok(())
    }

    /// `series = …` and the filters `vmax`, `p`, `initial`, `length` resolved to indices;
    /// `None` when the table selects nothing explicitly.
    fn selection(&self) -> Result<Option<Vec<usize>>, ConfigError> {
        let r = self.r;
        let filters = [
            ("vmax", r.vmax.is_some()),
            ("p", r.p.is_some()),
            ("initial", r.initial.is_some()),
            ("length", r.length.is_some()),
            ("zone_p", r.zone_p.is_some()),
            ("zone_vmax", r.zone_vmax.is_some()),
            ("lanes", r.lanes.is_some()),
            ("lane_rule", r.lane_rule.is_some()),
            ("pass_on_right", r.pass_on_right.is_some()),
            ("slow_fraction", r.slow_fraction.is_some()),
            ("alpha", r.alpha.is_some()),
            ("beta", r.beta.is_some()),
        ];
        self.ranges()?;
        let Some(v) = &self.r.series else {
            let Some(&(key, _)) = filters.iter().find(|f| f.1) else {
                return Ok(None);
            };
            let all: Vec<usize> = (0..self.panel.series.len())
                .filter(|&j| self.in_filter(j))
                .collect();
            if all.is_empty() {
                return Err(self.error(
                    key,
                    "no series has the vmax, p, initial, length, zone_p, zone_vmax, lanes, \
                     lane_rule, pass_on_right, slow_fraction, alpha and beta selected",
                ));
            }
            return Ok(Some(all));
        };
        let at = v.span().start;
        let keep = |j: usize| self.in_filter(j);
        let one =
            |x: &toml::Value| select(self.src, x, at, self.panel, &keep, &self.field("series"));
        match v.get_ref() {
            toml::Value::Array(items) => items.iter().map(one).collect::<Result<_, _>>(),
            x => one(x).map(|j| vec![j]),
        }
        .map(Some)
    }

    fn bound(&self, b: &Spanned<RawBound>, key: &str) -> Result<Bound, ConfigError> {
        let rb = b.get_ref();
        let err = |m: String| self.src.error(Some(b.span().start), self.field(key), m);
        if rb.min.is_none() && rb.max.is_none() {
            return Err(err("give `max`, `min` or both".into()));
        }
        let (min, max) = (rb.min.unwrap_or(0.0), rb.max.unwrap_or(1.0));
        if !(min.is_finite() && max.is_finite() && min <= max) {
            return Err(err(format!(
                "need finite min <= max, got min = {min}, max = {max}"
            )));
        }
        if rb.x > self.panel.x_max + 1 {
            return Err(err(format!(
                "x = {} is beyond figure.x_max + 1 = {}",
                rb.x,
                self.panel.x_max + 1
            )));
        }
        Ok(Bound { x: rb.x, min, max })
    }

    /// `higher_in` and `equal_in`, with their keys.
    fn profile_claims(&self) -> Result<Vec<(Claim, &'static str)>, ConfigError> {
        let r = self.r;
        let mut claims = Vec::new();
        if let Some(v) = &r.higher_in {
            let (a, b) = self.windows(v, "higher_in")?;
            claims.push((Claim::HigherIn(a, b), "higher_in"));
        }
        if let Some(v) = &r.equal_in {
            let (a, b) = self.windows(v, "equal_in")?;
            claims.push((Claim::EqualIn(a, b), "equal_in"));
        }
        Ok(claims)
    }

    /// `lanes_alike`, `more_in_lane`, `change_rate_peak_above_flux_maximum` and the claims about
    /// slow vehicles, with their keys.
    fn lane_claims(&self) -> Result<Vec<(Claim, &'static str)>, ConfigError> {
        let r = self.r;
        let mut claims = Vec::new();
        let only_true = |set: Option<bool>, key: &'static str, claim: Claim| match set {
            Some(true) => Ok(Some((claim, key))),
            Some(false) => {
                Err(self.error(key, "only `true` is meaningful; remove the key otherwise"))
            }
            None => Ok(None),
        };
        claims.extend(only_true(r.lanes_alike, "lanes_alike", Claim::LanesAlike)?);
        if let Some(k) = &r.more_in_lane {
            let lane = *k.get_ref();
            if lane == 0 {
                let at = Some(k.span().start);
                return Err(self.src.error(
                    at,
                    self.field("more_in_lane"),
                    "lanes are numbered from 1 (the right-hand lane)",
                ));
            }
            claims.push((Claim::MoreInLane(lane as usize - 1), "more_in_lane"));
        }
        claims.extend(only_true(
            r.change_rate_peak_above_flux_maximum,
            "change_rate_peak_above_flux_maximum",
            Claim::ChangeRatePeakAboveFluxMaximum,
        )?);
        claims.extend(only_true(
            r.kinds_same_speed,
            "kinds_same_speed",
            Claim::KindsSameSpeed,
        )?);
        claims.extend(only_true(
            r.flux_capped_by_slow,
            "flux_capped_by_slow",
            Claim::FluxCappedBySlow,
        )?);
        if let Some(k) = &r.flux_above_lanes {
            let lanes = *k.get_ref();
            if lanes == 0 || lanes > nasch_core::MAX_LANES as u64 {
                return Err(self.src.error(
                    Some(k.span().start),
                    self.field("flux_above_lanes"),
                    format!(
                        "flux_above_lanes names the lanes of the road compared with: 1..={}",
                        nasch_core::MAX_LANES
                    ),
                ));
            }
            claims.push((Claim::FluxAboveLanes(lanes as u32), "flux_above_lanes"));
        }
        Ok(claims)
    }

    /// `higher_in` / `equal_in`: two windows of a profile panel, by name.
    fn windows(&self, v: &Spanned<Vec<String>>, key: &str) -> Result<(usize, usize), ConfigError> {
        let err = |m: String| self.src.error(Some(v.span().start), self.field(key), m);
        if !self.panel.observable.is_profile() {
            return Err(err(
                "compares a profile's means over two windows: for density_profile or \
                 speed_profile panels"
                    .into(),
            ));
        }
        let names: Vec<String> = self
            .panel
            .windows
            .iter()
            .map(|w| format!("\"{}\"", w.name))
            .collect();
        let find = |n: &String| {
            let i = self.panel.windows.iter().position(|w| w.name == *n);
            i.ok_or_else(|| {
                err(format!(
                    "no [[window]] is called \"{n}\"; the panel's windows are: {}",
                    if names.is_empty() {
                        "none".to_string()
                    } else {
                        names.join(", ")
                    }
                ))
            })
        };
        match v.get_ref().as_slice() {
            [a, b] if a != b => Ok((find(a)?, find(b)?)),
            _ => Err(err(
                "give two different windows by name, [\"upstream\", \"downstream\"]".into(),
            )),
        }
    }

    fn theory(&self, s: Source, key: &str) -> Result<TheoryName, ConfigError> {
        let Some(t) = s.theory() else {
            return Err(self.error(
                key,
                "name a theory: \"mean_field\", \"two_cluster\", \"exact_ring\" or \"comf\"",
            ));
        };
        match t.info().not_in_claims {
            Some(why) => Err(self.error(key, why)),
            None => Ok(t),
        }
    }

    /// The claims of the table with their keys, in a fixed order.
    fn claims(&self) -> Result<Vec<(Claim, &'static str)>, ConfigError> {
        let r = self.r;
        let mut claims: Vec<(Claim, &'static str)> = Vec::new();
        let mut push = |c: Option<Claim>, key| claims.extend(c.map(|c| (c, key)));
        push(r.peaks.map(|n| Claim::Peaks(n as usize)), "peaks");
        push(r.coexistence.map(Claim::Coexistence), "coexistence");
        push(r.regime.map(Claim::Regime), "regime");
        push(
            r.coexistence_somewhere.map(Claim::CoexistenceSomewhere),
            "coexistence_somewhere",
        );
        let flux = r.flux_agrees_with.map(|s| {
            let t = self.theory(s, "flux_agrees_with")?;
            match t.info().no_flux {
                Some(why) => Err(self.error("flux_agrees_with", why)),
                None => Ok(t),
            }
        });
        push(
            flux.transpose()?.map(Claim::FluxAgreesWith),
            "flux_agrees_with",
        );
        push(r.peak_at.map(Claim::PeakAt), "peak_at");
        push(r.mode_at.map(Claim::ModeAt), "mode_at");
        push(r.mode_at_least.map(Claim::ModeAtLeast), "mode_at_least");
        push(r.mode_at_most.map(Claim::ModeAtMost), "mode_at_most");
        let below = r.mass_below.as_ref().map(|b| self.bound(b, "mass_below"));
        push(below.transpose()?.map(Claim::MassBelow), "mass_below");
        let at = r.mass_at.as_ref().map(|b| self.bound(b, "mass_at"));
        push(at.transpose()?.map(Claim::MassAt), "mass_at");
        let agrees = r.agrees_with.map(|t| self.theory(t, "agrees_with"));
        push(agrees.transpose()?.map(Claim::AgreesWith), "agrees_with");
        push(r.increasing_at.map(Claim::IncreasingAt), "increasing_at");
        for (set, claim, key) in [
            (
                r.outer_peak_decreasing,
                Claim::OuterPeakDecreasing,
                "outer_peak_decreasing",
            ),
            (r.stationary, Claim::Stationary, "stationary"),
            (
                r.flux_on_jam_branch,
                Claim::FluxOnJamBranch,
                "flux_on_jam_branch",
            ),
            (r.flux_plateau, Claim::FluxPlateau, "flux_plateau"),
            (
                r.flux_plateau_limit,
                Claim::FluxPlateauLimit,
                "flux_plateau_limit",
            ),
        ] {
            match set {
                Some(true) => push(Some(claim), key),
                Some(false) => {
                    return Err(
                        self.error(key, "only `true` is meaningful; remove the key otherwise")
                    )
                }
                None => {}
            }
        }
        let key = "differs_more_at_lower_density";
        let differs = r.differs_more_at_lower_density.map(|t| self.theory(t, key));
        push(
            differs.transpose()?.map(Claim::DiffersMoreAtLowerDensity),
            key,
        );
        claims.extend(self.profile_claims()?);
        claims.extend(self.lane_claims()?);
        if claims.is_empty() {
            let at = Some(self.start);
            return Err(self.src.error(at, format!("expect[{}]", self.i), NO_CLAIM));
        }
        Ok(claims)
    }

    /// One claim applied to its series: one expectation per series, or one for an ordering.
    fn expectations(
        &self,
        claim: Claim,
        key: &str,
        selected: Option<&[usize]>,
        sigmas: Option<f64>,
    ) -> Result<Vec<Expectation>, ConfigError> {
        let panel = self.panel;
        if let Some(x) = claim.x().filter(|&x| x > panel.x_max) {
            return Err(self.error(
                key,
                format!("x = {x} is beyond figure.x_max = {}", panel.x_max),
            ));
        }
        let mc_only = claim.mc_only();
        let series: Vec<usize> = match selected {
            Some(s) => s.to_vec(),
            None => (0..panel.series.len())
                .filter(|&j| !mc_only || panel.series[j].is_mc())
                .filter(|&j| self.in_filter(j))
                .collect(),
        };
        if let Some(&j) = series
            .iter()
            .find(|&&j| mc_only && !panel.series[j].is_mc())
        {
            return Err(self.error(
                key,
                format!(
                    "series \"{}\" is a theory curve; this claim is about Monte Carlo data",
                    panel.series[j].label
                ),
            ));
        }
        if series.is_empty() {
            return Err(self.error(key, "no series to check"));
        }
        self.check_theory(&claim, key, &series)?;
        self.check_one_curve(&claim, key, &series)?;
        let sigmas = sigmas.unwrap_or(match claim {
            Claim::AgreesWith(_) => AGREE_SIGMAS,
            // Set from the family-wise error rate and the replicas at evaluation (0: not given).
            Claim::FluxAgreesWith(_)
            | Claim::FluxOnJamBranch
            | Claim::FluxPlateau
            | Claim::FluxPlateauLimit
            | Claim::HigherIn(..)
            | Claim::EqualIn(..)
            | Claim::LanesAlike
            | Claim::MoreInLane(_)
            | Claim::ChangeRatePeakAboveFluxMaximum
            | Claim::KindsSameSpeed
            | Claim::FluxCappedBySlow
            | Claim::FluxAboveLanes(_) => 0.0,
            _ => PEAK_SIGMAS,
        });
        let line = self.src.line(self.start);
        if !claim.is_together() {
            return Ok(series
                .into_iter()
                .map(|j| Expectation {
                    claim: claim.clone(),
                    series: vec![j],
                    sigmas,
                    line,
                })
                .collect());
        }
        if claim.is_ordering() && series.len() < 2 {
            return Err(self.error(key, "an ordering needs at least two series"));
        }
        let mut sorted = series;
        sorted.sort_by(|&a, &b| {
            panel.series[a]
                .density()
                .total_cmp(&panel.series[b].density())
        });
        Ok(vec![Expectation {
            claim,
            series: sorted,
            sigmas,
            line,
        }])
    }

    /// The theory a claim compares with is defined for every series it is about.
    fn check_theory(&self, claim: &Claim, key: &str, series: &[usize]) -> Result<(), ConfigError> {
        for &j in series {
            let s = &self.panel.series[j];
            let Some(run) = s.mc() else { continue };
            self.check_lanes(claim, key, s, run)?;
            if *claim == Claim::FluxOnJamBranch && run.model.p0().is_none() {
                return Err(self.error(
                    key,
                    format!(
                        "series \"{}\" is not the slow-to-start model (kind = \"vdr\"), whose \
                         jammed branch this claim checks",
                        s.label
                    ),
                ));
            }
            let curve = match *claim {
                Claim::AgreesWith(t) => {
                    TheoryCurve::for_run(t, self.panel.observable, run, &self.panel.zones)
                }
                Claim::FluxAgreesWith(t @ TheoryName::ExactOpen) => {
                    TheoryCurve::for_run(t, ObservableName::DensityProfile, run, &self.panel.zones)
                }
                Claim::FluxAgreesWith(t) => {
                    TheoryCurve::for_run(t, self.panel.observable, run, &self.panel.zones)
                }
                Claim::DiffersMoreAtLowerDensity(t) => {
                    TheoryCurve::at_vmax_1(t, self.panel.observable, run)
                }
                _ => continue,
            };
            curve.map_err(|why| self.error(key, format!("series \"{}\": {why}", s.label)))?;
        }
        Ok(())
    }
}

impl Table<'_> {
    /// Where the lane-change rate peaks is a claim about one curve's grid points.
    fn check_one_curve(
        &self,
        claim: &Claim,
        key: &str,
        series: &[usize],
    ) -> Result<(), ConfigError> {
        let spec = |j: usize| self.panel.series[j].mc().map(|m| (m.lanes, m.model));
        if *claim == Claim::ChangeRatePeakAboveFluxMaximum
            && series.iter().any(|&j| spec(j) != spec(series[0]))
        {
            return Err(self.error(
                key,
                "select the grid points of one curve (one model, lanes and lane rule), e.g. \
                 with lanes = 2",
            ));
        }
        Ok(())
    }

    /// A lane claim is about a road of several lanes, with the lane it names.
    fn check_lanes(
        &self,
        claim: &Claim,
        key: &str,
        s: &super::Series,
        run: &super::McRun,
    ) -> Result<(), ConfigError> {
        let k = run.lanes.count as usize;
        let slow = run.slow.map_or(0, |f| f.engine().count(run.vehicles));
        let bad = match *claim {
            Claim::LanesAlike | Claim::ChangeRatePeakAboveFluxMaximum if k < 2 => {
                format!(
                    "series \"{}\" has one lane: this claim is about roads of several",
                    s.label
                )
            }
            Claim::MoreInLane(lane) if lane >= k || k < 2 => format!(
                "series \"{}\" has {k} lane(s): more_in_lane must name one of 1..={k} on a road \
                 of several lanes",
                s.label
            ),
            Claim::KindsSameSpeed if slow == 0 || slow == run.vehicles => format!(
                "series \"{}\" has {slow} slow vehicle(s) of {}: kinds_same_speed compares \
                 the two kinds, so it needs both",
                s.label, run.vehicles
            ),
            Claim::FluxCappedBySlow if slow == 0 => format!(
                "series \"{}\" has no slow vehicle: flux_capped_by_slow needs one",
                s.label
            ),
            Claim::FluxAboveLanes(other) if other == run.lanes.count => format!(
                "series \"{}\" has {k} lane(s) itself: flux_above_lanes compares with a road \
                 of another number of lanes",
                s.label
            ),
            _ => return Ok(()),
        };
        Err(self.error(key, bad))
    }
}

/// Whether `x` lies in the filter's interval (`None`: no filter), ends included to rounding.
fn within(range: Option<&Spanned<super::raw::RawRange>>, x: f64) -> bool {
    range.is_none_or(|r| {
        let r = r.get_ref();
        r.min.is_none_or(|lo| x >= lo - 1e-12) && r.max.is_none_or(|hi| x <= hi + 1e-12)
    })
}

/// Resolves one selector (a density or a label) to a series index.
fn select(
    src: &ConfigText,
    value: &toml::Value,
    at: usize,
    panel: &Panel,
    keep: &dyn Fn(usize) -> bool,
    field: &str,
) -> Result<usize, ConfigError> {
    let labels = || {
        let all: Vec<String> = (0..panel.series.len())
            .filter(|&j| keep(j))
            .map(|j| format!("\"{}\"", panel.series[j].label))
            .collect();
        // A sweep has hundreds of points: name the first few.
        if all.len() > 12 {
            format!("{}, … ({} in all)", all[..12].join(", "), all.len())
        } else {
            all.join(", ")
        }
    };
    let err = |m: String| src.error(Some(at), field, m);
    let c = match value {
        toml::Value::String(l) => {
            return (0..panel.series.len())
                .find(|&j| keep(j) && &panel.series[j].label == l)
                .ok_or_else(|| {
                    err(format!(
                        "no series is labelled \"{l}\"; the labels are {}",
                        labels()
                    ))
                })
        }
        toml::Value::Float(f) => *f,
        toml::Value::Integer(i) => *i as f64,
        other => {
            return Err(err(format!(
                "expected a density, a label or a list of them, got {}",
                other.type_str()
            )))
        }
    };
    let matching: Vec<usize> = (0..panel.series.len())
        .filter(|&i| keep(i) && (panel.series[i].density_requested - c).abs() < 1e-12)
        .collect();
    let mc: Vec<usize> = matching
        .iter()
        .copied()
        .filter(|&i| panel.series[i].is_mc())
        .collect();
    match (if mc.is_empty() { matching } else { mc }).as_slice() {
        [i] => Ok(*i),
        [] => Err(err(format!(
            "no series has density {c}; the series are {}",
            labels()
        ))),
        _ => Err(err(format!(
            "several series have density {c}; select one by its label: {}",
            labels()
        ))),
    }
}
