//! The peak rule: which local maxima of a distribution are significant (see the module docs of
//! [`crate::checks`] for the rule and why), read by the sweep's analysis and by the claims.

use crate::config::Regime;
use crate::result::SeriesResult;
use nasch_core::Estimate;

/// A peak's prominence must also be this fraction of the series' largest `P`.
pub const MIN_PROMINENCE_FRACTION: f64 = 0.01;

/// A local maximum and how significant it is.
#[derive(Clone, Debug, PartialEq)]
pub struct Peak {
    /// Where the peak is.
    pub x: u64,
    /// `P(x)` there.
    pub height: f64,
    /// Its standard error.
    pub height_err: f64,
    /// How far the peak stands above the minimum that separates it (`base`).
    pub prominence: f64,
    /// Standard error of the prominence (0 for theory).
    pub prominence_err: f64,
    /// Where the separating minimum is.
    pub base: u64,
    /// Whether the prominence is larger than its error allows by chance.
    pub significant: bool,
}

/// Standard error of `P(a) − P(b)` from the replicas (0 without replicas).
fn diff_err(r: &[Vec<f64>], a: usize, b: usize) -> f64 {
    if r.len() < 2 {
        return 0.0;
    }
    let d: Vec<f64> = r.iter().map(|v| v[a] - v[b]).collect();
    Estimate::from_replicas(&d).stderr
}

/// Every local maximum of the series with its prominence; see the module docs for the rule.
pub fn peaks(s: &SeriesResult, sigmas: f64) -> Vec<Peak> {
    find_peaks(&s.points, &s.per_replica, sigmas)
}

/// Every local maximum of `points` (with `per_replica`, each replica's values, for the errors of
/// differences; empty for a theory curve) and whether it is significant at `sigmas`.
///
/// `points` is a distribution's `P(x)` for `x = 0..=x_max`; what it lacks of 1 lies beyond
/// `x_max`. The last bin is a maximum only when that mass is smaller than `P(x_max)`: then
/// `P(x_max + 1)`, at most the mass beyond, is smaller too. Otherwise the histogram is merely cut
/// where the distribution goes on, and its last bin says nothing.
pub fn find_peaks(points: &[Estimate], per_replica: &[Vec<f64>], sigmas: f64) -> Vec<Peak> {
    let p: Vec<f64> = points.iter().map(|e| e.mean).collect();
    let n = p.len();
    let top = p.iter().cloned().fold(0.0, f64::max);
    let beyond = 1.0 - p.iter().sum::<f64>();
    let mut out = Vec::new();
    let mut x = 0;
    while x < n {
        // A plateau [x, end] of equal values.
        let mut end = x;
        while end + 1 < n && p[end + 1] == p[x] {
            end += 1;
        }
        let rises = x == 0 || p[x - 1] < p[x];
        let falls = if end == n - 1 {
            beyond < p[x]
        } else {
            p[end + 1] < p[x]
        };
        if rises && falls && p[x] > 0.0 {
            // Minimum between x and the nearest higher point on each side (or the end).
            let mut left: Option<usize> = None;
            let mut i = x;
            while i > 0 {
                i -= 1;
                if p[i] > p[x] {
                    break;
                }
                if left.is_none_or(|l| p[i] < p[l]) {
                    left = Some(i);
                }
            }
            let mut right: Option<usize> = None;
            let mut i = end;
            while i + 1 < n {
                i += 1;
                if p[i] > p[x] {
                    break;
                }
                if right.is_none_or(|r| p[i] < p[r]) {
                    right = Some(i);
                }
            }
            let base = match (left, right) {
                (Some(l), Some(r)) => Some(if p[l] >= p[r] { l } else { r }),
                (a, b) => a.or(b),
            };
            let (prominence, prominence_err, base) = match base {
                Some(b) => (p[x] - p[b], diff_err(per_replica, x, b), b),
                None => (p[x], points[x].stderr, x),
            };
            let significant = prominence >= MIN_PROMINENCE_FRACTION * top
                && prominence >= sigmas * prominence_err;
            out.push(Peak {
                x: x as u64,
                height: p[x],
                height_err: points[x].stderr,
                prominence,
                prominence_err,
                base: base as u64,
                significant,
            });
        }
        x = end + 1;
    }
    out
}

/// Whether the significant peaks of a gap distribution show coexistence: one at `j = 0` (the
/// jammed vehicles) and another at some `j > 0` (the free-flowing ones).
pub fn coexists(significant: &[u64]) -> bool {
    regime(significant) == Regime::JammedAndFree
}

/// The regime the significant peaks of a gap distribution show.
pub fn regime(significant: &[u64]) -> Regime {
    match (significant.len(), significant.contains(&0)) {
        (0 | 1, _) => Regime::OnePeak,
        (_, true) => Regime::JammedAndFree,
        (_, false) => Regime::TwoPeaksOffZero,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 16 replicas of `shape`, each bin shifted by a fixed pseudo-noise of `amplitude`.
    fn replicas(shape: &[f64], amplitude: f64) -> (Vec<Estimate>, Vec<Vec<f64>>) {
        let per: Vec<Vec<f64>> = (0..16u64)
            .map(|r| {
                shape
                    .iter()
                    .enumerate()
                    .map(|(x, &v)| {
                        let k = ((r * 37 + x as u64 * 11) % 13) as f64 - 6.0;
                        v + amplitude * k / 6.0
                    })
                    .collect()
            })
            .collect();
        let points = (0..shape.len())
            .map(|x| Estimate::from_replicas(&per.iter().map(|v| v[x]).collect::<Vec<_>>()))
            .collect();
        (points, per)
    }

    fn significant(shape: &[f64], amplitude: f64) -> Vec<u64> {
        let (points, per) = replicas(shape, amplitude);
        find_peaks(&points, &per, 4.0)
            .iter()
            .filter(|k| k.significant)
            .map(|k| k.x)
            .collect()
    }

    #[test]
    fn two_clear_peaks_are_both_significant() {
        let shape = [0.30, 0.10, 0.05, 0.08, 0.20, 0.12, 0.06, 0.03];
        assert_eq!(significant(&shape, 0.005), vec![0, 4]);
    }

    #[test]
    fn a_shoulder_is_not_a_peak() {
        // A decreasing curve that flattens: the bump at x = 3 is smaller than its noise.
        let shape = [0.40, 0.20, 0.150, 0.1505, 0.05, 0.02];
        let (points, per) = replicas(&shape, 0.005);
        let all = find_peaks(&points, &per, 4.0);
        assert!(all.iter().any(|k| k.x == 3 && !k.significant), "{all:?}");
        assert_eq!(significant(&shape, 0.005), vec![0]);
    }

    #[test]
    fn flat_noise_has_no_significant_peak() {
        let shape = [0.1; 10];
        let (points, per) = replicas(&shape, 0.01);
        let all = find_peaks(&points, &per, 4.0);
        assert!(all.len() >= 2, "noise makes local maxima: {all:?}");
        assert!(all.iter().all(|k| !k.significant), "{all:?}");
    }

    #[test]
    fn peaks_at_either_edge_count() {
        assert_eq!(significant(&[0.5, 0.3, 0.1, 0.05], 0.005), vec![0]);
        assert_eq!(significant(&[0.05, 0.1, 0.3, 0.5], 0.005), vec![3]);
    }

    #[test]
    fn a_cut_histogram_has_no_peak_at_its_last_bin() {
        // Rising to x_max = 3 with 0.45 of the mass beyond: the distribution goes on rising or
        // spreads out past the range; the last bin is no maximum.
        let cut = [0.05, 0.1, 0.15, 0.25];
        assert!(significant(&cut, 0.002).is_empty());
        // The same shape with less mass beyond than P(x_max) ends there.
        let ends = [0.05, 0.15, 0.3, 0.4];
        assert_eq!(significant(&ends, 0.002), vec![3]);
        // A theory curve alike: a peak inside counts, the cut end does not.
        let curve: Vec<Estimate> = [0.1, 0.3, 0.1, 0.2]
            .iter()
            .map(|&mean| Estimate { mean, stderr: 0.0 })
            .collect();
        let at: Vec<u64> = find_peaks(&curve, &[], 4.0).iter().map(|k| k.x).collect();
        assert_eq!(at, vec![1]);
    }

    #[test]
    fn a_theory_curve_needs_one_percent_of_the_top() {
        let points: Vec<Estimate> = [0.5, 0.2, 0.2001, 0.1, 0.12, 0.0]
            .iter()
            .map(|&mean| Estimate { mean, stderr: 0.0 })
            .collect();
        let all = find_peaks(&points, &[], 4.0);
        let sig: Vec<u64> = all.iter().filter(|k| k.significant).map(|k| k.x).collect();
        assert_eq!(sig, vec![0, 4], "{all:?}");
    }

    #[test]
    fn a_plateau_is_one_peak() {
        let points: Vec<Estimate> = [0.1, 0.3, 0.3, 0.1]
            .iter()
            .map(|&mean| Estimate { mean, stderr: 0.0 })
            .collect();
        let all = find_peaks(&points, &[], 4.0);
        assert_eq!(all.len(), 1, "{all:?}");
        assert_eq!(all[0].x, 1);
    }
}
