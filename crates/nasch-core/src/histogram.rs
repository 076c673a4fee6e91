//! Integer-count histograms of non-negative integers (gaps, distances between jams).

use std::collections::BTreeMap;

/// Values below this are counted in a dense array; larger ones (rare: the gap in front of a lone
/// vehicle on a huge ring) in a sparse map, so memory stays bounded whatever `L` is.
pub(crate) const DENSE_LIMIT: u64 = 1 << 16;

/// Exact counts of integer observations. Histograms merge exactly (integer addition), so the
/// result of a run does not depend on the order in which partial histograms are combined.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Histogram {
    dense: Vec<u64>,
    sparse: BTreeMap<u64, u64>,
    total: u64,
}

impl Histogram {
    /// An empty histogram.
    pub fn new() -> Self {
        Self::default()
    }

    /// Counts one observation of `x`.
    #[inline]
    pub fn add(&mut self, x: u64) {
        self.total += 1;
        match self.dense.get_mut(x as usize) {
            Some(slot) => *slot += 1,
            None => self.add_slow(x),
        }
    }

    #[cold]
    fn add_slow(&mut self, x: u64) {
        self.total -= 1;
        self.add_count(x, 1);
    }

    /// Counts `n` observations of `x` at once.
    pub fn add_count(&mut self, x: u64, n: u64) {
        self.total += n;
        if x < DENSE_LIMIT {
            if self.dense.len() <= x as usize {
                self.dense.resize(x as usize + 1, 0);
            }
            self.dense[x as usize] += n;
        } else {
            *self.sparse.entry(x).or_insert(0) += n;
        }
    }

    /// Adds every count of `other` (exact: integer addition).
    pub fn merge(&mut self, other: &Histogram) {
        for (x, n) in other.iter() {
            self.add_count(x, n);
        }
    }

    /// Observations of exactly `x`.
    pub fn count(&self, x: u64) -> u64 {
        match self.dense.get(x as usize) {
            Some(&c) => c,
            None => self.sparse.get(&x).copied().unwrap_or(0),
        }
    }

    /// Number of observations.
    pub fn total(&self) -> u64 {
        self.total
    }

    /// `count(x) / total`, 0 for an empty histogram.
    pub fn probability(&self, x: u64) -> f64 {
        if self.total == 0 {
            0.0
        } else {
            self.count(x) as f64 / self.total as f64
        }
    }

    /// `(x, count)` for every `x` with a non-zero count, in increasing `x`.
    pub fn iter(&self) -> impl Iterator<Item = (u64, u64)> + '_ {
        self.dense
            .iter()
            .enumerate()
            .filter(|(_, &c)| c > 0)
            .map(|(x, &c)| (x as u64, c))
            .chain(self.sparse.iter().map(|(&x, &c)| (x, c)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dense_and_sparse_counts_iterate_in_order() {
        let mut h = Histogram::new();
        for x in [0, 3, 3, 7, 1 << 20, 1, 3, 1 << 40] {
            h.add(x);
        }
        assert_eq!(h.total(), 8);
        assert_eq!(h.count(3), 3);
        assert_eq!(h.count(1 << 40), 1);
        let seen: Vec<(u64, u64)> = h.iter().collect();
        assert_eq!(
            seen,
            vec![(0, 1), (1, 1), (3, 3), (7, 1), (1 << 20, 1), (1 << 40, 1)]
        );
    }

    #[test]
    fn counts_beyond_2_pow_53_stay_exact() {
        // 10^10 car-updates give counts near 10^10; far larger ones must not overflow or round.
        let mut h = Histogram::new();
        h.add_count(0, 3_000_000_000_000_000_000);
        h.add_count(1 << 20, 7);
        h.add(1);
        assert_eq!(h.total(), 3_000_000_000_000_000_008);
        assert_eq!(h.count(1 << 20), 7);
        let p = h.probability(1 << 20);
        assert!((p - 7.0 / 3e18).abs() < 1e-15 * p);
    }

    #[test]
    fn probabilities_sum_to_one() {
        let mut h = Histogram::new();
        for x in 0..1000u64 {
            h.add(x % 17);
        }
        let s: f64 = (0..17).map(|x| h.probability(x)).sum();
        assert!((s - 1.0).abs() < 1e-12);
    }
}
