//! How far a Monte Carlo distribution is from a theory's: the total-variation distance, per
//! replica and with its error.

use nasch_core::Estimate;

/// Total-variation distance between two distributions tabulated on `0..=x_max`, the mass beyond
/// `x_max` lumped into one overflow bin (a lower bound on the distance over all `x`).
pub fn total_variation(a: &[f64], b: &[f64]) -> f64 {
    let inside: f64 = a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum();
    let overflow = (a.iter().sum::<f64>() - b.iter().sum::<f64>()).abs();
    0.5 * (inside + overflow)
}

/// The total-variation distance of a Monte Carlo series to `curve`, with its error: one distance
/// per replica's normalised histogram, their mean and standard error.
pub fn replica_distance(per_replica: &[Vec<f64>], curve: &[f64]) -> Estimate {
    let per: Vec<f64> = per_replica
        .iter()
        .map(|v| total_variation(v, curve))
        .collect();
    Estimate::from_replicas(&per)
}
