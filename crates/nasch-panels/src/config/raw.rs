//! The config schema as serde reads it: syntax, unknown keys, types and required keys. Every
//! value keeps its span so that validation can point at it.

use super::models::ModelKind;
use super::names::{
    AheadName, BoundaryName, InitialName, KindName, LaneRuleName, Layout, LegendPosition, Marker,
    ObservableName, Regime, SweepPlot, YScale,
};
use super::sources::Source;
use serde::Deserialize;
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawConfig {
    pub figure: RawFigure,
    pub model: Option<RawModel>,
    pub run: Option<RawRun>,
    #[serde(default)]
    pub series: Vec<Spanned<RawSeries>>,
    pub sweep: Option<OneOrMany<RawSweep>>,
    pub space_time: Option<Spanned<RawSpaceTime>>,
    pub observe: Option<Spanned<RawObserve>>,
    #[serde(default)]
    pub expect: Vec<Spanned<RawExpect>>,
    #[serde(default)]
    pub zone: Vec<Spanned<RawZone>>,
    #[serde(default)]
    pub window: Vec<Spanned<RawWindow>>,
}

/// `[[window]]`: a stretch of a ring observed on its own.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawWindow {
    pub name: Spanned<String>,
    pub first_site: Spanned<u64>,
    pub sites: Spanned<u64>,
    pub detector: Option<Spanned<u64>>,
}

/// `[[zone]]`: a stretch of road with its own `p` and/or `vmax`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawZone {
    pub first_site: Spanned<u64>,
    pub sites: Spanned<u64>,
    pub p: Option<Spanned<f64>>,
    pub vmax: Option<Spanned<u64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawFigure {
    pub id: Spanned<String>,
    pub title: Option<Spanned<String>>,
    pub observable: ObservableName,
    pub x_max: Option<Spanned<u64>>,
    pub y_scale: Option<YScale>,
    pub y_min: Option<Spanned<f64>>,
    pub legend: Option<LegendPosition>,
    pub layout: Option<Spanned<Layout>>,
    pub plot: Option<Spanned<SweepPlot>>,
    pub fit_half_width: Option<Spanned<u64>>,
    pub zoom: Option<Spanned<f64>>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(super) struct RawModel {
    pub kind: Option<ModelKind>,
    pub vmax: Option<Spanned<u64>>,
    pub p: Option<Spanned<f64>>,
    pub p0: Option<Spanned<f64>>,
    pub boundary: Option<Spanned<BoundaryName>>,
    pub alpha: Option<Spanned<f64>>,
    pub beta: Option<Spanned<f64>>,
    /// Lanes and the lane change ([`super::lanes`]).
    pub lanes: Option<Spanned<u64>>,
    pub p_change: Option<Spanned<f64>>,
    pub lane_rule: Option<Spanned<LaneRuleName>>,
    pub lane_ahead: Option<Spanned<AheadName>>,
    pub look_back: Option<Spanned<u64>>,
    pub pass_on_right: Option<Spanned<bool>>,
    /// Slow vehicles ([`super::kinds`]).
    pub slow_fraction: Option<Spanned<f64>>,
    pub slow_vmax: Option<Spanned<u64>>,
    pub slow_p: Option<Spanned<f64>>,
}

/// `[observe]`: the bulk window of an open road.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawObserve {
    pub first_site: Option<Spanned<u64>>,
    pub sites: Option<Spanned<u64>>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(super) struct RawRun {
    pub length: Option<Spanned<u64>>,
    pub warmup: Option<Spanned<u64>>,
    pub steps: Option<Spanned<u64>>,
    pub sample_every: Option<Spanned<u64>>,
    pub replicas: Option<Spanned<u64>>,
    pub seed: Option<u64>,
    pub detectors: Option<Spanned<u64>>,
    pub initial: Option<Spanned<InitialName>>,
}

/// `[space_time]`: the window of a space–time panel.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawSpaceTime {
    pub sites: Spanned<u64>,
    pub steps: Spanned<u64>,
    pub first_site: Option<Spanned<u64>>,
}

/// `[sweep]` (one table) or `[[sweep]]` (several, concatenated). Not `#[serde(untagged)]`:
/// that buffers the input and loses the spans of the values inside.
pub(super) enum OneOrMany<T> {
    One(T),
    Many(Vec<T>),
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for OneOrMany<T> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T>(std::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de>> serde::de::Visitor<'de> for V<T> {
            type Value = OneOrMany<T>;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a [sweep] table or [[sweep]] tables")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                a: A,
            ) -> Result<Self::Value, A::Error> {
                T::deserialize(serde::de::value::MapAccessDeserializer::new(a)).map(OneOrMany::One)
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                a: A,
            ) -> Result<Self::Value, A::Error> {
                Vec::deserialize(serde::de::value::SeqAccessDeserializer::new(a))
                    .map(OneOrMany::Many)
            }
        }
        d.deserialize_any(V(std::marker::PhantomData))
    }
}

impl<T> OneOrMany<T> {
    pub fn as_slice(&self) -> &[T] {
        match self {
            OneOrMany::One(t) => std::slice::from_ref(t),
            OneOrMany::Many(v) => v,
        }
    }
}

/// One grid of a sweep: each axis a number, a list or `{ from, to, step }`, read as a TOML
/// value so that validation can say exactly what is wrong with it.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawSweep {
    pub density: Option<Spanned<toml::Value>>,
    /// An open road's entry and exit axes (instead of `density`).
    pub alpha: Option<Spanned<toml::Value>>,
    pub beta: Option<Spanned<toml::Value>>,
    pub p: Option<Spanned<toml::Value>>,
    pub vmax: Option<Spanned<toml::Value>>,
    pub kind: Option<ModelKind>,
    pub p0: Option<Spanned<f64>>,
    pub initial: Option<Spanned<InitialName>>,
    pub length: Option<Spanned<u64>>,
    pub warmup: Option<u64>,
    pub steps: Option<Spanned<u64>>,
    /// Runs the table's rings without the panel's zones.
    pub homogeneous: Option<Spanned<bool>>,
    /// Axes of the panel's first zone: its `p`, its sites and its `vmax`.
    pub zone_p: Option<Spanned<toml::Value>>,
    pub zone_sites: Option<Spanned<toml::Value>>,
    pub zone_vmax: Option<Spanned<toml::Value>>,
    /// Lanes and the lane change ([`super::lanes`]).
    pub lanes: Option<Spanned<u64>>,
    pub p_change: Option<Spanned<f64>>,
    pub lane_rule: Option<Spanned<LaneRuleName>>,
    pub lane_ahead: Option<Spanned<AheadName>>,
    pub look_back: Option<Spanned<u64>>,
    pub pass_on_right: Option<Spanned<bool>>,
    /// Slow vehicles ([`super::kinds`]): `slow_fraction` an axis.
    pub slow_fraction: Option<Spanned<toml::Value>>,
    pub slow_vmax: Option<Spanned<u64>>,
    pub slow_p: Option<Spanned<f64>>,
    /// Theory flux lines over the table's `(vmax, p)`: `[{ source = "comf" }, …]`.
    #[serde(default)]
    pub theory: Vec<Spanned<RawSweepTheory>>,
}

/// One theory line of a sweep table: its source, cluster size, and densities (default: the
/// table's).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawSweepTheory {
    pub source: Spanned<Source>,
    pub n: Option<Spanned<u64>>,
    pub density: Option<Spanned<toml::Value>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawSeries {
    /// A ring's density (an open road has none: `alpha` and `beta` instead).
    pub density: Option<Spanned<f64>>,
    pub boundary: Option<Spanned<BoundaryName>>,
    pub alpha: Option<Spanned<f64>>,
    pub beta: Option<Spanned<f64>>,
    pub source: Option<Source>,
    /// Cluster size of `source = "n_cluster"`.
    pub n: Option<Spanned<u64>>,
    pub label: Option<Spanned<String>>,
    pub kind: Option<ModelKind>,
    pub vmax: Option<Spanned<u64>>,
    pub p: Option<Spanned<f64>>,
    pub p0: Option<Spanned<f64>>,
    pub initial: Option<Spanned<InitialName>>,
    pub length: Option<Spanned<u64>>,
    pub warmup: Option<u64>,
    pub steps: Option<Spanned<u64>>,
    pub marker: Option<Marker>,
    /// The `[[window]]` whose histograms the series shows.
    pub window: Option<Spanned<String>>,
    /// Runs the ring without the panel's zones.
    pub homogeneous: Option<Spanned<bool>>,
    /// Changes to the panel's first zone for this series.
    pub zone_p: Option<Spanned<f64>>,
    pub zone_sites: Option<Spanned<u64>>,
    pub zone_vmax: Option<Spanned<u64>>,
    /// Lanes and the lane change ([`super::lanes`]).
    pub lanes: Option<Spanned<u64>>,
    pub p_change: Option<Spanned<f64>>,
    pub lane_rule: Option<Spanned<LaneRuleName>>,
    pub lane_ahead: Option<Spanned<AheadName>>,
    pub look_back: Option<Spanned<u64>>,
    pub pass_on_right: Option<Spanned<bool>>,
    /// The lane whose histograms the series shows, `1..=lanes` (1 the right-hand lane).
    pub lane: Option<Spanned<u64>>,
    /// Slow vehicles ([`super::kinds`]) and the kind whose histograms the series shows.
    pub slow_fraction: Option<Spanned<f64>>,
    pub slow_vmax: Option<Spanned<u64>>,
    pub slow_p: Option<Spanned<f64>>,
    pub vehicles: Option<Spanned<KindName>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawExpect {
    pub series: Option<Spanned<toml::Value>>,
    /// Filters on a run's change to the panel's first zone.
    pub zone_p: Option<Spanned<f64>>,
    pub zone_vmax: Option<Spanned<u64>>,
    pub vmax: Option<Spanned<u64>>,
    pub p: Option<Spanned<f64>>,
    pub initial: Option<Spanned<InitialName>>,
    pub length: Option<Spanned<u64>>,
    /// Filters on a run's lanes, lane rule and passing on the right.
    pub lanes: Option<Spanned<u64>>,
    pub lane_rule: Option<Spanned<LaneRuleName>>,
    pub pass_on_right: Option<Spanned<bool>>,
    /// Filters on an open road's entry and exit probabilities: `{ min = …, max = … }`.
    pub alpha: Option<Spanned<RawRange>>,
    pub beta: Option<Spanned<RawRange>>,
    pub lanes_alike: Option<bool>,
    pub more_in_lane: Option<Spanned<u64>>,
    pub change_rate_peak_above_flux_maximum: Option<bool>,
    /// Claims about slow vehicles, and the filter on their fraction.
    pub kinds_same_speed: Option<bool>,
    pub flux_capped_by_slow: Option<bool>,
    pub flux_above_lanes: Option<Spanned<u64>>,
    pub slow_fraction: Option<Spanned<f64>>,
    pub peaks: Option<u64>,
    pub coexistence: Option<bool>,
    pub regime: Option<Regime>,
    pub coexistence_somewhere: Option<bool>,
    pub flux_agrees_with: Option<Source>,
    pub flux_on_jam_branch: Option<bool>,
    pub flux_plateau: Option<bool>,
    pub flux_plateau_limit: Option<bool>,
    pub higher_in: Option<Spanned<Vec<String>>>,
    pub equal_in: Option<Spanned<Vec<String>>>,
    pub peak_at: Option<u64>,
    pub mode_at: Option<u64>,
    pub mode_at_least: Option<u64>,
    pub mode_at_most: Option<u64>,
    pub mass_below: Option<Spanned<RawBound>>,
    pub mass_at: Option<Spanned<RawBound>>,
    pub agrees_with: Option<Source>,
    pub increasing_at: Option<u64>,
    pub outer_peak_decreasing: Option<bool>,
    pub differs_more_at_lower_density: Option<Source>,
    pub stationary: Option<bool>,
    pub sigmas: Option<f64>,
}

/// A closed interval of an `[[expect]]` filter; either end may be left open.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawRange {
    pub min: Option<f64>,
    pub max: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawBound {
    pub x: u64,
    pub max: Option<f64>,
    pub min: Option<f64>,
}
