//! The config schema as serde reads it: syntax, unknown keys, types and required keys. Every
//! value keeps its span so that validation can point at it.

use super::names::{LegendPosition, Marker, ModelKind, ObservableName, SourceName, YScale};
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
    #[serde(default)]
    pub expect: Vec<Spanned<RawExpect>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawFigure {
    pub id: Spanned<String>,
    pub title: Option<Spanned<String>>,
    pub observable: ObservableName,
    pub x_max: Spanned<u64>,
    pub y_scale: Option<YScale>,
    pub y_min: Option<Spanned<f64>>,
    pub legend: Option<LegendPosition>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(super) struct RawModel {
    pub kind: Option<ModelKind>,
    pub vmax: Option<Spanned<u64>>,
    pub p: Option<Spanned<f64>>,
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
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawSeries {
    pub density: Spanned<f64>,
    pub source: Option<SourceName>,
    pub label: Option<Spanned<String>>,
    pub kind: Option<ModelKind>,
    pub vmax: Option<Spanned<u64>>,
    pub p: Option<Spanned<f64>>,
    pub length: Option<Spanned<u64>>,
    pub warmup: Option<u64>,
    pub steps: Option<Spanned<u64>>,
    pub marker: Option<Marker>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawExpect {
    pub series: Option<Spanned<toml::Value>>,
    pub peaks: Option<u64>,
    pub peak_at: Option<u64>,
    pub mode_at: Option<u64>,
    pub mode_at_least: Option<u64>,
    pub mode_at_most: Option<u64>,
    pub mass_below: Option<Spanned<RawBound>>,
    pub mass_at: Option<Spanned<RawBound>>,
    pub agrees_with: Option<SourceName>,
    pub increasing_at: Option<u64>,
    pub outer_peak_decreasing: Option<bool>,
    pub differs_more_at_lower_density: Option<SourceName>,
    pub stationary: Option<bool>,
    pub sigmas: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawBound {
    pub x: u64,
    pub max: Option<f64>,
    pub min: Option<f64>,
}
