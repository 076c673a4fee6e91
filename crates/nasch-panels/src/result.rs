//! What a run gives for one series of a panel: its points with error bars, each replica's
//! histogram, and its Monte Carlo or theory scalars.

use crate::config::Series;
use nasch_core::Estimate;

/// Bins with at least this probability are the ones whose relative error the configs control.
pub const PRECISION_FLOOR: f64 = 1e-3;

/// Monte Carlo scalars of one series.
#[derive(Clone, Debug)]
pub struct McSummary {
    /// Flux `J`.
    pub flux: Estimate,
    /// Fraction of vehicles at speed 0.
    pub jammed_fraction: Estimate,
    /// Mean speed.
    pub mean_speed: Estimate,
    /// Flux of the second half of the samples minus that of the first half: consistent with 0
    /// when the warm-up removed the initial state.
    pub flux_drift: Estimate,
    /// Samples each replica took.
    pub samples_per_replica: u64,
    /// Histogram entries summed over replicas.
    pub observations: u64,
    /// Car-updates the series took, all replicas.
    pub car_updates: u128,
    /// The braking probability simulated (`p` to the engine's resolution).
    pub effective_p: Option<f64>,
    /// An open road's density in its bulk window (`None` on a ring).
    pub window_density: Option<Estimate>,
    /// Largest `stderr / P` over bins with `P ≥ PRECISION_FLOOR`, and its `x`.
    pub max_rel_stderr: Option<(f64, u64)>,
    /// A road of several lanes: its lane changes and each lane's share of the vehicles and
    /// flux (`None` on one lane).
    pub lanes: Option<LaneSummary>,
    /// A road with slow vehicles: each kind's speed and flux (`None` with one kind).
    pub kinds: Option<KindSummary>,
}

/// What a road with slow vehicles measured kind by kind (the road's own vehicles first, then
/// the slow ones), with errors from the replicas.
#[derive(Clone, Debug)]
pub struct KindSummary {
    /// Each kind's mean speed.
    pub mean_speed: [Estimate; 2],
    /// Each kind's share of the flux `Σ v / (K L)`: the two add up to the road's flux.
    pub flux: [Estimate; 2],
    /// Each kind's lane changes per vehicle per step (0 on one lane).
    pub change_rate: [Estimate; 2],
    /// Lane by lane (lane 1 first), each kind's share of its vehicles in that lane (lane usage).
    pub share: Vec<[Estimate; 2]>,
}

/// What a road of several lanes measured lane by lane, with errors from the replicas.
#[derive(Clone, Debug)]
pub struct LaneSummary {
    /// Lane changes per vehicle per step.
    pub change_rate: Estimate,
    /// Each lane's share of the vehicles (lane 1, the right-hand one, first).
    pub share: Vec<Estimate>,
    /// Each lane's flux `Σ v / L` over its own `L` sites.
    pub flux: Vec<Estimate>,
}

/// One curve's data.
#[derive(Clone, Debug)]
pub struct SeriesResult {
    /// The series.
    pub series: Series,
    /// `P(x) ± stderr` for `x = 0..=x_max` (stderr 0 for theory).
    pub points: Vec<Estimate>,
    /// Each replica's normalised histogram over `0..=x_max` (empty for theory).
    pub per_replica: Vec<Vec<f64>>,
    /// A Monte Carlo series' scalars.
    pub mc: Option<McSummary>,
    /// A theory series' flux and jammed fraction, where the theory gives them.
    pub theory_flux: Option<f64>,
    /// A theory series' jammed fraction.
    pub theory_jammed_fraction: Option<f64>,
    /// Why a sweep's theory point has no values (its solve did not converge there): a sweep
    /// of hundreds of points keeps going and lists it; any other panel stops with the error.
    pub refused: Option<String>,
}

impl SeriesResult {
    /// `series` with no data (a space-time panel's series, a refused theory point).
    pub(crate) fn bare(series: &Series) -> SeriesResult {
        SeriesResult {
            series: series.clone(),
            points: Vec::new(),
            per_replica: Vec::new(),
            mc: None,
            theory_flux: None,
            theory_jammed_fraction: None,
            refused: None,
        }
    }
}
