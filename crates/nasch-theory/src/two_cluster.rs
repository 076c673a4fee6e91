//! NaSch with `vmax = 1` in the 2-cluster theory (§3.2), exact for an infinite ring.
//!
//! With the update order 2-3-4-1 every vehicle has speed 1 and a site is `s = +1` (vehicle) or
//! `s = −1` (empty). Of the four 2-cluster probabilities one is independent (Schreckenberg et al.
//! 1995), Eq. (8):
//!
//! `y = P2(+1, −1) = [1 − sqrt(1 − 4qc(1−c))] / (2q)`, `q = 1 − p`,
//!
//! and Eqs. (9)–(11): `P2(+1,+1) = c − y`, `P2(−1,+1) = y`, `P2(−1,−1) = 1 − c − y`.
//! The gap distribution, Eq. (12), is `P2c(0) = 1 − y/c` and
//! `P2c(j) = y²/(c(1−c)) · (1 − y/(1−c))^(j−1)` for `j ≥ 1`: one maximum for every `c`, `p`.
//! The flux is `J = qy = [1 − sqrt(1 − 4qc(1−c))]/2` (a vehicle moves when the site ahead is
//! empty and it does not brake).

use crate::error::{check_density, check_p};
use crate::DomainError;

/// The site states of the 2-3-4-1 picture, in the order used by [`p2`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Site {
    /// `s = +1`: a vehicle (speed 1 after step 1).
    Vehicle,
    /// `s = −1`: an empty site.
    Empty,
}

/// `sqrt(1 − 4qc(1−c))`, the root shared by `y` and `J`.
fn root(c: f64, q: f64) -> f64 {
    (1.0 - 4.0 * q * c * (1.0 - c)).max(0.0).sqrt()
}

/// `y = P2(+1, −1)`, Eq. (8), for `0 < c < 1`, `0 ≤ p ≤ 1`.
///
/// Computed as `2c(1−c) / (1 + sqrt(1 − 4qc(1−c)))`, algebraically Eq. (8) times the conjugate:
/// no division by `2q`, so `p → 1` gives `y → c(1 − c)` (no correlations) without `0/0`.
pub fn y(c: f64, p: f64) -> Result<f64, DomainError> {
    check_density(c)?;
    check_p(p)?;
    let q = 1.0 - p;
    Ok(2.0 * c * (1.0 - c) / (1.0 + root(c, q)))
}

/// The 2-cluster probability `P2(s, s')` of Eqs. (8)–(11): `s` at site `i`, `s'` at `i + 1`.
pub fn p2(c: f64, p: f64, s: Site, s_next: Site) -> Result<f64, DomainError> {
    let y = y(c, p)?;
    Ok(match (s, s_next) {
        (Site::Vehicle, Site::Empty) => y,
        (Site::Vehicle, Site::Vehicle) => c - y,
        (Site::Empty, Site::Vehicle) => y,
        (Site::Empty, Site::Empty) => 1.0 - c - y,
    })
}

/// Gap distribution `P2c(j)`, Eq. (12).
pub fn gap(c: f64, p: f64, j: u64) -> Result<f64, DomainError> {
    let y = y(c, p)?;
    Ok(if j == 0 {
        1.0 - y / c
    } else {
        // P2(−1|−1) = 1 − y/(1−c) is exactly 0 at p = 0, c ≥ 1/2; rounding must not make it negative.
        y * y / (c * (1.0 - c)) * (1.0 - y / (1.0 - c)).max(0.0).powf((j - 1) as f64)
    })
}

/// Flux `J = qy = [1 − sqrt(1 − 4qc(1−c))]/2` (stable form `2qc(1−c)/(1 + sqrt(…))`).
pub fn flux(c: f64, p: f64) -> Result<f64, DomainError> {
    let y = y(c, p)?;
    Ok((1.0 - p) * y)
}

/// Mean speed `J / c`.
pub fn mean_speed(c: f64, p: f64) -> Result<f64, DomainError> {
    Ok(flux(c, p)? / c)
}

/// Density of jammed vehicles per site, `c − J = c − qy` (vehicles with speed 0 after step 3:
/// the site ahead is occupied, or it is empty and the vehicle brakes).
///
/// Written as `c·D/(1 + s)` with `s = sqrt(1 − 4qc(1−c))` and `D = s + 1 − 2q(1−c)`, where `D`
/// is evaluated without cancellation (`s² − (1 − 2q(1−c))² = 4pq(1−c)²`), so it is accurate
/// down to `p → 0` (where it vanishes for `c ≤ 1/2`).
pub fn jammed_density(c: f64, p: f64) -> Result<f64, DomainError> {
    check_density(c)?;
    check_p(p)?;
    let q = 1.0 - p;
    let s = root(c, q);
    let a = 1.0 - 2.0 * q * (1.0 - c);
    let d = if a >= 0.0 {
        s + a
    } else {
        let den = s - a;
        4.0 * p * q * (1.0 - c) * (1.0 - c) / den
    };
    Ok(c * d / (1.0 + s))
}

/// Fraction of vehicles with speed 0, `1 − J/c = 1 − qy/c`.
pub fn jammed_fraction(c: f64, p: f64) -> Result<f64, DomainError> {
    Ok(jammed_density(c, p)? / c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn y_solves_its_quadratic_and_matches_eq8() {
        for &c in &[0.01, 0.1, 0.3, 0.5, 0.8, 0.99] {
            for &p in &[0.0, 0.1, 0.5, 0.9, 0.999] {
                let q = 1.0 - p;
                let y = y(c, p).unwrap();
                assert!((q * y * y - y + c * (1.0 - c)).abs() < 1e-14);
                let eq8 = (1.0 - (1.0 - 4.0 * q * c * (1.0 - c)).sqrt()) / (2.0 * q);
                assert!((y - eq8).abs() < 1e-12, "c={c} p={p}");
            }
        }
        assert_eq!(y(0.3, 1.0).unwrap(), 0.3 * 0.7);
    }

    #[test]
    fn two_cluster_probabilities_are_consistent() {
        for &c in &[0.05, 0.5, 0.95] {
            let s: f64 = [Site::Vehicle, Site::Empty]
                .iter()
                .flat_map(|&a| [Site::Vehicle, Site::Empty].map(|b| p2(c, 0.3, a, b).unwrap()))
                .sum();
            assert!((s - 1.0).abs() < 1e-15);
            let occ = p2(c, 0.3, Site::Vehicle, Site::Vehicle).unwrap()
                + p2(c, 0.3, Site::Vehicle, Site::Empty).unwrap();
            assert!((occ - c).abs() < 1e-15);
        }
    }

    #[test]
    fn jammed_density_is_c_minus_flux() {
        for &c in &[0.02, 0.3, 0.5, 0.7, 0.98] {
            for &p in &[0.0, 1e-9, 0.2, 0.5, 1.0] {
                let jd = jammed_density(c, p).unwrap();
                let direct = c - flux(c, p).unwrap();
                assert!((jd - direct).abs() < 1e-14, "c={c} p={p}: {jd} vs {direct}");
                assert!(jd >= 0.0);
            }
        }
        assert_eq!(jammed_density(0.3, 0.0).unwrap(), 0.0);
    }
}
