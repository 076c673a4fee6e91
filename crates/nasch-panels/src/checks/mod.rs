//! Evaluation of the paper's claims (`[[expect]]` in a panel config, validated into
//! [`Expectation`]s by `config`) on freshly computed data. [`crate::peaks`] is the peak rule,
//! [`claims`] has one function per claim kind, [`report`] the lines and tables a check prints.
//!
//! # Kinds
//!
//! | key | claim about each selected series |
//! |---|---|
//! | `peaks = n` | exactly `n` significant local maxima in `0..=x_max` |
//! | `peak_at = x` | one of the significant maxima is at `x` |
//! | `mode_at = x`, `mode_at_least = x`, `mode_at_most = x` | position of the largest `P(x)` |
//! | `mass_below = { x, max, min }` | `Σ_{x' < x} P(x')` within the bounds given |
//! | `mass_at = { x, max, min }` | `P(x)` within the bounds given |
//! | `agrees_with = "exact_ring"` (or `"two_cluster"`, `"mean_field"`) | every bin of a Monte Carlo series agrees with the theory at its density (and ring, for `exact_ring`) |
//! | `stationary = true` | the flux of the second half of the measurement equals that of the first half within the error bars: the warm-up removed the initial state |
//! | `coexistence = true` (or `false`) | the gap distribution has (has not) significant peaks both at `j = 0` (jammed vehicles) and at some `j > 0` (free flow): the point is in (outside) the coexistence region of a sweep |
//! | `regime = "one_peak"` (or `"jammed_and_free"`, `"two_peaks_off_zero"`) | the significant peaks are at most one; two or more with one at `j = 0`; two or more with none at `j = 0` (the categories of a coexistence map) |
//!
//! and about the selected series taken together, in increasing density:
//!
//! | key | claim |
//! |---|---|
//! | `increasing_at = x` | `P(x)` grows with the density, each step significant |
//! | `outer_peak_decreasing = true` | the largest-x significant peak moves to smaller x (never up, strictly down overall) |
//! | `differs_more_at_lower_density = "two_cluster"` | the total-variation distance to the `vmax = 1` theory at the same `c` and `p` (mass beyond `x_max` lumped into one bin) shrinks as `c` grows, each step significant |
//! | `coexistence_somewhere = true` (or `false`) | at least one (none) of the series is in the coexistence region |
//! | `flux_agrees_with = "exact_ring"` (or `"two_cluster"`, `"comf"`) | every Monte Carlo flux equals the theory's at its density (and ring) |
//! | `flux_on_jam_branch = true` | every slow-to-start (VDR) Monte Carlo flux equals the jammed branch's `(1 − p0)(1 − c)` (an infinite-ring result: `+ 1/L`) |
//! | `flux_plateau = true` | every Monte Carlo flux equals the same constant, their inverse-variance weighted mean: the flux does not depend on the density there (a bottleneck's plateau) |
//! | `kinds_same_speed = true` | on a road with slow vehicles both kinds have one mean speed, within the threshold plus `L/T` (over `T` measured steps no vehicle on one lane gains a lap on another): true on one lane, false where fast vehicles overtake |
//! | `flux_capped_by_slow = true` | the flux is at most the slow vehicles' free flow `c (vmax_s − p_s)` plus `c L/T` and the threshold: true on one lane |
//! | `flux_above_lanes = k` | each flux is above that of the series of the same model, density and slow vehicles on a road of `k` lanes |
//!
//! `series` selects by density (`series = 0.08`), by label (`series = "c = 0.08"`) or a list of
//! either; `vmax = v`, `p = q`, `initial = "megajam"`, `length = L`, `lanes = k`,
//! `lane_rule`, `pass_on_right` and `slow_fraction = f` restrict the choice to the
//! series of that model, start and ring (in a sweep, the grid points of one curve); without any, every series (the Monte Carlo ones for `agrees_with`, `stationary` and
//! `differs_more_at_lower_density`). A density picks the Monte Carlo series at that density if
//! there is one, else the theory curve. `sigmas = k` overrides the significance threshold.
//!
//! # What counts as a peak
//!
//! A local maximum at `x` is *significant* when its prominence (the height above the higher of
//! the two minima that separate it from higher ground, or from the ends of `0..=x_max`) is
//!
//! * at least `k` standard errors of that height difference, estimated from the replicas as the
//!   spread of the per-replica differences `P_r(x) − P_r(base)` (so correlations between bins are
//!   accounted for), with `k = 4` by default; and
//! * at least 1 % of the largest `P` in the series, so that a wiggle too small to see in the
//!   figure is not a peak however precise the data.
//!
//! The last bin, `x_max`, is a local maximum only when the mass beyond it (what `P` over
//! `0..=x_max` lacks of 1) is smaller than `P(x_max)`, so that `P(x_max + 1)` must be smaller
//! too; otherwise the histogram is cut where the distribution goes on and its last bin is no
//! peak. A sweep's grid point with at most one significant peak whose range holds less than
//! [`crate::sweep::MIN_MASS_IN_RANGE`] of its distribution has no regime on the coexistence map
//! (undecided: a second peak may lie beyond `x_max`).
//!
//! For a theory curve (no error bars) only the second condition applies. A 4σ threshold makes a
//! noise maximum in one of the ~30 bins of a series a rare event (one-sided normal tail 3e-5 per
//! bin); `cargo xtask check --quick --seeds 20` shows that every claim holds for 20 seeds at
//! quick statistics, and the full-statistics run agrees.
//!
//! Agreement with a theory allows `k σ` per bin (`k = 5` by default) for `exact_ring`, the exact
//! result for the run's own ring, and `k σ + 1/L` for the infinite-ring theories (`two_cluster`,
//! `mean_field`), `1/L` covering the finite-ring difference (measured by `nasch-theory`'s
//! `finite_size` example: at most `0.56/L`). σ is the replicas' standard error of the bin,
//! floored at the counting error `sqrt(P/n)` of `n` independent observations (the series'
//! histogram entries): a bin the replicas never saw has an estimated error of 0, but a count with
//! expectation `P·n` cannot be known better than that.
//!
//! `flux_agrees_with` is one claim about many points (a sweep's curve has a hundred), so its
//! tolerance is set for the family: each of `n` points may deviate by the Student-t quantile
//! with `R − 1` degrees of freedom (`R` replicas) whose two-sided tail is `10^-4 / n`
//! ([`claims::FLUX_FAMILY_ALPHA`]), so that a true claim fails with probability at most 10^-4
//! whatever the grid. The t tail, not the normal one, because σ is itself estimated from the
//! replicas: with 8 replicas a "5σ" deviation has probability 1.6·10^-3, not 5.7·10^-7 (see
//! [`student`]). `sigmas = k` replaces the quantile by `k`. Infinite-ring theories get `+ 1/L`.
//! `flux_on_jam_branch` and `flux_plateau` are judged the same way. The plateau's constant `J̄`
//! is the weighted mean of the same points, so `Var(J_i − J̄) = σ_i² − 1/Σ_k σ_k^−2 ≤ σ_i²`:
//! measured in `σ_i` the deviations are a little smaller than the threshold assumes, and a
//! true plateau fails less often than the family-wise rate says, never more.

pub mod claims;
mod kinds;
mod lanes;
pub mod report;
pub mod student;

pub use crate::config::{AGREE_SIGMAS, PEAK_SIGMAS};
pub use report::report_line;

use crate::config::{Claim, Expectation};
use crate::runner::PanelResult;

/// The outcome of one expectation.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// Whether the claim holds.
    pub passed: bool,
    /// One line: the claim, the series, what was observed.
    pub summary: String,
    /// On failure: the numbers that decided.
    pub details: String,
}

impl Outcome {
    /// A claim that could not be evaluated.
    pub fn failed(why: String) -> Outcome {
        Outcome {
            passed: false,
            summary: why,
            details: String::new(),
        }
    }
}

/// Evaluates one expectation on a panel's data.
pub fn evaluate(e: &Expectation, r: &PanelResult) -> Outcome {
    let one = &r.series[e.series[0]];
    match &e.claim {
        Claim::Peaks(n) => claims::peak_count(one, *n, e.sigmas),
        Claim::PeakAt(x) => claims::peak_at(one, *x, e.sigmas),
        Claim::ModeAt(x) => claims::mode_claim(one, "mode_at", *x, |m, x| m == x),
        Claim::ModeAtLeast(x) => claims::mode_claim(one, "mode_at_least", *x, |m, x| m >= x),
        Claim::ModeAtMost(x) => claims::mode_claim(one, "mode_at_most", *x, |m, x| m <= x),
        Claim::MassBelow(b) => claims::mass_claim(one, b, true),
        Claim::MassAt(b) => claims::mass_claim(one, b, false),
        Claim::AgreesWith(t) => claims::agrees_with(r, one, *t, e.sigmas),
        Claim::Stationary => claims::stationary(one, e.sigmas),
        Claim::IncreasingAt(x) => claims::increasing_at(r, e, *x),
        Claim::OuterPeakDecreasing => claims::outer_peak_decreasing(r, e),
        Claim::DiffersMoreAtLowerDensity(t) => claims::differs_more_at_lower_density(r, e, *t),
        Claim::Coexistence(b) => claims::coexistence(one, *b, e.sigmas),
        Claim::Regime(g) => claims::regime_claim(one, *g, e.sigmas),
        Claim::CoexistenceSomewhere(b) => claims::coexistence_somewhere(r, e, *b),
        Claim::FluxAgreesWith(t) => claims::flux_agrees_with(r, e, *t),
        Claim::FluxOnJamBranch => claims::flux_on_jam_branch(r, e),
        Claim::FluxPlateau => claims::flux_plateau(r, e),
        Claim::FluxPlateauLimit => claims::flux_plateau_limit(r, e),
        Claim::HigherIn(a, b) => claims::profile_windows(r, one, (*a, *b), true),
        Claim::EqualIn(a, b) => claims::profile_windows(r, one, (*a, *b), false),
        Claim::LanesAlike => lanes::lanes_alike(r, e),
        Claim::MoreInLane(k) => lanes::more_in_lane(r, e, *k),
        Claim::ChangeRatePeakAboveFluxMaximum => lanes::change_rate_peak(r, e),
        Claim::KindsSameSpeed => kinds::kinds_same_speed(r, e),
        Claim::FluxCappedBySlow => kinds::flux_capped_by_slow(r, e),
        Claim::FluxAboveLanes(k) => kinds::flux_above_lanes(r, e, *k),
    }
}

/// Evaluates every expectation of a panel, in config order.
pub fn evaluate_panel(r: &PanelResult) -> Vec<(Expectation, Outcome)> {
    r.panel
        .expect
        .iter()
        .map(|e| (e.clone(), evaluate(e, r)))
        .collect()
}
