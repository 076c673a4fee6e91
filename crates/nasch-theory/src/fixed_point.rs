//! The fixed points the theories solve for, `x = G(x)` with `x` a probability vector, by
//! Anderson mixing (Walker & Ni, SIAM J. Numer. Anal. 49, 1715 (2011)): each step takes the
//! combination of the last few `G(x)` whose residuals cancel best. Plain iteration relaxes a
//! long gap tail diffusively (thousands of steps at low density); the mixing needs tens.
//!
//! The combination's weights sum to 1, so every linear constraint that `G` keeps (total mass,
//! mean gap, the consistency of a pair measure's two marginals) is kept by the mixed iterate
//! too. Where the mixing would push an entry below zero, the step goes from `G(x)` towards the
//! mixed point only as far as every entry stays non-negative, which keeps the constraints; if
//! the residual grows, the history is dropped and the step is a plain one.

/// Negative entries of the mixed point below this fraction of the largest entry are clipped
/// rather than limiting the step.
const NEGLIGIBLE: f64 = 1e-15;

/// Evaluations without halving the best residual after which a solve is stalled.
const STALL: u64 = 1000;

/// A residual this many times the best one so far sends the solve back to the best point.
const RESET: f64 = 1e3;

/// Returns to the best point before giving up.
const MAX_RESETS: u32 = 20;

/// How a solve ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    /// Evaluations of `G`.
    pub iterations: u64,
    /// `max |G(x) − x|` at the returned `x`.
    pub residual: f64,
}

/// Settings of [`solve`].
#[derive(Clone, Copy, Debug)]
pub struct Anderson {
    /// Residuals kept (the mixing's depth).
    pub depth: usize,
    /// Stop when `max |G(x) − x|` is below this.
    pub tolerance: f64,
    /// Give up after this many evaluations of `G`.
    pub max_iterations: u64,
}

impl Default for Anderson {
    fn default() -> Self {
        Anderson {
            depth: 8,
            tolerance: 1e-14,
            max_iterations: 20_000,
        }
    }
}

/// Iterates `map(x, out)` (which writes `G(x)` into `out`) from `x` to its fixed point. On
/// success `x` holds the last `G(x)`; when the tolerance was not reached (too many evaluations,
/// or no progress: the residual not halved in 400 evaluations) `x` holds the best point seen
/// and `Err` its residual, for the caller to accept or refuse.
pub fn solve(
    x: &mut Vec<f64>,
    settings: Anderson,
    mut map: impl FnMut(&[f64], &mut [f64]),
) -> Result<Outcome, Outcome> {
    let len = x.len();
    let depth = settings.depth.max(1);
    let mut g = vec![0.0; len];
    // Differences of successive residuals f = G(x) − x and of successive G(x).
    let mut df: Vec<Vec<f64>> = Vec::with_capacity(depth);
    let mut dg: Vec<Vec<f64>> = Vec::with_capacity(depth);
    let mut f_prev: Vec<f64> = Vec::new();
    let mut g_prev: Vec<f64> = Vec::new();
    let mut best = f64::INFINITY;
    // Inner products of the residual differences kept, updated as columns come and go.
    let mut gram: Vec<Vec<f64>> = Vec::new();
    let mut best_x = x.clone();
    let mut resets = 0;
    let mut improved = 0;
    let mut iterations = 0;
    loop {
        map(x, &mut g);
        iterations += 1;
        let f: Vec<f64> = g.iter().zip(x.iter()).map(|(a, b)| a - b).collect();
        let residual = f.iter().fold(0.0f64, |m, r| m.max(r.abs()));
        if residual < settings.tolerance {
            std::mem::swap(x, &mut g);
            return Ok(Outcome {
                iterations,
                residual,
            });
        }
        let stalled = iterations - improved > STALL;
        if iterations >= settings.max_iterations || stalled || !residual.is_finite() {
            x.clone_from(&best_x);
            return Err(Outcome {
                iterations,
                residual: best,
            });
        }
        if residual > RESET * best {
            // The mixing went astray (near convergence its differences are rounding): go back
            // to the best point and start again from a plain step there.
            df.clear();
            dg.clear();
            gram.clear();
            f_prev.clear();
            x.clone_from(&best_x);
            resets += 1;
            if resets > MAX_RESETS {
                x.clone_from(&best_x);
                return Err(Outcome {
                    iterations,
                    residual: best,
                });
            }
            continue;
        }
        if residual < best {
            if residual < 0.5 * best {
                improved = iterations;
            }
            best = residual;
            best_x.clone_from(x);
        }
        if !f_prev.is_empty() {
            if df.len() == depth {
                df.remove(0);
                dg.remove(0);
                gram.remove(0);
                gram.iter_mut().for_each(|row| {
                    row.remove(0);
                });
            }
            let column: Vec<f64> = f.iter().zip(&f_prev).map(|(a, b)| a - b).collect();
            let products: Vec<f64> = df.iter().map(|d| dot(d, &column)).collect();
            for (row, &pr) in gram.iter_mut().zip(&products) {
                row.push(pr);
            }
            let mut last = products;
            last.push(dot(&column, &column));
            gram.push(last);
            df.push(column);
            dg.push(g.iter().zip(&g_prev).map(|(a, b)| a - b).collect());
        }
        f_prev.clone_from(&f);
        g_prev.clone_from(&g);
        let gamma = least_squares(&mut gram, &df, &f);
        // The mixed point G(x) − Σ γ_j ΔG_j, approached from G(x) only as far as every entry
        // stays non-negative: an affine combination of two points that keep the map's linear
        // constraints keeps them too (clipping at zero would not).
        for (i, xi) in x.iter_mut().enumerate() {
            *xi = g[i] - dg.iter().zip(&gamma).map(|(d, c)| c * d[i]).sum::<f64>();
        }
        // Negative entries of rounding size (deep in a tail) are clipped: what that moves is
        // below the tolerance.
        let floor = -NEGLIGIBLE * g.iter().fold(0.0f64, |m, v| m.max(*v));
        let theta = x
            .iter()
            .zip(&g)
            .filter(|(m, _)| **m < floor)
            .fold(1.0f64, |t, (m, gi)| t.min(gi / (gi - m)));
        for (xi, gi) in x.iter_mut().zip(&g) {
            *xi = (gi + theta * (*xi - gi)).max(0.0);
        }
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// `γ = argmin ‖f − Σ γ_j df_j‖₂` by the normal equations with the kept inner products `gram`
/// (Cholesky with a small ridge: the columns are few and nearly dependent near convergence).
fn least_squares(gram: &mut [Vec<f64>], df: &[Vec<f64>], f: &[f64]) -> Vec<f64> {
    let m = df.len();
    if m == 0 {
        return Vec::new();
    }
    let mut a: Vec<Vec<f64>> = gram.to_vec();
    let b: Vec<f64> = df.iter().map(|d| dot(d, f)).collect();
    let scale = (0..m).map(|i| a[i][i]).fold(0.0f64, f64::max);
    for (i, row) in a.iter_mut().enumerate() {
        row[i] += 1e-12 * scale;
    }
    // Cholesky a = L Lᵀ, then two triangular solves.
    let mut l = vec![vec![0.0; m]; m];
    for i in 0..m {
        for j in 0..=i {
            let s = a[i][j] - (0..j).map(|k| l[i][k] * l[j][k]).sum::<f64>();
            if i == j {
                if s <= 0.0 {
                    return vec![0.0; m];
                }
                l[i][i] = s.sqrt();
            } else {
                l[i][j] = s / l[j][j];
            }
        }
    }
    let mut y = vec![0.0; m];
    for i in 0..m {
        y[i] = (b[i] - (0..i).map(|k| l[i][k] * y[k]).sum::<f64>()) / l[i][i];
    }
    let mut gamma = vec![0.0; m];
    for i in (0..m).rev() {
        gamma[i] = (y[i] - (i + 1..m).map(|k| l[k][i] * gamma[k]).sum::<f64>()) / l[i][i];
    }
    gamma
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A slowly mixing linear chain (a lazy random walk on 40 states with a drift back to 0):
    /// plain iteration needs thousands of steps, the mixing far fewer, to the same point. (On
    /// 200 states the mixing of depth 8 stalls near 1e-8: a diffusive tail that long needs a
    /// preconditioner, which is what limits `comf2` at low density.)
    #[test]
    fn mixing_reaches_the_plain_fixed_point_in_fewer_steps() {
        let n = 40;
        let map = |x: &[f64], out: &mut [f64]| {
            out.fill(0.0);
            for i in 0..n {
                let (down, up) = (0.55 * 0.05, 0.45 * 0.05);
                out[i] += x[i] * (1.0 - down - up);
                out[i.saturating_sub(1)] += x[i] * down;
                out[(i + 1).min(n - 1)] += x[i] * up;
            }
        };
        let start: Vec<f64> = vec![1.0 / n as f64; n];
        let mut plain = start.clone();
        let mut next = vec![0.0; n];
        let mut steps = 0;
        loop {
            map(&plain, &mut next);
            steps += 1;
            let r = next
                .iter()
                .zip(&plain)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            std::mem::swap(&mut plain, &mut next);
            if r < 1e-15 {
                break;
            }
        }
        let mut mixed = start;
        let out = solve(&mut mixed, Anderson::default(), map).unwrap();
        assert!(out.iterations * 20 < steps, "{} vs {steps}", out.iterations);
        for (a, b) in mixed.iter().zip(&plain) {
            // A residual of 1e-14 on a chain this slow leaves errors up to ~1e-10.
            assert!((a - b).abs() < 1e-9, "{a} vs {b}");
        }
        let total: f64 = mixed.iter().sum();
        assert!((total - 1.0).abs() < 1e-12);
    }
}
