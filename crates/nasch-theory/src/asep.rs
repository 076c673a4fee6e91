//! The ASEP on a finite ring: exact gap distribution (not in the paper).
//!
//! The stationary measure of the ASEP on a ring of `L` sites with `N` particles is uniform over
//! the `C(L, N)` configurations. Given a particle, the other `N − 1` sit uniformly on the other
//! `L − 1` sites, so the gap in front of it is `j` with probability
//! `C(L − j − 2, N − 2) / C(L − 1, N − 1)`, which tends to Eq. (2), `c(1 − c)^j`, as `L → ∞`.

use crate::DomainError;

/// Exact `P_L(j)` for `N` particles on `L` sites, `1 ≤ N ≤ L`.
pub fn gap_finite_ring(length: u64, vehicles: u64, j: u64) -> Result<f64, DomainError> {
    if vehicles == 0 || vehicles > length {
        return Err(DomainError::Outside {
            parameter: "vehicles",
            value: vehicles as f64,
            allowed: "1 <= N <= L",
        });
    }
    let (l, n) = (length, vehicles);
    if n == 1 {
        return Ok(if j == l - 1 { 1.0 } else { 0.0 });
    }
    if j > l - n {
        return Ok(0.0);
    }
    // P(gap >= j) = prod_{i<j} (L − N − i) / (L − 1 − i); P(j) = P(gap >= j) (N − 1)/(L − 1 − j).
    let mut tail = 1.0f64;
    for i in 0..j {
        tail *= (l - n - i) as f64 / (l - 1 - i) as f64;
    }
    Ok(tail * (n - 1) as f64 / (l - 1 - j) as f64)
}
