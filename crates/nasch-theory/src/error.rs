//! The one error type: a parameter outside a result's domain.

use std::fmt;

/// A parameter outside the domain of the result asked for.
#[derive(Clone, Debug, PartialEq)]
pub struct DomainError {
    /// `"c"`, `"p"`, `"vmax"`, `"length"`, …
    pub parameter: &'static str,
    pub value: f64,
    /// What is allowed, in words (`"0 < c < 1"`).
    pub allowed: &'static str,
}

impl fmt::Display for DomainError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} = {} is outside the domain of this result ({})",
            self.parameter, self.value, self.allowed
        )
    }
}

impl std::error::Error for DomainError {}

pub(crate) fn check_density(c: f64) -> Result<(), DomainError> {
    if c > 0.0 && c < 1.0 {
        Ok(())
    } else {
        Err(DomainError {
            parameter: "c",
            value: c,
            allowed: "0 < c < 1",
        })
    }
}

pub(crate) fn check_p(p: f64) -> Result<(), DomainError> {
    if (0.0..=1.0).contains(&p) {
        Ok(())
    } else {
        Err(DomainError {
            parameter: "p",
            value: p,
            allowed: "0 <= p <= 1",
        })
    }
}

/// The 2-cluster results are for NaSch with `vmax = 1` only.
pub fn check_two_cluster_vmax(vmax: u32) -> Result<(), DomainError> {
    if vmax == 1 {
        Ok(())
    } else {
        Err(DomainError {
            parameter: "vmax",
            value: vmax as f64,
            allowed: "the 2-cluster results hold for vmax = 1 only",
        })
    }
}
