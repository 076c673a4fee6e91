//! Student's t distribution: a standard error estimated from `R` replicas is itself uncertain,
//! so `(mean − truth) / stderr` has `R − 1` degrees of freedom, not a normal tail. With 8
//! replicas a 5σ deviation has probability 1.6e-3, not 5.7e-7; a claim over a hundred grid
//! points needs the heavier tail.

/// `ln Γ(x)` for `x > 0` (Lanczos, g = 7, 9 terms; relative error < 1e-13).
fn ln_gamma(x: f64) -> f64 {
    const G: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let t = x + 7.5;
    let a = G[0] + (1..9).map(|i| G[i] / (x + i as f64)).sum::<f64>();
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// The regularised incomplete beta function `I_x(a, b)` (continued fraction, modified Lentz).
fn incomplete_beta(x: f64, a: f64, b: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    if x > (a + 1.0) / (a + b + 2.0) {
        return 1.0 - incomplete_beta(1.0 - x, b, a);
    }
    let front =
        (ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln()).exp() / a;
    let tiny = 1e-300;
    let (mut c, mut d) = (1.0, 1.0 - (a + b) * x / (a + 1.0));
    d = if d.abs() < tiny { 1.0 / tiny } else { 1.0 / d };
    let mut f = d;
    for m in 1..500 {
        let m = m as f64;
        for num in [
            m * (b - m) * x / ((a + 2.0 * m - 1.0) * (a + 2.0 * m)),
            -(a + m) * (a + b + m) * x / ((a + 2.0 * m) * (a + 2.0 * m + 1.0)),
        ] {
            d = 1.0 + num * d;
            d = if d.abs() < tiny { 1.0 / tiny } else { 1.0 / d };
            c = 1.0 + num / c;
            if c.abs() < tiny {
                c = tiny;
            }
            f *= c * d;
        }
        if (c * d - 1.0).abs() < 1e-15 {
            break;
        }
    }
    front * f
}

/// `P(|T| > t)` for Student's t with `nu` degrees of freedom.
pub fn two_sided_tail(t: f64, nu: f64) -> f64 {
    incomplete_beta(nu / (nu + t * t), nu / 2.0, 0.5)
}

/// The `t` with `P(|T| > t) = alpha` (bisection on the tail; `alpha` in `(0, 1)`).
pub fn two_sided_quantile(alpha: f64, nu: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, 1.0);
    while two_sided_tail(hi, nu) > alpha {
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if two_sided_tail(mid, nu) > alpha {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_are_reproduced() {
        // Two-sided 5 % and 1 % points from standard tables.
        for (alpha, nu, t) in [
            (0.05, 1.0, 12.706),
            (0.05, 7.0, 2.365),
            (0.01, 15.0, 2.947),
            (0.05, 1e6, 1.960),
            (0.01, 30.0, 2.750),
        ] {
            let q = two_sided_quantile(alpha, nu);
            assert!((q - t).abs() < 1e-3, "nu = {nu}: {q} vs {t}");
        }
        // Cauchy (nu = 1): P(|T| > 1) = 1/2 exactly.
        assert!((two_sided_tail(1.0, 1.0) - 0.5).abs() < 1e-12);
        // The normal tail at 5 sigma for large nu.
        assert!((two_sided_tail(5.0, 1e7) / 5.733e-7 - 1.0).abs() < 1e-3);
    }
}
