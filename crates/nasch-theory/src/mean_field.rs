//! Mean-field gap distribution, Eq. (2): `P_mfa(j) = c (1 − c)^j`, any `vmax`.
//!
//! Neglecting all correlations, a gap of `j` is `j` empty sites followed by an occupied one. It
//! is exact for the ASEP on an infinite ring (its stationary measure is uniform); it has a single
//! maximum, at `j = 0`, for every `c` (§3.2, Fig. 3).

use crate::error::check_density;
use crate::DomainError;

/// `P_mfa(j) = c(1−c)^j` (Eq. 2), for `0 < c < 1`.
pub fn gap(c: f64, j: u64) -> Result<f64, DomainError> {
    check_density(c)?;
    Ok(c * (1.0 - c).powf(j as f64))
}
