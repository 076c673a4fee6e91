//! Estimates with standard errors from independent replicas.

use crate::Histogram;

/// A mean over independent replicas and its standard error `s / sqrt(R)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// The mean over replicas.
    pub mean: f64,
    /// Its standard error: the replicas' standard deviation over √R.
    pub stderr: f64,
}

impl Estimate {
    /// Mean and standard error of `values`, each from one independent replica. Two passes (mean,
    /// then squared deviations) keep it stable when the spread is tiny against the mean.
    /// With one replica the standard error is unknown and reported as NaN.
    pub fn from_replicas(values: &[f64]) -> Estimate {
        let r = values.len();
        if r == 0 {
            return Estimate {
                mean: f64::NAN,
                stderr: f64::NAN,
            };
        }
        let mean = values.iter().sum::<f64>() / r as f64;
        let stderr = if r < 2 {
            f64::NAN
        } else {
            let ss: f64 = values.iter().map(|v| (v - mean) * (v - mean)).sum();
            (ss / ((r - 1) as f64 * r as f64)).sqrt()
        };
        Estimate { mean, stderr }
    }
}

/// For each `x` in `0..=x_max`, the probability `P(x)` estimated as the mean over replicas of
/// each replica's normalised histogram, with its standard error.
pub fn histogram_estimates(replicas: &[&Histogram], x_max: u64) -> Vec<Estimate> {
    (0..=x_max)
        .map(|x| {
            let v: Vec<f64> = replicas.iter().map(|h| h.probability(x)).collect();
            Estimate::from_replicas(&v)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stderr_is_stable_for_large_offsets() {
        let v: Vec<f64> = (0..10).map(|i| 1e9 + (i % 2) as f64).collect();
        let e = Estimate::from_replicas(&v);
        assert!((e.mean - (1e9 + 0.5)).abs() < 1e-6);
        // sd of 0,1,0,1,... (n = 10) is sqrt(10/36); stderr = sd / sqrt(10).
        let expect = (0.25f64 * 10.0 / 9.0 / 10.0).sqrt();
        assert!((e.stderr - expect).abs() < 1e-9, "{}", e.stderr);
    }
}
