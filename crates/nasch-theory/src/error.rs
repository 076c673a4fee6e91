//! The one error type: a parameter outside a result's domain, or a solve its caller stopped.

use crate::Observable;
use std::fmt;

/// Why a result is not defined for what was asked.
#[derive(Clone, Debug, PartialEq)]
pub enum DomainError {
    /// A parameter outside the result's domain.
    Outside {
        /// `"c"`, `"p"`, `"vmax"`, `"length"`, …
        parameter: &'static str,
        /// The value given.
        value: f64,
        /// What is allowed, in words (`"0 < c < 1"`).
        allowed: &'static str,
    },
    /// An observable the theory does not give.
    Unsupported {
        /// The observable asked for.
        observable: Observable,
        /// What the theory gives, in words.
        allowed: &'static str,
    },
    /// The caller stopped the solve (its stop flag was set) before it converged.
    Stopped,
}

impl DomainError {
    /// The parameter at fault (`"observable"` for an observable the theory does not give).
    pub fn parameter(&self) -> &'static str {
        match self {
            DomainError::Outside { parameter, .. } => parameter,
            DomainError::Unsupported { .. } => "observable",
            DomainError::Stopped => "stop",
        }
    }

    /// What is allowed, in words.
    pub fn allowed(&self) -> &'static str {
        match self {
            DomainError::Outside { allowed, .. } | DomainError::Unsupported { allowed, .. } => {
                allowed
            }
            DomainError::Stopped => "a solve left to finish",
        }
    }
}

impl fmt::Display for DomainError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DomainError::Outside {
                parameter,
                value,
                allowed,
            } => write!(
                f,
                "{parameter} = {value} is outside the domain of this result ({allowed})"
            ),
            DomainError::Unsupported {
                observable,
                allowed,
            } => write!(
                f,
                "this result has no {} distribution ({allowed})",
                observable.name()
            ),
            DomainError::Stopped => write!(f, "the solve was stopped before it converged"),
        }
    }
}

impl std::error::Error for DomainError {}

pub(crate) fn check_density(c: f64) -> Result<(), DomainError> {
    if c > 0.0 && c < 1.0 {
        Ok(())
    } else {
        Err(DomainError::Outside {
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
        Err(DomainError::Outside {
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
        Err(DomainError::Outside {
            parameter: "vmax",
            value: vmax as f64,
            allowed: "the 2-cluster results hold for vmax = 1 only",
        })
    }
}
